// The fit to measured loops: the PCHIP velocity against the analytic
// derivative of a sampled sine (second order), the unit along a sampled
// motion against run_cycle (the same physics and stepping), noise-free
// synthetic loops fitted back to the true values, and the coverage of the
// 3-sigma intervals over 100 noise seeds; the loop reader's errors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "isusim/core/error.h"
#include "isusim/design/fit.h"
#include "isusim/design/loops.h"
#include "isusim/motion/motion.h"
#include "isusim/quasistatic/cycle.h"

using namespace isusim;
using namespace isusim::design;

namespace {

constexpr double kPi = 3.14159265358979323846;

// The largest velocity error of the PCHIP derivative of Eq. 9 sampled N times a
// period, away from the turning points (|cos| > 0.3), relative to the amplitude velocity.
double pchip_velocity_error(const WheelMotion& m, int N) {
  std::vector<double> t, W;
  for (int i = 0; i <= N; ++i) {
    t.push_back(i / (m.frequency_Hz * N));
    W.push_back(wheel_displacement_m(m, t.back()));
  }
  const SampledMotion s = sampled_motion(t, W, "sine");
  const double vmax = max_wheel_velocity_m_s(m);
  double worst = 0;
  for (int i = 1; i < N; ++i) {
    const double v = wheel_velocity_m_s(m, t[static_cast<std::size_t>(i)]);
    if (std::fabs(v) < 0.3 * vmax) continue;
    worst = std::max(worst, std::fabs(s.V_m_s[static_cast<std::size_t>(i)] - v) / vmax);
  }
  return worst;
}

Study fit_study_text(const std::string& variables) { return parse_study_toml("[fit]\nmodel = \"cycle\"\n" + variables, "fit.toml"); }

const char* kFourKeys = R"(
[[variable]]
key = "damper.C1"
start = 0.55
[[variable]]
key = "damper.C3"
start = 0.45
[[variable]]
key = "linkage.piston_friction"
start = 0.03
[[variable]]
key = "gas.polytropic_exponent"
start = 1.3
)";

}  // namespace

TEST(SampledMotion, PchipVelocityConvergesAtSecondOrder) {
  const WheelMotion m = make_motion(config::Config::defaults().resolve().motion);
  const double e1 = pchip_velocity_error(m, 200);
  const double e2 = pchip_velocity_error(m, 400);
  const double e3 = pchip_velocity_error(m, 800);
  EXPECT_LT(e1, 1e-3);
  EXPECT_GT(e1 / e2, 3.5);  // 4 for second order
  EXPECT_GT(e2 / e3, 3.5);
}

TEST(SampledMotion, RejectsTooFewSamplesAndTimesThatDoNotIncrease) {
  EXPECT_THROW(sampled_motion({0, 1, 2}, {0, 1, 0}, "x"), InputError);
  EXPECT_THROW(sampled_motion({0, 1, 1, 2}, {0, 1, 0, 1}, "x"), InputError);
  EXPECT_THROW(sampled_motion({0, 1, 2, 3}, {0, 1, NAN, 1}, "x"), InputError);
}

TEST(SampledMotion, TheUnitAlongTheCyclesOwnMotionIsTheCycle) {
  // Along the samples of run_cycle's reported period with the exact velocity,
  // run_sampled_motion gives run_cycle's forces: at t = 0 the flow rises
  // (the largest wheel velocity is later), so the valve that starts closed is
  // on the loading branch as the settled one is.
  const UnitModel m = make_unit(config::Config::defaults().resolve());
  const CycleResult c = run_cycle(m);
  SampledMotion s;
  for (const CycleSample& x : c.samples) {
    const WheelState w = wheel_state(m.motion, x.t_s);
    s.t_s.push_back(x.t_s);
    s.W_D_m.push_back(w.displacement_m);
    s.V_m_s.push_back(w.velocity_m_s);
  }
  const std::vector<CycleSample> r = run_sampled_motion(m, s);
  ASSERT_EQ(r.size(), c.samples.size());
  for (std::size_t i = 0; i < r.size(); ++i) {
    EXPECT_NEAR(r[i].F_w_N, c.samples[i].F_w_N, 1e-7 * std::fabs(c.samples[i].F_w_N)) << "sample " << i;
    EXPECT_NEAR(r[i].s_dm_m, c.samples[i].s_dm_m, 1e-12) << "sample " << i;
  }
}

TEST(SampledMotion, EnergyWithThePchipVelocityConvergesToTheCycles) {
  const UnitModel m = make_unit(config::Config::defaults().resolve());
  const double E = run_cycle(m, CycleOptions{false}).summary.energy_J;
  double previous = 0;
  for (const int N : {250, 500, 1000, 2000}) {
    std::vector<double> t, W;
    for (int i = 0; i <= N; ++i) {
      t.push_back(i / (m.motion.frequency_Hz * N));
      W.push_back(wheel_displacement_m(m.motion, t.back()));
    }
    const std::vector<CycleSample> r = run_sampled_motion(m, sampled_motion(t, W, "sine"), false);
    double e = 0;
    for (std::size_t i = 1; i < r.size(); ++i) e += 0.5 * (r[i].F_w_N + r[i - 1].F_w_N) * (r[i].W_D_m - r[i - 1].W_D_m);
    const double err = std::fabs(e - E) / E;
    if (N > 250) {
      EXPECT_LT(err, previous) << N;
    }
    previous = err;
  }
  EXPECT_LT(previous, 2e-3);
}

