// The tolerance study through the model: a metric that equals a variable
// (the static wheel force at SP is the static load the charge is solved
// from), whose mean and standard deviation are known in closed form; a
// variable the metric does not depend on, whose indices are exactly zero;
// results identical for any thread count and for rows evaluated in pieces;
// failed evaluations counted.
#include <gtest/gtest.h>

#include <cmath>

#include "isusim/core/error.h"
#include "isusim/design/tolerance.h"
#include "isusim/studies/studies.h"

using namespace isusim;
using namespace isusim::design;

namespace {

Study read(const std::string& text) { return parse_study_toml(text, "test.toml"); }

constexpr const char* kLoadStudy = R"(
[[variable]]
key = "gas.static_load"
distribution = "normal"
mean = "29.4 kN"
sigma = "500 N"

[[variable]]
key = "damper.C1"
distribution = "uniform"
lower = 0.55
upper = 0.70

[[metric]]
study = "static"
metric = "static_force_N"
)";

}  // namespace

TEST(ToleranceStudy, MetricEqualToANormalVariableHasItsMeanAndStandardDeviation) {
  const Study s = read(kLoadStudy);
  for (const Sampling sampling : {Sampling::sobol, Sampling::lhs}) {
    ToleranceOptions o;
    o.samples = 512;
    o.sampling = sampling;
    o.bootstrap = 100;
    const ToleranceResult r = tolerance_study(s, study_config(s, config::Config::defaults()), o);
    const auto& m = r.result.summary["metrics"][0];
    const double n = 512;
    // Sampling errors of the mean and the standard deviation of a normal sample.
    EXPECT_NEAR(m["mean"].get<double>(), 29400.0, 3 * 500.0 / std::sqrt(n)) << sampling_name(sampling);
    EXPECT_NEAR(m["std"].get<double>(), 500.0, 3 * 500.0 / std::sqrt(2 * (n - 1))) << sampling_name(sampling);
    // The normal quantiles: 1.6449 sigma at 95 %, 2.3263 sigma at 99 %.
    EXPECT_NEAR(m["percentiles"]["p95"].get<double>(), 29400.0 + 1.6449 * 500.0, 40.0);
    EXPECT_NEAR(m["percentiles"]["p50"].get<double>(), 29400.0, 40.0);
    // Sobol' indices: all of the variance from the load, none from C1. With
    // Sobol' points the estimate is close; with a Latin hypercube (random
    // pairs A, B) its error is of order 1/sqrt(n) = 0.04 and the bootstrap
    // interval holds the true value.
    const auto& idx = m["indices"];
    if (sampling == Sampling::sobol) {
      EXPECT_NEAR(idx[0]["first_order"].get<double>(), 1.0, 0.01);
      EXPECT_NEAR(idx[0]["total"].get<double>(), 1.0, 0.01);
    }
    for (const char* k : {"first_order_ci", "total_ci"}) {
      EXPECT_LE(idx[0][k][0].get<double>(), 1.0) << k << " " << sampling_name(sampling);
      EXPECT_GE(idx[0][k][1].get<double>(), 1.0) << k << " " << sampling_name(sampling);
    }
    EXPECT_EQ(idx[1]["first_order"].get<double>(), 0.0);  // f(A_B^C1) = f(A) exactly
    EXPECT_EQ(idx[1]["total"].get<double>(), 0.0);
    EXPECT_EQ(r.failed_evaluations, 0U);
    EXPECT_EQ(r.evaluations, 512U * 4);
  }
}

TEST(ToleranceStudy, IdenticalForAnyThreadCount) {
  const Study s = read(kLoadStudy);
  ToleranceOptions o;
  o.samples = 200;
  o.bootstrap = 50;
  o.threads = 1;
  const config::Config cfg = study_config(s, config::Config::defaults());
  const ToleranceResult one = tolerance_study(s, cfg, o);
  o.threads = 3;
  const ToleranceResult three = tolerance_study(s, cfg, o);
  EXPECT_EQ(one.result.summary.dump(), three.result.summary.dump());
  for (const auto& [stem, table] : one.result.tables) {
    std::ostringstream a, b;
    table.write_csv(a);
    three.result.tables.at(stem).write_csv(b);
    EXPECT_EQ(a.str(), b.str()) << stem;
  }
}

