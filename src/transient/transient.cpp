#include "isusim/transient/transient.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <optional>

#include "isusim/core/error.h"
#include "isusim/transient/integrator.h"

namespace isusim {
namespace {

// No run of a unit needs this many steps or events at one instant; more is a failure.
constexpr long kMaxSteps = 50'000'000;
constexpr std::size_t kMaxEventsPerStep = 8;

// One unit driven by a prescribed motion, as CVODE sees it: the unit's
// states only (the energies are integrated along the solution, below).
class UnitDrive final : public OdeSystem {
 public:
  UnitDrive(const HydraulicModel& m, const WheelInput& motion) : m_(m), motion_(motion), n_(state_size(m)) {}

  std::size_t size() const { return n_; }

  UnitEvaluation evaluate(double t, std::span<const double> y, bool with_forces = true) {
    ++evaluations;
    if (t != pose_t_) {  // the motion and the linkage at t, once per time (Newton iterates share it)
      pose_t_ = t;
      wheel_ = motion_.at(t);
      pose_ = solve_kinematics(m_.unit.linkage, wheel_.displacement_m, wheel_.velocity_m_s, false);
    }
    return derivatives(m_, unpack_state(m_, y), memory, wheel_.displacement_m, wheel_.velocity_m_s, pose_,
                       with_forces);
  }

  void rhs(double t, std::span<const double> y, std::span<double> ydot) override {
    const UnitEvaluation e = evaluate(t, y, false);
    ydot[0] = e.rates.main_pressure_Pa_s;
    ydot[1] = e.rates.accumulator_velocity_m_s;
    if (n_ == 3) ydot[2] = e.rates.gas_temperature_K_s;
  }

  void roots(double /*t*/, std::span<const double> y, SolutionRate& rate, std::span<double> g) override {
    ++evaluations;
    const ValveInputs in = valve_inputs(m_, unpack_state(m_, y), memory);
    const UnitRates along = unit_roots_need_rates(m_, memory, in) ? rates_of(rate.get()) : UnitRates{};
    const auto r = unit_roots(m_, memory, in, along);
    std::copy(r.begin(), r.end(), g.begin());
  }

  UnitRates rates_of(std::span<const double> ydot) const {
    return UnitRates{ydot[0], ydot[1], n_ == 3 ? ydot[2] : 0.0};
  }

  ValveMemory memory;
  long evaluations = 0;

