#include "isusim/motion/motion.h"

// Boost 1.74's pchip.hpp calls isnan unqualified: <math.h> declares it globally.
#include <math.h>  // NOLINT(modernize-deprecated-headers)

#include <boost/math/interpolators/pchip.hpp>
#include <cmath>
#include <fmt/format.h>

#include "isusim/core/conventions.h"
#include "isusim/core/error.h"

namespace isusim {

WheelMotion make_motion(const MotionParams& p) {
  WheelMotion m;
  m.amplitude_m = 0.5 * (p.full_jounce_m + p.full_rebound_m);
  m.offset_m = 0.5 * (p.full_jounce_m - p.full_rebound_m);
  m.phase_rad = std::asin((p.full_jounce_m - p.full_rebound_m) / (p.full_jounce_m + p.full_rebound_m));  // Eq. 10
  m.frequency_Hz = p.frequency_Hz;
  return m;
}

double frequency_from_max_velocity_Hz(double fj, double fr, double v_max) { return v_max / (kPi * (fj + fr)); }

double max_wheel_velocity_m_s(const WheelMotion& m) { return 2.0 * kPi * m.frequency_Hz * m.amplitude_m; }

double wheel_displacement_m(const WheelMotion& m, double t) {
  return m.amplitude_m * std::sin(2.0 * kPi * m.frequency_Hz * t - m.phase_rad) + m.offset_m;  // Eq. 9
}

WheelState wheel_state(const WheelMotion& m, double t) {
  const double w = 2.0 * kPi * m.frequency_Hz;
  const double arg = w * t - m.phase_rad;
  return {m.amplitude_m * std::sin(arg) + m.offset_m, m.amplitude_m * w * std::cos(arg)};
}

double wheel_velocity_m_s(const WheelMotion& m, double t) {
  const double w = 2.0 * kPi * m.frequency_Hz;
  return m.amplitude_m * w * std::cos(w * t - m.phase_rad);
}

UniformWheelMotion::UniformWheelMotion(const WheelMotion& m, double dt_s, long first_index)
    : m_(m), dt_s_(dt_s), omega_rad_s_(2.0 * kPi * m.frequency_Hz), index_(first_index) {
  cos_step_ = std::cos(omega_rad_s_ * dt_s);
  sin_step_ = std::sin(omega_rad_s_ * dt_s);
  resync();
}

void UniformWheelMotion::resync() {
  // The argument exactly as wheel_state forms it.
  const double arg = omega_rad_s_ * (static_cast<double>(index_) * dt_s_) - m_.phase_rad;
  cos_ = std::cos(arg);
  sin_ = std::sin(arg);
  until_resync_ = kResyncSteps;
}

WheelState UniformWheelMotion::next() {
  if (until_resync_ == 0) resync();
  const WheelState out{m_.amplitude_m * sin_ + m_.offset_m, m_.amplitude_m * omega_rad_s_ * cos_};
  // Rotate by the step: (cos, sin)(a + w dt) from the angle sums.
  const double c = cos_ * cos_step_ - sin_ * sin_step_;
  const double s = sin_ * cos_step_ + cos_ * sin_step_;
  cos_ = c;
  sin_ = s;
  ++index_;
  --until_resync_;
  return out;
}

SampledMotion sampled_motion(std::vector<double> t_s, std::vector<double> W_D_m, std::string_view source) {
  if (t_s.size() != W_D_m.size()) {
    throw InputError(fmt::format("{}: {} times but {} displacements", source, t_s.size(), W_D_m.size()));
  }
  if (t_s.size() < 4) {
    throw InputError(fmt::format("{}: {} sample(s); a measured motion needs at least 4 (the velocity is the "
                                 "derivative of a piecewise cubic through them)",
                                 source, t_s.size()));
  }
  for (std::size_t i = 0; i < t_s.size(); ++i) {
    if (!std::isfinite(t_s[i]) || !std::isfinite(W_D_m[i])) {
      throw InputError(fmt::format("{}: sample {} is not finite (t = {} s, W_D = {} m)", source, i + 1, t_s[i],
                                   W_D_m[i]));
    }
    if (i > 0 && !(t_s[i] > t_s[i - 1])) {
      throw InputError(fmt::format("{}: the time must increase from sample to sample (sample {}: t = {} s after "
                                   "t = {} s)",
                                   source, i + 1, t_s[i], t_s[i - 1]));
    }
  }
  SampledMotion out;
  out.t_s = t_s;
  out.W_D_m = W_D_m;
  const boost::math::interpolators::pchip<std::vector<double>> spline(std::move(t_s), std::move(W_D_m));
  out.V_m_s.reserve(out.t_s.size());
  for (const double t : out.t_s) out.V_m_s.push_back(spline.prime(t));
  return out;
}

}  // namespace isusim
