// Property-based tests (RapidCheck, fixed seed) over random valid designs
// around the built-in configuration: every numeric key of key_table() that has
// a default (except [simulation]) is scaled by a factor in [0.8, 1.25]
// (log-uniform), every count moved by -1, 0 or +1; designs the configuration's
// own validation rejects are discarded. For each design:
//   - every output of the cycle is finite; E_D >= 0; Q1 + Q3 = Q0;
//   - the virtual-work identity F_w dW/dt = F_p v_m without piston friction;
//   - every event lies where the flow equals its threshold;
//   - on each steady branch of the damper the opening solves the spring
//     balance, the pressure drop rises with the flow, and the loading branch is
//     at or above the unloading one at the same flow.
// A failing design is printed as a ready-to-run `isusim cycle --set ...` line
// (shrunk towards the defaults).
//
// ISUSIM_PROPERTY_SEED and ISUSIM_PROPERTY_DESIGNS override the seed and the
// number of designs (to explore; the defaults are what CI runs).
#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <rapidcheck/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fmt/format.h>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "isusim/config/config.h"
#include "isusim/quasistatic/cycle.h"
#include "isusim/unit/damper.h"
#include "isusim/core/error.h"
#include "isusim/motion/motion.h"
#include "isusim/unit/unit.h"
#include "isusim/core/units.h"

using namespace isusim;
using config::Config;
using units::Dimension;

