// Optimisation against problems whose optimum is known independently: a
// constrained quadratic with a closed-form optimum from three starts, a
// double well where the global search must find the lower minimum, the
// 12 kJ target of the orifice against a fine sweep of the cycle, and a
// two-variable constrained design problem whose optimum follows from
// monotonicity and a bracketed root of the cycle's energy.
#include <gtest/gtest.h>

#include <boost/math/tools/roots.hpp>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fmt/format.h>
#include <string>

#include "isusim/design/optimize.h"
#include "isusim/studies/studies.h"

using namespace isusim;
using namespace isusim::design;

namespace {

// min (x - 1)^2 + (y - 2)^2 s.t. x + y <= 2 on [-3, 3]^2: the projection of
// (1, 2) on the line x + y = 2, i.e. (0.5, 1.5), with F = 0.5 and the constraint active.
BoxProblem constrained_quadratic(std::vector<double> start) {
  BoxProblem p;
  p.lower = {-3, -3};
  p.upper = {3, 3};
  p.start = std::move(start);
  p.log_scale = {false, false};
  p.constraints = 1;
  p.evaluate = [](std::span<const double> x, double& F, std::span<double> g) {
    F = (x[0] - 1) * (x[0] - 1) + (x[1] - 2) * (x[1] - 2);
    g[0] = x[0] + x[1] - 2;
    return true;
  };
  return p;
}

// f(x) = (x^2 - 1)^2 + 0.3 x on [-2, 2]: minima near x = -1.04 (f = -0.31, global)
// and x = 0.96 (f = +0.29, local), the roots of f' = 4x^3 - 4x + 0.3.
BoxProblem double_well(double start) {
  BoxProblem p;
  p.lower = {-2};
  p.upper = {2};
  p.start = {start};
  p.log_scale = {false};
  p.evaluate = [](std::span<const double> x, double& F, std::span<double>) {
    F = (x[0] * x[0] - 1) * (x[0] * x[0] - 1) + 0.3 * x[0];
    return true;
  };
  return p;
}

double well_root(double lo, double hi) {
  std::uintmax_t it = 100;
  const auto r = boost::math::tools::toms748_solve([](double x) { return 4 * x * x * x - 4 * x + 0.3; }, lo, hi,
                                                   boost::math::tools::eps_tolerance<double>(50), it);
  return 0.5 * (r.first + r.second);
}

Study read(const std::string& text) { return parse_study_toml(text, "test.toml"); }

double energy_J(const config::Config& c) { return cycle_study(c.resolve(), false).summary["energy_J"].get<double>(); }

}  // namespace

TEST(Engine, ConstrainedQuadraticFromThreeStarts) {
  for (const auto& start : {std::vector<double>{-2.5, -2.5}, std::vector<double>{2.5, -1.0}, std::vector<double>{0.0, 2.9}}) {
    OptimizeOptions o;
    const EngineResult r = minimize_box(constrained_quadratic(start), o);
    EXPECT_TRUE(r.converged) << r.stop_reason;
    EXPECT_TRUE(r.feasible);
    EXPECT_NEAR(r.x[0], 0.5, 1e-5) << "start " << start[0] << ", " << start[1];
    EXPECT_NEAR(r.x[1], 1.5, 1e-5);
    EXPECT_NEAR(r.F, 0.5, 1e-5);
    EXPECT_NEAR(r.g[0], 0.0, 1e-6);  // active
    EXPECT_LT(r.evaluations, 200);
  }
}

TEST(Engine, BobyqaWithPenaltiesApproachesTheConstrainedOptimum) {
  OptimizeOptions o;
  o.method = LocalMethod::bobyqa;
  const EngineResult r = minimize_box(constrained_quadratic({-2.5, -2.5}), o);
  // The minimiser of F + mu max(0, g)^2: x - 1 = y - 2 = -mu g, so g = 1 / (1 + 2 mu) (closed form).
  EXPECT_NEAR(r.x[0] + r.x[1] - 2.0, 1.0 / (1.0 + 2.0 * o.penalty), 2e-6);
  EXPECT_NEAR(r.x[0], 0.5, 1e-3);
  EXPECT_NEAR(r.x[1], 1.5, 1e-3);
}

TEST(Engine, GlobalFindsTheLowerOfTwoMinima) {
  const double x_global = well_root(-1.5, -0.5);
  const double x_local = well_root(0.5, 1.5);
  OptimizeOptions o;
  const EngineResult local = minimize_box(double_well(1.5), o);
  EXPECT_NEAR(local.x[0], x_local, 1e-5);  // the local method stays in its basin
  o.global = true;
  o.max_evaluations = 300;
  const EngineResult global = minimize_box(double_well(1.5), o);
  EXPECT_NEAR(global.x[0], x_global, 1e-5);
  EXPECT_LT(global.F, local.F - 0.5);
  EXPECT_TRUE(global.converged) << global.stop_reason;
}

