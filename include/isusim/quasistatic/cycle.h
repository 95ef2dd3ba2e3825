// The quasi-static wheel-motion cycle: docs/model.md §7.
//
// The wheel motion is prescribed (Eq. 9); at each instant everything follows
// algebraically from the wheel position and velocity, except the valve
// opening, which is the only memory (valve_state.h). The stepping lives here;
// the physics it steps lives in unit.h, damper.h and valve_state.h.
#pragma once

#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "isusim/unit/unit.h"
#include "isusim/unit/valve_state.h"

namespace isusim {

/// One instant of the cycle (the CSV columns of `isusim cycle`).
struct CycleSample {
  double t_s = 0;
  double W_D_m = 0;
  double W_D_dot_m_s = 0;  ///< wheel vertical velocity (Eq. 9 differentiated)
  double theta1_rad = 0;
  double theta2_rad = 0;
  double theta3_rad = 0;
  double d_m_m = 0;
  double d_p_m = 0;
  double v_m_m_s = 0;
  double Q0_m3_s = 0;  ///< signed, positive in jounce
  double Q1_m3_s = 0;  ///< signed like Q0
  double Q3_m3_s = 0;  ///< signed like Q0
  double s_dm_m = 0;
  ValveMode mode = ValveMode::closed;
  double p_g_Pa = 0;
  double p_d_Pa = 0;
  double p_Pa = 0;
  double F_c_N = 0;
  double F_w_N = 0;
  double F_w_undamped_N = 0;
  double T_g_K = 0;  ///< gas temperature (polytropic: the ideal-gas polytrope T0 (rho/rho0)^(n-1))
};

/// Evaluates one instant from the valve's previous state; returns the sample
/// and the new valve state.
struct Instant {
  CycleSample sample;
  ValveState valve;
};
/// `gas_temperature_K` is the gas temperature at t_s for the heat-transfer
/// process (from advance_gas_temperature); without it, and for every other gas
/// model (which ignore it), the gas is on its process curve (heat transfer: the
/// quasi-static isotherm at the wall temperature).
Instant evaluate_instant(const UnitModel& m, const ValveState& previous, double t_s,
                         std::optional<double> gas_temperature_K = std::nullopt);

// ---- The gas temperature as state (nitrogen, gas.process = heat_transfer) ----

/// The gas's own memory along the cycle, kept apart from the parameters: its
/// temperature at a time.
struct GasThermalState {
  double t_s = 0;
  double temperature_K = 0;
};

/// Error control of the gas-temperature integration: Boost.Odeint dopri5 with
/// dense output, steps chosen by the error control alone (max step 1/50 of the
/// period), values between steps from the dense output, so the sampling of the
/// cycle does not limit the accuracy. Per step |err| <= abs + rel |T|.
inline constexpr double kGasTemperatureAbsTol_K = 1e-7;
inline constexpr double kGasTemperatureRelTol = 1e-9;
/// The periodic state: start and end of a period differ by at most this.
inline constexpr double kGasPeriodicityTol_K = 1e-6;

/// Integrates the energy equation of the gas (gas_temperature_rate_K_s along
/// the prescribed motion) from `from` to t1_s >= from.t_s.
GasThermalState advance_gas_temperature(const UnitModel& m, const GasThermalState& from, double t1_s);

/// The gas temperatures at the increasing times `times_s` (all >= from.t_s),
/// from one integration (dense output).
std::vector<double> gas_temperatures_K(const UnitModel& m, const GasThermalState& from,
                                       std::span<const double> times_s);

/// The periodic state of the gas temperature: the start temperature T* at
/// t = 0 (SP) that the period map T(0) -> T(1/f) leaves unchanged, found by a
/// secant iteration on T(1/f) - T(0) started from the charge temperature (the
/// first period from the charge is the transient's first period).
struct GasPeriodicState {
  double temperature_start_K = 0;  ///< T*
  double residual_K = 0;           ///< |T(1/f) - T*| <= kGasPeriodicityTol_K
  int periods = 0;                 ///< periods integrated to find T*
};
/// @throws NumericalError if the iteration does not converge in 30 periods.
GasPeriodicState periodic_gas_temperature(const UnitModel& m);

/// The periodic state and the gas temperatures of that period at the times
/// `times_s` in [0, 1/f], read from the last period of the iteration (so the
/// reported period costs no extra integration).
struct GasPeriod {
  GasPeriodicState state;
  std::vector<double> temperatures_K;  ///< at times_s
};
GasPeriod periodic_gas_period(const UnitModel& m, std::span<const double> times_s);

enum class EventType { crack, reseat, choke, unchoke };
std::string_view event_name(EventType type);

/// A vertex of the orbit: where the valve cracks, reseats, chokes or unchokes.
struct CycleEvent {
  EventType type = EventType::crack;
  Direction direction = Direction::jounce;
  double time_s = 0;               ///< within the reported period
  double wheel_displacement_m = 0;
  double flow_m3_s = 0;            ///< signed flow at the event (the threshold)
  double wheel_force_N = 0;        ///< on the orbit at the event (interpolated)
};

/// Summary metrics of the reported period.
struct CycleSummary {
  double energy_J = 0;              ///< E_D = closed integral of F_w dW_D (Eq. 25), > 0 absorbed
  double wheel_force_max_N = 0;
  double wheel_force_min_N = 0;
  double flow_max_m3_s = 0;
  double flow_min_m3_s = 0;
  double damper_pressure_max_Pa = 0;
  double damper_pressure_min_Pa = 0;
  double charge_pressure_Pa = 0;
  double gas_pressure_max_Pa = 0;
  double pressure_min_Pa = 0;       ///< lowest absolute main-cylinder pressure p = p_g + p_d
  /// The oil cavitates: p fell below hydraulics.vapour_pressure. The
  /// quasi-static model then no longer holds (docs/model.md §7): its forces
  /// there are those of a liquid in tension, reported but not physical.
  bool cavitation = false;
  double cavitation_time_s = 0;               ///< first instant below the vapour pressure (interpolated)
  double cavitation_wheel_displacement_m = 0; ///< W_D there
  double cavitation_duration_s = 0;           ///< time below the vapour pressure within the period
  double opening_max_m = 0;
  bool cracked = false;
  bool choked = false;
  double gas_energy_J = 0;              ///< closed integral of F_w_undamped dW_D: the gas spring's own hysteresis
  double gas_temperature_min_K = 0;
  double gas_temperature_max_K = 0;
  double gas_temperature_start_K = 0;   ///< at the start of the reported period (heat transfer: periodic T*)
  double gas_periodicity_residual_K = 0;  ///< heat transfer: |T(end) - T(start)| of the reported period
  int gas_settling_periods = 0;         ///< heat transfer: periods integrated to find the periodic state
};

struct CycleOptions {
  bool keep_samples = true;  ///< keep the N+1 samples of the last period
};

struct CycleResult {
  CycleSummary summary;
  std::vector<CycleEvent> events;
  std::vector<CycleSample> samples;  ///< empty unless keep_samples
};

/// Runs `cycles` periods of N samples and reports the last period (N + 1
/// samples, time from 0). The valve settles over the first cycles - 1 periods,
/// evaluated from the last sample before the reported period at which the
/// valve is certainly closed (its flow at most the reseating flow; near the
/// bottom turning point of the wheel): the valve's memory is empty there, so
/// the earlier samples cannot change the result;
/// with heat transfer the gas temperature of the reported period is the
/// periodic state (periodic_gas_temperature), whatever `cycles`.
/// @throws NumericalError on a non-finite force.
CycleResult run_cycle(const UnitModel& m, const CycleOptions& options = {});

/// The quasi-static unit along a sampled wheel motion (a rig's measured
/// W_D(t), motion.h): at each sample the instant of evaluate_instant with the
/// sample's displacement and velocity, the valve closed before the first
/// sample and carried from each sample to the next (the same stepping as
/// run_cycle, along the given motion instead of Eq. 9). Returns one sample per
/// motion sample; the angles theta1..3 only `with_angles`.
/// @throws InputError for a gas with thermal state (heat transfer), whose
///         temperature is integrated only along the prescribed motion, or
///         naming the time if the linkage cannot reach a sample's W_D;
///         NumericalError on a non-finite force.
std::vector<CycleSample> run_sampled_motion(const UnitModel& m, const SampledMotion& motion, bool with_angles = true);

/// The first of the samples at which the main-cylinder pressure is below the
/// oil's vapour pressure (the oil cavitates: the model does not hold there), or nullptr.
const CycleSample* first_cavitating_sample(const UnitModel& m, std::span<const CycleSample> samples);

/// One point of the unit's undamped spring characteristic.
struct StaticPoint {
  double W_D_m = 0;
  double W_D_dot_m_s = 0;  ///< wheel vertical velocity (Eq. 9 differentiated)
  double theta1_rad = 0;
  double d_m_m = 0;
  double d_p_m = 0;
  double p_g_Pa = 0;
  double F_w_undamped_N = 0;
};

/// The undamped characteristic over the travel from -W_FR to W_FJ, `points` >= 2.
std::vector<StaticPoint> static_characteristic(const UnitModel& m, int points);

}  // namespace isusim