namespace {

constexpr int kSamplesPerCycle = 400;
constexpr int kDesigns = 1000;
constexpr std::uint64_t kSeed = 20240608;
constexpr int kFactorSteps = 1000;  // factor = 1.25^(i / kFactorSteps), i in [-kFactorSteps, kFactorSteps]

// One varied key of the table.
struct Axis {
  std::string key;
  Dimension dim;
  double default_si;
  double min, max;
};

std::vector<Axis> axes() {
  std::vector<Axis> out;
  const Config defaults = Config::defaults();
  for (const auto& k : config::key_table()) {
    if (k.dim == Dimension::choice || k.dim == Dimension::length_list || k.default_value.empty() ||
        k.key.starts_with("simulation.")) {
      continue;
    }
    // Keys that do not apply to the built-in model are refused there.
    if (!config::condition_holds(k.applies_when, [&](std::string_view key) { return defaults.choice(key); },
                                 [&](std::string_view key) { return defaults.get(key).has_value(); })) {
      continue;
    }
    const Dimension parse_dim = k.dim == Dimension::count ? Dimension::dimensionless : k.dim;
    out.push_back({std::string(k.key), k.dim, units::parse_quantity(k.default_value, parse_dim, k.key), k.min, k.max});
  }
  return out;
}

// A design: the --set assignments that differ from the built-in configuration.
struct Design {
  std::vector<std::string> sets;
};

std::string command_line(const std::vector<std::string>& sets) {
  std::string out = "isusim cycle";
  for (const auto& s : sets) out += " --set " + s;
  return out;
}

std::vector<std::string> with_simulation(std::vector<std::string> sets) {
  sets.push_back(fmt::format("simulation.samples_per_cycle={}", kSamplesPerCycle));
  sets.push_back("simulation.cycles=2");
  return sets;
}

void showValue(const Design& d, std::ostream& os) { os << command_line(with_simulation(d.sets)); }

Design design_of(const std::vector<Axis>& ax, const std::vector<int>& steps) {
  Design d;
  for (std::size_t i = 0; i < ax.size(); ++i) {
    if (steps[i] == 0) continue;
    const Axis& a = ax[i];
    double v = 0;
    if (a.dim == Dimension::count) {
      v = std::clamp(a.default_si + steps[i], a.min, a.max);
    } else {
      v = a.default_si * std::pow(1.25, static_cast<double>(steps[i]) / kFactorSteps);
    }
    if (v == a.default_si) continue;
    d.sets.push_back(fmt::format("{}={}", a.key, units::format_number(v)));
  }
  return d;
}

// Each axis draws an integer in [-kFactorSteps, kFactorSteps], shrinking towards
// 0 (the default); a count moves by -1 below -kFactorSteps/3, +1 above +kFactorSteps/3.
rc::Gen<Design> designs() {
  const std::vector<Axis> ax = axes();
  auto raw = rc::gen::container<std::vector<int>>(ax.size(), rc::gen::inRange(-kFactorSteps, kFactorSteps + 1));
  return rc::gen::map(raw, [ax](std::vector<int> steps) {
    for (std::size_t i = 0; i < ax.size(); ++i) {
      if (ax[i].dim == Dimension::count) steps[i] = steps[i] < -kFactorSteps / 3 ? -1 : (steps[i] > kFactorSteps / 3 ? 1 : 0);
    }
    return design_of(ax, steps);
  });
}

// Counters of one run.
struct Tally {
  int accepted = 0;
  int discarded = 0;
};
Tally g_tally;

// Fails the property with the reproducer.
#define REQUIRE_OR_SHOW(cond, sets, ...)                                                              \
  do {                                                                                                \
    if (!(cond)) {                                                                                    \
      RC_FAIL(fmt::format(__VA_ARGS__) + "\n  reproduce: " + command_line(with_simulation(sets))); \
    }                                                                                                 \
  } while (false)

bool finite_all(std::initializer_list<double> xs) {
  return std::all_of(xs.begin(), xs.end(), [](double x) { return std::isfinite(x); });
}

double flow_at(const UnitModel& m, double t) {
  const Kinematics k = solve_kinematics(m.linkage, wheel_displacement_m(m.motion, t), wheel_velocity_m_s(m.motion, t));
  return m.piston_area_m2 * k.piston_velocity_m_s;
}

UnitModel model_of(const std::vector<std::string>& sets) {
  Config c = Config::defaults();
  for (const auto& s : sets) c.set(s);
  return make_unit(c.resolve());
}

void check_cycle(const std::vector<std::string>& sets, const UnitModel& m) {
  CycleResult r;
  try {
    r = run_cycle(m);
  } catch (const std::exception& e) {
    REQUIRE_OR_SHOW(false, sets, "run_cycle threw on an accepted design: {}", e.what());
  }
  REQUIRE_OR_SHOW(r.samples.size() == kSamplesPerCycle + 1u, sets, "{} samples", r.samples.size());
  for (const CycleSample& s : r.samples) {
    REQUIRE_OR_SHOW(finite_all({s.t_s, s.W_D_m, s.theta1_rad, s.theta2_rad, s.theta3_rad, s.d_m_m, s.d_p_m, s.v_m_m_s,
                                s.Q0_m3_s, s.Q1_m3_s, s.Q3_m3_s, s.s_dm_m, s.p_g_Pa, s.p_d_Pa, s.p_Pa, s.F_c_N, s.F_w_N,
                                s.F_w_undamped_N}),
                    sets, "non-finite output at t = {} s", s.t_s);
    const double q_scale = std::fabs(s.Q0_m3_s) + 1e-300;
    REQUIRE_OR_SHOW(std::fabs(s.Q1_m3_s + s.Q3_m3_s - s.Q0_m3_s) <= 1e-12 * q_scale, sets,
                    "continuity at t = {} s: Q1 + Q3 = {} + {} != Q0 = {}", s.t_s, s.Q1_m3_s, s.Q3_m3_s, s.Q0_m3_s);
    REQUIRE_OR_SHOW(s.s_dm_m >= 0.0 && s.s_dm_m <= m.damper.max_opening_m, sets, "opening {} m outside [0, {}]",
                    s.s_dm_m, m.damper.max_opening_m);
  }
  const CycleSummary& y = r.summary;
  REQUIRE_OR_SHOW(finite_all({y.energy_J, y.wheel_force_max_N, y.wheel_force_min_N, y.flow_max_m3_s, y.flow_min_m3_s,
                              y.damper_pressure_max_Pa, y.damper_pressure_min_Pa, y.charge_pressure_Pa,
                              y.gas_pressure_max_Pa, y.opening_max_m}),
                  sets, "non-finite summary");
  REQUIRE_OR_SHOW(y.energy_J >= 0.0, sets, "E_D = {} J < 0", y.energy_J);
  for (const CycleEvent& e : r.events) {
    REQUIRE_OR_SHOW(finite_all({e.time_s, e.wheel_displacement_m, e.flow_m3_s, e.wheel_force_N}), sets,
                    "non-finite event {}", event_name(e.type));
    const double q = flow_at(m, e.time_s);
    REQUIRE_OR_SHOW(std::fabs(q - e.flow_m3_s) <= 1e-6 * std::fabs(e.flow_m3_s), sets,
                    "{} {} event at t = {} s: the flow there is {} m^3/s, not the threshold {} m^3/s",
                    event_name(e.type), direction_name(e.direction), e.time_s, q, e.flow_m3_s);
  }
}

// F_w dW/dt = F_p v_m at every sample, without piston friction.
void check_virtual_work(const std::vector<std::string>& sets, const UnitModel& m) {
  const CycleResult r = run_cycle(m);
  double scale = 0;
  for (const CycleSample& s : r.samples) scale = std::max(scale, std::fabs(m.piston_area_m2 * s.p_Pa * s.v_m_m_s));
  for (const CycleSample& s : r.samples) {
    const double wheel = s.F_w_N * wheel_velocity_m_s(m.motion, s.t_s);
    const double piston = m.piston_area_m2 * s.p_Pa * s.v_m_m_s;
    REQUIRE_OR_SHOW(std::fabs(wheel - piston) <= 1e-9 * (std::fabs(wheel) + std::fabs(piston)) + 1e-12 * scale, sets,
                    "virtual work at t = {} s: F_w dW/dt = {} W, F_p v_m = {} W", s.t_s, wheel, piston);
  }
}

void check_damper_branches(const std::vector<std::string>& sets, const DamperModel& d) {
  constexpr int kFlows = 60;
  for (const Direction dir : {Direction::jounce, Direction::rebound}) {
    const double q_max = 1.2 * std::max(choke_flow_m3_s(d, dir, Branch::loading), choke_flow_m3_s(d, dir, Branch::unloading));
    std::array<double, 2> previous{0.0, 0.0};
    for (int i = 1; i <= kFlows; ++i) {
      const double Q = q_max * i / kFlows;
      std::array<double, 2> s{};
      std::array<double, 2> p{};
      for (const Branch b : {Branch::loading, Branch::unloading}) {
        const std::size_t j = index_of(b);
        s[j] = steady_opening_m(d, Q, dir, b);
        REQUIRE_OR_SHOW(std::isfinite(s[j]) && s[j] >= 0.0 && s[j] <= d.max_opening_m, sets,
                        "{} {} opening {} m at Q = {} m^3/s", direction_name(dir), branch_name(b), s[j], Q);
        if (s[j] > 0.0 && s[j] < d.max_opening_m) {
          const double g = valve_balance_N(d, Q, dir, b, s[j]);
          REQUIRE_OR_SHOW(std::fabs(g) <= 1e-8 * d.flat_load_N[j], sets,
                          "{} {} opening {} m at Q = {} m^3/s leaves a spring balance of {} N", direction_name(dir),
                          branch_name(b), s[j], Q, g);
        }
        const DamperFlow f = damper_flow(d, Q, dir, s[j]);
        p[j] = f.pressure_drop_Pa;
        REQUIRE_OR_SHOW(std::isfinite(p[j]) && p[j] > 0.0, sets, "p_d = {} Pa at Q = {} m^3/s", p[j], Q);
        REQUIRE_OR_SHOW(std::fabs(f.Q1_m3_s + f.Q3_m3_s - Q) <= 1e-12 * Q, sets, "continuity in the damper at Q = {}",
                        Q);
        REQUIRE_OR_SHOW(p[j] >= previous[j] * (1.0 - 1e-12), sets,
                        "{} {} pressure drop falls with the flow: {} Pa at Q = {} m^3/s after {} Pa",
                        direction_name(dir), branch_name(b), p[j], Q, previous[j]);
        previous[j] = p[j];
      }
      REQUIRE_OR_SHOW(s[0] <= s[1] * (1.0 + 1e-12) + 1e-300, sets,
                      "{} at Q = {} m^3/s: loading opening {} m above the unloading one {} m", direction_name(dir), Q,
                      s[0], s[1]);
      REQUIRE_OR_SHOW(p[0] >= p[1] * (1.0 - 1e-12), sets,
                      "{} at Q = {} m^3/s: loading pressure drop {} Pa below the unloading one {} Pa",
                      direction_name(dir), Q, p[0], p[1]);
    }
  }
}

void design_property(const Design& design) {
  const std::vector<std::string> sets = with_simulation(design.sets);
  UnitModel m;
  try {
    m = model_of(sets);
  } catch (const InputError&) {
    ++g_tally.discarded;
    RC_DISCARD("rejected by the configuration");
  }
  ++g_tally.accepted;
  check_damper_branches(design.sets, m.damper);
  check_cycle(design.sets, m);
  std::vector<std::string> frictionless = design.sets;
  frictionless.push_back("linkage.piston_friction=0");
  UnitModel m0;
  try {
    m0 = model_of(with_simulation(frictionless));
  } catch (const InputError& e) {
    REQUIRE_OR_SHOW(false, frictionless, "rejected without piston friction: {}", e.what());
  }
  check_virtual_work(frictionless, m0);
}

template <typename T>
T env_or(const char* name, T fallback) {
  const char* v = std::getenv(name);
  if (v == nullptr || *v == '\0') return fallback;
  return static_cast<T>(std::strtoull(v, nullptr, 10));
}

}  // namespace