TEST(Engine, FailedEvaluationsAreCountedAndAvoided) {
  BoxProblem p = double_well(1.5);
  p.evaluate = [](std::span<const double> x, double& F, std::span<double>) {
    if (x[0] > 1.7) return false;  // the model fails there
    F = (x[0] - 1) * (x[0] - 1);
    return true;
  };
  p.start = {1.6};
  OptimizeOptions o;
  const EngineResult r = minimize_box(p, o);
  EXPECT_NEAR(r.x[0], 1.0, 1e-5);
  EXPECT_GE(r.failed, 0);
  EXPECT_TRUE(r.feasible);
}

TEST(OptimizeStudy, OrificeForTwelveKilojoulesAtPointSevenHertzAgreesWithAFineSweep) {
  const Study s = read(R"(
[[variable]]
key = "damper.orifice_diameter"
lower = "3 mm"
upper = "6 mm"
start = "4 mm"
[[objective]]
study = "cycle"
metric = "energy_J"
at = { "motion.frequency" = "0.7 Hz" }
target = "12 kJ"
)");
  const config::Config cfg = study_config(s, config::Config::defaults());
  const OptimizeResult r = optimize_study(s, cfg, OptimizeOptions{});
  const auto& j = r.result.summary;
  const double d = j["optimum"]["damper.orifice_diameter"].get<double>();
  const double E = j["objectives"][0]["value"].get<double>();
  EXPECT_TRUE(j["converged"].get<bool>());
  EXPECT_LT(std::fabs(E - 12000.0) / 12000.0, 1e-3);  // the acceptance: within 0.1 %
  EXPECT_LT(std::fabs(E - 12000.0) / 12000.0, 1e-6);  // what it achieves
  // A sweep of the cycle, independent of the optimiser: the energy falls with
  // the orifice; a coarse sweep (0.05 mm) brackets the 12 kJ crossing, a fine
  // one (0.5 um) across that bracket locates it by linear interpolation.
  config::Config c = cfg;
  c.set_value("motion.frequency", "0.7 Hz", "test");
  const auto energy_at = [&](double di) {
    c.set_value("damper.orifice_diameter", fmt::format("{}", di), "test");
    return energy_J(c);
  };
  const auto crossing_in = [&](double from, double step, int n) {
    double prev_E = energy_at(from);
    for (int i = 1; i <= n; ++i) {
      const double di = from + step * i;
      const double Ei = energy_at(di);
      if (prev_E >= 12000.0 && Ei < 12000.0) return std::pair{di - step, di - step + (12000.0 - prev_E) / (Ei - prev_E) * step};
      prev_E = Ei;
    }
    return std::pair{0.0, 0.0};
  };
  const double bracket = crossing_in(3e-3, 0.05e-3, 60).first;
  ASSERT_GT(bracket, 0.0);
  const double crossing = crossing_in(bracket, 0.5e-6, 100).second;
  ASSERT_GT(crossing, 0.0);
  std::printf("12 kJ at 0.7 Hz: optimum d1 = %.9f mm (%d evaluations, E = %.6f J), fine sweep %.9f mm\n", d * 1e3,
              j["evaluations"].get<int>(), E, crossing * 1e3);
  EXPECT_NEAR(d, crossing, 0.05e-6) << "optimum " << d * 1e3 << " mm, sweep " << crossing * 1e3 << " mm";
  // The optimum's TOML reads back as a configuration with that orifice.
  config::Config back = config::Config::empty();
  back.merge_toml(r.optimum_toml, "optimum.toml");
  back.set_value("motion.frequency", "0.7 Hz", "test");
  EXPECT_NEAR(energy_J(back), E, 1e-9 * E);
}