// The distributed study evaluates the rows in chunks anywhere and assembles
// them on the client: any split gives the files of the study run whole.
TEST(ToleranceStudy, RowsEvaluatedInPiecesGiveTheSameFiles) {
  const Study s = read(kLoadStudy);
  ToleranceOptions o;
  o.samples = 60;
  o.bootstrap = 20;
  const config::Config cfg = study_config(s, config::Config::defaults());
  const TolerancePlan plan(s, cfg, o);
  ASSERT_EQ(plan.evaluations(), 60U * 4U);  // n (k + 2), k = 2
  ToleranceRows rows;
  for (const std::size_t piece : {1U, 99U, 0U, 140U}) rows.append(plan.evaluate(rows.count, piece));
  EXPECT_EQ(result_files("tolerance", plan.assemble(rows).result),
            result_files("tolerance", tolerance_study(s, cfg, o).result));
  // Rows out of order, or not all of them, are refused.
  ToleranceRows gap;
  EXPECT_THROW(gap.append(plan.evaluate(1, 5)), InputError);
  ToleranceRows part;
  part.append(plan.evaluate(0, 10));
  EXPECT_THROW((void)plan.assemble(part), InputError);
  EXPECT_THROW((void)plan.evaluate(200, 41), InputError);
}

TEST(ToleranceStudy, NormalValuesAreQuantilesTruncatedToTheBounds) {
  Variable v;
  v.key = "damper.C1";
  v.distribution = Distribution::normal;
  v.sigma_si = 0.01;
  // Untruncated: the median is the mean; Phi(1) = 0.841344746 is one sigma above.
  EXPECT_NEAR(tolerance_value(v, 0.63, 0.5), 0.63, 1e-15);
  EXPECT_NEAR(tolerance_value(v, 0.63, 0.8413447460685429), 0.64, 1e-12);
  // Truncated to [0.62, 0.63]: every value inside, u = 1/2 at the truncated median.
  v.lower_si = 0.62;
  v.upper_si = 0.63;
  for (const double u : {1e-12, 0.3, 0.5, 0.9, 1 - 1e-12}) {
    const double x = tolerance_value(v, 0.63, u);
    EXPECT_GE(x, 0.62);
    EXPECT_LE(x, 0.63);
  }
  // Median of N(0.63, 0.01) on [0.62, 0.63]: Phi^-1((Phi(-1) + 1/2) / 2) sigma above the mean.
  EXPECT_NEAR(tolerance_value(v, 0.63, 0.5), 0.63 + 0.01 * (-0.44177054668658), 1e-12);
}

TEST(ToleranceStudy, FailedEvaluationsAreCountedAndLeftOut) {
  // A pre-deflection tolerance so wide that some samples press the stack
  // flat (pre_deflection >= series x cone_height = 4.7 mm): those rows fail.
  const Study s = read(R"(
[[variable]]
key = "spring.pre_deflection"
distribution = "normal"
sigma = "1.2 mm"
[[metric]]
study = "damper"
metric = "crack_pressure_jounce_Pa"
)");
  ToleranceOptions o;
  o.samples = 256;
  o.bootstrap = 20;
  const ToleranceResult r = tolerance_study(s, study_config(s, config::Config::defaults()), o);
  EXPECT_GT(r.failed_evaluations, 0U);
  const Table& t = r.result.tables.at("samples");
  std::size_t errors = 0;
  for (std::size_t i = 0; i < t.rows(); ++i) {
    if (std::get<std::string>(t.at(i, t.column_index("status"))) == "error") {
      ++errors;
      EXPECT_NE(std::get<std::string>(t.at(i, t.column_index("error"))).find("spring.pre_deflection"), std::string::npos);
    }
  }
  EXPECT_GT(errors, 0U);
  EXPECT_EQ(r.result.summary["metrics"][0]["count"].get<std::size_t>(), t.rows() - errors);
}
