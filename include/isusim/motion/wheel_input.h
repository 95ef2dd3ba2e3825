// The prescribed wheel motions of the time-domain unit (docs/model.md §11):
// the paper's Eq. 9 (motion.h), a sine, a linear chirp and a measured
// W_D(t) read from a file (motion_file.h), behind one immutable WheelInput
// that gives the displacement and velocity at any time of the run.
#pragma once

#include <memory>
#include <optional>
#include <string_view>
#include <variant>

#include "isusim/config/params.h"
#include "isusim/motion/motion.h"
#include "isusim/motion/motion_file.h"

namespace isusim {

/// W_D(t) = offset + amplitude sin(2 pi f t): W_D(0) = offset, moving up.
struct SineMotion {
  double offset_m = 0;
  double amplitude_m = 0;
  double frequency_Hz = 0;
};

/// W_D(t) = offset + amplitude sin(phi(t)), phi(t) = 2 pi (f0 t + (f1 - f0) t^2 / (2 T)):
/// the instantaneous frequency phi'/(2 pi) runs linearly from f0 at t = 0 to f1 at t = T.
struct ChirpMotion {
  double offset_m = 0;
  double amplitude_m = 0;
  double start_frequency_Hz = 0;  ///< f0
  double end_frequency_Hz = 0;    ///< f1
  double duration_s = 0;          ///< T
};

WheelState sine_state(const SineMotion& m, double t_s);
WheelState chirp_state(const ChirpMotion& m, double t_s);

/// The phase phi(t) of a chirp, rad.
double chirp_phase_rad(const ChirpMotion& m, double t_s);

/// The first time t in [0, T] at which the chirp's phase reaches `phase_rad`
/// (>= 0), or nullopt if it does not within the sweep.
std::optional<double> chirp_time_of_phase_s(const ChirpMotion& m, double phase_rad);

/// @throws InputError naming motion.offset, motion.amplitude and the travel
/// keys, the time and the position if offset +- amplitude leaves the travel
/// [-W_FR, W_FJ] (sine and chirp; nothing to check for the other kinds).
void check_motion_within_travel(const MotionParams& p);

/// A prescribed wheel motion of any kind; immutable, cheap to copy (a file's
/// spline is shared).
class WheelInput {
 public:
  static WheelInput paper(const WheelMotion& m);
  static WheelInput sine(const SineMotion& m);
  static WheelInput chirp(const ChirpMotion& m);
  static WheelInput tabulated(std::shared_ptr<const TabulatedMotion> m);

  MotionKind kind() const;
  /// W_D and dW_D/dt at t (a file's motion is clamped to its time span).
  WheelState at(double t_s) const;
  /// First instant of the motion (0, or a file's first time).
  double start_s() const;
  /// The period of a periodic motion (paper, sine).
  std::optional<double> period_s() const;
  /// The end of a run of this motion: `cycles` periods of a periodic motion,
  /// the sweep's duration, the file's last time.
  double end_s(int cycles) const;
  /// The largest integration step that still samples every feature of the
  /// input: a tenth of the shortest period (periodic and chirp motions), the
  /// shortest interval between the samples of a file.
  double max_step_s() const;
  /// The largest frequency the motion contains (a file: 0).
  double max_frequency_Hz() const;

 private:
  using Motion = std::variant<WheelMotion, SineMotion, ChirpMotion, std::shared_ptr<const TabulatedMotion>>;
  explicit WheelInput(Motion m) : motion_(std::move(m)) {}
  Motion motion_;
};

/// The configured wheel motion (motion.kind): the paper's Eq. 9 from the
/// travel and frequency, a sine, a chirp, or the file read and checked
/// (errors name the row).
/// @throws InputError for a bad file or a motion outside the travel (naming
///         the time and the position).
WheelInput make_wheel_input(const MotionParams& p);

std::string_view motion_kind_name(MotionKind kind);

}  // namespace isusim