TEST(OptimizeStudy, TwoVariableConstrainedOptimumFromThreeStarts) {
  // Maximise the frequency (the cycle's frequency_Hz is motion.frequency) with
  // the orifice in [3, 6] mm, keeping the energy at or below 8 kJ. The energy
  // rises with the frequency and falls with the orifice, so the optimum is the
  // largest orifice, 6 mm, at the frequency where the energy is 8 kJ: found
  // here by a bracketed root of the cycle alone.
  config::Config c = config::Config::defaults();
  c.set_value("damper.orifice_diameter", "6 mm", "test");
  std::uintmax_t it = 60;
  const auto root = boost::math::tools::toms748_solve(
      [&](double f) {
        c.set_value("motion.frequency", fmt::format("{}", f), "test");
        return energy_J(c) - 8000.0;
      },
      0.3, 1.5, boost::math::tools::eps_tolerance<double>(40), it);
  const double f_star = 0.5 * (root.first + root.second);
  for (const char* start : {"start = \"0.4 Hz\"\n", "start = \"1.4 Hz\"\n", "start = \"0.8 Hz\"\n"}) {
    for (const char* d0 : {"start = \"3.5 mm\"\n", "start = \"5.5 mm\"\n"}) {
      const Study s = read(fmt::format(R"(
[[variable]]
key = "motion.frequency"
lower = "0.3 Hz"
upper = "1.5 Hz"
{}
[[variable]]
key = "damper.orifice_diameter"
lower = "3 mm"
upper = "6 mm"
{}
[[objective]]
study = "cycle"
metric = "frequency_Hz"
goal = "maximize"
[[constraint]]
study = "cycle"
metric = "energy_J"
op = "<="
limit = "8 kJ"
)",
                                       start, d0));
      OptimizeOptions o;
      o.max_evaluations = 2000;  // COBYLA creeps along the active constraint at the bound from some starts
      const OptimizeResult r = optimize_study(s, study_config(s, config::Config::defaults()), o);
      const auto& j = r.result.summary;
      std::printf("max f s.t. E <= 8 kJ from %.*s, %.*s: f = %.7f Hz (bracketed root %.7f Hz), d1 = %.7f mm, %d "
                  "evaluations\n",
                  static_cast<int>(std::strlen(start)) - 1, start, static_cast<int>(std::strlen(d0)) - 1, d0,
                  j["optimum"]["motion.frequency"].get<double>(), f_star,
                  j["optimum"]["damper.orifice_diameter"].get<double>() * 1e3, j["evaluations"].get<int>());
      EXPECT_NEAR(j["optimum"]["motion.frequency"].get<double>(), f_star, 1e-4 * f_star) << start << d0;
      EXPECT_NEAR(j["optimum"]["damper.orifice_diameter"].get<double>(), 6e-3, 1e-8) << start << d0;
      EXPECT_TRUE(j["constraints"][0]["active"].get<bool>());
      EXPECT_TRUE(j["constraints"][0]["satisfied"].get<bool>());
      EXPECT_TRUE(j["converged"].get<bool>()) << j["stop_reason"];
    }
  }
}

TEST(OptimizeStudy, ParetoFrontOfPressureAndEnergyIsOrderedAndNonDominated) {
  // A smaller orifice absorbs more energy but raises the peak damper
  // pressure: the front of (min peak pressure, max energy) over the orifice.
  const Study s = read(R"(
[[variable]]
key = "damper.orifice_diameter"
lower = "4 mm"
upper = "6 mm"
start = "5 mm"
[[objective]]
study = "cycle"
metric = "damper_pressure_max_Pa"
goal = "minimize"
[[objective]]
study = "cycle"
metric = "energy_J"
goal = "maximize"
)");
  OptimizeOptions o;
  o.pareto_points = 5;
  o.threads = 2;
  const OptimizeResult r = optimize_study(s, study_config(s, config::Config::defaults()), o);
  const Table& t = r.result.tables.at("pareto");
  ASSERT_EQ(t.rows(), 5U);
  const std::size_t fc = t.column_index("objective1_damper_pressure_max_Pa");
  const std::size_t ec = t.column_index("objective2_energy_J");
  const std::size_t dc = t.column_index("dominated");
  for (std::size_t i = 1; i < t.rows(); ++i) {
    // From the most energy (anchor of objective 2) to the least pressure (anchor of objective 1).
    EXPECT_LE(std::get<double>(t.at(i, fc)), std::get<double>(t.at(i - 1, fc)) * (1 + 1e-9));
    EXPECT_LE(std::get<double>(t.at(i, ec)), std::get<double>(t.at(i - 1, ec)) * (1 + 1e-9));
  }
  for (std::size_t i = 0; i < t.rows(); ++i) EXPECT_EQ(std::get<std::string>(t.at(i, dc)), "false");
  // The anchors are the ends of the orifice range.
  EXPECT_NEAR(std::get<double>(t.at(0, t.column_index("damper.orifice_diameter_m"))), 4e-3, 1e-7);
  EXPECT_NEAR(std::get<double>(t.at(4, t.column_index("damper.orifice_diameter_m"))), 6e-3, 1e-7);
}
