// Fitting a study's variables to measured force-displacement loops
// (docs/design.md, "isusim fit"), with Ceres Solver as the flow-bench
// calibration does.
//
// Model ([fit] model = "cycle"): the quasi-static unit along each test's
// measured motion (run_sampled_motion; the velocity from the PCHIP
// interpolant of W_D(t)), the valve closed before each test's first sample.
// Residuals: measured minus model wheel force at every sample of every test,
// in N, each its own residual block so that a robust loss ([fit] loss) acts
// per sample. Derivatives: central differences through the whole model
// (least_squares.h). Standard errors sqrt(diag(sigma^2 (J^T J)^-1)),
// sigma^2 = RSS / (n - p); with a robust loss J and the residuals are those
// Ceres corrects by the loss (an approximation).
#pragma once

#include <optional>
#include <string>

#include "isusim/config/config.h"
#include "isusim/design/evaluate.h"
#include "isusim/design/loops.h"
#include "isusim/design/study.h"
#include "isusim/studies/studies.h"

namespace isusim::design {

struct FitOptions {
  int threads = 1;                 ///< tests evaluated in parallel (results identical for any count)
  int max_iterations = 100;        ///< Ceres iterations
  std::optional<Loss> loss;        ///< overrides the study's [fit] loss
  std::optional<double> loss_scale_N;
  void check() const;              ///< @throws InputError naming the option
};

struct FitResult {
  StudyResult result;        ///< summary (fit.json): values, stderr, correlation, ...; table "residuals"
  std::string fitted_toml;   ///< the configuration with the fitted values
  std::vector<std::string> keys;
  std::vector<double> values;
  std::vector<double> stderrs;
  bool converged = false;
};

/// Fits the study's variables (start: `start` or the configured value; bounds:
/// lower/upper or the key's allowed range) to the loops.
/// @throws InputError on a bad study, loops the model cannot follow at the start
///         values (a W_D beyond the linkage's reach, cavitation), or keys the loops
///         cannot identify; NumericalError if Ceres finds no usable solution.
FitResult fit_study(const Study& study, const config::Config& cfg, const LoopData& data, const FitOptions& options,
                    const ProgressFn& progress = {});

}  // namespace isusim::design
