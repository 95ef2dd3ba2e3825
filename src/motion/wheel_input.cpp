#include "isusim/motion/wheel_input.h"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

#include "isusim/core/conventions.h"
#include "isusim/core/error.h"

namespace isusim {

WheelState sine_state(const SineMotion& m, double t) {
  const double w = 2.0 * kPi * m.frequency_Hz;
  return {m.offset_m + m.amplitude_m * std::sin(w * t), m.amplitude_m * w * std::cos(w * t)};
}

double chirp_phase_rad(const ChirpMotion& m, double t) {
  const double rate = (m.end_frequency_Hz - m.start_frequency_Hz) / m.duration_s;  // df/dt
  return 2.0 * kPi * t * (m.start_frequency_Hz + 0.5 * rate * t);
}

WheelState chirp_state(const ChirpMotion& m, double t) {
  const double rate = (m.end_frequency_Hz - m.start_frequency_Hz) / m.duration_s;
  const double phase = chirp_phase_rad(m, t);
  const double omega = 2.0 * kPi * (m.start_frequency_Hz + rate * t);  // phi'(t)
  return {m.offset_m + m.amplitude_m * std::sin(phase), m.amplitude_m * omega * std::cos(phase)};
}

std::optional<double> chirp_time_of_phase_s(const ChirpMotion& m, double phase) {
  // phase / (2 pi) = f0 t + a t^2 / 2, a = (f1 - f0) / T: the root t >= 0 of
  // (a/2) t^2 + f0 t - c = 0, written without cancellation.
  const double c = phase / (2.0 * kPi);
  const double a = (m.end_frequency_Hz - m.start_frequency_Hz) / m.duration_s;
  const double f0 = m.start_frequency_Hz;
  const double disc = f0 * f0 + 2.0 * a * c;
  if (disc < 0.0) return std::nullopt;  // a falling chirp that stops before reaching the phase
  const double t = 2.0 * c / (f0 + std::sqrt(disc));
  if (!(t >= 0.0 && t <= m.duration_s)) return std::nullopt;
  return t;
}

std::string_view motion_kind_name(MotionKind kind) {
  switch (kind) {
    case MotionKind::paper: return "paper";
    case MotionKind::sine: return "sine";
    case MotionKind::chirp: return "chirp";
    case MotionKind::file: return "file";
  }
  return "paper";
}

namespace {

std::string mm(double x) { return fmt::format("{:.6g} mm", x * 1e3); }

SineMotion sine_of(const MotionParams& p) { return {p.offset_m, p.amplitude_m, p.frequency_Hz}; }

ChirpMotion chirp_of(const MotionParams& p) {
  return {p.offset_m, p.amplitude_m, p.frequency_Hz, p.frequency_end_Hz, p.duration_s};
}

// The first time the motion is at its extreme on one side (phase pi/2 up, 3 pi/2 down).
std::optional<double> first_extreme_s(const MotionParams& p, bool up) {
  const double phase = up ? 0.5 * kPi : 1.5 * kPi;
  if (p.kind == MotionKind::sine) return phase / (2.0 * kPi * p.frequency_Hz);
  return chirp_time_of_phase_s(chirp_of(p), phase);
}

}  // namespace

void check_motion_within_travel(const MotionParams& p) {
  if (p.kind != MotionKind::sine && p.kind != MotionKind::chirp) return;
  for (const bool up : {true, false}) {
    const double extreme = p.offset_m + (up ? p.amplitude_m : -p.amplitude_m);
    const bool outside = up ? extreme > p.full_jounce_m : extreme < -p.full_rebound_m;
    if (!outside) continue;
    const std::optional<double> t = first_extreme_s(p, up);
    throw InputError(fmt::format(
        "motion.offset = {}, motion.amplitude = {} (motion.kind = \"{}\"): the wheel would reach W_D = {}{}, beyond "
        "the travel from -{} (motion.full_rebound) to {} (motion.full_jounce), where the linkage, the gas spring and "
        "the main chamber are checked; offset - amplitude and offset + amplitude must lie within it",
        mm(p.offset_m), mm(p.amplitude_m), motion_kind_name(p.kind), mm(extreme),
        t ? fmt::format(" at t = {:.6g} s", *t) : std::string(" within the sweep"), mm(p.full_rebound_m),
        mm(p.full_jounce_m)));
  }
}

WheelInput WheelInput::paper(const WheelMotion& m) { return WheelInput(Motion(m)); }
WheelInput WheelInput::sine(const SineMotion& m) { return WheelInput(Motion(m)); }
WheelInput WheelInput::chirp(const ChirpMotion& m) { return WheelInput(Motion(m)); }
WheelInput WheelInput::tabulated(std::shared_ptr<const TabulatedMotion> m) { return WheelInput(Motion(std::move(m))); }

MotionKind WheelInput::kind() const {
  constexpr MotionKind kinds[] = {MotionKind::paper, MotionKind::sine, MotionKind::chirp, MotionKind::file};
  return kinds[motion_.index()];
}

WheelState WheelInput::at(double t) const {
  switch (motion_.index()) {
    case 0: return wheel_state(std::get<0>(motion_), t);
    case 1: return sine_state(std::get<1>(motion_), t);
    case 2: return chirp_state(std::get<2>(motion_), t);
    default: return std::get<3>(motion_)->at(t);
  }
}

double WheelInput::start_s() const {
  if (const auto* f = std::get_if<3>(&motion_)) return (*f)->start_s();
  return 0.0;
}

std::optional<double> WheelInput::period_s() const {
  if (const auto* p = std::get_if<0>(&motion_)) return 1.0 / p->frequency_Hz;
  if (const auto* s = std::get_if<1>(&motion_)) return 1.0 / s->frequency_Hz;
  return std::nullopt;
}

double WheelInput::end_s(int cycles) const {
  if (const auto period = period_s()) return cycles * *period;
  if (const auto* c = std::get_if<2>(&motion_)) return c->duration_s;
  return std::get<3>(motion_)->end_s();
}

double WheelInput::max_frequency_Hz() const {
  switch (motion_.index()) {
    case 0: return std::get<0>(motion_).frequency_Hz;
    case 1: return std::get<1>(motion_).frequency_Hz;
    case 2: return std::max(std::get<2>(motion_).start_frequency_Hz, std::get<2>(motion_).end_frequency_Hz);
    default: return 0.0;
  }
}

double WheelInput::max_step_s() const {
  if (const auto* f = std::get_if<3>(&motion_)) return (*f)->min_interval_s();
  return 0.1 / max_frequency_Hz();
}

WheelInput make_wheel_input(const MotionParams& p) {
  switch (p.kind) {
    case MotionKind::paper: return WheelInput::paper(make_motion(p));
    case MotionKind::sine:
      check_motion_within_travel(p);
      return WheelInput::sine(sine_of(p));
    case MotionKind::chirp:
      check_motion_within_travel(p);
      return WheelInput::chirp(chirp_of(p));
    case MotionKind::file: break;
  }
  MotionTable table = read_motion_file(p.file);
  for (std::size_t i = 0; i < table.t_s.size(); ++i) {
    const double w = table.W_D_m[i];
    if (w > p.full_jounce_m || w < -p.full_rebound_m) {
      throw InputError(fmt::format(
          "{}: row {} (line {}): W_D_m = {} m ({}) at t = {} s is beyond the travel from -{} (motion.full_rebound) to "
          "{} (motion.full_jounce), where the linkage, the gas spring and the main chamber are checked",
          table.source, i + 1, table.line[i], w, mm(w), table.t_s[i], mm(p.full_rebound_m), mm(p.full_jounce_m)));
    }
  }
  return WheelInput::tabulated(std::make_shared<const TabulatedMotion>(std::move(table)));
}

}  // namespace isusim