TEST(Fit, NoiseFreeLoopsGiveBackTheTrueValues) {
  LoopPlan plan;
  plan.frequencies_Hz = {0.5, 1.0};
  plan.noise = 0.0;
  const config::Config truth = config::Config::defaults();  // C1 0.63, C3 0.35, friction 0.05, n 1.4
  const LoopData data = synthesize_loops(truth, plan);
  const Study s = fit_study_text(kFourKeys);
  FitOptions o;
  o.threads = 2;
  const FitResult r = fit_study(s, study_config(s, truth), data, o);
  EXPECT_TRUE(r.converged);
  const double want[] = {0.63, 0.35, 0.05, 1.4};
  for (std::size_t k = 0; k < 4; ++k) EXPECT_NEAR(r.values[k], want[k], 1e-6) << r.keys[k];
  EXPECT_LT(r.result.summary["rms_residual_N"].get<double>(), 1e-3);
}

TEST(Fit, ThreeSigmaIntervalsCoverTheTruthOverNoiseSeeds) {
  // 1 % noise (of each test's peak force) on two tests, 100 seeds: the
  // 3-sigma interval of every key holds the true value in at least 95 fits.
  const config::Config truth = config::Config::defaults();
  const Study s = fit_study_text(kFourKeys);
  const config::Config cfg = study_config(s, truth);
  const double want[] = {0.63, 0.35, 0.05, 1.4};
  int covered[4] = {0, 0, 0, 0};
  double worst_z[4] = {0, 0, 0, 0};
  for (std::uint64_t seed = 1; seed <= 100; ++seed) {
    LoopPlan plan;
    plan.frequencies_Hz = {0.5, 1.0};
    plan.samples_per_period = 100;
    plan.noise = 0.01;
    plan.seed = seed;
    const FitResult r = fit_study(s, cfg, synthesize_loops(truth, plan), FitOptions{});
    for (std::size_t k = 0; k < 4; ++k) {
      const double z = std::fabs(r.values[k] - want[k]) / r.stderrs[k];
      covered[k] += z <= 3.0 ? 1 : 0;
      worst_z[k] = std::max(worst_z[k], z);
    }
  }
  for (std::size_t k = 0; k < 4; ++k) {
    std::printf("coverage %s: %d of 100 within 3 sigma, largest |z| %.3g\n", s.variables[k].key.c_str(), covered[k],
                worst_z[k]);
    EXPECT_GE(covered[k], 95) << s.variables[k].key << ": covered in " << covered[k] << " of 100, largest |z| "
                              << worst_z[k];
  }
}

TEST(Fit, RobustLossIgnoresAnOutlier) {
  LoopPlan plan;
  plan.frequencies_Hz = {0.5, 1.0};
  plan.noise = 0.0;
  const config::Config truth = config::Config::defaults();
  LoopData data = synthesize_loops(truth, plan);
  data.tests[0].F_w_N[50] += 20000.0;  // one gross error of 20 kN
  const Study s = fit_study_text(kFourKeys);
  FitOptions o;
  o.loss = Loss::cauchy;
  o.loss_scale_N = 100.0;
  const FitResult robust = fit_study(s, study_config(s, truth), data, o);
  const FitResult plain = fit_study(s, study_config(s, truth), data, FitOptions{});
  EXPECT_LT(std::fabs(robust.values[0] - 0.63), 0.1 * std::fabs(plain.values[0] - 0.63));
  EXPECT_NEAR(robust.values[0], 0.63, 1e-3);
}

TEST(Loops, ReaderErrorsNameTheFileLineAndColumn) {
  const auto err = [](const std::string& text) {
    try {
      parse_loops_csv(text, "loops.csv");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  const std::string head = "test,t_s,W_D_m,F_w_N\n";
  const std::string a = "a,0,0,1\na,0.1,0.01,2\na,0.2,0.02,3\na,0.3,0.01,2\n";
  EXPECT_NE(err("test,t_s,W_D_m\na,0,0\n").find("no column \"F_w_N\""), std::string::npos);
  EXPECT_NE(err(head + a + "b,0,0,1\na,0.4,0,1\n").find("line 7: test \"a\" continues after another test"),
            std::string::npos);
  EXPECT_NE(err(head + "a,0,0,1\na,0,0,1\n").find("line 3, column t_s"), std::string::npos);
  EXPECT_NE(err(head + "a,0,0,1\na,0.1,x,1\n").find("line 3, column W_D_m: \"x\" is not a number"), std::string::npos);
  EXPECT_NE(err(head + "a,0,0,1\na,0.1,0,1\n").find("test \"a\" has 2 sample(s)"), std::string::npos);
  const LoopData d = parse_loops_csv("# rig\n" + head + a, "loops.csv");
  ASSERT_EQ(d.tests.size(), 1U);
  EXPECT_EQ(d.tests[0].lines.front(), 3);
  EXPECT_DOUBLE_EQ(d.tests[0].W_D_m[1], 0.01);
}
