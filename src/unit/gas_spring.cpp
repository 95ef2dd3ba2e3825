#include "isusim/unit/gas_spring.h"

#include <algorithm>
#include <boost/math/interpolators/cardinal_cubic_b_spline.hpp>
#include <cmath>
#include <fmt/format.h>
#include <vector>

#include "isusim/core/error.h"
#include "isusim/unit/nitrogen.h"

namespace isusim {

// ln p(ln rho) and, for the isentrope, ln T(ln rho) on a uniform grid in ln rho.
// Along an isentrope ln p is nearly linear in ln rho (slope kappa, 1.4 to about 2
// here) and ln T too (slope the Grueneisen parameter), so the interpolant's
// fourth derivative is small and a grid step of 0.01 keeps the error far below
// 1e-8 (tests/unit/test_gas_spring.cpp measures it). The end slopes are the exact
// ones from the equation of state (a clamped spline).
struct ProcessCurve {
  double x_min = 0;  ///< ln rho at the first node
  double x_max = 0;  ///< ln rho at the last node
  int nodes = 0;
  bool isothermal = false;
  double temperature_K = 0;  ///< the isotherm's temperature, or T0 of the isentrope
  boost::math::interpolators::cardinal_cubic_b_spline<double> ln_p;
  boost::math::interpolators::cardinal_cubic_b_spline<double> ln_T;  ///< isentrope only
};

namespace {

constexpr double kGridStep = 0.01;          // in ln rho
constexpr double kMarginFraction = 0.05;    // of the ln rho width of the travel, each side
constexpr double kMarginMin = 0.01;         // in ln rho, each side
constexpr int kMinNodes = 16;

[[noreturn]] void exhausted(const GasParams& gas, double d_p) {
  throw InputError(fmt::format(
      "accumulator piston displacement {:.6g} mm reaches the gas column length gas.column_length = {:.6g} mm: "
      "the gas would be exhausted",
      d_p * 1e3, gas.column_length_m * 1e3));
}

double compression_ratio(const GasParams& gas, double d_p) {
  const double remaining = gas.column_length_m - d_p;
  if (!(remaining > 0.0)) exhausted(gas, d_p);
  return gas.column_length_m / remaining;
}

bool isentropic(const GasParams& g) { return g.process == GasProcess::adiabatic; }

// Temperature of the process curve's isotherm, or T0 of its isentrope.
double curve_temperature_K(const GasParams& g) {
  return g.process == GasProcess::heat_transfer ? g.wall_temperature_K : g.charge_temperature_K;
}

// The nitrogen process curve at density rho from the equation of state.
GasPoint nitrogen_direct(const GasParams& g, double rho0, double rho) {
  const nitrogen::GasState s = isentropic(g) ? nitrogen::isentropic_state(rho0, g.charge_temperature_K, rho)
                                             : nitrogen::isothermal_state(rho0, curve_temperature_K(g), rho);
  return GasPoint{s.rho_kg_m3, s.T_K, s.p_Pa};
}

// d ln p / d ln rho and d ln T / d ln rho along the curve at a state on it.
std::pair<double, double> log_slopes(const GasParams& g, const GasPoint& s) {
  const nitrogen::Properties q = nitrogen::properties(s.density_kg_m3, s.temperature_K);
  if (isentropic(g)) return {q.kappa, q.dp_dT_rho_Pa_K / (q.rho_kg_m3 * q.cv_J_kgK)};
  return {q.rho_kg_m3 / q.p_Pa * q.dp_drho_T_m2_s2, 0.0};
}

std::string charge_text(const GasParams& g, double p0) {
  return fmt::format("charge p_g0 = {:.6g} MPa at gas.charge_temperature = {:.6g} K", p0 * 1e-6,
                     g.charge_temperature_K);
}

double nitrogen_charge_density(const GasParams& g, double p0, std::string_view source) {
  try {
    return nitrogen::density_from_pT_kg_m3(p0, g.charge_temperature_K);
  } catch (const InputError& e) {
    throw InputError(fmt::format("{} ({}): not a gas state of the nitrogen equation of state: {}", source,
                                 charge_text(g, p0), e.what()));
  }
}

// The process end state at d_p, with the keys named if it leaves the valid region.
void check_end_state(const GasParams& g, double p0, double rho0, double d_p) {
  const double rho = rho0 * compression_ratio(g, d_p);
  try {
    nitrogen_direct(g, rho0, rho);
    if (g.process == GasProcess::heat_transfer) nitrogen::isentropic_state(rho0, g.wall_temperature_K, rho);
  } catch (const InputError& e) {
    throw InputError(fmt::format(
        "gas.model = \"nitrogen\", gas.process = \"{}\" ({}, gas.wall_temperature = {:.6g} K): at the accumulator "
        "displacement {:.6g} mm of the travel (motion.full_jounce, motion.full_rebound, gas.column_length = {:.6g} "
        "mm) the gas density is {:.6g} kg/m^3 and the gas leaves the valid region of the equation of state: {}",
        gas_process_name(g.process), charge_text(g, p0), g.wall_temperature_K, d_p * 1e3, g.column_length_m * 1e3,
        rho, e.what()));
  }
}

bool valid_at(const GasParams& g, double rho0, double rho) {
  try {
    nitrogen_direct(g, rho0, rho);
    return true;
  } catch (const InputError&) {
    return false;
  }
}

// Widest end within `margin` of x (ln rho) at which the curve is valid; x itself is valid.
double extend(const GasParams& g, double rho0, double x, double margin) {
  for (int i = 0; i < 4; ++i, margin *= 0.5) {
    if (valid_at(g, rho0, std::exp(x + margin))) return x + margin;
  }
  return x;
}

std::shared_ptr<const ProcessCurve> build_curve(const GasParams& g, double rho0, double rho_lo, double rho_hi) {
  auto c = std::make_shared<ProcessCurve>();
  c->isothermal = !isentropic(g);
  c->temperature_K = curve_temperature_K(g);
  const double x_lo = std::log(rho_lo);
  const double x_hi = std::log(rho_hi);
  const double margin = kMarginFraction * (x_hi - x_lo) + kMarginMin;
  c->x_min = extend(g, rho0, x_lo, -margin);
  c->x_max = extend(g, rho0, x_hi, margin);
  c->nodes = std::max(kMinNodes, static_cast<int>(std::ceil((c->x_max - c->x_min) / kGridStep)) + 1);
  const double h = (c->x_max - c->x_min) / (c->nodes - 1);
  std::vector<double> ln_p(static_cast<std::size_t>(c->nodes));
  std::vector<double> ln_T(ln_p.size());
  GasPoint first;
  GasPoint last;
  for (int i = 0; i < c->nodes; ++i) {
    const double x = i + 1 == c->nodes ? c->x_max : c->x_min + h * i;
    const GasPoint s = nitrogen_direct(g, rho0, std::exp(x));
    ln_p[static_cast<std::size_t>(i)] = std::log(s.pressure_Pa);
    ln_T[static_cast<std::size_t>(i)] = std::log(s.temperature_K);
    if (i == 0) first = s;
    last = s;
  }
  const auto [dp_lo, dT_lo] = log_slopes(g, first);
  const auto [dp_hi, dT_hi] = log_slopes(g, last);
  using Spline = boost::math::interpolators::cardinal_cubic_b_spline<double>;
  c->ln_p = Spline(ln_p.begin(), ln_p.end(), c->x_min, h, dp_lo, dp_hi);
  if (!c->isothermal) c->ln_T = Spline(ln_T.begin(), ln_T.end(), c->x_min, h, dT_lo, dT_hi);
  return c;
}

}  // namespace

std::string_view gas_model_name(GasModel model) {
  return model == GasModel::nitrogen ? "nitrogen" : "polytropic";
}

std::string_view gas_process_name(GasProcess process) {
  switch (process) {
    case GasProcess::adiabatic: return "adiabatic";
    case GasProcess::isothermal: return "isothermal";
    case GasProcess::heat_transfer: return "heat_transfer";
  }
  return "adiabatic";
}

bool has_thermal_state(const GasParams& gas) {
  return gas.model == GasModel::nitrogen && gas.process == GasProcess::heat_transfer;
}

void check_gas_charge(const GasParams& g, double p0, std::string_view source, double d_min, double d_max) {
  if (g.model != GasModel::nitrogen) return;
  const double rho0 = nitrogen_charge_density(g, p0, source);
  check_end_state(g, p0, rho0, d_min);
  check_end_state(g, p0, rho0, d_max);
}

GasSpringModel make_gas_spring(const GasParams& gas, double p0, double d_min, double d_max) {
  GasSpringModel m;
  m.gas = gas;
  m.charge_pressure_Pa = p0;
  if (gas.model == GasModel::polytropic) {
    m.charge_density_kg_m3 = p0 / (nitrogen::kGasConstant_J_kgK * gas.charge_temperature_K);
    return m;
  }
  m.charge_density_kg_m3 = nitrogen_charge_density(gas, p0, "gas.charge_pressure (or gas.static_load)");
  check_end_state(gas, p0, m.charge_density_kg_m3, d_min);
  check_end_state(gas, p0, m.charge_density_kg_m3, d_max);
  m.curve = build_curve(gas, m.charge_density_kg_m3, m.charge_density_kg_m3 * compression_ratio(gas, d_min),
                        m.charge_density_kg_m3 * compression_ratio(gas, d_max));
  return m;
}

double polytropic_pressure_Pa(const GasParams& gas, double p0, double d_p) {
  return p0 * std::pow(compression_ratio(gas, d_p), gas.polytropic_exponent);  // Eq. 6
}

double gas_density_kg_m3(const GasSpringModel& m, double d_p) {
  return m.charge_density_kg_m3 * compression_ratio(m.gas, d_p);
}

GasPoint gas_state_direct(const GasSpringModel& m, double d_p) {
  const double r = compression_ratio(m.gas, d_p);
  const double rho = m.charge_density_kg_m3 * r;
  if (m.gas.model == GasModel::polytropic) {
    // Eq. 6, p = p0 r^n, and T = T0 r^(n-1): one log and one exp for both.
    const double e = std::exp((m.gas.polytropic_exponent - 1.0) * std::log(r));
    return GasPoint{rho, m.gas.charge_temperature_K * e, m.charge_pressure_Pa * r * e};
  }
  try {
    return nitrogen_direct(m.gas, m.charge_density_kg_m3, rho);
  } catch (const InputError& e) {
    throw InputError(fmt::format("gas at the accumulator displacement {:.6g} mm (density {:.6g} kg/m^3): {}",
                                 d_p * 1e3, rho, e.what()));
  }
}

GasPoint gas_state(const GasSpringModel& m, double d_p) {
  if (!m.curve) return gas_state_direct(m, d_p);
  const ProcessCurve& c = *m.curve;
  const double rho = gas_density_kg_m3(m, d_p);
  const double x = std::log(rho);
  if (!(x >= c.x_min && x <= c.x_max)) return gas_state_direct(m, d_p);
  return GasPoint{rho, c.isothermal ? c.temperature_K : std::exp(c.ln_T(x)), std::exp(c.ln_p(x))};
}

GasPoint gas_state_at_temperature(const GasSpringModel& m, double d_p, double T) {
  const double rho = gas_density_kg_m3(m, d_p);
  if (m.gas.model == GasModel::polytropic) return GasPoint{rho, T, rho * nitrogen::kGasConstant_J_kgK * T};
  try {
    return GasPoint{rho, T, nitrogen::pressure_Pa(rho, T)};
  } catch (const InputError& e) {
    throw InputError(fmt::format("gas at the accumulator displacement {:.6g} mm (density {:.6g} kg/m^3, "
                                 "temperature {:.6g} K): {}",
                                 d_p * 1e3, rho, T, e.what()));
  }
}

double gas_pressure_Pa(const GasSpringModel& m, double d_p) {
  if (m.gas.model == GasModel::polytropic) return polytropic_pressure_Pa(m.gas, m.charge_pressure_Pa, d_p);
  return gas_state(m, d_p).pressure_Pa;
}

double gas_temperature_rate_K_s(const GasSpringModel& m, double d_p, double v_p, double T) {
  const double r = compression_ratio(m.gas, d_p);
  const double rho = m.charge_density_kg_m3 * r;
  // rho = rho0 l_g / (l_g - d_p)  =>  drho/dt = rho0 l_g v_p / (l_g - d_p)^2 = rho r v_p / l_g.
  const double drho_dt = rho * r * v_p / m.gas.column_length_m;
  try {
    return nitrogen::heat_transfer_dTdt_K_s(rho, T, drho_dt, m.gas.wall_temperature_K,
                                            m.gas.thermal_time_constant_s);
  } catch (const InputError& e) {
    throw InputError(fmt::format("gas.process = \"heat_transfer\": gas at the accumulator displacement {:.6g} mm "
                                 "(density {:.6g} kg/m^3, temperature {:.6g} K): {}",
                                 d_p * 1e3, rho, T, e.what()));
  }
}

GasPointSlope gas_state_with_slope(const GasSpringModel& m, double d_p) {
  const double remaining = m.gas.column_length_m - d_p;
  if (!m.curve) {
    const GasPoint g = gas_state_direct(m, d_p);
    // p = p0 (l_g / (l_g - d_p))^n: dp/dd_p = n p / (l_g - d_p).
    return {g, m.gas.polytropic_exponent * g.pressure_Pa / remaining};
  }
  // d ln rho / dd_p = 1 / (l_g - d_p).
  const ProcessCurve& c = *m.curve;
  const double rho = gas_density_kg_m3(m, d_p);
  const double x = std::log(rho);
  if (x >= c.x_min && x <= c.x_max) {
    const double p = std::exp(c.ln_p(x));
    const GasPoint g{rho, c.isothermal ? c.temperature_K : std::exp(c.ln_T(x)), p};
    return {g, p * c.ln_p.prime(x) / remaining};
  }
  const GasPoint g = gas_state_direct(m, d_p);
  return {g, g.pressure_Pa * log_slopes(m.gas, g).first / remaining};
}

ThermalGasState thermal_gas_state(const GasSpringModel& m, double d_p, double T) {
  const double r = compression_ratio(m.gas, d_p);
  const double rho = m.charge_density_kg_m3 * r;
  nitrogen::Properties q{};
  try {
    q = nitrogen::properties(rho, T);
  } catch (const InputError& e) {
    throw InputError(fmt::format("gas.process = \"heat_transfer\": gas at the accumulator displacement {:.6g} mm "
                                 "(density {:.6g} kg/m^3, temperature {:.6g} K): {}",
                                 d_p * 1e3, rho, T, e.what()));
  }
  ThermalGasState out;
  out.point = GasPoint{rho, T, q.p_Pa};
  // d rho / dd_p = rho r / l_g (rho = rho0 l_g / (l_g - d_p)).
  const double drho_dd_p = rho * r / m.gas.column_length_m;
  out.pressure_slope_Pa_m = q.dp_drho_T_m2_s2 * drho_dd_p;
  out.dp_dT_Pa_K = q.dp_dT_rho_Pa_K;
  out.cv_J_kgK = q.cv_J_kgK;
  // The two terms of the energy balance of nitrogen.h (heat_transfer_dTdt_K_s).
  const double tau = m.gas.thermal_time_constant_s;
  out.exchange_rate_K_s = std::isinf(tau) ? 0.0 : (m.gas.wall_temperature_K - T) / tau;
  out.isentropic_slope_K_m = T * q.dp_dT_rho_Pa_K / (rho * rho * q.cv_J_kgK) * drho_dd_p;
  return out;
}

double gas_stored_energy_J(const GasSpringModel& m, double V0, double d_p) {
  const double r = compression_ratio(m.gas, d_p);
  if (m.gas.model == GasModel::polytropic) {
    const double e = m.gas.polytropic_exponent - 1.0;
    const double ln_r = std::log(r);
    // (r^e - 1) / e without cancellation, -> ln r as e -> 0.
    const double shape = e == 0.0 ? ln_r : std::expm1(e * ln_r) / e;
    return m.charge_pressure_Pa * V0 * shape;
  }
  const double mass = m.charge_density_kg_m3 * V0;
  const double rho0 = m.charge_density_kg_m3;
  const double rho = rho0 * r;
  if (m.gas.process == GasProcess::adiabatic) {
    const GasPoint g = gas_state(m, d_p);
    return mass * (nitrogen::internal_energy_J_kg(rho, g.temperature_K) -
                   nitrogen::internal_energy_J_kg(rho0, m.gas.charge_temperature_K));
  }
  // Isotherm at T: the work is the change of the Helmholtz energy a = u - T s.
  const double T = curve_temperature_K(m.gas);
  const auto helmholtz = [&](double density) {
    return nitrogen::internal_energy_J_kg(density, T) - T * nitrogen::entropy_J_kgK(density, T);
  };
  return mass * (helmholtz(rho) - helmholtz(rho0));
}

double gas_internal_energy_J(const GasSpringModel& m, double V0, double d_p, double T) {
  const double rho = gas_density_kg_m3(m, d_p);
  return m.charge_density_kg_m3 * V0 *
         (nitrogen::internal_energy_J_kg(rho, T) -
          nitrogen::internal_energy_J_kg(m.charge_density_kg_m3, m.gas.charge_temperature_K));
}

ProcessCurveInfo process_curve_info(const GasSpringModel& m) {
  if (!m.curve) return {};
  const ProcessCurve& c = *m.curve;
  return ProcessCurveInfo{std::exp(c.x_min), std::exp(c.x_max), c.nodes, c.temperature_K};
}

}  // namespace isusim
