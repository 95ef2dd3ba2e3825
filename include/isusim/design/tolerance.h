// The spread a production batch will have (docs/design.md, "isusim
// tolerance"): the study's variables drawn from their tolerances (normal or
// uniform), the metrics' distribution (mean, standard deviation, percentiles,
// histogram) and their first-order and total Sobol' indices.
//
// n samples in Saltelli's scheme cost n (k + 2) evaluations for k variables
// (n without sensitivity). Every evaluation is a pure function of its row, so
// the rows are evaluated on any number of threads with identical results.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "isusim/config/config.h"
#include "isusim/design/evaluate.h"
#include "isusim/design/sampling.h"
#include "isusim/design/study.h"
#include "isusim/studies/studies.h"

namespace isusim::design {

struct ToleranceOptions {
  std::size_t samples = 1000;  ///< n, the rows of A (the distribution's sample)
  std::uint64_t seed = 1;      ///< of the sampling and the bootstrap
  Sampling sampling = Sampling::sobol;
  bool sensitivity = true;     ///< Sobol' indices (n (k + 2) evaluations instead of n)
  int bootstrap = 500;         ///< resamples for the intervals of the indices
  double confidence = 0.95;    ///< probability of those intervals
  int bins = 40;               ///< histogram bins per metric
  int threads = 1;
  void check() const;          ///< @throws InputError naming the option
};

/// The value of a variable at the unit-cube coordinate u in (0, 1): the
/// quantile of its (truncated) normal or uniform distribution. `mean` is the
/// normal's mean (start_values for Command::tolerance).
double tolerance_value(const Variable& v, double mean, double u);

struct ToleranceResult {
  StudyResult result;  ///< summary (tolerance.json); tables "samples", "histograms", "sensitivity"
  std::size_t evaluations = 0;
  std::size_t failed_evaluations = 0;
};

/// The evaluations of rows [first, first + count) of a tolerance study (rows
/// are numbered block by block: A, B, then A_B^(i) for each variable).
struct ToleranceRows {
  std::size_t first = 0;
  std::size_t count = 0;
  std::vector<double> values;       ///< count x metrics, row-major; NaN where a study failed
  std::vector<std::string> errors;  ///< count; empty where every study ran
  /// Appends the rows that follow these. @throws InputError if `next` does not start at first + count.
  void append(const ToleranceRows& next);
};

/// A tolerance study in its two parts, so that its evaluations can run
/// anywhere (isusim.distributed runs them on a cluster): the rows, each a pure
/// function of its index, and the result assembled from all of them.
/// tolerance_study() is evaluate(0, evaluations()) then assemble().
class TolerancePlan {
 public:
  /// @throws InputError on bad options or a study tolerance cannot use.
  TolerancePlan(const Study& study, const config::Config& cfg, const ToleranceOptions& options);

  std::size_t evaluations() const { return n_ * blocks_; }  ///< n (k + 2), or n without sensitivity
  std::size_t metric_count() const { return refs_.size(); }

  /// Rows [first, first + count) on options.threads threads. Progress per evaluation.
  /// @throws InputError if the range is not within evaluations().
  ToleranceRows evaluate(std::size_t first, std::size_t count, const ProgressFn& progress = {}) const;

  /// The result from every row. @throws InputError unless `rows` holds rows 0 to evaluations() - 1.
  ToleranceResult assemble(const ToleranceRows& rows) const;

 private:
  std::vector<double> inputs(std::size_t row) const;  // the variables' values of a row

  Study study_;
  ToleranceOptions options_;
  std::vector<double> means_;
  std::vector<MetricRef> refs_;
  Evaluator eval_;
  SaltelliDesign design_;
  std::size_t n_ = 0;
  std::size_t blocks_ = 0;
};

/// Runs the tolerance study on its configuration `cfg` (study_config).
/// Progress per evaluation. @throws InputError on a study tolerance cannot use.
ToleranceResult tolerance_study(const Study& study, const config::Config& cfg, const ToleranceOptions& options,
                                const ProgressFn& progress = {});

}  // namespace isusim::design
