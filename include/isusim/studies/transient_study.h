// The time-domain studies of `isusim transient` and `isusim response` (and
// their Python twins): tables with the CSV columns and summaries with the
// JSON keys of the command reference (README.md), docs/model.md §11.
#pragma once

#include <nlohmann/json.hpp>
#include <string_view>
#include <vector>

#include "isusim/studies/studies.h"
#include "isusim/transient/transient.h"

namespace isusim {

/// The configured motion (motion.kind) run through the time-domain unit:
/// tables "transient" (the samples, if `keep_samples`) and "events" (every
/// event of the run), the summary of `isusim transient`.
StudyResult transient_study(const UnitParams& p, bool keep_samples = true);

/// The summary object of a run (the JSON keys of `isusim transient`).
nlohmann::ordered_json transient_summary_json(const HydraulicModel& m, const WheelInput& motion,
                                              const TransientResult& r);

/// Frequencies from "FROM:TO:COUNT" (log-spaced, both ends included) or a
/// list "0.5 Hz,1 Hz,2 Hz"; each within motion.frequency's range.
/// @throws InputError naming `option`.
std::vector<double> parse_frequencies(std::string_view text, std::string_view option);

/// The limits of the dynamic stiffness of the unit linearised about SP
/// (docs/model.md §11, "Linear case"): w -> 0, the gas and the oil in
/// series; w -> infinity, the oil column alone (the damper blocked).
struct ResponseLimits {
  double static_stiffness_N_m = 0;
  double oil_column_stiffness_N_m = 0;
};
ResponseLimits response_limits(const HydraulicModel& m);

/// The frequencies and the amplitude of `isusim response` when not given.
inline constexpr std::string_view kDefaultResponseFrequencies = "0.1 Hz:20 Hz:30";
inline constexpr double kDefaultResponseAmplitude_m = 0.01;

/// The frequency response to a sine of `amplitude_m` about SP at each
/// frequency (docs/model.md §11), on `threads` threads: table "response" and
/// {"points": [...]} with the keys of `isusim response`, after the limits of
/// the linearisation and the largest loss angle with its frequency.
/// @throws InputError if the sine leaves the travel or a frequency is out of range.
/// `amplitude_name` names the amplitude in messages ("--amplitude").
StudyResult response_study(const UnitParams& p, const std::vector<double>& frequencies_Hz, double amplitude_m,
                           int threads = 1, std::string_view amplitude_name = "--amplitude");

}  // namespace isusim
