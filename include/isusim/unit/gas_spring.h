// The nitrogen spring of the pressure accumulator: docs/model.md §3, paper Eq. 6,
// and the real-gas processes of docs/nitrogen.md.
//
// The gas column of length l_g at SP is compressed by the PA-piston
// displacement d_p (positive in jounce). Pressures are absolute. The gas is a
// closed mass: its density at d_p is rho = rho0 l_g / (l_g - d_p).
//
// Models ([gas] model / process):
// - polytropic: Eq. 6, p = p_g0 (l_g / (l_g - d_p))^n, the paper's ideal gas.
// - nitrogen, adiabatic: the isentrope of Span et al. (2000) through (rho0, T0).
// - nitrogen, isothermal: the isotherm T = T0.
// - nitrogen, heat_transfer: p(rho, T) with the gas temperature T carried along
//   the cycle (cycle.h); its quasi-static (infinitely slow) curve is the isotherm
//   at the wall temperature.
// The charge: p_g0 (given or solved from the static load, unit.h) at T0, so
// rho0 = rho(p_g0, T0) from the equation of state.
//
// For speed the nitrogen process curve is precomputed once per configuration
// (make_gas_spring) as clamped cubic B-splines of ln p and ln T against ln rho
// on a uniform grid over the density range of the travel plus a margin;
// outside that range the equation of state is evaluated directly.
#pragma once

#include <memory>
#include <string_view>

#include "isusim/config/params.h"

