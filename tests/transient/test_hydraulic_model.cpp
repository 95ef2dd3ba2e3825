// The time-domain unit's right-hand side against the quasi-static parts it is
// built from: the flow law's two limits, the network and the spring balance
// of the quasi-static valve, the valve's thresholds, the rest state and the
// instantaneous energy balance (a conservation law checked by differences).
#include <gtest/gtest.h>

#include <cmath>

#include "isusim/config/config.h"
#include "isusim/core/error.h"
#include "isusim/transient/hydraulic_model.h"
#include "isusim/unit/damper.h"
#include "isusim/unit/gas_spring.h"

using namespace isusim;

namespace {

HydraulicModel model(std::initializer_list<const char*> sets = {}) {
  config::Config c = config::Config::defaults();
  for (const char* s : sets) c.set(s);
  return make_hydraulic_model(make_unit(c.resolve()));
}

}  // namespace

// Q0 = G dp / (dp^2 + dp_t^2)^(1/4): the turbulent law dp = k Q^2 far above
// dp_t, the laminar Q = dp / sqrt(k dp_t) far below it.
TEST(HydraulicModel, FlowLawLimits) {
  const HydraulicModel m = model();
  const double k = m.unit.damper.closed_coef;
  const double t = m.transition_pressure_Pa;
  for (const double dp : {1e3 * t, -3e3 * t}) {
    const double Q = damper_flow_at_m3_s(m, Direction::jounce, 0.0, dp);
    const double turbulent = std::copysign(std::sqrt(std::fabs(dp) / k), dp);
    EXPECT_NEAR(Q / turbulent, 1.0, 0.3 * (t / dp) * (t / dp));  // (1 + x^2)^(-1/4), x = dp_t/dp
  }
  for (const double dp : {1e-3 * t, -2e-3 * t}) {
    const double Q = damper_flow_at_m3_s(m, Direction::jounce, 0.0, dp);
    EXPECT_NEAR(Q / (dp / std::sqrt(k * t)), 1.0, 1e-6);
  }
}

// k(s) is the quasi-static network's drop per flow squared at that opening
// (Eq. 18, 19, 24), and the branch's opening at the drop D = k(s) Q^2 is the
// quasi-static valve's steady opening at Q (the same spring balance).
TEST(HydraulicModel, NetworkAndOpeningAreTheQuasiStaticValves) {
  for (const char* eta : {"damper.eta_model=exact", "damper.eta_model=quadratic"}) {
    const HydraulicModel m = model({eta});
    const DamperModel& d = m.unit.damper;
    EXPECT_DOUBLE_EQ(network_coefficient(m, Direction::jounce, 0.0), d.closed_coef);
    for (const Direction dir : {Direction::jounce, Direction::rebound}) {
      for (const Branch b : {Branch::loading, Branch::unloading}) {
        const double q_cra = crack_flow_m3_s(d, dir, b);
        const double q_cho = choke_flow_m3_s(d, dir, b);
        for (const double f : {0.1, 0.4, 0.8, 0.97}) {
          const double Q = q_cra + f * (q_cho - q_cra);
          const double s = steady_opening_m(d, Q, dir, b);
          const DamperFlow flow = damper_flow(d, Q, dir, s);
          const double k = network_coefficient(m, dir, s);
          EXPECT_NEAR(k * Q * Q / flow.pressure_drop_Pa, 1.0, 1e-12) << eta;
          EXPECT_NEAR(branch_opening_m(m, dir, b, k * Q * Q) / s, 1.0, 1e-10) << eta << " Q = " << Q;
          EXPECT_NEAR(branch_drop_Pa(m, dir, b, s) / (k * Q * Q), 1.0, 1e-10);
        }
      }
    }
  }
}

// The thresholds in the drop are the quasi-static flows' (D = k Q^2).
TEST(HydraulicModel, ThresholdsAreTheQuasiStaticFlows) {
  const HydraulicModel m = model();
  const DamperModel& d = m.unit.damper;
  for (const Direction dir : {Direction::jounce, Direction::rebound}) {
    const std::size_t i = index_of(dir);
    const double q_cra = crack_flow_m3_s(d, dir, Branch::loading);
    EXPECT_NEAR(m.crack_drop_Pa[i] / (d.closed_coef * q_cra * q_cra), 1.0, 1e-12);
    const double q_res = crack_flow_m3_s(d, dir, Branch::unloading);
    EXPECT_NEAR(m.reseat_drop_Pa[i] / (d.closed_coef * q_res * q_res), 1.0, 1e-12);
    const double q_cho = choke_flow_m3_s(d, dir, Branch::loading);
    const double k_max = network_coefficient(m, dir, d.max_opening_m);
    EXPECT_NEAR(m.choke_drop_Pa[i] / (k_max * q_cho * q_cho), 1.0, 1e-12);
    // Q0 at the crack difference is the cracking flow.
    EXPECT_NEAR(std::fabs(damper_flow_at_m3_s(m, dir, 0.0, m.crack_difference_Pa[i])) / q_cra, 1.0, 1e-12);
  }
}

