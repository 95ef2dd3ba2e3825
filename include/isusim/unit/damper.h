// The damper flow network: docs/model.md §6, paper Eq. 16-24.
//
// Path I: orifice A1 (C1, flow Q1) then exit A2 (C2, flow Q0).
// Path II: opening holes A4 (C4) then the gap past the disc springs A3 (C3,
// flow Q3), open only when the springs lift; A3 = pi d_i s in jounce (the
// springs hinge at the outer edge and open at the inner one), pi d_o s in
// rebound. Each restriction is a turbulent orifice, dp = rho/2 (Q/(C A))^2.
//
// Functions here take a flow magnitude Q >= 0 (m^3/s), a direction and an
// opening s (m, 0 <= s <= s_max) and are pure. The valve's memory (which
// opening it has) is in valve_state.h.
#pragma once

#include <array>
#include <utility>

#include "isusim/core/conventions.h"
#include "isusim/config/params.h"

namespace isusim {

/// Constants of one damper, computed once from validated parameters.
struct DamperModel {
  DamperParams damper;
  SpringParams spring;
  double C1A1_m2 = 0;     ///< C1 pi d1^2 / 4
  double C2A2_m2 = 0;     ///< C2 pi d2^2 / 4
  double C4A4_m2 = 0;     ///< C4 pi d4^2 / 4
  double closed_coef = 0; ///< rho/2 (1/(C1A1)^2 + 1/(C2A2)^2), Eq. 19: p_d = closed_coef Q^2
  double max_opening_m = 0;                 ///< s_max
  std::array<double, 2> lever_m{};          ///< a (Eq. 14), [jounce, rebound]
  std::array<double, 2> pressure_area_m2{}; ///< K = pi/4 a (d_o + d_i), [jounce, rebound]
  std::array<double, 2> gap_perimeter_m{};  ///< A3 / s: pi d_i (jounce), pi d_o (rebound)
  std::array<double, 2> pre_load_N{};       ///< F_pre, [loading, unloading]
  std::array<double, 2> flat_load_N{};      ///< F_comb at s_max, [loading, unloading]
  std::array<std::array<double, 3>, 2> eta_quadratic{};  ///< eta = c0 + c1 s + c2 s^2 per direction
  // Disc-spring stack force as a polynomial of the opening (Eq. 12-15), so the
  // valve's root finding does not re-derive K1 at every evaluation.
  double spring_scale_N = 0;        ///< 4 E t^4 / ((1 - nu^2) K1 d_o^2)
  double spring_h_over_t = 0;       ///< h / t
  double stack_thickness_m = 0;     ///< n_s t: stack deflection per unit s/t of one spring
  std::array<double, 2> stack_factor{};     ///< n_p / mu_comb, [loading, unloading]
  std::array<std::array<double, 2>, 2> crack_flow_sq{};  ///< Q_cra^2 [direction][branch]
  std::array<std::array<double, 2>, 2> choke_flow_sq{};  ///< Q_cho^2 [direction][branch]
  // Reciprocals, so that the valve's inner loop multiplies instead of dividing.
  double inv_C1A1_m2 = 0;             ///< 1 / (C1 A1)
  double inv_C4A4_m2 = 0;             ///< 1 / (C4 A4)
  std::array<double, 2> inv_C3_perimeter{};  ///< 1 / (C3 A3/s), [jounce, rebound]
  std::array<double, 2> eta_at_max{};        ///< eta(s_max), [jounce, rebound]
  double inv_stack_thickness_per_m = 0;      ///< 1 / (n_s t)
  std::array<double, 2> stack_scale_N{};     ///< stack_factor * spring_scale_N, [loading, unloading]
};

/// Builds the damper constants. Parameters must be validated.
DamperModel make_damper(const DamperParams& damper, const SpringParams& spring);

/// Index 0 for jounce / loading, 1 for rebound / unloading.
constexpr std::size_t index_of(Direction d) { return d == Direction::jounce ? 0 : 1; }
constexpr std::size_t index_of(Branch b) { return b == Branch::loading ? 0 : 1; }

/// Area of the gap past the springs A3 at opening s, in m^2.
double gap_area_m2(const DamperModel& m, Direction dir, double opening_m);

/// eta = Q3/Q1 at opening s (Eq. 22): exact, or the paper's quadratic fit if the
/// damper is configured so. eta(0) = 0.
double flow_ratio_eta(const DamperModel& m, Direction dir, double opening_m);

/// Exact Eq. 22, regardless of the configured model.
double flow_ratio_eta_exact(const DamperModel& m, Direction dir, double opening_m);

/// Flows and pressures of the network at flow magnitude Q and opening s.
struct DamperFlow {
  double Q1_m3_s = 0;            ///< path I (orifice) flow
  double Q3_m3_s = 0;            ///< path II (spring gap) flow; Q1 + Q3 = Q
  double spring_pressure_Pa = 0; ///< dp_s across the springs, rho/2 (Q3/(C3 A3))^2 (Eq. 23)
  double pressure_drop_Pa = 0;   ///< p_d = rho/2 ((Q1/C1A1)^2 + (Q/C2A2)^2) (Eq. 18, 24), >= 0
};
DamperFlow damper_flow(const DamperModel& m, double flow_m3_s, Direction dir, double opening_m);

/// Spring-gap pressure per flow squared, dp_s = c(s) Q^2; c(0) is the orifice's rho/2/(C1A1)^2.
double spring_pressure_coef(const DamperModel& m, Direction dir, double opening_m);

/// What the valve's root finding and the flows need at one opening, from one
/// square root (exact eta) or none (quadratic eta): eta, the spring-gap
/// coefficient c = dp_s / Q^2 and their slopes in s.
struct GapCoefficient {
  double eta = 0;        ///< Q3/Q1 (Eq. 22)
  double eta_slope = 0;  ///< d eta / ds, 1/m
  double c = 0;          ///< dp_s / Q^2 (Eq. 23), Pa s^2/m^6; equals spring_pressure_coef
  double c_slope = 0;    ///< dc / ds
};
GapCoefficient gap_coefficient(const DamperModel& m, Direction dir, double opening_m);

/// c(s) = dp_s / Q^2 from eta(s) already known at that opening (no square root).
double spring_pressure_coef_from_eta(const DamperModel& m, Direction dir, double opening_m, double eta);

/// Flows and pressures at flow magnitude Q, opening s and eta(s) already known
/// (as the valve state carries it): the same as damper_flow without evaluating Eq. 22.
DamperFlow damper_flow_from_eta(const DamperModel& m, double flow_m3_s, Direction dir, double opening_m, double eta);

/// Steady opening on a branch at flow magnitude Q: the root of
/// F_comb,branch(s_pre + s) = K dp_s(s, Q) on [0, s_max] (0 if the springs hold
/// at s = 0, s_max if the pressure wins at s_max). Bracketed (TOMS 748).
double steady_opening_m(const DamperModel& m, double flow_m3_s, Direction dir, Branch branch);

/// Same root, searched only in [lo, hi] (a bracket known from the valve's
/// previous opening). The caller guarantees the sign change.
double steady_opening_in_m(const DamperModel& m, double flow_m3_s, Direction dir, Branch branch, double lo,
                           double hi);

/// Stack force F_comb,branch(s_pre + s) at valve opening s (Eq. 12-15), N.
double stack_force_N(const DamperModel& m, double opening_m, Branch branch);

/// The stack force and its slope dF_comb/ds (N/m) at valve opening s.
std::pair<double, double> stack_force_and_slope(const DamperModel& m, double opening_m, Branch branch);

/// Balance g(s) = F_comb,branch(s_pre + s) - K dp_s(s, Q), N; increasing in s.
double valve_balance_N(const DamperModel& m, double flow_m3_s, Direction dir, Branch branch, double opening_m);

/// g(s) and dg/ds (N/m) together, for Newton's method.
std::pair<double, double> valve_balance_and_slope(const DamperModel& m, double flow_m3_s, Direction dir, Branch branch,
                                                  double opening_m);

/// A steady opening with eta there.
struct SteadyOpening {
  double opening_m = 0;
  double eta = 0;  ///< eta(opening_m)
};

/// The steady opening in [lo, hi] by Newton's method safeguarded by the
/// bracket (a step that leaves the bracket, which shrinks with the sign of each
/// evaluation, is replaced by bisection), started from `guess`: the valve's
/// extrapolated opening, one or two iterations from the root. It stops when a
/// step is below 2^-26 of the opening: the step's error is then of the order
/// of its square, i.e. full double precision, and the root is not evaluated
/// again (eta there from the last slope). Same root as steady_opening_in_m to
/// round-off; falls back to it after 60 iterations. The caller guarantees the
/// sign change, g(lo) < 0 < g(hi).
SteadyOpening steady_opening_near_m(const DamperModel& m, double flow_m3_s, Direction dir, Branch branch, double lo,
                                    double hi, double guess);

/// Cracking (loading) or reseating (unloading) flow: C1 A1 sqrt(2 F_pre / (rho K)).
double crack_flow_m3_s(const DamperModel& m, Direction dir, Branch branch = Branch::loading);

/// Pressure across the springs at cracking, F_pre / K, in Pa.
double crack_pressure_Pa(const DamperModel& m, Direction dir, Branch branch = Branch::loading);

/// Flow at which the opening reaches s_max on a branch (choking / unchoking).
double choke_flow_m3_s(const DamperModel& m, Direction dir, Branch branch = Branch::loading);

}  // namespace isusim