TEST(Properties, RandomDesignsAroundTheDefault) {
  rc::detail::TestParams params;
  params.seed = env_or<std::uint64_t>("ISUSIM_PROPERTY_SEED", kSeed);
  params.maxSuccess = env_or<int>("ISUSIM_PROPERTY_DESIGNS", kDesigns);
  params.maxSize = 100;
  params.maxDiscardRatio = 10;
  rc::detail::TestMetadata metadata;
  metadata.id = "Properties/RandomDesignsAroundTheDefault";
  metadata.description = "random valid designs around the default";
  g_tally = {};
  const auto start = std::chrono::steady_clock::now();
  const auto result = rc::detail::checkTestable(
      [] {
        static const rc::Gen<Design> gen = designs();
        const Design d = *gen;
        design_property(d);
      },
      metadata, params);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cout << fmt::format("properties: seed {}, {} designs checked, {} rejected by the configuration, {:.1f} s\n",
                           params.seed, g_tally.accepted, g_tally.discarded, seconds);
  if (result.template is<rc::detail::SuccessResult>()) {
    EXPECT_GE(result.template get<rc::detail::SuccessResult>().numSuccess, params.maxSuccess);
  } else {
    std::ostringstream ss;
    rc::detail::printResultMessage(result, ss);
    FAIL() << ss.str();
  }
}

TEST(Properties, ReproducerIsARunnableCommandLine) {
  // The printed line goes through the same Config::set as the CLI does.
  const std::vector<Axis> ax = axes();
  ASSERT_FALSE(ax.empty());
  std::vector<int> steps(ax.size(), 0);
  steps[0] = kFactorSteps;  // the first axis scaled by 1.25
  const Design d = design_of(ax, steps);
  ASSERT_EQ(d.sets.size(), 1u);
  std::ostringstream shown;
  showValue(d, shown);
  EXPECT_EQ(shown.str(), fmt::format("isusim cycle --set {}={} --set simulation.samples_per_cycle=400 --set "
                                     "simulation.cycles=2",
                                     ax[0].key, units::format_number(ax[0].default_si * 1.25)));
  Config c = Config::defaults();
  c.set(d.sets[0]);
  const Dimension dim = ax[0].dim == Dimension::count ? Dimension::dimensionless : ax[0].dim;
  EXPECT_EQ(units::parse_quantity(c.get(ax[0].key)->text, dim, ax[0].key), ax[0].default_si * 1.25);
}