TEST(HydraulicModel, AtRestNothingMoves) {
  for (const char* gas : {"gas.model=polytropic", "gas.process=isothermal", "gas.process=heat_transfer"}) {
    config::Config c = config::Config::defaults();
    if (std::string(gas) != "gas.model=polytropic") c.set("gas.model=nitrogen");
    c.set(gas);
    const HydraulicModel m = make_hydraulic_model(make_unit(c.resolve()));
    for (const double W : {-0.1, 0.0, 0.2}) {
      const UnitState s = rest_state(m, W);
      const UnitEvaluation e = derivatives(m, s, ValveMemory{}, W, 0.0);
      EXPECT_EQ(e.out.Q0_m3_s, 0.0) << gas;
      EXPECT_EQ(e.rates.main_pressure_Pa_s, 0.0);
      EXPECT_EQ(e.rates.accumulator_velocity_m_s, 0.0);
      EXPECT_NEAR(e.rates.gas_temperature_K_s, 0.0, 1e-9);
      EXPECT_NEAR(e.out.F_w_N / e.out.F_w_undamped_N, 1.0, 1e-12);  // no flow, no friction, p_m = p_g
    }
  }
}

// Energy is conserved instant by instant: F_w dW/dt = dp Q0 + friction +
// convected oil energy (+ gas heat) + d/dt (stored oil and gas energy), the
// last by a central difference of stored_energy along the rates.
TEST(HydraulicModel, InstantaneousEnergyBalance) {
  for (const char* gas : {"gas.model=polytropic", "gas.process=adiabatic", "gas.process=isothermal",
                          "gas.process=heat_transfer"}) {
    config::Config c = config::Config::defaults();
    if (std::string(gas) != "gas.model=polytropic") c.set("gas.model=nitrogen");
    c.set(gas);
    const HydraulicModel m = make_hydraulic_model(make_unit(c.resolve()));
    struct Case {
      double W, V, dp;
      ValveMemory v;
    };
    ValveMemory open;  // the jounce loading branch from nothing held
    const double crack = m.crack_difference_Pa[0];
    for (const Case& k : {Case{0.05, 0.4, 2e6, ValveMemory{}}, Case{-0.08, -0.9, -3e6, ValveMemory{}},
                          Case{0.15, 0.6, 1.2 * crack, open}}) {
      UnitState s = rest_state(m, k.W);
      s.main_pressure_Pa += k.dp;
      s.accumulator_displacement_m += 0.002;
      s.gas_temperature_K += 5.0;
      const UnitEvaluation e = derivatives(m, s, k.v, k.W, k.V);
      const double h = 1e-6;
      const auto stored = [&](double sign) {
        UnitState x = s;
        x.main_pressure_Pa += sign * h * e.rates.main_pressure_Pa_s;
        x.accumulator_displacement_m += sign * h * e.rates.accumulator_velocity_m_s;
        x.gas_temperature_K += sign * h * e.rates.gas_temperature_K_s;
        const StoredEnergy se = stored_energy(m, x, k.W + sign * h * k.V);
        return se.oil_J + se.gas_J;
      };
      const double dE = (stored(1.0) - stored(-1.0)) / (2.0 * h);
      const UnitPowers& p = e.powers;
      const double out = p.damper_W + p.friction_W + p.oil_convected_W + p.gas_heat_W + dE;
      EXPECT_NEAR(out / p.input_W, 1.0, 1e-6) << gas << " W = " << k.W;
      EXPECT_GT(p.damper_W, 0.0);
      EXPECT_GE(p.friction_W, 0.0);
    }
  }
}

TEST(HydraulicModel, MainVolumeMustStayPositiveOverTheTravel) {
  UnitParams p = config::Config::defaults().resolve();
  p.hydraulics.main_volume_m3 = 0.5e-3;  // the piston sweeps about 0.73 L up to full jounce
  try {
    make_hydraulic_model(make_unit(p));
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("hydraulics.main_volume"), std::string::npos) << e.what();
  }
}
