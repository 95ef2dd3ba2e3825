// One time-domain unit as CVODE sees it (docs/model.md §11), shared by the
// driver of a prescribed motion (transient.h) and the FMU (fmu/slave.h): the
// unit's states, its valve memory, the wheel motion on the current smooth
// piece, the valve's events applied where the root finding located them, and
// the energy integrals along the computed solution.
#pragma once

#include <array>
#include <functional>
#include <limits>
#include <span>
#include <string_view>
#include <vector>

#include "isusim/motion/motion.h"
#include "isusim/transient/hydraulic_model.h"
#include "isusim/transient/integrator.h"
#include "isusim/transient/transient.h"

namespace isusim {

class UnitDrive final : public OdeSystem {
 public:
  /// W_D and dW_D/dt at t on the current smooth piece of the motion.
  using Motion = std::function<WheelState(double)>;

  explicit UnitDrive(const HydraulicModel& m) : m_(&m), n_(state_size(m)) {}

  /// The motion from now on (a new piece: the pose cached for a time is dropped).
  void set_motion(Motion motion);
  std::size_t size() const { return n_; }
  const HydraulicModel& model() const { return *m_; }

  /// Every output at (t, y) with the current memory and motion.
  UnitEvaluation evaluate(double t, std::span<const double> y, bool with_forces = true);

  void rhs(double t, std::span<const double> y, std::span<double> ydot) override;
  void roots(double t, std::span<const double> y, SolutionRate& rate, std::span<double> g) override;

  UnitRates rates_of(std::span<const double> ydot) const;

  /// At an integrator's return at a root: applies the valve's event (the
  /// first valve function in `found`), then any the new memory finds already
  /// passed at the same point, appending them to `events` if given; `e` is
  /// re-evaluated with the memory after them. Returns whether the rates
  /// changed (the integration must restart at t). No valve function in
  /// `found` (the cavitation root): nothing changes.
  /// @throws NumericalError if the valve changes mode more than a few times at one instant (chattering).
  bool apply_valve_events(double t, std::span<const double> y, std::span<const int> found, const UnitRates& along,
                          UnitEvaluation& e, std::vector<TransientEvent>* events);

  ValveMemory memory;
  long evaluations = 0;  ///< evaluations of the unit's derivatives (CVODE's, events, samples)

 private:
  const HydraulicModel* m_;
  std::size_t n_;
  Motion motion_;
  double pose_t_ = std::numeric_limits<double>::quiet_NaN();
  WheelState wheel_;
  Kinematics pose_;
};

/// The valve's events of one unit at an integrator's return at a root, for any
/// system that holds the unit (UnitDrive, the vehicle's stations): the first
/// valve function in `found` moves `memory`, then any event the new memory
/// finds already passed at the same point, each appended to `events` if
/// given; `e` is re-evaluated by `reevaluate` (the unit at t with the current
/// memory) after each. Returns whether the rates changed (the integration
/// must restart at t); no valve function in `found`: nothing changes.
/// @throws NumericalError naming `who` if the valve changes mode more than a
/// few times at one instant (chattering).
bool apply_valve_events(const HydraulicModel& m, ValveMemory& memory, double t, std::span<const int> found,
                        const UnitRates& along, UnitEvaluation& e, const std::function<UnitEvaluation()>& reevaluate,
                        std::vector<TransientEvent>* events, std::string_view who, long* event_count = nullptr);

/// The energy integrals along a solution: input work, damper and friction
/// dissipation, oil convected, gas heat (UnitPowers), J.
struct EnergyIntegrals {
  std::array<double, 5> J{};
  static std::array<double, 5> of(const UnitPowers& p) {
    return {p.input_W, p.damper_W, p.friction_W, p.oil_convected_W, p.gas_heat_W};
  }
};

/// Points before b in the quartic of the energy integrals (EnergyQuadrature).
inline constexpr std::size_t kQuarticHistory = 4;

/// The weights w of the integral over [t[3], b] of the quartic through values
/// at the times t[0] < ... < t[3] and b: the integral is sum_i w[i] p(t[i]) +
/// w[4] p(b). False (no weights) unless every gap between the points lies
/// within a factor 4 of b - t[3].
bool quartic_quadrature_weights(std::span<const double, kQuarticHistory> t, double b,
                                std::array<double, kQuarticHistory + 1>& w);

/// The energy integrals advanced along a solution from one return of the
/// integrator to the next (docs/model.md §11, "Energy balance"). Over [a, b]:
/// the quartic through the powers at b, at a and at the three returns before
/// a, integrated exactly, where those points lie on the same smooth piece of
/// the solution (no restart, breakpoint of the motion or valve event between
/// them) and are spaced like the step (each gap within a factor 4 of b - a);
/// else Simpson's rule with the powers at the midpoint. The quartic needs no
/// evaluation of the unit beyond those at the returns.
class EnergyQuadrature {
 public:
  /// A start at t with powers p: nothing before it is used.
  void start(double t_s, const UnitPowers& p);
  /// The solution restarted at the last point: the points before it are not used.
  void cut();
  /// Advances to b > time() (else only the powers at time() are replaced);
  /// `midpoint(t)` gives the powers at t = (time() + b) / 2 when Simpson's rule is needed.
  template <class Midpoint>
  void advance(double b_s, const UnitPowers& pb, Midpoint&& midpoint) {
    const std::array<double, 5> P = EnergyIntegrals::of(pb);
    const double a = t_[count_ - 1];
    if (!(b_s > a)) {
      p_[count_ - 1] = P;
      return;
    }
    if (!add_from_history(b_s, P)) {
      const std::array<double, 5> M = EnergyIntegrals::of(midpoint(0.5 * (a + b_s)));
      const double w = (b_s - a) / 6.0;
      for (std::size_t i = 0; i < P.size(); ++i) energy.J[i] += w * (p_[count_ - 1][i] + 4.0 * M[i] + P[i]);
    }
    push(b_s, P);
  }
  double time() const { return t_[count_ - 1]; }

  EnergyIntegrals energy;

 private:
  static constexpr std::size_t kHistory = kQuarticHistory;
  bool add_from_history(double b_s, const std::array<double, 5>& pb);
  void push(double t_s, const std::array<double, 5>& p);
  std::array<double, kHistory> t_{};          ///< the last points, oldest first
  std::array<std::array<double, 5>, kHistory> p_{};
  std::size_t count_ = 0;
};

/// @throws NumericalError naming the time if a component of y is not finite.
void check_finite_state(double t_s, std::span<const double> y);

}  // namespace isusim