namespace isusim {

/// The state of the gas at one instant.
struct GasPoint {
  double density_kg_m3 = 0;  ///< rho
  double temperature_K = 0;  ///< T (polytropic: T0 (rho/rho0)^(n-1), the ideal-gas polytrope)
  double pressure_Pa = 0;    ///< p, absolute
};

/// The precomputed process curve (nitrogen); opaque, immutable.
struct ProcessCurve;

/// Grid of the precomputed process curve, for reports and tests.
struct ProcessCurveInfo {
  double density_min_kg_m3 = 0;  ///< lower end of the spline (travel minus margin)
  double density_max_kg_m3 = 0;  ///< upper end
  int nodes = 0;                 ///< grid points, uniform in ln rho
  double temperature_K = 0;      ///< reference temperature: T0 (adiabatic, isothermal) or T_wall (heat transfer)
};

/// Gas-spring constants: the parameters, the charge and the process curve.
/// Immutable once built; copies share the curve.
struct GasSpringModel {
  GasParams gas;
  double charge_pressure_Pa = 0;    ///< p_g0, absolute, at SP
  double charge_density_kg_m3 = 0;  ///< rho0: nitrogen rho(p_g0, T0); polytropic p_g0 / (R T0) (ideal gas)
  std::shared_ptr<const ProcessCurve> curve;  ///< nitrogen only; null for the polytropic model
};

/// Builds the gas spring for PA-piston displacements in [d_p_min, d_p_max]
/// (the travel; the curve gets a margin beyond it). Parameters must be
/// validated. @throws InputError naming the keys if the charge or the process
/// over the travel leaves the valid region of the equation of state.
GasSpringModel make_gas_spring(const GasParams& gas, double charge_pressure_Pa, double accumulator_displacement_min_m,
                               double accumulator_displacement_max_m);

/// Checks, without building the curve, that the charge state and the process
/// end states at d_p_min and d_p_max lie in the valid region of the equation
/// of state (nitrogen; nothing to check for the polytropic model).
/// `charge_source` names where p_g0 comes from ("gas.charge_pressure" or
/// "gas.static_load"). @throws InputError naming the keys, values and ranges.
void check_gas_charge(const GasParams& gas, double charge_pressure_Pa, std::string_view charge_source,
                      double accumulator_displacement_min_m, double accumulator_displacement_max_m);

/// Polytropic gas pressure p_g0 (l_g / (l_g - d_p))^n (Eq. 6), in Pa.
/// @throws InputError if d_p >= l_g (the gas column would be exhausted).
double polytropic_pressure_Pa(const GasParams& gas, double charge_pressure_Pa, double accumulator_displacement_m);

/// Gas density rho0 l_g / (l_g - d_p), kg/m^3. @throws InputError if d_p >= l_g.
double gas_density_kg_m3(const GasSpringModel& m, double accumulator_displacement_m);

/// The gas on its process curve at d_p (heat transfer: the quasi-static
/// isotherm at the wall temperature). Uses the precomputed curve inside its
/// range and the equation of state outside. @throws InputError if d_p >= l_g
/// or the state leaves the valid region.
GasPoint gas_state(const GasSpringModel& m, double accumulator_displacement_m);

/// The same from the equation of state directly, never the spline (reference for tests).
GasPoint gas_state_direct(const GasSpringModel& m, double accumulator_displacement_m);

/// The gas at d_p and a given temperature T (the heat-transfer process):
/// nitrogen p(rho, T) by the equation of state; polytropic: the ideal gas rho R T.
GasPoint gas_state_at_temperature(const GasSpringModel& m, double accumulator_displacement_m, double temperature_K);

/// Gas pressure of the configured model on its process curve at d_p, in Pa.
double gas_pressure_Pa(const GasSpringModel& m, double accumulator_displacement_m);

/// dT/dt of the heat-transfer process (Otis and Pourmovahed, nitrogen.h
/// heat_transfer_dTdt_K_s) at d_p, PA-piston velocity v_p and gas temperature T,
/// with drho/dt = rho0 l_g v_p / (l_g - d_p)^2, K/s.
double gas_temperature_rate_K_s(const GasSpringModel& m, double accumulator_displacement_m,
                                double accumulator_velocity_m_s, double temperature_K);

/// True if the gas temperature is state carried along the cycle (nitrogen heat transfer).
bool has_thermal_state(const GasParams& gas);

// ---- For the time-domain unit (docs/model.md §11) ----

/// The gas on its process curve at d_p (as gas_state) with the slope of its
/// pressure along the curve, dp/dd_p in Pa/m (the spline's derivative inside
/// its range, the equation of state's slope outside; polytropic: n p / (l_g - d_p)).
struct GasPointSlope {
  GasPoint point;
  double pressure_slope_Pa_m = 0;
};
GasPointSlope gas_state_with_slope(const GasSpringModel& m, double accumulator_displacement_m);

/// The gas at d_p and temperature T (nitrogen, heat transfer) from one
/// evaluation of the equation of state: the pressure, its slopes, c_v and the
/// two terms of the energy balance of nitrogen.h (heat_transfer_dTdt_K_s),
/// dT/dt = (T_wall - T)/tau + T (dp/dT)_rho / (rho^2 c_v) (drho/dd_p) v_p.
struct ThermalGasState {
  GasPoint point;
  double pressure_slope_Pa_m = 0;   ///< (dp/dd_p) at constant T
  double dp_dT_Pa_K = 0;            ///< (dp/dT) at constant density
  double cv_J_kgK = 0;
  double exchange_rate_K_s = 0;     ///< (T_wall - T) / tau
  double isentropic_slope_K_m = 0;  ///< T (dp/dT)_rho / (rho^2 c_v) (drho/dd_p): dT/dd_p of the compression
};
ThermalGasState thermal_gas_state(const GasSpringModel& m, double accumulator_displacement_m, double temperature_K);

/// The energy stored in the gas on its process curve at d_p relative to the
/// charge at SP, for a gas volume V0 at SP (J): the compression work along the
/// curve. Polytropic: p_g0 V0 ((l_g/(l_g - d_p))^(n-1) - 1) / (n - 1) (p_g0 V0
/// ln(l_g/(l_g - d_p)) for n = 1); nitrogen adiabatic: m (u - u0); nitrogen
/// isothermal: m (a - a0), a = u - T s the Helmholtz energy; heat transfer:
/// as isothermal at the wall temperature (its quasi-static curve).
double gas_stored_energy_J(const GasSpringModel& m, double gas_volume_sp_m3, double accumulator_displacement_m);

/// The internal energy m (u(rho, T) - u(rho0, T0)) of the gas mass (volume V0
/// at SP) at d_p and temperature T relative to the charge, J (nitrogen).
double gas_internal_energy_J(const GasSpringModel& m, double gas_volume_sp_m3, double accumulator_displacement_m,
                             double temperature_K);

/// The grid of the precomputed curve (nodes = 0 for the polytropic model).
ProcessCurveInfo process_curve_info(const GasSpringModel& m);

std::string_view gas_model_name(GasModel model);
std::string_view gas_process_name(GasProcess process);

}  // namespace isusim
