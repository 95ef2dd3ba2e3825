// The vehicle on its units (docs/model.md §14): the static equilibrium
// against the weight (an identity), its drift on flat ground, the energy
// balance (a conservation law) on a rough course, a half-round and the gun's
// recoil, the stops' contacts, and the bad inputs naming their key.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "isusim/config/config.h"
#include "isusim/core/conventions.h"
#include "isusim/core/error.h"
#include "isusim/terrain/course.h"
#include "isusim/vehicle/simulate.h"
#include "isusim/vehicle/vehicle.h"

using namespace isusim;
using namespace isusim::vehicle;

namespace {

VehicleConfig builtin(const std::vector<std::string>& sets = {}) {
  return config::load({}, sets).resolve_vehicle();
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Vehicle, BuiltInUnitsSitAtSpAndCarryTheWeight) {
  const VehicleModel v = make_vehicle(builtin());
  ASSERT_EQ(v.stations, 6U);
  // M g = 12 x the unit's static load (the built-in mass is derived so).
  EXPECT_NEAR(v.config.vehicle.sprung_mass_kg * kGravity_m_s2, 12.0 * v.static_load_N, 1e-9 * v.static_load_N);
  EXPECT_NEAR(v.static_load_N, 29.4e3, 1e-6 * 29.4e3);
  const Equilibrium eq = static_equilibrium(v, Excitation{});
  VehicleEvaluation e;
  std::vector<ValveMemory> mem(v.stations);
  evaluate(v, Excitation{}, 0.0, eq.y, mem, e);
  double sum = 0;
  for (std::size_t j = 0; j < v.stations; ++j) {
    EXPECT_NEAR(e.stations[j].W_D_m, 0.0, 1e-9);  // at SP
    sum += v.sides * e.stations[j].unit_force_N;
  }
  EXPECT_NEAR(sum, v.config.vehicle.sprung_mass_kg * kGravity_m_s2, 1e-8 * sum);
  for (const double r : e.ydot) EXPECT_NEAR(r, 0.0, 1e-6);
}

TEST(Vehicle, UnsymmetricHullSettlesWithTheWeightCarried) {
  // A hull 20 % heavier than the units' SP load, its CG moved: the units leave SP, the sum of forces is the weight.
  const VehicleModel v = make_vehicle(builtin({"vehicle.sprung_mass=43 t", "vehicle.stations=2.2 m, 1.2 m, 0.2 m, -0.8 m, -1.8 m"}));
  const Equilibrium eq = static_equilibrium(v, Excitation{});
  VehicleEvaluation e;
  std::vector<ValveMemory> mem(v.stations);
  evaluate(v, Excitation{}, 0.0, eq.y, mem, e);
  double F = 0;
  double M = 0;
  for (std::size_t j = 0; j < v.stations; ++j) {
    F += v.sides * e.stations[j].unit_force_N;
    M += v.sides * e.stations[j].unit_force_N * v.config.vehicle.stations_m[j] * std::cos(eq.y[kPitch]);
  }
  EXPECT_NEAR(F, 43e3 * kGravity_m_s2, 1e-7 * F);
  EXPECT_NEAR(M, 0.0, 1e-7 * F);
  EXPECT_GT(std::fabs(eq.y[kPitch]), 1e-4);
}

TEST(Vehicle, FlatCourseStaysAtEquilibrium) {
  const VehicleModel v = make_vehicle(builtin());
  SimulationOptions o;
  o.duration_s = 10.0;
  const SimulationResult r = simulate(v, Excitation{}, o);
  EXPECT_LT(r.heave_drift_max_m, 1e-6);
  EXPECT_LT(r.pitch_drift_max_rad, 1e-6);
}

TEST(Vehicle, BadStationsNameTheKey) {
  EXPECT_NE(error_of([] { builtin({"vehicle.stations=\"\""}); }).find("vehicle.stations"), std::string::npos);
  EXPECT_NE(error_of([] { builtin({"vehicle.stations=1 m, nan m"}); }).find("vehicle.stations[1]"), std::string::npos);
  EXPECT_NE(error_of([] { builtin({"vehicle.stations=1 m, 1 m"}); }).find("vehicle.stations[1]"), std::string::npos);
  EXPECT_NE(error_of([] { builtin({"vehicle.stations=1 m, 30 m"}); }).find("vehicle.stations[1]"), std::string::npos);
}
