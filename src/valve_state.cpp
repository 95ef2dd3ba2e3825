#include "isusim/valve_state.h"

#include <algorithm>
#include <cmath>

namespace isusim {
namespace {

ValveMode mode_for(Direction dir, ValveMode jounce_mode) {
  if (dir == Direction::jounce || jounce_mode == ValveMode::closed) return jounce_mode;
  // The rebound modes follow the jounce ones in the same order.
  return static_cast<ValveMode>(static_cast<int>(jounce_mode) + 4);
}

// Labels the move from s_old to s_new, knowing which side (if any) was active;
// eta_new = eta(s_new); the history of changes moves on by one.
ValveState label(const DamperModel& m, Direction dir, double s_old, double s_new, double eta_new, int side,
                 const std::array<double, 4>& changes) {
  ValveState out;
  out.direction = dir;
  out.opening_m = s_new;
  out.changes_m = {s_new - s_old, changes[0], changes[1], changes[2]};
  out.eta = eta_new;
  if (s_new <= 0.0) {
    out.mode = ValveMode::closed;
    out.opening_m = 0.0;
    out.eta = 0.0;
  } else if (s_new >= m.max_opening_m) {
    out.opening_m = m.max_opening_m;
    out.changes_m[0] = m.max_opening_m - s_old;
    out.eta = m.eta_at_max[index_of(dir)];
    out.mode = mode_for(dir, ValveMode::jounce_choked);
  } else if (s_new > s_old || side > 0) {
    out.mode = mode_for(dir, ValveMode::jounce_loading);
  } else if (s_new < s_old || side < 0) {
    out.mode = mode_for(dir, ValveMode::jounce_unloading);
  } else {
    out.mode = mode_for(dir, ValveMode::jounce_deadband);
  }
  out.eta_opening_m = out.opening_m;
  return out;
}

}  // namespace

std::string_view mode_name(ValveMode mode) {
  switch (mode) {
    case ValveMode::closed: return "closed";
    case ValveMode::jounce_loading: return "jounce-loading";
    case ValveMode::jounce_unloading: return "jounce-unloading";
    case ValveMode::jounce_deadband: return "jounce-deadband";
    case ValveMode::jounce_choked: return "jounce-choked";
    case ValveMode::rebound_loading: return "rebound-loading";
    case ValveMode::rebound_unloading: return "rebound-unloading";
    case ValveMode::rebound_deadband: return "rebound-deadband";
    case ValveMode::rebound_choked: return "rebound-choked";
  }
  return "closed";
}

ValveState update_valve(const DamperModel& m, const ValveState& previous, double signed_flow) {
  const Direction dir = direction_of(signed_flow);
  const double Q = std::fabs(signed_flow);
  // A reversal of the flow re-seats the edge that was open.
  const bool same_edge = dir == previous.direction;
  const double s_old = same_edge ? previous.opening_m : 0.0;
  const std::array<double, 4> changes = same_edge ? previous.changes_m : std::array<double, 4>{};

  // Closed and below the cracking flow: g_load(0) = K c(0) (Q_cra^2 - Q^2) >= 0.
  if (s_old <= 0.0 && Q * Q <= m.crack_flow_sq[index_of(dir)][0]) return label(m, dir, 0.0, 0.0, 0.0, 0, changes);

  // g_branch(s) = F_comb,branch(s) - K dp_s(s, Q) increases with s, and
  // g_load < g_unload. So: g_load(s_old) < 0 -> the loading root lies above
  // s_old; g_unload(s_old) > 0 -> the unloading root lies below; else hold.
  // Both share K c(s_old) Q^2, from the eta the state carries.
  const double eta_old = s_old <= 0.0 ? 0.0
                         : previous.eta_opening_m == s_old ? previous.eta
                                                           : flow_ratio_eta(m, dir, s_old);
  const double KQ2c = m.pressure_area_m2[index_of(dir)] * Q * Q * spring_pressure_coef_from_eta(m, dir, s_old, eta_old);
  // The previous opening brackets the root; Newton's method starts where the
  // last four changes carry the opening (fourth-order extrapolation: in a
  // cycle the start is then within 1e-10 of the root, one Newton step).
  const double predicted = 4.0 * changes[0] - 6.0 * changes[1] + 4.0 * changes[2] - changes[3];
  if (stack_force_N(m, s_old, Branch::loading) - KQ2c < 0.0) {
    if (Q * Q >= m.choke_flow_sq[index_of(dir)][0]) {  // g_load(s_max) <= 0
      return label(m, dir, s_old, m.max_opening_m, 0.0, +1, changes);  // choked
    }
    const double guess = s_old + std::max(predicted, 0.0);
    const SteadyOpening r = steady_opening_near_m(m, Q, dir, Branch::loading, s_old, m.max_opening_m, guess);
    return label(m, dir, s_old, r.opening_m, r.eta, +1, changes);
  }
  if (s_old > 0.0 && stack_force_N(m, s_old, Branch::unloading) - KQ2c > 0.0) {
    if (Q * Q <= m.crack_flow_sq[index_of(dir)][1]) return label(m, dir, s_old, 0.0, 0.0, -1, changes);  // reseated
    const double guess = s_old + std::min(predicted, 0.0);
    const SteadyOpening r = steady_opening_near_m(m, Q, dir, Branch::unloading, 0.0, s_old, guess);
    return label(m, dir, s_old, r.opening_m, r.eta, -1, changes);
  }
  return label(m, dir, s_old, s_old, eta_old, 0, changes);
}

ValveState update_valve_reference(const DamperModel& m, const ValveState& previous, double signed_flow) {
  const Direction dir = direction_of(signed_flow);
  const double Q = std::fabs(signed_flow);
  const double s_old = (dir == previous.direction) ? previous.opening_m : 0.0;
  const double s_load = steady_opening_m(m, Q, dir, Branch::loading);
  const double s_unload = steady_opening_m(m, Q, dir, Branch::unloading);
  const double s_new = std::clamp(s_old, s_load, s_unload);
  const int side = s_new == s_load && s_new > s_old ? +1 : (s_new == s_unload && s_new < s_old ? -1 : 0);
  return label(m, dir, s_old, s_new, s_new > 0.0 ? flow_ratio_eta(m, dir, s_new) : 0.0, side, {});
}

}  // namespace isusim
