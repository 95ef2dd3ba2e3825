// Sign conventions and units of isusim, stated once (docs/model.md §1).
//
// - SI inside: m, s, kg, N, Pa, rad, m^3/s, K.
// - Wheel displacement W_D is positive upward from the stationary position (SP).
// - Jounce = wheel moving up: the main piston compresses oil, which flows main
//   cylinder -> damper -> pressure accumulator (PA). Piston displacement d_m,
//   piston velocity v_m and the damper flow Q0 are positive in jounce.
// - Pressures are absolute. The damper pressure drop p_d is signed like Q0
//   (positive in jounce); the main-cylinder pressure is p = p_g + p_d.
// - The damping energy of a cycle is positive when the unit absorbs energy.
#pragma once

#include <string_view>

namespace isusim {

/// Direction of the oil flow through the damper.
enum class Direction { jounce, rebound };

/// Branch of the disc-spring friction hysteresis (Eq. 13).
enum class Branch { loading, unloading };

inline constexpr std::string_view direction_name(Direction d) {
  return d == Direction::jounce ? "jounce" : "rebound";
}

inline constexpr std::string_view branch_name(Branch b) {
  return b == Branch::loading ? "loading" : "unloading";
}

inline constexpr double kPi = 3.14159265358979323846;
/// Standard gravity (m/s^2): the weight of the vehicle and the unit "g".
inline constexpr double kGravity_m_s2 = 9.80665;

}  // namespace isusim
