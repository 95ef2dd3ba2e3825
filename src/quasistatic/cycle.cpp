#include "isusim/quasistatic/cycle.h"

#include <algorithm>
#include <array>
#include <boost/math/tools/roots.hpp>
#include <boost/numeric/odeint.hpp>
#include <cmath>
#include <cstdint>
#include <fmt/format.h>

#include "isusim/core/error.h"

namespace isusim {
namespace {

double signed_of(Direction d) { return d == Direction::jounce ? 1.0 : -1.0; }

double flow_at(const UnitModel& m, double t) {
  const Kinematics k =
      solve_kinematics(m.linkage, wheel_displacement_m(m.motion, t), wheel_velocity_m_s(m.motion, t));
  return m.piston_area_m2 * k.piston_velocity_m_s;  // Eq. 16
}

// Time in [t0, t1] at which the signed flow, taken in direction `dir`, equals
// `threshold`; the valve changed state between the two samples.
double locate_flow_crossing(const UnitModel& m, Direction dir, double threshold, double t0, double t1) {
  auto h = [&](double t) { return signed_of(dir) * flow_at(m, t) - threshold; };
  const double h0 = h(t0);
  const double h1 = h(t1);
  if (h0 == 0.0) return t0;
  if (h1 == 0.0) return t1;
  if ((h0 < 0.0) == (h1 < 0.0)) {
    // The valve compares Q^2 with the squared threshold: at a sample that sits
    // on the threshold to round-off, that sample is the crossing.
    const double slack = 1e-12 * threshold;
    if (std::fabs(h1) <= slack) return t1;
    if (std::fabs(h0) <= slack) return t0;
    throw NumericalError(fmt::format(
        "cycle event location: |Q0(t)| - {:.9g} m^3/s ({}) does not change sign between t = {:.9g} s and {:.9g} s "
        "(values {:.6g} and {:.6g} m^3/s), although the valve changed state there",
        threshold, direction_name(dir), t0, t1, h0, h1));
  }
  constexpr std::uintmax_t kMaxIterations = 100;
  std::uintmax_t iterations = kMaxIterations;
  const auto tol = [](double a, double b) { return std::fabs(a - b) <= 1e-14 * std::fmax(1.0, std::fabs(a)); };
  const auto [a, b] = boost::math::tools::toms748_solve(h, t0, t1, h0, h1, tol, iterations);
  if (iterations >= kMaxIterations) {
    throw NumericalError(fmt::format(
        "cycle event location: |Q0(t)| = {:.9g} m^3/s ({}) not converged in {} iterations between t = {:.9g} s "
        "and {:.9g} s",
        threshold, direction_name(dir), kMaxIterations, t0, t1));
  }
  return 0.5 * (a + b);
}

bool is_choked(const ValveState& v) {
  return v.mode == ValveMode::jounce_choked || v.mode == ValveMode::rebound_choked;
}

void add_event(const UnitModel& m, std::vector<CycleEvent>& events, EventType type, Direction dir, double threshold,
               const CycleSample& a, const CycleSample& b) {
  CycleEvent e;
  e.type = type;
  e.direction = dir;
  e.time_s = locate_flow_crossing(m, dir, threshold, a.t_s, b.t_s);
  e.wheel_displacement_m = wheel_displacement_m(m.motion, e.time_s);
  e.flow_m3_s = signed_of(dir) * threshold;
  const double w = b.t_s > a.t_s ? (e.time_s - a.t_s) / (b.t_s - a.t_s) : 1.0;
  e.wheel_force_N = a.F_w_N + w * (b.F_w_N - a.F_w_N);
  events.push_back(e);
}

// Detects the valve events between two consecutive samples.
void detect_events(const UnitModel& m, const ValveState& va, const ValveState& vb, const CycleSample& a,
                   const CycleSample& b, std::vector<CycleEvent>& events) {
  const DamperModel& d = m.damper;
  const bool open_a = va.opening_m > 0.0;
  const bool open_b = vb.opening_m > 0.0;
  const bool reversed = va.direction != vb.direction;
  if (is_choked(va) && (!is_choked(vb) || reversed)) {
    add_event(m, events, EventType::unchoke, va.direction, choke_flow_m3_s(d, va.direction, Branch::unloading), a, b);
  }
  if (open_a && (!open_b || reversed)) {
    add_event(m, events, EventType::reseat, va.direction, crack_flow_m3_s(d, va.direction, Branch::unloading), a, b);
  }
  if (open_b && (!open_a || reversed)) {
    add_event(m, events, EventType::crack, vb.direction, crack_flow_m3_s(d, vb.direction, Branch::loading), a, b);
  }
  if (is_choked(vb) && (!is_choked(va) || reversed)) {
    add_event(m, events, EventType::choke, vb.direction, choke_flow_m3_s(d, vb.direction, Branch::loading), a, b);
  }
}

// The valve forgets its past whenever it is closed: the next update starts
// from s = 0 whatever came before. After a sample whose flow is at most the
// reseating flow of its direction the valve is closed, from any state (above
// s = 0 the unloading balance is positive and reseats it; at s = 0 the flow is
// below cracking). So the state at the start of the reported period is that of
// a valve closed at the last such sample before it. The flow vanishes with the
// wheel velocity at the bottom turning point, (pi/2 - phi) / (2 pi) of a period
// before the start (Eq. 9); the search starts just after it and goes back at
// most a period. Returns the sample to start settling from (0 if none is found).
long valve_memory_start(const UnitModel& m, long first_reported, double dt) {
  const long N = m.params.simulation.samples_per_cycle;
  if (first_reported == 0) return 0;
  const double before = (0.5 * kPi - m.motion.phase_rad) / (2.0 * kPi) * static_cast<double>(N);
  const long start = std::min(first_reported - 1, first_reported - static_cast<long>(std::floor(before)) + 1);
  for (long i = start; i >= 0 && i > start - N; --i) {
    const double t = static_cast<double>(i) * dt;
    const WheelState w = wheel_state(m.motion, t);
    const double Q = m.piston_area_m2 * solve_kinematics(m.linkage, w.displacement_m, w.velocity_m_s, false)
                                            .piston_velocity_m_s;  // Eq. 16
    if (Q * Q <= m.damper.crack_flow_sq[index_of(direction_of(Q))][index_of(Branch::unloading)]) return i;
  }
  return 0;
}

void check_finite(const CycleSample& s) {
  for (const double v : {s.F_w_N, s.p_Pa, s.Q0_m3_s, s.F_w_undamped_N}) {
    if (!std::isfinite(v)) {
      throw NumericalError(fmt::format("cycle: non-finite wheel force or pressure at t = {:.9g} s (W_D = {:.6g} mm)",
                                       s.t_s, s.W_D_m * 1e3));
    }
  }
}

// ---- Gas temperature (heat transfer) ----

namespace odeint = boost::numeric::odeint;
using GasStepper = odeint::runge_kutta_dopri5<double, double, double, double, odeint::vector_space_algebra>;

// dT/dt along the prescribed motion; d_p and v_p from the kinematics at t.
struct GasTemperatureRhs {
  const UnitModel* m;
  void operator()(const double& T, double& dTdt, double t) const {
    const WheelState w = wheel_state(m->motion, t);
    const Kinematics k = solve_kinematics(m->linkage, w.displacement_m, w.velocity_m_s, false);
    dTdt = gas_temperature_rate_K_s(m->gas, k.accumulator_displacement_m, k.accumulator_velocity_m_s, T);
  }
};

// The integration's accuracy: the reported one (kGasTemperature*Tol), or a
// coarse one for the first periods of the periodic-state search, whose start
// temperatures are corrected by the accurate periods after them.
enum class GasAccuracy { reported, coarse };
constexpr double kCoarseAbsTol_K = 1e-4;
constexpr double kCoarseRelTol = 1e-6;

// Largest step: 1/50 of the period (coarse: 1/10), and 2 tau, inside dopri5's
// stability interval (about 3.3 tau for the relaxation term), so that no trial
// step of a stiff (small-tau) problem visits temperatures outside the equation
// of state.
double max_gas_step_s(const UnitModel& m, GasAccuracy accuracy) {
  const double per_period = accuracy == GasAccuracy::reported ? 50.0 : 10.0;
  return std::fmin(1.0 / (per_period * m.motion.frequency_Hz), 2.0 * m.gas.gas.thermal_time_constant_s);
}

auto make_gas_integrator(const UnitModel& m, GasAccuracy accuracy) {
  const bool reported = accuracy == GasAccuracy::reported;
  return odeint::make_dense_output(reported ? kGasTemperatureAbsTol_K : kCoarseAbsTol_K,
                                   reported ? kGasTemperatureRelTol : kCoarseRelTol, max_gas_step_s(m, accuracy),
                                   GasStepper());
}

void require_heat_transfer(const UnitModel& m) {
  if (!has_thermal_state(m.gas.gas)) {
    throw InputError(fmt::format("the gas temperature is state only with gas.model = \"nitrogen\" and gas.process = "
                                 "\"heat_transfer\" (configured: gas.model = \"{}\", gas.process = \"{}\")",
                                 gas_model_name(m.gas.gas.model), gas_process_name(m.gas.gas.process)));
  }
}

void check_temperature_result(double T, double t) {
  if (!std::isfinite(T)) {
    throw NumericalError(fmt::format("cycle: the gas-temperature integration gave a non-finite value at t = {:.9g} s", t));
  }
}

}  // namespace

namespace {

std::vector<double> integrate_gas_temperature(const UnitModel& m, const GasThermalState& from,
                                              std::span<const double> times, GasAccuracy accuracy) {
  require_heat_transfer(m);
  std::vector<double> out;
  out.reserve(times.size());
  const GasTemperatureRhs rhs{&m};
  auto stepper = make_gas_integrator(m, accuracy);
  const double period = 1.0 / m.motion.frequency_Hz;
  stepper.initialize(from.temperature_K, from.t_s, std::fmin(1e-3 * period, 0.5 * max_gas_step_s(m, accuracy)));
  for (const double t : times) {
    if (!(t >= from.t_s)) {
      throw InputError(fmt::format("gas temperature requested at t = {:.9g} s before the start {:.9g} s", t, from.t_s));
    }
    while (stepper.current_time() < t) stepper.do_step(rhs);
    double T = from.temperature_K;
    if (t > from.t_s) stepper.calc_state(t, T);
    check_temperature_result(T, t);
    out.push_back(T);
  }
  return out;
}

}  // namespace

std::vector<double> gas_temperatures_K(const UnitModel& m, const GasThermalState& from,
                                       std::span<const double> times) {
  return integrate_gas_temperature(m, from, times, GasAccuracy::reported);
}

GasThermalState advance_gas_temperature(const UnitModel& m, const GasThermalState& from, double t1) {
  const double times[] = {t1};
  return GasThermalState{t1, gas_temperatures_K(m, from, times).front()};
}

GasPeriod periodic_gas_period(const UnitModel& m, std::span<const double> times_s) {
  require_heat_transfer(m);
  const double period = 1.0 / m.motion.frequency_Hz;
  std::vector<double> times(times_s.begin(), times_s.end());
  times.push_back(period);
  const std::vector<double> end_only{period};
  GasPeriod out;
  // F(T) = T(1/f; T(0) = T) - T: coarse (end only), or accurate with the
  // temperatures at `times` (the period that converges is the reported one).
  // `read` = false: the end only (a period that will not be the reported one).
  auto F = [&](double T, GasAccuracy accuracy, bool read = true) {
    ++out.state.periods;
    const bool reported = accuracy == GasAccuracy::reported && read;
    std::vector<double> T_out = integrate_gas_temperature(m, GasThermalState{0.0, T}, reported ? times : end_only,
                                                          accuracy);
    const double end = T_out.back();
    if (reported) {
      T_out.pop_back();
      out.temperatures_K = std::move(T_out);
    }
    return end - T;
  };
  auto fail = [&](double T, double FT) {
    return NumericalError(fmt::format(
        "cycle: the periodic gas temperature was not found after {} periods (start {:.9g} K, end - start {:.3g} K, "
        "gas.thermal_time_constant = {:.6g} s)",
        out.state.periods, T, FT, m.gas.gas.thermal_time_constant_s));
  };
  constexpr double kMaxStep_K = 50.0;  // no trial start far outside the cycle's temperatures
  const auto step_to = [&](double T, double FT, double slope) {
    return T + std::clamp(-FT / slope, -kMaxStep_K, kMaxStep_K);
  };
  // The period map is close to affine, T -> T* + b (T - T*), with
  // b = exp(-(1/f)/tau): exactly so for an ideal gas, whose compression term
  // (R T / (rho c_v)) d rho/dt changes ln T by a periodic amount. The search
  // takes one period from the charge temperature, one from the affine map's
  // fixed point, and a secant step. Its periods are coarse when that is
  // cheaper, i.e. when the period (not tau) limits the accurate step; then a
  // residual within the coarse error is not resolved (e.g. an adiabatic wall,
  // tau = inf, where every start is periodic).
  // The coarse search is also left out where the fixed point is poorly
  // conditioned (1 - b below 1e-3, tau above ~700 periods; tau = inf has none),
  // since a coarse residual divided by 1 - b would then carry the start far off.
  double slope = std::expm1(-period / m.gas.gas.thermal_time_constant_s);  // b - 1 <= 0
  const bool coarse_pays = max_gas_step_s(m, GasAccuracy::reported) < 2.0 * m.gas.gas.thermal_time_constant_s;
  const GasAccuracy search = coarse_pays && slope < -1e-3 ? GasAccuracy::coarse : GasAccuracy::reported;
  const double resolved_K = search == GasAccuracy::coarse ? 1e-2 : kGasPeriodicityTol_K;
  if (!(slope < 0.0)) slope = -1.0;
  auto done = [&](double T, double FT) {
    out.state.temperature_start_K = T;
    out.state.residual_K = std::fabs(FT);
    return out;
  };
  const double Ta = m.gas.gas.charge_temperature_K;
  const double Fa = F(Ta, search);
  if (std::fabs(Fa) <= resolved_K && search == GasAccuracy::reported) return done(Ta, Fa);
  double T = Ta;
  if (std::fabs(Fa) > resolved_K) {
    const double Tb = step_to(Ta, Fa, slope);
    const double Fb = F(Tb, search);
    if (std::fabs(Fb) <= kGasPeriodicityTol_K && search == GasAccuracy::reported) return done(Tb, Fb);
    const double secant = (Fb - Fa) / (Tb - Ta);
    if (secant < 0.0 && std::isfinite(secant)) slope = secant;
    T = step_to(Tb, Fb, slope);
  }
  // Accurate periods: Newton steps with the slope known to a fraction 1e-4 or
  // better, refreshed by the secant of accurate periods, converge in one or
  // two (the first accurate period is off by the coarse error only).
  // After a coarse search the first accurate period is off by the coarse
  // error (far above the tolerance): its temperatures are not read, unless it
  // converges after all.
  const bool after_coarse = search == GasAccuracy::coarse;
  double FT = F(T, GasAccuracy::reported, !after_coarse);
  if (after_coarse && std::fabs(FT) <= kGasPeriodicityTol_K) FT = F(T, GasAccuracy::reported);
  while (std::fabs(FT) > kGasPeriodicityTol_K) {
    if (out.state.periods >= 30 || !std::isfinite(FT)) throw fail(T, FT);
    const double Tn = step_to(T, FT, slope);
    const double Fn = F(Tn, GasAccuracy::reported);
    // A secant over a span well above the integration error refines the slope.
    const double secant = (Fn - FT) / (Tn - T);
    if (std::fabs(Tn - T) > 1e-3 && secant < 0.0 && std::isfinite(secant)) slope = secant;
    T = Tn;
    FT = Fn;
  }
  return done(T, FT);
}

GasPeriodicState periodic_gas_temperature(const UnitModel& m) { return periodic_gas_period(m, {}).state; }

std::string_view event_name(EventType type) {
  switch (type) {
    case EventType::crack: return "crack";
    case EventType::reseat: return "reseat";
    case EventType::choke: return "choke";
    case EventType::unchoke: return "unchoke";
  }
  return "crack";
}

namespace {

// One instant at sample time t_s (as reported) with the wheel state there,
// written into `out` (no copies of the sample). The angles theta1..3 only if
// asked: a cycle that keeps no samples never reads them.
void evaluate_into(const UnitModel& m, const ValveState& previous, double t_s, const WheelState& wheel,
                   const double* gas_temperature_K, bool with_angles, Instant& out) {
  CycleSample& s = out.sample;
  s.t_s = t_s;
  s.W_D_m = wheel.displacement_m;
  s.W_D_dot_m_s = wheel.velocity_m_s;
  const Kinematics k = solve_kinematics(m.linkage, s.W_D_m, wheel.velocity_m_s, with_angles);
  s.theta1_rad = k.theta1_rad;
  s.theta2_rad = k.theta2_rad;
  s.theta3_rad = k.theta3_rad;
  s.d_m_m = k.piston_displacement_m;
  s.d_p_m = k.accumulator_displacement_m;
  s.v_m_m_s = k.piston_velocity_m_s;
  s.Q0_m3_s = m.piston_area_m2 * k.piston_velocity_m_s;  // Eq. 16

  out.valve = previous;
  advance_valve(m.damper, out.valve, s.Q0_m3_s);
  const double sign = signed_of(out.valve.direction);
  const DamperFlow flow =
      damper_flow_from_eta(m.damper, std::fabs(s.Q0_m3_s), out.valve.direction, out.valve.opening_m, out.valve.eta);
  s.Q1_m3_s = sign * flow.Q1_m3_s;
  s.Q3_m3_s = sign * flow.Q3_m3_s;
  s.s_dm_m = out.valve.opening_m;
  s.mode = out.valve.mode;

  const GasPoint gas = gas_temperature_K != nullptr && has_thermal_state(m.gas.gas)
                           ? gas_state_at_temperature(m.gas, k.accumulator_displacement_m, *gas_temperature_K)
                           : gas_state(m.gas, k.accumulator_displacement_m);
  s.T_g_K = gas.temperature_K;
  const UnitForces f = unit_forces(m, k, gas.pressure_Pa, sign * flow.pressure_drop_Pa);
  s.p_g_Pa = f.gas_pressure_Pa;
  s.p_d_Pa = f.damper_pressure_Pa;
  s.p_Pa = f.pressure_Pa;
  s.F_c_N = f.rod_force_N;
  s.F_w_N = f.wheel_force_N;
  s.F_w_undamped_N = f.wheel_force_undamped_N;
}

void start_summary(CycleSummary& sum, const CycleSample& s) {
  sum.wheel_force_max_N = sum.wheel_force_min_N = s.F_w_N;
  sum.flow_max_m3_s = sum.flow_min_m3_s = s.Q0_m3_s;
  sum.damper_pressure_max_Pa = sum.damper_pressure_min_Pa = s.p_d_Pa;
  sum.gas_pressure_max_Pa = s.p_g_Pa;
  sum.pressure_min_Pa = s.p_Pa;
  sum.gas_temperature_min_K = sum.gas_temperature_max_K = sum.gas_temperature_start_K = s.T_g_K;
}

void add_to_summary(CycleSummary& sum, const CycleSample& s, const ValveState& v) {
  sum.wheel_force_max_N = std::max(sum.wheel_force_max_N, s.F_w_N);
  sum.wheel_force_min_N = std::min(sum.wheel_force_min_N, s.F_w_N);
  sum.flow_max_m3_s = std::max(sum.flow_max_m3_s, s.Q0_m3_s);
  sum.flow_min_m3_s = std::min(sum.flow_min_m3_s, s.Q0_m3_s);
  sum.damper_pressure_max_Pa = std::max(sum.damper_pressure_max_Pa, s.p_d_Pa);
  sum.damper_pressure_min_Pa = std::min(sum.damper_pressure_min_Pa, s.p_d_Pa);
  sum.gas_pressure_max_Pa = std::max(sum.gas_pressure_max_Pa, s.p_g_Pa);
  sum.pressure_min_Pa = std::min(sum.pressure_min_Pa, s.p_Pa);
  sum.gas_temperature_min_K = std::min(sum.gas_temperature_min_K, s.T_g_K);
  sum.gas_temperature_max_K = std::max(sum.gas_temperature_max_K, s.T_g_K);
  sum.opening_max_m = std::max(sum.opening_max_m, s.s_dm_m);
  sum.cracked = sum.cracked || s.s_dm_m > 0.0;
  sum.choked = sum.choked || is_choked(v);
}

void note_cavitation(CycleSummary& sum, double t_s, double W_D_m) {
  if (sum.cavitation) return;
  sum.cavitation = true;
  sum.cavitation_time_s = t_s;
  sum.cavitation_wheel_displacement_m = W_D_m;
}

// The interval between two samples: the first instant the pressure falls below
// the vapour pressure (linear in time between them) and the time spent below.
void track_cavitation(CycleSummary& sum, const CycleSample& a, const CycleSample& b, double p_vap) {
  const bool below_a = a.p_Pa < p_vap;
  const bool below_b = b.p_Pa < p_vap;
  if (!below_a && !below_b) return;
  const double dt = b.t_s - a.t_s;
  const double w = below_a == below_b ? 0.0 : (p_vap - a.p_Pa) / (b.p_Pa - a.p_Pa);  // crossing at a + w dt
  if (!below_a) note_cavitation(sum, a.t_s + w * dt, a.W_D_m + w * (b.W_D_m - a.W_D_m));
  sum.cavitation_duration_s += below_a && below_b ? dt : (below_a ? w * dt : (1.0 - w) * dt);
}

}  // namespace

Instant evaluate_instant(const UnitModel& m, const ValveState& previous, double t,
                         std::optional<double> gas_temperature_K) {
  Instant out;
  evaluate_into(m, previous, t, wheel_state(m.motion, t), gas_temperature_K ? &*gas_temperature_K : nullptr, true,
                out);
  return out;
}

CycleResult run_cycle(const UnitModel& m, const CycleOptions& options) {
  if (m.params.motion.kind != MotionKind::paper) {
    throw InputError(fmt::format("motion.kind = \"{}\": the quasi-static cycle runs the paper's motion (Eq. 9, motion.kind = "
                                 "\"paper\"); `isusim transient` runs the others",
                                 m.params.motion.kind == MotionKind::sine    ? "sine"
                                 : m.params.motion.kind == MotionKind::chirp ? "chirp"
                                                                             : "file"));
  }
  const int N = m.params.simulation.samples_per_cycle;
  const int cycles = m.params.simulation.cycles;
  const double dt = 1.0 / (m.motion.frequency_Hz * N);

  CycleResult result;
  CycleSummary& sum = result.summary;
  sum.charge_pressure_Pa = m.gas.charge_pressure_Pa;
  if (options.keep_samples) result.samples.reserve(static_cast<std::size_t>(N) + 1);

  // Settle the valve over the periods before the reported one, from the last
  // instant at which it is certainly closed (its memory is empty there).
  const long first_reported = static_cast<long>(cycles - 1) * N;
  const long settle_from = valve_memory_start(m, first_reported, dt);
  UniformWheelMotion wheel(m.motion, dt, settle_from);
  ValveState valve;
  // Only the flow matters for the valve's memory: no pressures or forces here.
  for (long i = settle_from; i < first_reported; ++i) {
    const WheelState w = wheel.next();
    const Kinematics k = solve_kinematics(m.linkage, w.displacement_m, w.velocity_m_s, false);
    advance_valve(m.damper, valve, m.piston_area_m2 * k.piston_velocity_m_s);  // Eq. 16
  }

  // The gas temperature of the reported period: the periodic state, then one
  // integration over the period read at the sample instants.
  std::vector<double> gas_T;
  const bool thermal = has_thermal_state(m.gas.gas);
  if (thermal) {
    std::vector<double> times(static_cast<std::size_t>(N) + 1);
    for (int j = 0; j <= N; ++j) times[static_cast<std::size_t>(j)] = j * dt;
    GasPeriod periodic = periodic_gas_period(m, times);
    gas_T = std::move(periodic.temperatures_K);
    sum.gas_settling_periods = periodic.state.periods;
    sum.gas_periodicity_residual_K = std::fabs(gas_T.back() - gas_T.front());
  }

  // Two instants, the present one and the one before, written in turn.
  std::array<Instant, 2> instants;
  for (int j = 0; j <= N; ++j) {
    Instant& now = instants[static_cast<std::size_t>(j & 1)];
    const Instant& before = instants[static_cast<std::size_t>((j + 1) & 1)];
    const double t_local = j * dt;  // time within the reported period; the motion is periodic
    evaluate_into(m, j == 0 ? valve : before.valve, t_local, wheel.next(),
                  thermal ? &gas_T[static_cast<std::size_t>(j)] : nullptr, options.keep_samples, now);
    const CycleSample& s = now.sample;
    check_finite(s);
    if (j == 0) {
      start_summary(sum, s);
    } else {
      const CycleSample& prev = before.sample;
      sum.energy_J += 0.5 * (prev.F_w_N + s.F_w_N) * (s.W_D_m - prev.W_D_m);  // Eq. 25, trapezoidal
      sum.gas_energy_J += 0.5 * (prev.F_w_undamped_N + s.F_w_undamped_N) * (s.W_D_m - prev.W_D_m);
      detect_events(m, before.valve, now.valve, prev, s, result.events);
    }
    add_to_summary(sum, s, now.valve);
    if (j > 0) track_cavitation(sum, before.sample, s, m.params.hydraulics.vapour_pressure_Pa);
    else if (s.p_Pa < m.params.hydraulics.vapour_pressure_Pa) note_cavitation(sum, s.t_s, s.W_D_m);
    if (options.keep_samples) result.samples.push_back(s);
  }
  return result;
}

std::vector<CycleSample> run_sampled_motion(const UnitModel& m, const SampledMotion& motion, bool with_angles) {
  if (has_thermal_state(m.gas.gas)) {
    throw InputError("a sampled wheel motion is evaluated with a gas on its process curve: gas.process = "
                     "\"heat_transfer\" (the gas temperature as state) is integrated only along the prescribed "
                     "motion; use gas.process = \"adiabatic\" or \"isothermal\"");
  }
  const std::size_t n = motion.t_s.size();
  std::vector<CycleSample> out;
  out.reserve(n);
  Instant now;
  for (std::size_t i = 0; i < n; ++i) {
    const WheelState w{motion.W_D_m[i], motion.V_m_s[i]};
    const ValveState before = now.valve;  // closed before the first sample
    evaluate_into(m, before, motion.t_s[i], w, nullptr, with_angles, now);
    check_finite(now.sample);
    out.push_back(now.sample);
  }
  return out;
}

const CycleSample* first_cavitating_sample(const UnitModel& m, std::span<const CycleSample> samples) {
  for (const CycleSample& s : samples) {
    if (s.p_Pa < m.params.hydraulics.vapour_pressure_Pa) return &s;
  }
  return nullptr;
}

std::vector<StaticPoint> static_characteristic(const UnitModel& m, int points) {
  std::vector<StaticPoint> out;
  out.reserve(static_cast<std::size_t>(points));
  const double lo = -m.params.motion.full_rebound_m;
  const double hi = m.params.motion.full_jounce_m;
  for (int i = 0; i < points; ++i) {
    StaticPoint p;
    p.W_D_m = lo + (hi - lo) * i / (points - 1);
    const Kinematics k = solve_kinematics(m.linkage, p.W_D_m, 0.0);
    p.theta1_rad = k.theta1_rad;
    p.d_m_m = k.piston_displacement_m;
    p.d_p_m = k.accumulator_displacement_m;
    p.p_g_Pa = gas_pressure_Pa(m.gas, k.accumulator_displacement_m);
    p.F_w_undamped_N = unit_forces(m, k, p.p_g_Pa, 0.0).wheel_force_undamped_N;
    out.push_back(p);
  }
  return out;
}

}  // namespace isusim