 private:
  const HydraulicModel& m_;
  const WheelInput& motion_;
  std::size_t n_;
  double pose_t_ = std::numeric_limits<double>::quiet_NaN();
  WheelState wheel_;
  Kinematics pose_;
};

// The energy integrals: input work, damper and friction dissipation, oil
// convected, gas heat.
struct Energies {
  std::array<double, 5> J{};
  static std::array<double, 5> of(const UnitPowers& p) {
    return {p.input_W, p.damper_W, p.friction_W, p.oil_convected_W, p.gas_heat_W};
  }
  // Simpson's rule over [a, b] from the powers at a, the midpoint and b.
  void add(double a, double b, const UnitPowers& pa, const UnitPowers& pm, const UnitPowers& pb) {
    const auto A = of(pa);
    const auto M = of(pm);
    const auto B = of(pb);
    const double w = (b - a) / 6.0;
    for (std::size_t i = 0; i < J.size(); ++i) J[i] += w * (A[i] + 4.0 * M[i] + B[i]);
  }
};

TransientSample sample_of(double t, const UnitState& s, const UnitOutputs& o) {
  TransientSample x;
  x.t_s = t;
  x.W_D_m = o.W_D_m;
  x.W_D_dot_m_s = o.W_D_dot_m_s;
  x.d_m_m = o.d_m_m;
  x.d_p_m = s.accumulator_displacement_m;
  x.p_m_Pa = o.p_m_Pa;
  x.p_g_Pa = o.p_g_Pa;
  x.dp_Pa = o.dp_Pa;
  x.Q0_m3_s = o.Q0_m3_s;
  x.s_dm_m = o.s_dm_m;
  x.mode = o.mode;
  x.F_c_N = o.F_c_N;
  x.F_w_N = o.F_w_N;
  x.F_w_undamped_N = o.F_w_undamped_N;
  x.T_g_K = o.T_g_K;
  return x;
}

bool is_choked(ValveMode mode) { return mode == ValveMode::jounce_choked || mode == ValveMode::rebound_choked; }

// Extremes of the window.
struct Extremes {
  bool any = false;
  void add(const UnitOutputs& o, TransientSummary& s) {
    if (!any) {
      s.wheel_force_max_N = s.wheel_force_min_N = o.F_w_N;
      s.main_pressure_max_Pa = s.main_pressure_min_Pa = o.p_m_Pa;
      s.gas_pressure_max_Pa = o.p_g_Pa;
      s.flow_max_m3_s = s.flow_min_m3_s = o.Q0_m3_s;
      any = true;
    }
    s.wheel_force_max_N = std::max(s.wheel_force_max_N, o.F_w_N);
    s.wheel_force_min_N = std::min(s.wheel_force_min_N, o.F_w_N);
    s.main_pressure_max_Pa = std::max(s.main_pressure_max_Pa, o.p_m_Pa);
    s.main_pressure_min_Pa = std::min(s.main_pressure_min_Pa, o.p_m_Pa);
    s.gas_pressure_max_Pa = std::max(s.gas_pressure_max_Pa, o.p_g_Pa);
    s.flow_max_m3_s = std::max(s.flow_max_m3_s, o.Q0_m3_s);
    s.flow_min_m3_s = std::min(s.flow_min_m3_s, o.Q0_m3_s);
    s.opening_max_m = std::max(s.opening_max_m, o.s_dm_m);
    s.cracked = s.cracked || o.s_dm_m > 0.0;
    s.choked = s.choked || is_choked(o.mode);
  }
};

void check_finite(double t, std::span<const double> y) {
  for (const double v : y) {
    if (!std::isfinite(v)) throw NumericalError(fmt::format("time-domain unit: a non-finite state at t = {:.9g} s", t));
  }
}

}  // namespace

std::vector<double> sample_times_s(const UnitParams& p, const WheelInput& motion) {
  std::vector<double> out;
  const double t0 = motion.start_s();
  const double t1 = motion.end_s(p.simulation.cycles);
  if (const auto period = motion.period_s()) {
    const long N = p.simulation.samples_per_cycle;
    const long total = N * p.simulation.cycles;
    out.reserve(static_cast<std::size_t>(total) + 1);
    for (long j = 0; j <= total; ++j) out.push_back(*period * static_cast<double>(j) / static_cast<double>(N));
    out.back() = t1;
    return out;
  }
  const double dt = 1.0 / p.simulation.output_rate_Hz;
  const double span = t1 - t0;
  const auto count = static_cast<long>(std::floor(span / dt * (1.0 + 1e-12)));
  out.reserve(static_cast<std::size_t>(count) + 2);
  for (long j = 0; j <= count; ++j) out.push_back(t0 + dt * static_cast<double>(j));
  if (out.back() < t1 - 1e-9 * dt) out.push_back(t1);
  out.back() = std::min(out.back(), t1);
  return out;
}

TransientResult run_transient(const HydraulicModel& m, const WheelInput& motion, const TransientOptions& options) {
  const UnitParams& p = m.unit.params;
  UnitDrive drive(m, motion);
  const std::size_t n = drive.size();
  const double t0 = motion.start_s();
  const double t_end = motion.end_s(p.simulation.cycles);
  const std::optional<double> period = motion.period_s();
  const std::vector<double> times = sample_times_s(p, motion);
  // The window: the last period of a periodic motion (from its first sample), else the record.
  const double window_start =
      period ? times[times.size() - 1 - static_cast<std::size_t>(p.simulation.samples_per_cycle)] : t0;

  // Absolute tolerances: a fraction of each state's scale.
  const auto scales = state_scales(m);
  IntegratorOptions io;
  io.relative_tolerance = p.simulation.relative_tolerance;
  for (std::size_t i = 0; i < n; ++i) io.absolute_tolerances.push_back(p.simulation.absolute_tolerance * scales[i]);
  io.max_step_s = motion.max_step_s();
  io.root_count = kUnitRootCount;

  std::vector<double> y(n, 0.0);
  const UnitState rest = rest_state(m, motion.at(t0).displacement_m);
  pack_state(m, rest, y);
  Integrator integ(drive, io, t0, y);

  TransientResult result;
  TransientSummary& sum = result.summary;
  sum.window_start_s = window_start;
  sum.window_end_s = t_end;
  if (options.keep_samples) result.samples.reserve(times.size());
  Extremes extremes;
  std::vector<double> ys(n);
  std::vector<double> rates(n);
  std::size_t next = 0;
  const auto note_cavitation = [&](double t, double W) {
    if (sum.cavitation) return;
    sum.cavitation = true;
    sum.cavitation_time_s = t;
    sum.cavitation_wheel_displacement_m = W;
  };
  // Every full evaluation along the solution enters the extremes (in the window) and the cavitation check.
  const auto look = [&](double t, const UnitEvaluation& e) {
    if (t >= window_start) extremes.add(e.out, sum);
    if (e.out.p_m_Pa < m.vapour_pressure_Pa) note_cavitation(t, e.out.W_D_m);
  };
  // The samples up to time t of the solution valid since the last restart.
  const auto emit = [&](double t) {
    while (next < times.size() && times[next] <= t) {
      const double ts = times[next++];
      if (!options.keep_samples) continue;
      if (ts == integ.time()) {  // the integrator's point itself (the start, a step's end)
        std::copy(integ.state().begin(), integ.state().end(), ys.begin());
      } else {
        integ.interpolate(ts, ys);
      }
      check_finite(ts, ys);
      const UnitEvaluation e = drive.evaluate(ts, ys);
      look(ts, e);
      if (ts >= window_start || !options.window_samples_only) {
        result.samples.push_back(sample_of(ts, unpack_state(m, ys), e.out));
      }
    }
  };
  // The energies, integrated along the solution from one return of the
  // integrator to the next (Simpson's rule, the midpoint from the dense
  // output), split at the window's start.
  Energies energy;
  Energies energy_at_window;
  std::vector<double> y_window;
  std::vector<double> ym(n);
  double t_a = t0;
  const UnitEvaluation e0 = drive.evaluate(t0, y);
  look(t0, e0);
  UnitPowers p_a = e0.powers;
  if (window_start <= t0) {
    energy_at_window = energy;
    y_window = y;
  }
  const auto integrate_to = [&](double b, const UnitPowers& p_b) {
    const auto piece = [&](double a, double c, const UnitPowers& pa, const UnitPowers& pc) {
      if (!(c > a)) return;
      const double mid = 0.5 * (a + c);
      integ.interpolate(mid, ym);
      energy.add(a, c, pa, drive.evaluate(mid, ym).powers, pc);
    };
    if (y_window.empty() && window_start > t_a && window_start <= b) {
      y_window.resize(n);
      integ.interpolate(window_start, y_window);
      const UnitPowers p_w = drive.evaluate(window_start, y_window).powers;
      piece(t_a, window_start, p_a, p_w);
      energy_at_window = energy;
      piece(window_start, b, p_w, p_b);
    } else {
      piece(t_a, b, p_a, p_b);
    }
    t_a = b;
    p_a = p_b;
  };

  if (!times.empty() && times.front() <= t0) emit(t0);
  while (true) {
    const StepEnd end = integ.step(t_end);
    const double t = integ.time();
    check_finite(t, integ.state());
    if (integ.steps() > kMaxSteps) {
      throw NumericalError(fmt::format("time-domain unit: more than {} steps by t = {:.9g} s", kMaxSteps, t));
    }
    emit(t);
    std::copy(integ.state().begin(), integ.state().end(), ys.begin());
    UnitEvaluation e = drive.evaluate(t, ys);
    look(t, e);
    integrate_to(t, e.powers);
    if (end == StepEnd::stop) break;
    if (end != StepEnd::root) continue;
    const std::span<const int> found = integ.roots_found();
    integ.interpolate_rate(t, rates);
    const UnitRates along = drive.rates_of(rates);
    std::optional<std::size_t> root;
    for (std::size_t r = 0; r < kValveRootCount && !root; ++r) {
      if (found[r] != 0) root = r;
    }
    if (!root) continue;  // no valve event (the main pressure fell below the vapour pressure): go on
    // Apply the valve's event, then any that the new memory finds already
    // passed at the same point (a safeguard: none in a smooth motion).
    bool restart = false;
    for (std::size_t k = 0;; ++k) {
      if (k >= kMaxEventsPerStep) {
        throw NumericalError(fmt::format("time-domain unit: the valve changes mode more than {} times at t = {:.9g} s "
                                         "(chattering)",
                                         kMaxEventsPerStep, t));
      }
      const ValveTransition tr = valve_transition(m, drive.memory, *root, e);
      drive.memory = tr.memory;
      restart = restart || tr.changes_rates;
      e = drive.evaluate(t, ys);
      for (std::size_t i = 0; i < tr.event_count; ++i) {
        result.events.push_back(TransientEvent{tr.events[i], tr.direction, t, e.out.W_D_m, e.out.Q0_m3_s,
                                               e.out.dp_Pa, e.out.s_dm_m, e.out.F_w_N});
      }
      const auto g = unit_roots(m, drive.memory, valve_inputs(e), along);
      root.reset();
      for (std::size_t r = 0; r < kValveRootCount && !root; ++r) {
        if (g[r] > 0.0) root = r;
      }
      if (!root) break;
    }
    if (restart) integ.restart(ys);
  }

  // The energies over the window, and the stored energies at its ends.
  const std::span<const double> y_end = integ.state();
  if (y_window.empty()) y_window.assign(y_end.begin(), y_end.end());
  const auto quad = [&](std::size_t i) { return energy.J[i] - energy_at_window.J[i]; };
  sum.energy_J = quad(0);
  sum.damper_dissipation_J = quad(1);
  sum.friction_dissipation_J = quad(2);
  sum.oil_convected_J = quad(3);
  sum.gas_heat_J = quad(4);
  const StoredEnergy e_start = stored_energy(m, unpack_state(m, y_window), motion.at(window_start).displacement_m);
  const StoredEnergy e_end = stored_energy(m, unpack_state(m, y_end), motion.at(t_end).displacement_m);
  sum.oil_energy_change_J = e_end.oil_J - e_start.oil_J;
  sum.gas_energy_change_J = e_end.gas_J - e_start.gas_J;
  sum.energy_balance_residual_J = sum.energy_J - sum.damper_dissipation_J - sum.friction_dissipation_J -
                                  sum.oil_convected_J - sum.gas_heat_J - sum.oil_energy_change_J -
                                  sum.gas_energy_change_J;
  if (period) {
    const double range = sum.main_pressure_max_Pa - sum.main_pressure_min_Pa;
    const double change = std::fabs(y_end[0] - y_window[0]);
    sum.periodicity_residual = range > 0.0 ? change / range : change;
  }
  sum.steps = integ.steps();
  sum.solver_rhs_evaluations = integ.rhs_evaluations();
  sum.rhs_evaluations = drive.evaluations;
  sum.restarts = integ.restarts();
  return result;
}

std::pair<double, double> first_harmonic(const std::vector<double>& x) {
  const std::size_t N = x.size();
  double re = 0;
  double im = 0;
  for (std::size_t k = 0; k < N; ++k) {
    const double a = 2.0 * kPi * static_cast<double>(k) / static_cast<double>(N);
    re += x[k] * std::cos(a);
    im -= x[k] * std::sin(a);
  }
  return {2.0 * re / static_cast<double>(N), 2.0 * im / static_cast<double>(N)};
}

ResponsePoint run_response_point(const HydraulicModel& base, double f, double A) {
  HydraulicModel m = base;
  MotionParams& mo = m.unit.params.motion;
  mo.kind = MotionKind::sine;
  mo.offset_m = 0.0;
  mo.amplitude_m = A;
  mo.frequency_Hz = f;
  check_motion_within_travel(mo);
  const WheelInput motion = WheelInput::sine(SineMotion{0.0, A, f});
  TransientOptions options;
  options.window_samples_only = true;
  const TransientResult r = run_transient(m, motion, options);
  const TransientSummary& s = r.summary;
  // The last period's samples, its end (a repeat of its start) left out.
  std::vector<double> F;
  std::vector<double> W;
  for (std::size_t i = 0; i + 1 < r.samples.size(); ++i) {
    F.push_back(r.samples[i].F_w_N);
    W.push_back(r.samples[i].W_D_m);
  }
  if (F.size() < 8) throw NumericalError("frequency response: too few samples in the last period");
  const auto [Fr, Fi] = first_harmonic(F);
  const auto [Wr, Wi] = first_harmonic(W);
  // K = F1 / W1.
  const double den = Wr * Wr + Wi * Wi;
  const double Kr = (Fr * Wr + Fi * Wi) / den;
  const double Ki = (Fi * Wr - Fr * Wi) / den;
  ResponsePoint out;
  out.frequency_Hz = f;
  out.amplitude_m = A;
  out.stiffness_N_m = std::hypot(Kr, Ki);
  out.loss_angle_deg = std::atan2(Ki, Kr) * 180.0 / kPi;
  out.energy_J = s.energy_J;
  const double omega = 2.0 * kPi * f;
  out.equivalent_damping_N_s_m = s.energy_J / (kPi * omega * A * A);
  out.force_max_N = s.wheel_force_max_N;
  out.force_min_N = s.wheel_force_min_N;
  out.peak_velocity_m_s = omega * A;
  out.static_force_N =
      unit_forces(m.unit, solve_kinematics(m.unit.linkage, 0.0, 0.0), m.unit.gas.charge_pressure_Pa, 0.0)
          .wheel_force_undamped_N;
  // W_D = 0 moving up at the period's start, moving down half a period later
  // (linear between the samples around it).
  out.damping_force_jounce_N = F.front() - out.static_force_N;
  const double half = 0.5 * static_cast<double>(F.size());
  const auto j = static_cast<std::size_t>(std::floor(half));
  const double w = half - static_cast<double>(j);
  const double F_half = F[j] + w * (F[(j + 1) % F.size()] - F[j]);
  out.damping_force_rebound_N = F_half - out.static_force_N;
  out.energy_balance_residual_J = s.energy_balance_residual_J;
  out.periodicity_residual = s.periodicity_residual;
  out.cracked = s.cracked;
  out.cavitation = s.cavitation;
  out.steps = s.steps;
  out.rhs_evaluations = s.rhs_evaluations;
  return out;
}

}  // namespace isusim
