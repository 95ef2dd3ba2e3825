#include "isusim/unit/damper.h"

#include <boost/math/tools/roots.hpp>
#include <cmath>
#include <cstdint>
#include <fmt/format.h>

#include "isusim/unit/disc_spring.h"
#include "isusim/core/error.h"

namespace isusim {
namespace {

double circle_area(double d) { return 0.25 * kPi * d * d; }

// Solve to full double precision: results of different (warm-started or not)
// solves must agree to far better than 1e-12 relative.
struct FullPrecision {
  bool operator()(double a, double b) const {
    return std::fabs(a - b) <= 4.0 * std::numeric_limits<double>::epsilon() * std::fmax(std::fabs(a), std::fabs(b));
  }
};

}  // namespace

DamperModel make_damper(const DamperParams& damper, const SpringParams& spring) {
  DamperModel m;
  m.damper = damper;
  m.spring = spring;
  m.C1A1_m2 = damper.C1 * circle_area(damper.orifice_diameter_m);
  m.C2A2_m2 = damper.C2 * circle_area(damper.exit_diameter_m);
  m.C4A4_m2 = damper.C4 * circle_area(damper.hole_diameter_m);
  const double rho = damper.oil_density_kg_m3;
  m.closed_coef = 0.5 * rho * (1.0 / (m.C1A1_m2 * m.C1A1_m2) + 1.0 / (m.C2A2_m2 * m.C2A2_m2));  // Eq. 19
  m.max_opening_m = spring.max_opening_m;

  // Eq. 14: resultant of the pressure on the annulus at r_eq; moments about the hinge.
  const double d_o = spring.outer_diameter_m;
  const double d_i = spring.inner_diameter_m;
  const double r_eq = (d_o * d_o * d_o - d_i * d_i * d_i) / (3.0 * (d_o * d_o - d_i * d_i));
  m.lever_m = {d_o - 2.0 * r_eq, 2.0 * r_eq - d_i};
  for (std::size_t k = 0; k < 2; ++k) m.pressure_area_m2[k] = 0.25 * kPi * m.lever_m[k] * (d_o + d_i);
  m.gap_perimeter_m = {kPi * d_i, kPi * d_o};

  for (const Branch b : {Branch::loading, Branch::unloading}) {
    m.pre_load_N[index_of(b)] = pre_load_N(spring, b);
    m.flat_load_N[index_of(b)] = stack_force_at_opening_N(spring, m.max_opening_m, b);
    m.stack_factor[index_of(b)] = spring.parallel / stack_friction_factor(spring, b);
  }
  const double t = spring.thickness_m;
  m.spring_scale_N = 4.0 * spring.youngs_modulus_Pa * t * t * t * t /
                     ((1.0 - spring.poisson_ratio * spring.poisson_ratio) *
                      almen_K1(spring.outer_diameter_m / spring.inner_diameter_m) * d_o * d_o);
  m.spring_h_over_t = spring.cone_height_m / t;
  m.stack_thickness_m = spring.series * t;
  m.inv_stack_thickness_per_m = 1.0 / m.stack_thickness_m;
  for (std::size_t k = 0; k < 2; ++k) m.stack_scale_N[k] = m.stack_factor[k] * m.spring_scale_N;
  m.inv_C1A1_m2 = 1.0 / m.C1A1_m2;
  m.inv_C4A4_m2 = 1.0 / m.C4A4_m2;
  for (std::size_t k = 0; k < 2; ++k) m.inv_C3_perimeter[k] = 1.0 / (damper.C3 * m.gap_perimeter_m[k]);

  // The paper's approximation: eta quadratic in s through s = 0, s_max/2, s_max.
  for (const Direction dir : {Direction::jounce, Direction::rebound}) {
    const double h = m.max_opening_m;
    const double e_half = flow_ratio_eta_exact(m, dir, 0.5 * h);
    const double e_max = flow_ratio_eta_exact(m, dir, h);
    const double c2 = 2.0 * (e_max - 2.0 * e_half) / (h * h);
    const double c1 = (4.0 * e_half - e_max) / h;
    m.eta_quadratic[index_of(dir)] = {0.0, c1, c2};
    m.eta_at_max[index_of(dir)] = flow_ratio_eta(m, dir, h);
    for (const Branch b : {Branch::loading, Branch::unloading}) {
      const double q = crack_flow_m3_s(m, dir, b);
      m.crack_flow_sq[index_of(dir)][index_of(b)] = q * q;
      const double qc = choke_flow_m3_s(m, dir, b);
      m.choke_flow_sq[index_of(dir)][index_of(b)] = qc * qc;
    }
  }
  return m;
}

double gap_area_m2(const DamperModel& m, Direction dir, double s) { return m.gap_perimeter_m[index_of(dir)] * s; }

double flow_ratio_eta_exact(const DamperModel& m, Direction dir, double s) {
  // Eq. 22: 1/eta = C1 A1 sqrt(1/(C3 A3)^2 + 1/(C4 A4)^2), written so that s = 0 gives 0.
  const double c3a3 = m.damper.C3 * gap_area_m2(m, dir, s);
  return c3a3 * m.C4A4_m2 / (m.C1A1_m2 * std::sqrt(c3a3 * c3a3 + m.C4A4_m2 * m.C4A4_m2));
}

double flow_ratio_eta(const DamperModel& m, Direction dir, double s) {
  if (m.damper.eta_model == EtaModel::quadratic) {
    const auto& c = m.eta_quadratic[index_of(dir)];
    return c[0] + s * (c[1] + s * c[2]);
  }
  return flow_ratio_eta_exact(m, dir, s);
}

double spring_pressure_coef(const DamperModel& m, Direction dir, double s) {
  const double rho = m.damper.oil_density_kg_m3;
  if (m.damper.eta_model == EtaModel::quadratic) {
    // The paper's reading: Q3 from the fitted eta, dp_s = rho/2 (Q3/(C3 A3))^2
    // (Eq. 23), with eta/(C3 A3) = (c1 + c2 s)/(C3 pi d) regular at s = 0.
    const auto& c = m.eta_quadratic[index_of(dir)];
    const double eta = flow_ratio_eta(m, dir, s);
    const double r = (c[1] + c[2] * s) / (m.damper.C3 * m.gap_perimeter_m[index_of(dir)]) / (1.0 + eta);
    return 0.5 * rho * r * r;
  }
  // Exact eta: the pressure across the springs is the gap drop
  // rho/2 (Q3/(C3 A3))^2 (Eq. 23) = orifice drop - hole drop, written so that it
  // stays regular as s -> 0, where it tends to the orifice drop.
  const double eta = flow_ratio_eta(m, dir, s);
  const double q1 = 1.0 / ((1.0 + eta) * m.C1A1_m2);
  const double q3 = eta / ((1.0 + eta) * m.C4A4_m2);
  return 0.5 * rho * (q1 * q1 - q3 * q3);
}

DamperFlow damper_flow(const DamperModel& m, double Q, Direction dir, double s) {
  return damper_flow_from_eta(m, Q, dir, s, s <= 0.0 ? 0.0 : flow_ratio_eta(m, dir, s));
}

DamperFlow damper_flow_from_eta(const DamperModel& m, double Q, Direction dir, double s, double eta) {
  DamperFlow f;
  const double rho = m.damper.oil_density_kg_m3;
  if (s <= 0.0) {
    // Closed valve, Eq. 19.
    f.Q1_m3_s = Q;
    f.Q3_m3_s = 0.0;
    f.spring_pressure_Pa = spring_pressure_coef_from_eta(m, dir, 0.0, 0.0) * Q * Q;
    f.pressure_drop_Pa = m.closed_coef * Q * Q;
    return f;
  }
  f.Q1_m3_s = Q / (1.0 + eta);
  f.Q3_m3_s = Q - f.Q1_m3_s;
  f.spring_pressure_Pa = spring_pressure_coef_from_eta(m, dir, s, eta) * Q * Q;
  const double u1 = f.Q1_m3_s / m.C1A1_m2;
  const double u2 = Q / m.C2A2_m2;
  f.pressure_drop_Pa = 0.5 * rho * (u1 * u1 + u2 * u2);  // Eq. 18, 24
  return f;
}

double spring_pressure_coef_from_eta(const DamperModel& m, Direction dir, double s, double eta) {
  const double rho = m.damper.oil_density_kg_m3;
  const double inv = 1.0 / (1.0 + eta);
  if (m.damper.eta_model == EtaModel::quadratic) {
    const auto& c = m.eta_quadratic[index_of(dir)];
    const double r = (c[1] + c[2] * s) * m.inv_C3_perimeter[index_of(dir)] * inv;
    return 0.5 * rho * r * r;
  }
  // rho/2 (1/(C1A1)^2 - eta^2/(C4A4)^2) / (1 + eta)^2, as spring_pressure_coef.
  const double a = m.inv_C1A1_m2;
  const double b = eta * m.inv_C4A4_m2;
  return 0.5 * rho * inv * inv * (a * a - b * b);
}

GapCoefficient gap_coefficient(const DamperModel& m, Direction dir, double s) {
  GapCoefficient g;
  const double rho = m.damper.oil_density_kg_m3;
  const std::size_t d = index_of(dir);
  if (m.damper.eta_model == EtaModel::quadratic) {
    // eta = c1 s + c2 s^2; c = rho/2 r^2 with r = (c1 + c2 s) / (C3 pi d (1 + eta)).
    const auto& q = m.eta_quadratic[d];
    g.eta = s * (q[1] + s * q[2]);
    g.eta_slope = q[1] + 2.0 * q[2] * s;
    const double inv = 1.0 / (1.0 + g.eta);
    const double u = (q[1] + q[2] * s) * m.inv_C3_perimeter[d];
    const double r = u * inv;
    const double dr = (q[2] * m.inv_C3_perimeter[d] - r * g.eta_slope) * inv;
    g.c = 0.5 * rho * r * r;
    g.c_slope = rho * r * dr;
    return g;
  }
  // Eq. 22 with x = C3 A3 = k s, b = C4 A4 and R = sqrt(x^2 + b^2):
  // eta = x b / (C1A1 R). Then (1 + eta) C1A1 R = D = C1A1 R + x b, and the gap
  // drop rho/2 ((1/C1A1)^2 - (eta/C4A4)^2) / (1 + eta)^2 reduces to
  // c = rho/2 (b / D)^2; with D' = k (C1A1 x / R + b), c' = -rho b^2 D' / D^3.
  // 1/R and 1/D come from one division, 1/(R D).
  const double k = m.damper.C3 * m.gap_perimeter_m[d];
  const double x = k * s;
  const double b = m.C4A4_m2;
  const double R = std::sqrt(x * x + b * b);
  const double D = m.C1A1_m2 * R + x * b;
  const double inv_RD = 1.0 / (R * D);
  const double inv_R = D * inv_RD;
  const double b_D = b * R * inv_RD;  // b / D
  const double b_R = b * inv_R;
  g.eta = x * b_R * m.inv_C1A1_m2;
  g.eta_slope = k * b_R * b_R * b_R * m.inv_C1A1_m2;
  g.c = 0.5 * rho * b_D * b_D;
  g.c_slope = -rho * b_D * b_D * k * (m.C1A1_m2 * x * inv_R + b) * R * inv_RD;
  return g;
}

double stack_force_N(const DamperModel& m, double s, Branch branch) {
  // Eq. 12, 13, 15 from the constants: s/t of one spring, then the Almen-Laszlo polynomial.
  const double ht = m.spring_h_over_t;
  const double st = (m.spring.pre_deflection_m + s) * m.inv_stack_thickness_per_m;
  return m.stack_scale_N[index_of(branch)] * st * ((ht - st) * (ht - 0.5 * st) + 1.0);
}

std::pair<double, double> stack_force_and_slope(const DamperModel& m, double s, Branch branch) {
  const double ht = m.spring_h_over_t;
  const double st = (m.spring.pre_deflection_m + s) * m.inv_stack_thickness_per_m;
  const double slope = m.stack_scale_N[index_of(branch)] * m.inv_stack_thickness_per_m *
                       (ht * ht - 3.0 * ht * st + 1.5 * st * st + 1.0);
  return {stack_force_N(m, s, branch), slope};
}

double valve_balance_N(const DamperModel& m, double Q, Direction dir, Branch branch, double s) {
  return stack_force_N(m, s, branch) -
         m.pressure_area_m2[index_of(dir)] * spring_pressure_coef(m, dir, s) * Q * Q;
}

std::pair<double, double> valve_balance_and_slope(const DamperModel& m, double Q, Direction dir, Branch branch,
                                                  double s) {
  const auto [force, force_slope] = stack_force_and_slope(m, s, branch);
  const GapCoefficient g = gap_coefficient(m, dir, s);
  const double KQ2 = m.pressure_area_m2[index_of(dir)] * Q * Q;
  return {force - KQ2 * g.c, force_slope - KQ2 * g.c_slope};
}

// A Newton step below this fraction of the opening ends the iteration: the
// error after it is of the order of its square (quadratic convergence), i.e.
// about 2^-52 of the opening, full double precision.
constexpr double kNewtonStepTolerance = 0x1p-26;
constexpr int kNewtonMaxIterations = 60;

SteadyOpening steady_opening_near_m(const DamperModel& m, double Q, Direction dir, Branch branch, double lo, double hi,
                                    double guess) {
  const double KQ2 = m.pressure_area_m2[index_of(dir)] * Q * Q;
  double s = std::fmin(std::fmax(guess, lo), hi);
  for (int i = 0; i < kNewtonMaxIterations; ++i) {
    const auto [force, force_slope] = stack_force_and_slope(m, s, branch);
    const GapCoefficient gc = gap_coefficient(m, dir, s);
    const double g = force - KQ2 * gc.c;
    const double dg = force_slope - KQ2 * gc.c_slope;
    if (g == 0.0) return {s, gc.eta};
    // g increases with s: the evaluation shrinks the bracket.
    if (g < 0.0) {
      lo = s;
    } else {
      hi = s;
    }
    double next = s - g / dg;
    if (!(next > lo && next < hi)) {
      // Newton left the bracket (or dg <= 0): bisect; only a Newton step is
      // accepted by its size, a bisection only once the bracket is closed.
      next = 0.5 * (lo + hi);
      if (!(next > lo && next < hi)) return {next, flow_ratio_eta(m, dir, next)};
      s = next;
      continue;
    }
    const double step = s - next;
    if (std::fabs(step) <= kNewtonStepTolerance * next) {
      // eta at the accepted opening to second order in the step (the step is
      // below 2^-26 of s, so the neglected term is below eta'' s^2 2^-53).
      return {next, gc.eta - gc.eta_slope * step};
    }
    s = next;
  }
  const double root = steady_opening_in_m(m, Q, dir, branch, lo, hi);
  return {root, flow_ratio_eta(m, dir, root)};
}

double steady_opening_in_m(const DamperModel& m, double Q, Direction dir, Branch branch, double lo, double hi) {
  auto g = [&](double s) { return valve_balance_N(m, Q, dir, branch, s); };
  const double g_lo = g(lo);
  const double g_hi = g(hi);
  if (g_lo >= 0.0) return lo;
  if (g_hi <= 0.0) return hi;
  std::uintmax_t iterations = 200;
  const auto [a, b] = boost::math::tools::toms748_solve(g, lo, hi, g_lo, g_hi, FullPrecision{}, iterations);
  if (iterations >= 200) {
    throw NumericalError(fmt::format(
        "valve opening: the spring balance F_comb(s) = K dp_s(s, Q) did not converge for Q = {:.6g} m^3/s, "
        "{} {}, bracket [{:.6g}, {:.6g}] m",
        Q, direction_name(dir), branch_name(branch), lo, hi));
  }
  return 0.5 * (a + b);
}

double steady_opening_m(const DamperModel& m, double Q, Direction dir, Branch branch) {
  return steady_opening_in_m(m, Q, dir, branch, 0.0, m.max_opening_m);
}

double crack_pressure_Pa(const DamperModel& m, Direction dir, Branch branch) {
  return m.pre_load_N[index_of(branch)] / m.pressure_area_m2[index_of(dir)];
}

double crack_flow_m3_s(const DamperModel& m, Direction dir, Branch branch) {
  // g(0) = 0: F_pre = K c(0) Q^2; with the exact eta c(0) = rho/2/(C1 A1)^2, so
  // Q_cra = C1 A1 sqrt(2 F_pre / (rho K)) (docs/model.md §6).
  if (m.damper.eta_model == EtaModel::exact) {
    return m.C1A1_m2 * std::sqrt(2.0 * crack_pressure_Pa(m, dir, branch) / m.damper.oil_density_kg_m3);
  }
  return std::sqrt(crack_pressure_Pa(m, dir, branch) / spring_pressure_coef(m, dir, 0.0));
}

double choke_flow_m3_s(const DamperModel& m, Direction dir, Branch branch) {
  // g(s_max) = 0: F_comb(s_pre + s_max) = K c(s_max) Q^2.
  const double c = spring_pressure_coef(m, dir, m.max_opening_m);
  return std::sqrt(m.flat_load_N[index_of(branch)] / (m.pressure_area_m2[index_of(dir)] * c));
}

}  // namespace isusim
