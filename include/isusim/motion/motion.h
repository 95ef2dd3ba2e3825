// Prescribed wheel motion: docs/model.md §4, paper Eq. 9-10.
//
// W_D(t) = A sin(2 pi f t - phi) + (W_FJ - W_FR)/2, A = (W_FJ + W_FR)/2,
// phi = asin((W_FJ - W_FR)/(W_FJ + W_FR)): W_D(0) = 0, moving up at t = 0,
// max W_FJ, min -W_FR.
#pragma once

#include <string_view>
#include <vector>

#include "isusim/config/params.h"

namespace isusim {

struct WheelMotion {
  double amplitude_m = 0;  ///< A
  double offset_m = 0;     ///< (W_FJ - W_FR)/2
  double phase_rad = 0;    ///< phi
  double frequency_Hz = 0; ///< f
};

WheelMotion make_motion(const MotionParams& p);

/// f from the largest wheel vertical velocity (Eq. 10): V_max / (pi (W_FJ + W_FR)).
double frequency_from_max_velocity_Hz(double full_jounce_m, double full_rebound_m, double max_velocity_m_s);

/// Largest wheel vertical velocity of the motion, 2 pi f A, in m/s.
double max_wheel_velocity_m_s(const WheelMotion& m);

double wheel_displacement_m(const WheelMotion& m, double t_s);

/// Displacement and velocity together (one sin/cos pair).
struct WheelState {
  double displacement_m = 0;
  double velocity_m_s = 0;
};
WheelState wheel_state(const WheelMotion& m, double t_s);
double wheel_velocity_m_s(const WheelMotion& m, double t_s);

/// The wheel state at the uniform instants t_i = i dt, i = first, first + 1, ...
/// (a cycle's samples) without a sine and cosine per instant: the phasor
/// (cos, sin) of Eq. 9 is turned by the constant step angle w dt, and set
/// afresh from the exact argument every kResyncSteps instants, so that the
/// rounding of the rotations never accumulates beyond a few dozen ulp of the
/// amplitude (tests/test_linkage.cpp measures it against wheel_state).
class UniformWheelMotion {
 public:
  static constexpr long kResyncSteps = 64;
  UniformWheelMotion(const WheelMotion& m, double dt_s, long first_index = 0);
  /// The state at t_i of the current index i, then i += 1.
  WheelState next();

 private:
  void resync();
  WheelMotion m_;
  double dt_s_ = 0;
  double omega_rad_s_ = 0;
  double cos_step_ = 1;
  double sin_step_ = 0;
  long index_ = 0;
  long until_resync_ = 0;
  double cos_ = 1;  ///< cos(w t_i - phi)
  double sin_ = 0;  ///< sin(w t_i - phi)
};

/// A wheel motion given by samples, such as a rig's measured W_D(t): the
/// displacement at increasing instants and the velocity there, the derivative
/// of the shape-preserving piecewise-cubic Hermite interpolant (PCHIP,
/// Fritsch-Carlson with Brodlie's weighted harmonic mean of the neighbouring
/// secants; zero where the secants change sign, so a turning point between two
/// samples is not overshot). docs/model.md, "Evaluation along a measured motion".
struct SampledMotion {
  std::vector<double> t_s;    ///< strictly increasing
  std::vector<double> W_D_m;  ///< wheel displacement at t_s
  std::vector<double> V_m_s;  ///< dW_D/dt at t_s from the PCHIP interpolant
};

/// Builds a sampled motion from at least four samples of W_D(t).
/// @throws InputError naming `source` on fewer than four samples, sizes that
///         differ, non-finite values or times that do not increase.
SampledMotion sampled_motion(std::vector<double> t_s, std::vector<double> W_D_m, std::string_view source);

}  // namespace isusim
