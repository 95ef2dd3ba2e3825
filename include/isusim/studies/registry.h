// The registry of studies a design study may name (docs/design.md): each
// study's name, what it is, the summary metrics it provides and the function
// that runs it on a configuration. A design study's objectives, constraints
// and reported metrics are checked against this table before any work.
//
// Adding a study is one line in kStudies (src/studies/registry.cpp): its name,
// a description, its metric names (space-separated; a nested summary object's
// value as "object.key") and a function from a configuration to its summary.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <span>
#include <vector>

#include "isusim/config/config.h"
#include "isusim/core/units.h"

namespace isusim {

/// Runs a study on a configuration and returns its summary (the JSON of the command).
/// @throws InputError or NumericalError as the study does.
using StudySummaryFn = nlohmann::ordered_json (*)(const config::Config&);

struct RegisteredStudy {
  std::string_view name;     ///< "cycle": as written in a study file
  std::string_view doc;      ///< what it computes, for messages and docs/design.md
  std::string_view metrics;  ///< numeric summary keys, space-separated
  StudySummaryFn run;
};

/// Every registered study, in the order of the documentation.
std::span<const RegisteredStudy> study_registry();

/// The entry of a study, or nullptr.
const RegisteredStudy* find_study(std::string_view name);

/// The metric names of a study (its `metrics`, split).
std::vector<std::string> study_metrics(const RegisteredStudy& study);

/// Whether a study provides a metric.
bool has_metric(const RegisteredStudy& study, std::string_view metric);

/// "cycle, damper, static, spring": the names, for messages.
std::string registered_study_names();

/// The value of a metric in a summary: a number at the key, or inside nested
/// objects for "object.key"; nullopt if absent or not a number.
std::optional<double> metric_value(const nlohmann::ordered_json& summary, std::string_view metric);

/// The dimension of a metric from the unit suffix of its name (the project's
/// naming rule: energy_J, wheel_force_max_N, stiffness_at_sp_N_m, flow_max_m3_s);
/// dimensionless if the name carries no unit suffix.
units::Dimension metric_dimension(std::string_view metric);

}  // namespace isusim
