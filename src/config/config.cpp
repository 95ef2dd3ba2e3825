#include "isusim/config/config.h"

#include <algorithm>
#include <array>
#include <filesystem>
#include <fstream>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <set>
#include <sstream>
#include <toml++/toml.h>

#include "isusim/core/conventions.h"
#include "isusim/core/error.h"
#include "isusim/core/number.h"
#include "isusim/unit/linkage.h"
#include "isusim/motion/motion.h"
#include "isusim/motion/wheel_input.h"
#include "isusim/unit/unit.h"

namespace isusim::config {
namespace {

using units::Dimension;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kDeg = kPi / 180.0;

// clang-format off
constexpr std::array kKeys{
  // spring: paper Table 1, t and h as read in docs/model.md §5
  KeySpec{"spring.outer_diameter", Dimension::length, "63 mm", 5e-3, 0.3, true, true, "", "", "", Source::paper, "outer diameter d_o of one disc spring",
          "disc springs of DIN EN 16983 span 8 to 250 mm"},
  KeySpec{"spring.inner_diameter", Dimension::length, "31 mm", 2e-3, 0.2, true, true, "", "", "", Source::paper, "inner diameter d_i, below d_o",
          "DIN EN 16983 inner diameters span 4.2 to 127 mm"},
  KeySpec{"spring.thickness", Dimension::length, "1.8 mm", 1e-4, 0.02, true, true, "", "", "", Source::specification, "material thickness t (Table 1 printed t and h swapped; docs/model.md §5)",
          "DIN EN 16983 thicknesses span 0.2 to 14 mm"},
  KeySpec{"spring.cone_height", Dimension::length, "2.35 mm", 5e-5, 0.02, true, true, "", "", "", Source::specification, "free cone height h (h0), h/t <= sqrt(2)",
          "free cone heights of standard springs span 0.15 to 6 mm"},
  KeySpec{"spring.youngs_modulus", Dimension::pressure, "204 GPa", 5e10, 4e11, true, true, "", "", "", Source::paper, "Young's modulus E",
          "spring materials: 70 GPa (aluminium alloys) to 210 GPa (steels); 400 GPa bounds hard metals"},
  KeySpec{"spring.poisson_ratio", Dimension::dimensionless, "0.3", 0, 0.5, true, false, "", "", "", Source::paper, "Poisson's ratio nu",
          "the bounds of an isotropic elastic solid"},
  KeySpec{"spring.parallel", Dimension::count, "3", 1, 50, true, true, "", "", "", Source::paper, "springs nested in parallel in each group, n_p",
          "a whole number; no valve nests more than a few"},
  KeySpec{"spring.series", Dimension::count, "2", 1, 100, true, true, "", "", "", Source::paper, "groups stacked in series, n_s",
          "a whole number"},
  KeySpec{"spring.friction", Dimension::dimensionless, "0.0012", 0, 0.5, true, true, "", "", "", Source::paper, "friction coefficient mu between nested springs",
          "0 (frictionless) up to dry steel on steel"},
  KeySpec{"spring.pre_deflection", Dimension::length, "2.35 mm", 1e-5, 0.05, true, true, "", "", "", Source::paper, "stack pre-deflection s_pre set by the nut (> 0: the valve must close)",
          "a fraction of a cone height to tens of them; 1000 x or 1/1000 of a millimetre value falls outside"},
  KeySpec{"spring.max_opening", Dimension::length, "", 1e-5, 0.05, true, true, "", "", "series * cone_height - pre_deflection (the stack pressed flat)", Source::specification, "opening s_max at which the valve chokes",
          "as the pre-deflection"},
  // damper: paper Table 1 and Section 4.1
  KeySpec{"damper.orifice_diameter", Dimension::length, "4 mm", 5e-4, 0.05, true, true, "", "", "", Source::paper, "orifice diameter d1 of path I",
          "drilled damper orifices of 0.5 to 50 mm"},
  KeySpec{"damper.exit_diameter", Dimension::length, "28 mm", 2e-3, 0.2, true, true, "", "", "", Source::paper, "exit diameter d2",
          "damper passages of 2 to 200 mm"},
  KeySpec{"damper.hole_diameter", Dimension::length, "17 mm", 1e-3, 0.2, true, true, "", "", "", Source::paper, "opening-hole diameter d4 of path II",
          "damper passages of 1 to 200 mm"},
  KeySpec{"damper.C1", Dimension::dimensionless, "0.63", 0.01, 1.5, true, true, "", "", "", Source::paper, "orifice flow coefficient (fitted in the paper)",
          "discharge coefficients are 0.6 to 0.8 for sharp orifices; a fitted one may absorb an area error"},
  KeySpec{"damper.C2", Dimension::dimensionless, "1.0", 0.01, 1.5, true, true, "", "", "", Source::paper, "exit flow coefficient",
          "as C1"},
  KeySpec{"damper.C3", Dimension::dimensionless, "0.35", 0.01, 1.5, true, true, "", "", "", Source::paper, "spring-gap flow coefficient (fitted in the paper)",
          "as C1"},
  KeySpec{"damper.C4", Dimension::dimensionless, "1.0", 0.01, 1.5, true, true, "", "", "", Source::paper, "opening-hole flow coefficient",
          "as C1"},
  KeySpec{"damper.oil_density", Dimension::density, "947 kg/m^3", 500, 2000, true, true, "", "", "", Source::paper, "oil density rho",
          "hydraulic fluids: mineral oils 850 to 950, water-glycol 1070, phosphate esters 1150 kg/m^3"},
  KeySpec{"damper.eta_model", Dimension::choice, "exact", 0, 0, true, true, "exact|quadratic", "", "", Source::specification, "flow ratio eta: exact Eq. 22, or the paper's quadratic fit (reproduction only)"},
  // hydraulics: the oil in the unit
  KeySpec{"hydraulics.vapour_pressure", Dimension::pressure, "2 kPa", 10, 1e5, true, true, "", "", "", Source::assumed, "absolute pressure below which the oil cavitates (vapour and released air); reported, never passed silently",
          "oil vapour pressures are 10 Pa to a few kPa; dissolved air comes out below atmospheric pressure"},
  // hydraulics: the time-domain unit (docs/model.md §11)
  KeySpec{"hydraulics.bulk_modulus", Dimension::pressure, "1.5 GPa", 1e7, 1e12, true, true, "", "", "", Source::assumed, "effective bulk modulus beta of the main-chamber oil, with entrained air and the compliance of the cylinder (time-domain model)",
          "oil with air and hose or cylinder compliance measures 0.2 to 2 GPa (pure mineral oil 1.5 to 2 GPa); up to 1000 GPa so that the incompressible limit (the quasi-static cycle) can be approached; a bare 1.5 meant in GPa falls outside"},
  KeySpec{"hydraulics.main_volume", Dimension::volume, "1.0 L", 1e-5, 0.1, true, true, "", "", "", Source::assumed, "oil volume V_m0 between the main piston and the damper at SP; V_m = V_m0 - A_m d_m must stay positive over the travel (time-domain model)",
          "in-arm units hold 0.1 to 10 L of oil; a bare 1 meant in litres is 1 m^3 and falls outside"},
  KeySpec{"hydraulics.transition_pressure", Dimension::pressure, "10 kPa", 1e-2, 1e10, true, true, "", "", "", Source::numerical, "pressure difference dp_t at which the damper's orifice law turns from turbulent (Q ~ sqrt(dp)) to laminar (Q ~ dp) near zero flow (time-domain model)",
          "a regularisation, not a material property: 0.01 Pa (turbulent down to zero flow) to 10 GPa (laminar far above any drop), so no unit slip is caught"},
  // linkage: assumed (docs/model.md §9)
  KeySpec{"linkage.arm_length", Dimension::length, "0.40 m", 0.05, 2, true, true, "", "", "", Source::assumed, "arm length L1, rotation centre to wheel centre",
          "road arms of tracked vehicles are 0.3 to 0.6 m"},
  KeySpec{"linkage.arm_angle", Dimension::angle, "25 deg", -80 * kDeg, 80 * kDeg, true, true, "", "", "", Source::assumed, "arm angle alpha below the horizontal at SP",
          "the arm may not point vertically; a bare number is radians"},
  KeySpec{"linkage.crank_angle", Dimension::angle, "90 deg", -180 * kDeg, 180 * kDeg, true, true, "", "", "", Source::assumed, "crank angle beta at SP",
          "any orientation; a bare number is radians"},
  KeySpec{"linkage.crank_length", Dimension::length, "0.126 m", 0.01, 1, true, true, "", "", "", Source::assumed, "crank length L2",
          "cranks of in-arm units are 0.05 to 0.4 m"},
  KeySpec{"linkage.rod_length", Dimension::length, "0.30 m", 0.01, 2, true, true, "", "", "", Source::assumed, "connecting-rod length L3",
          "as the crank"},
  KeySpec{"linkage.pin_offset", Dimension::length, "", -1, 1, true, true, "", "", "crank_length * sin(arm_angle + crank_angle) (rod horizontal at SP)", Source::assumed, "offset H of the piston-pin line",
          "within a metre of the arm axis; 0 is a valid offset, so a value 1/1000 of another is not caught"},
  KeySpec{"linkage.piston_friction", Dimension::dimensionless, "0.05", 0, 1, true, false, "", "", "", Source::assumed, "wall friction coefficient of the main piston",
          "0 (frictionless) to below 1"},
  // cylinders: assumed
  KeySpec{"cylinders.main_diameter", Dimension::length, "90.3 mm", 0.01, 0.5, true, true, "", "", "", Source::assumed, "main piston diameter D_m",
          "hydropneumatic unit bores of 10 to 500 mm"},
  KeySpec{"cylinders.accumulator_diameter", Dimension::length, "90.3 mm", 0.01, 0.5, true, true, "", "", "", Source::assumed, "accumulator (PA) piston diameter D_p",
          "as the main bore"},
  // gas: assumed
  KeySpec{"gas.column_length", Dimension::length, "0.200 m", 0.01, 2, true, true, "", "", "", Source::assumed, "gas column length l_g at SP",
          "accumulator gas columns of 10 mm to 2 m"},
  KeySpec{"gas.polytropic_exponent", Dimension::dimensionless, "1.4", 1, 2, true, true, "", "", "", Source::paper, "polytropic exponent n (1.4 adiabatic, 1.0 isothermal)",
          "isothermal (1) to beyond a monatomic adiabat (1.67)", "gas.model=polytropic"},
  KeySpec{"gas.static_load", Dimension::force, "29.4 kN", 1e3, 1e6, true, true, "", "gas.charge_pressure", "", Source::assumed, "static wheel load at SP; the charge pressure is solved from it",
          "wheel loads of tracked vehicles are 10 to 100 kN; a bare 29.4 (meant in kN) is 29.4 N and falls outside"},
  KeySpec{"gas.charge_pressure", Dimension::pressure, "", 1e5, 1e8, true, true, "", "gas.static_load", "", Source::assumed, "gas pressure p_g0 at the charge position, absolute",
          "accumulator charges are 1 to 30 MPa; a bare 145 (meant in bar) is 145 Pa and falls outside"},
  KeySpec{"gas.charge_position", Dimension::choice, "SP", 0, 0, true, true, "SP|full_rebound", "", "", Source::assumed, "where gas.charge_pressure holds: at SP, or at full rebound with the wheel hanging (as units are charged in service; the gas then reaches SP isothermally)",
          "", "gas.charge_pressure"},
  // gas: real nitrogen (docs/nitrogen.md); the polytropic ideal gas stays the default (the paper)
  KeySpec{"gas.model", Dimension::choice, "polytropic", 0, 0, true, true, "polytropic|nitrogen", "", "", Source::paper, "gas model: polytropic ideal gas (Eq. 6, the paper) or real nitrogen (Span et al. 2000 equation of state)"},
  KeySpec{"gas.process", Dimension::choice, "adiabatic", 0, 0, true, true, "adiabatic|isothermal|heat_transfer", "", "", Source::specification, "thermal process of the nitrogen charge",
          "", "gas.model=nitrogen"},
  KeySpec{"gas.charge_temperature", Dimension::temperature, "293.15 K", 100, 1000, true, true, "", "", "", Source::assumed, "gas temperature T0 at the charge position when charged; with p_g0 it fixes the gas mass (nitrogen) and the temperature of the ideal gas's polytrope",
          "the nitrogen equation of state's range; a bare 20 (meant in degC) is 20 K and falls outside"},
  KeySpec{"gas.wall_temperature", Dimension::temperature, "", 100, 1000, true, true, "", "", "charge_temperature", Source::assumed, "accumulator wall temperature",
          "as the charge temperature", "gas.model=nitrogen&gas.process=heat_transfer"},
  KeySpec{"gas.thermal_time_constant", Dimension::time, "1 s", 0, 1e6, false, true, "", "", "", Source::assumed, "thermal time constant tau = m c_v / (h A) of the gas (Otis and Pourmovahed)",
          "accumulators measure 1 to 100 s; tau -> 0 (isothermal) and tau -> infinity (adiabatic) are both meaningful limits, so no slip is caught", "gas.model=nitrogen&gas.process=heat_transfer"},
  // motion: paper Section 4
  KeySpec{"motion.full_jounce", Dimension::length, "362.7 mm", 0.01, 1, true, true, "", "", "", Source::paper, "full-jounce wheel travel W_FJ above SP",
          "wheel travels of tracked vehicles are 0.1 to 0.6 m"},
  KeySpec{"motion.full_rebound", Dimension::length, "120.2 mm", 0, 1, true, true, "", "", "", Source::paper, "full-rebound wheel travel W_FR below SP",
          "as the jounce; 0 (a motion above SP only) is valid, so a value 1/1000 of another is not caught"},
  KeySpec{"motion.kind", Dimension::choice, "paper", 0, 0, true, true, "paper|sine|chirp|file", "", "", Source::specification, "wheel motion of the time-domain commands: the paper's Eq. 9 from full rebound to full jounce, a sine, a linear chirp, or a measured W_D(t) from a file (`isusim cycle` runs the paper's motion only)"},
  KeySpec{"motion.frequency", Dimension::frequency, "0.5 Hz", 0.01, 100, true, true, "", "motion.max_velocity", "", Source::paper, "wheel motion frequency f (a chirp's start frequency)",
          "ride and bench frequencies are 0.1 to 20 Hz", "motion.kind=paper|sine|chirp"},
  KeySpec{"motion.max_velocity", Dimension::velocity, "", 0.01, 20, true, true, "", "motion.frequency", "", Source::paper, "largest wheel vertical velocity (Eq. 10), instead of f",
          "damper test velocities are 0.05 to 5 m/s", "motion.kind=paper"},
  KeySpec{"motion.offset", Dimension::length, "0 mm", -1, 1, true, true, "", "", "", Source::assumed, "mean wheel displacement of a sine or chirp from SP",
          "within a metre of SP; 0 is valid, so a value 1/1000 of another is not caught; offset +- amplitude must lie within the travel", "motion.kind=sine|chirp"},
  KeySpec{"motion.amplitude", Dimension::length, "10 mm", 1e-6, 1, true, true, "", "", "", Source::assumed, "amplitude of a sine or chirp",
          "from a micrometre (small-signal tests) to a metre, so a value 1/1000 of another is not caught; offset +- amplitude must lie within the travel", "motion.kind=sine|chirp"},
  KeySpec{"motion.frequency_end", Dimension::frequency, "10 Hz", 0.01, 100, true, true, "", "", "", Source::assumed, "frequency at the end of a chirp (it starts at motion.frequency)",
          "as motion.frequency", "motion.kind=chirp"},
  KeySpec{"motion.duration", Dimension::time, "10 s", 1e-3, 1e5, true, true, "", "", "", Source::assumed, "length of a chirp",
          "a millisecond to a day; a value 1000 times another is not caught", "motion.kind=chirp"},
  KeySpec{"motion.file", Dimension::text, "", 0, 0, true, true, "", "", "", Source::assumed, "CSV file of a measured wheel motion: a header t_s,W_D_m, then rows of time (s, increasing) and wheel displacement from SP (m); a relative path is taken from the directory of the configuration file that gives it (from the working directory with --set)",
          "", "motion.kind=file"},
  KeySpec{"motion.interpolation", Dimension::choice, "pchip", 0, 0, true, true, "pchip|linear", "", "", Source::specification, "how the samples of a motion file are joined: the shape-preserving cubic spline (its derivative the velocity), or straight lines with the velocity constant between two samples, as a co-simulation master that sets position and velocity at each communication point feeds the FMU (docs/fmu.md)",
          "", "motion.kind=file"},
  // simulation: docs/model.md §7
  KeySpec{"simulation.samples_per_cycle", Dimension::count, "2000", 100, 1e7, true, true, "", "", "", Source::numerical, "samples per period N (of the quasi-static cycle, and of a time-domain run of a periodic motion)",
          "a whole number; below 100 the events are not resolved"},
  KeySpec{"simulation.cycles", Dimension::count, "2", 2, 1000, true, true, "", "", "", Source::numerical, "periods simulated; the last one is reported",
          "a whole number; the valve settles in the first"},
  KeySpec{"simulation.relative_tolerance", Dimension::dimensionless, "1e-6", 1e-12, 1e-2, true, true, "", "", "", Source::numerical, "relative error tolerance of the time-domain integration (CVODE, per step)",
          "from near round-off to 1 %"},
  KeySpec{"simulation.absolute_tolerance", Dimension::dimensionless, "", 1e-14, 1e-2, true, true, "", "", "relative_tolerance", Source::numerical, "absolute error tolerance of the time-domain integration, as a fraction of each state's scale (docs/model.md §11)",
          "as the relative tolerance"},
  KeySpec{"simulation.output_rate", Dimension::frequency, "1000 Hz", 10, 1e5, true, true, "", "", "", Source::numerical, "samples per second of a time-domain run of a chirp or a file (a sine or the paper's motion writes simulation.samples_per_cycle per period)",
          "10 to 100000 samples per second; a bare 1 meant in kHz falls outside", "motion.kind=chirp|file"},
  // vehicle: the tracked vehicle on its units (docs/model.md §14)
  KeySpec{"vehicle.sprung_mass", Dimension::mass, "", 100, 2e5, true, true, "", "", "the units' count times the unit's static load at SP over g (the units carry the hull at SP)", Source::assumed, "hull mass M (everything the units carry)",
          "a light trailer (100 kg) to the heaviest tanks (200 t); a value in t given as a bare number (kg) falls outside"},
  KeySpec{"vehicle.pitch_inertia", Dimension::inertia, "", 10, 1e7, true, true, "", "", "98183 kg m^2 x sprung_mass / 25 t (the Marder's hull scaled by the mass)", Source::assumed, "pitch moment of inertia I of the hull about its centre of gravity",
          "10 kg m^2 (a small trailer) to 1e7 kg m^2 (a 200 t vehicle 10 m long)"},
  KeySpec{"vehicle.stations", Dimension::length_list, "1.95 m, 1.17 m, 0.39 m, -0.39 m, -1.17 m, -1.95 m", -20, 20, true, true, "", "", "", Source::assumed, "longitudinal positions of the road-wheel pivots from the CG, positive forward (a TOML array of lengths, or a comma-separated string); the Marder's station pitch of 0.78 m",
          "each within 20 m of the CG, at least one station, no two equal"},
  KeySpec{"vehicle.sides", Dimension::count, "2", 1, 4, true, true, "", "", "", Source::assumed, "identical units per station that see the same profile (2: left and right)",
          "a whole number: 1 (a half vehicle) to 4"},
  KeySpec{"vehicle.unsprung_mass", Dimension::mass, "250 kg", 1, 5000, true, true, "", "", "", Source::assumed, "mass moving with each wheel: the double road wheel, the arm with its unit and a share of the track (docs/model.md §14)",
          "1 kg to 5 t; a value in t given as a bare number (kg) falls outside"},
  KeySpec{"vehicle.pad_stiffness", Dimension::stiffness, "2 MN/m", 1e4, 1e9, true, true, "", "", "", Source::assumed, "vertical stiffness of the road wheel's rubber tyre and the track pad to the ground, per wheel",
          "10 kN/m (a soft tyre) to 1 GN/m (steel on steel)"},
  KeySpec{"vehicle.pad_damping", Dimension::damping, "4.5 kN s/m", 0, 1e6, true, true, "", "", "", Source::assumed, "viscous damping of the tyre and pad, per wheel (10 % of critical with the unsprung mass)",
          "0 to 1 MN s/m"},
  KeySpec{"vehicle.contact_length", Dimension::length, "0.25 m", 0, 5, true, true, "", "", "", Source::assumed, "length of ground the wheel sees through the track: the profile is averaged over it, centred on the wheel",
          "0 (a point contact) to 5 m"},
  KeySpec{"vehicle.driver_position", Dimension::length, "1.5 m", -20, 20, true, true, "", "", "", Source::assumed, "driver seat from the CG, positive forward, where the ride metrics are taken",
          "within 20 m of the CG"},
  KeySpec{"vehicle.unit_model", Dimension::choice, "isu", 0, 0, true, true, "isu|linear", "", "", Source::specification, "what sits between hull and wheel: the time-domain unit, or a linear spring and viscous damper (the check of the chain against the frequency domain)"},
  KeySpec{"vehicle.linear_stiffness", Dimension::stiffness, "", 1e3, 1e9, true, true, "", "", "the unit's static stiffness dF_w/dW_D at SP", Source::assumed, "stiffness of the linear unit about the static load",
          "1 kN/m to 1 GN/m", "vehicle.unit_model=linear"},
  KeySpec{"vehicle.linear_damping", Dimension::damping, "10 kN s/m", 0, 1e6, true, true, "", "", "", Source::assumed, "viscous damping of the linear unit",
          "0 to 1 MN s/m", "vehicle.unit_model=linear"},
  // stops: the elastomer end stops beyond the travel (docs/model.md §14)
  KeySpec{"stops.stiffness", Dimension::stiffness, "2 MN/m", 1e4, 1e9, true, true, "", "", "", Source::assumed, "secant stiffness of the elastomer end stop at the reference deflection",
          "10 kN/m to 1 GN/m"},
  KeySpec{"stops.exponent", Dimension::dimensionless, "2", 1, 5, true, true, "", "", "", Source::assumed, "progressive exponent n of the stop: F = k d_r (d / d_r)^n",
          "1 (linear) to 5 (very progressive)"},
  KeySpec{"stops.reference_deflection", Dimension::length, "20 mm", 1e-4, 0.2, true, true, "", "", "", Source::assumed, "deflection d_r at which the stop has its stated stiffness; also where its damping reaches full value",
          "0.1 mm to 200 mm"},
  KeySpec{"stops.damping", Dimension::damping, "20 kN s/m", 0, 1e7, true, true, "", "", "", Source::assumed, "damping of the stop at full contact (scaled by min(1, d / d_r) so that the force is continuous)",
          "0 to 10 MN s/m"},
  // firing: the recoil of the gun (docs/model.md §14)
  KeySpec{"firing.history", Dimension::choice, "half_sine", 0, 0, true, true, "half_sine|file", "", "", Source::specification, "the recoil force's history: a half-sine of firing.impulse over firing.duration, or a measured or computed history from firing.file"},
  KeySpec{"firing.file", Dimension::text, "", 0, 0, true, true, "", "", "", Source::assumed, "CSV file of the recoil force history: a header t_s,F_N, then rows of time from the shot (s, increasing, the first >= 0) and the force along the barrel pushing the trunnion rearward (N; negative pulls it forward, as a muzzle brake's or the counter-recoil's); joined by straight lines, zero before the first row and after the last; a relative path is taken from the directory of the configuration file that gives it",
          "", "firing.history=file"},
  KeySpec{"firing.impulse", Dimension::impulse, "24 kN s", 100, 1e6, true, true, "", "", "", Source::assumed, "impulse of the recoil force (ESTIMATE: the momentum of a 120 mm round's projectile and propellant gases)",
          "100 N s (about a 20 mm round's momentum) to 1 MN s", "firing.history=half_sine"},
  KeySpec{"firing.duration", Dimension::time, "0.12 s", 1e-3, 10, true, true, "", "", "", Source::assumed, "duration of the half-sine recoil force (ESTIMATE: the recoil stroke's time)",
          "1 ms to 10 s", "firing.history=half_sine"},
  KeySpec{"firing.trunnion_position", Dimension::length, "0.3 m", -20, 20, true, true, "", "", "", Source::assumed, "trunnion from the CG, positive forward",
          "within 20 m of the CG"},
  KeySpec{"firing.trunnion_height", Dimension::length, "1.2 m", -10, 10, true, true, "", "", "", Source::assumed, "trunnion above the CG",
          "within 10 m of the CG"},
  KeySpec{"firing.elevation", Dimension::angle, "0 deg", -0.5 * kPi, 0.5 * kPi, false, false, "", "", "", Source::assumed, "barrel elevation above the hull's horizontal",
          "within +-90 deg"},
  // ride: limits and sampling of the ride studies (docs/model.md §13, §14)
  KeySpec{"ride.absorbed_power_limit", Dimension::power, "6 W", 0.01, 1000, true, true, "", "", "", Source::specification, "absorbed power at the driver seat that limits the ride speed (the U.S. Army's 6 W)",
          "0.01 W to 1 kW (the criteria in use are 6 W and 10 W)"},
  KeySpec{"ride.shock_limit", Dimension::acceleration, "2.5 g", 0.1, 1e4, true, true, "", "", "", Source::specification, "peak driver acceleration (30 Hz low-pass) that limits the speed over an obstacle (the U.S. Army's 2.5 g)",
          "0.1 m/s^2 to 1000 g"},
  KeySpec{"ride.sample_rate", Dimension::frequency, "500 Hz", 100, 1e5, true, true, "", "", "", Source::numerical, "samples per second of the driver's acceleration and the recorded time series (the filters need 30 Hz resolved)",
          "100 Hz (3 samples per period at 30 Hz) to 100 kHz"},
};

constexpr std::array kCrossChecks{
  CrossCheck{"spring.inner_diameter, spring.outer_diameter", "inner diameter below outer diameter"},
  CrossCheck{"spring.cone_height, spring.thickness", "cone_height / thickness <= sqrt(2) (no snap-through: the force rises with the deflection)"},
  CrossCheck{"spring.pre_deflection, spring.series, spring.cone_height", "pre_deflection < series * cone_height (the stack is not pressed flat by the nut)"},
  CrossCheck{"spring.pre_deflection, spring.max_opening, spring.series, spring.cone_height", "pre_deflection + max_opening <= series * cone_height (choking at or before flat)"},
  CrossCheck{"spring.parallel, spring.friction", "(parallel - 1) * friction < 1 (a positive loading friction factor)"},
  CrossCheck{"motion.full_jounce, motion.full_rebound, linkage.arm_length, linkage.arm_angle", "|L1 sin(alpha) - W_D| < L1 over the travel (the arm reaches every wheel position)"},
  CrossCheck{"linkage.crank_length, linkage.rod_length, linkage.pin_offset, linkage.arm_angle, linkage.crank_angle, motion.full_jounce, motion.full_rebound", "the linkage closes (real root of Eq. 2) from full rebound to full jounce"},
  CrossCheck{"linkage.piston_friction, linkage.crank_length, linkage.rod_length, linkage.pin_offset, motion.full_jounce, motion.full_rebound", "cos(theta3) > piston_friction |sin(theta3)| over the travel (the piston does not self-lock)"},
  CrossCheck{"gas.column_length, cylinders.main_diameter, cylinders.accumulator_diameter, motion.full_jounce", "the accumulator piston stays short of the gas column end over the travel"},
  CrossCheck{"gas.static_load, linkage.crank_angle, linkage.arm_angle, linkage.crank_length, linkage.rod_length, linkage.pin_offset, cylinders.main_diameter", "with a static load, gas pressure at SP pushes the wheel up (wheel force per pascal > 0), so that the charge pressure can be solved"},
  CrossCheck{"gas.model, gas.process, gas.charge_pressure, gas.static_load, gas.charge_temperature, gas.wall_temperature, gas.column_length, motion.full_jounce, motion.full_rebound", "with gas.model = nitrogen, the charge (p_g0, charge_temperature) is a gas state of the equation of state and the process end states over the travel lie in its valid region (100 K to 1000 K, p up to min(2200 MPa, melting pressure))"},
  CrossCheck{"gas.static_load, gas.charge_pressure", "exactly one of the two"},
  CrossCheck{"motion.frequency, motion.max_velocity", "exactly one of the two"},
  CrossCheck{"hydraulics.main_volume, cylinders.main_diameter, linkage.crank_length, linkage.rod_length, linkage.pin_offset, motion.full_jounce, motion.full_rebound", "the main chamber keeps oil over the travel: V_m = main_volume - (pi/4) main_diameter^2 d_m > 0 at the largest piston displacement d_m"},
  CrossCheck{"motion.offset, motion.amplitude, motion.full_jounce, motion.full_rebound", "with motion.kind = sine or chirp, offset - amplitude >= -full_rebound and offset + amplitude <= full_jounce (the motion stays within the travel)"},
};
// clang-format on

constexpr std::string_view kBuiltin = R"(# isusim built-in configuration.
# [spring], [damper], [motion]: the paper's Table 1 and Section 4, read as in
# docs/model.md §5 (t = 1.8 mm, h = 2.35 mm). [linkage], [cylinders], [gas]:
# ASSUMED (the paper does not publish them), sized after a public in-arm unit
# with the same wheel travel (docs/model.md §9).

[spring]
outer_diameter = "63 mm"
inner_diameter = "31 mm"
thickness = "1.8 mm"
cone_height = "2.35 mm"
youngs_modulus = "204 GPa"
poisson_ratio = 0.3
parallel = 3
series = 2
friction = 0.0012
pre_deflection = "2.35 mm"

[damper]
orifice_diameter = "4 mm"
exit_diameter = "28 mm"
hole_diameter = "17 mm"
C1 = 0.63
C2 = 1.0
C3 = 0.35
C4 = 1.0
oil_density = "947 kg/m^3"
eta_model = "exact"

[hydraulics]
vapour_pressure = "2 kPa"
bulk_modulus = "1.5 GPa"
main_volume = "1.0 L"
transition_pressure = "10 kPa"

[linkage]
arm_length = "0.40 m"
arm_angle = "25 deg"
crank_angle = "90 deg"
crank_length = "0.126 m"
rod_length = "0.30 m"
piston_friction = 0.05

[cylinders]
main_diameter = "90.3 mm"
accumulator_diameter = "90.3 mm"

[gas]
column_length = "0.200 m"
static_load = "29.4 kN"
model = "polytropic"
charge_temperature = "293.15 K"

[motion]
kind = "paper"
full_jounce = "362.7 mm"
full_rebound = "120.2 mm"

[simulation]
samples_per_cycle = 2000
cycles = 2
relative_tolerance = 1e-6

[vehicle]
stations = ["1.95 m", "1.17 m", "0.39 m", "-0.39 m", "-1.17 m", "-1.95 m"]
sides = 2
unsprung_mass = "250 kg"
pad_stiffness = "2 MN/m"
pad_damping = "4.5 kN s/m"
contact_length = "0.25 m"
driver_position = "1.5 m"
unit_model = "isu"

[stops]
stiffness = "2 MN/m"
exponent = 2
reference_deflection = "20 mm"
damping = "20 kN s/m"

[firing]
history = "half_sine"
trunnion_position = "0.3 m"
trunnion_height = "1.2 m"
elevation = "0 deg"

[ride]
absorbed_power_limit = "6 W"
shock_limit = "2.5 g"
sample_rate = "500 Hz"
)";

std::string section_of(std::string_view key) { return std::string(key.substr(0, key.find('.'))); }

bool known_section(std::string_view section) {
  return std::any_of(kKeys.begin(), kKeys.end(), [&](const KeySpec& k) { return section_of(k.key) == section; });
}

std::string known_keys_of(std::string_view section) {
  std::string out;
  for (const auto& k : kKeys) {
    if (section_of(k.key) != section) continue;
    if (!out.empty()) out += ", ";
    out += k.key.substr(k.key.find('.') + 1);
  }
  return out;
}

std::string known_sections() {
  std::string out;
  std::set<std::string> seen;
  for (const auto& k : kKeys) {
    if (seen.insert(section_of(k.key)).second) {
      if (!out.empty()) out += ", ";
      out += section_of(k.key);
    }
  }
  return out;
}

const KeySpec& spec_or_throw(std::string_view key, std::string_view origin) {
  const KeySpec* s = find_key(key);
  if (s == nullptr) {
    const std::string section = section_of(key);
    if (key.find('.') == std::string_view::npos || !known_section(section)) {
      throw InputError(fmt::format("{}: unknown key \"{}\" (sections: {})", origin, key, known_sections()));
    }
    throw InputError(
        fmt::format("{}: unknown key \"{}\" (keys of [{}]: {})", origin, key, section, known_keys_of(section)));
  }
  return *s;
}

std::string origin_of(std::string_view name, const toml::source_region& src) {
  return fmt::format("{}:{}:{}", name, src.begin.line, src.begin.column);
}

// Shows a value in its display unit, e.g. "70 mm".
std::string show(const KeySpec& s, double si) { return units::format_quantity(si, s.dim); }

std::string range_text(const KeySpec& s) {
  std::string lo = s.min_inclusive ? ">= " : "> ";
  std::string hi = s.max_inclusive ? "<= " : "< ";
  if (s.dim == Dimension::count) {
    return fmt::format("a whole number from {} to {}", static_cast<long long>(s.min), static_cast<long long>(s.max));
  }
  std::string out = lo + show(s, s.min);
  if (std::isfinite(s.max)) out += " and " + hi + show(s, s.max);
  return out;
}

// Parses and range-checks a list of lengths ("1.95 m, -1.95 m"): at least
// one, each finite and in range, no two within 1 mm; errors name the element.
std::vector<double> parse_length_list(const KeySpec& s, const RawValue& v) {
  const std::string name(s.key);
  std::vector<double> out;
  std::string_view rest = v.text;
  std::size_t index = 0;
  while (true) {
    const auto comma = rest.find(',');
    std::string_view item = rest.substr(0, comma);
    while (!item.empty() && (item.front() == ' ' || item.front() == '\t')) item.remove_prefix(1);
    while (!item.empty() && (item.back() == ' ' || item.back() == '\t')) item.remove_suffix(1);
    if (item.empty() && comma == std::string_view::npos && out.empty()) break;
    const std::string element = fmt::format("{}[{}]", name, index);
    if (item.empty()) {
      throw InputError(fmt::format("{} = \"{}\": {} is empty (a list of lengths, e.g. [\"1.95 m\", \"-1.95 m\"]; from {})",
                                   name, excerpt(v.text), element, v.origin));
    }
    const double x = units::parse_quantity(item, Dimension::length, element);
    if (!in_allowed_range(s, x)) {
      throw InputError(fmt::format("{} = {}: must be {} (length m; from {})", element, excerpt(item), range_text(s),
                                   v.origin));
    }
    for (std::size_t j = 0; j < out.size(); ++j) {
      if (std::fabs(out[j] - x) < 1e-3) {
        throw InputError(fmt::format("{} = {}: within 1 mm of {}[{}] = {} (each station once; from {})", element,
                                     excerpt(item), name, j, units::format_quantity(out[j], Dimension::length),
                                     v.origin));
      }
    }
    out.push_back(x);
    ++index;
    if (comma == std::string_view::npos) break;
    rest = rest.substr(comma + 1);
  }
  if (out.empty()) {
    throw InputError(fmt::format("{} = \"{}\": must list at least one length (from {})", name, excerpt(v.text), v.origin));
  }
  return out;
}

// Parses and range-checks one value; NaN fails every comparison.
double parse_checked(const KeySpec& s, const RawValue& v) {
  const std::string name(s.key);
  double x = 0;
  if (s.dim == Dimension::length_list) return static_cast<double>(parse_length_list(s, v).size());
  if (s.dim == Dimension::count) {
    x = units::parse_quantity(v.text, Dimension::dimensionless, name);
    if (!(x == std::floor(x))) {
      throw InputError(fmt::format("{} = {}: must be {} ({})", name, excerpt(v.text), range_text(s), v.origin));
    }
  } else {
    x = units::parse_quantity(v.text, s.dim, name);
  }
  if (!in_allowed_range(s, x)) {
    // The value as the user wrote it, then in the display unit if that differs.
    const std::string display = show(s, x);
    const std::string shown = s.dim == Dimension::count || display == v.text
                                  ? excerpt(v.text)
                                  : fmt::format("{} (= {})", excerpt(v.text), display);
    throw InputError(fmt::format("{} = {}: must be {} ({} {}; from {})", name, shown, range_text(s),
                                 units::dimension_name(s.dim), units::si_unit(s.dim), v.origin));
  }
  return x;
}

// Checks a choice key's word against its list.
std::string checked_choice(const KeySpec& s, const RawValue& v) {
  std::string_view rest = s.choices;
  while (!rest.empty()) {
    const auto bar = rest.find('|');
    if (rest.substr(0, bar) == v.text) return v.text;
    rest = bar == std::string_view::npos ? std::string_view{} : rest.substr(bar + 1);
  }
  throw InputError(fmt::format("{} = \"{}\": must be one of {} (from {})", s.key, excerpt(v.text), s.choices, v.origin));
}

// Checks a text key's value: not empty.
std::string checked_text(const KeySpec& s, const RawValue& v) {
  if (v.text.empty()) throw InputError(fmt::format("{} = \"\": must not be empty ({}; from {})", s.key, s.doc, v.origin));
  return v.text;
}

// Reads the resolved values of a Config, key by key.
class Reader {
 public:
  explicit Reader(const std::map<std::string, RawValue>& values) : values_(values) {}

  bool has(std::string_view key) const { return values_.count(std::string(key)) != 0; }

  double number(std::string_view key) const {
    const KeySpec& s = *find_key(key);
    const auto it = values_.find(std::string(key));
    if (it == values_.end()) {
      // A key that applies only under some choices is not in the built-in
      // configuration; its default comes from the table.
      if (!s.applies_when.empty() && !s.default_value.empty()) {
        return parse_checked(s, RawValue{std::string(s.default_value), true, "default"});
      }
      throw InputError(fmt::format("{}: missing required key ({}, {})", key, units::dimension_name(s.dim), s.doc));
    }
    return parse_checked(s, it->second);
  }

  int count(std::string_view key) const { return static_cast<int>(number(key)); }

  std::vector<double> lengths(std::string_view key) const {
    const KeySpec& s = *find_key(key);
    const auto it = values_.find(std::string(key));
    if (it == values_.end()) return parse_length_list(s, RawValue{std::string(s.default_value), true, "default"});
    return parse_length_list(s, it->second);
  }

  std::string choice(std::string_view key) const {
    const KeySpec& s = *find_key(key);
    const auto it = values_.find(std::string(key));
    if (it == values_.end()) return std::string(s.default_value);
    return checked_choice(s, it->second);
  }

  std::optional<double> optional_number(std::string_view key) const {
    if (!has(key)) return std::nullopt;
    return number(key);
  }

  /// A text key (a file path); required where it applies.
  std::string text(std::string_view key) const {
    const KeySpec& s = *find_key(key);
    const auto it = values_.find(std::string(key));
    if (it == values_.end()) {
      throw InputError(fmt::format("{}: missing required key ({}; {})", key, s.doc,
                                   s.applies_when.empty() ? std::string("always needed")
                                                          : "needed with " + condition_text(s.applies_when)));
    }
    return checked_text(s, it->second);
  }

 private:
  const std::map<std::string, RawValue>& values_;
};

[[noreturn]] void cross_fail(const std::string& message) { throw InputError(message); }

std::string q(double si, Dimension dim) { return units::format_quantity(si, dim); }

void check_spring(const SpringParams& s, bool max_opening_given) {
  if (!(s.inner_diameter_m < s.outer_diameter_m)) {
    cross_fail(fmt::format("spring.inner_diameter = {}: must be below spring.outer_diameter = {}",
                           q(s.inner_diameter_m, Dimension::length), q(s.outer_diameter_m, Dimension::length)));
  }
  if (!(s.cone_height_m / s.thickness_m <= std::sqrt(2.0))) {
    cross_fail(fmt::format(
        "spring.cone_height = {} with spring.thickness = {}: h/t = {:.4g} must be <= sqrt(2) = 1.414 "
        "(beyond it the spring force is not monotonic in the deflection and the valve opening is not unique)",
        q(s.cone_height_m, Dimension::length), q(s.thickness_m, Dimension::length), s.cone_height_m / s.thickness_m));
  }
  const double flat = s.series * s.cone_height_m;
  if (!(s.pre_deflection_m < flat)) {
    cross_fail(fmt::format(
        "spring.pre_deflection = {}: must be below spring.series * spring.cone_height = {} * {} = {} "
        "(the nut would press the stack flat or past it)",
        q(s.pre_deflection_m, Dimension::length), s.series, q(s.cone_height_m, Dimension::length),
        q(flat, Dimension::length)));
  }
  if (max_opening_given && !(s.pre_deflection_m + s.max_opening_m <= flat * (1.0 + 1e-12))) {
    cross_fail(fmt::format(
        "spring.max_opening = {} with spring.pre_deflection = {}: their sum {} must be <= spring.series * "
        "spring.cone_height = {} (the opening would press the stack past flat)",
        q(s.max_opening_m, Dimension::length), q(s.pre_deflection_m, Dimension::length),
        q(s.pre_deflection_m + s.max_opening_m, Dimension::length), q(flat, Dimension::length)));
  }
  if (!((s.parallel - 1) * s.friction < 1.0)) {
    cross_fail(fmt::format("spring.friction = {} with spring.parallel = {}: (parallel - 1) * friction must be < 1",
                           s.friction, s.parallel));
  }
}

std::string travel_keys() { return "motion.full_jounce, motion.full_rebound"; }

void check_travel(const UnitParams& p) {
  const LinkageParams& L = p.linkage;
  const double fj = p.motion.full_jounce_m;
  const double fr = p.motion.full_rebound_m;
  const double top = L.arm_length_m * std::sin(L.arm_angle_rad) + L.arm_length_m;     // wheel level with the centre +L1
  const double bottom = L.arm_length_m - L.arm_length_m * std::sin(L.arm_angle_rad);  // -L1
  if (!(fj < top) || !(fr < bottom)) {
    cross_fail(fmt::format(
        "motion.full_jounce = {}, motion.full_rebound = {}: the arm (linkage.arm_length = {}, linkage.arm_angle = "
        "{}) reaches from {} below to {} above SP; the travel must lie strictly inside",
        q(fj, Dimension::length), q(fr, Dimension::length), q(L.arm_length_m, Dimension::length),
        q(L.arm_angle_rad, Dimension::angle), q(bottom, Dimension::length), q(top, Dimension::length)));
  }
  // The linkage, the piston friction and the gas column over the whole travel.
  // The linkage must close at SP before make_linkage solves it there.
  const auto check_closes = [&](double W) {
    const double theta2 = L.arm_angle_rad + L.crank_angle_rad - arm_angle_from_sp_rad(L, W);
    if (!(linkage_radicand_m2(L, theta2) >= 0.0)) {
      cross_fail(fmt::format(
          "linkage.crank_length = {}, linkage.rod_length = {}, linkage.pin_offset = {}, linkage.arm_angle = {}, "
          "linkage.crank_angle = {}: the linkage cannot close at wheel displacement {} (within {} = {} / {})",
          q(L.crank_length_m, Dimension::length), q(L.rod_length_m, Dimension::length),
          q(L.pin_offset_m, Dimension::length), q(L.arm_angle_rad, Dimension::angle),
          q(L.crank_angle_rad, Dimension::angle), q(W, Dimension::length), travel_keys(), q(fj, Dimension::length),
          q(fr, Dimension::length)));
    }
  };
  check_closes(0.0);
  const LinkageModel lm = make_linkage(L, p.cylinders);
  constexpr int kPoints = 2001;
  double d_p_max = -kInf;
  double W_at_max = 0;
  double d_m_max = -kInf;
  double W_at_d_m_max = 0;
  for (int i = 0; i < kPoints; ++i) {
    const double W = -fr + (fj + fr) * i / (kPoints - 1);
    check_closes(W);
    const Kinematics k = solve_kinematics(lm, W, 0.0);
    const double c = std::cos(k.theta3_rad);
    const double sn = std::fabs(std::sin(k.theta3_rad));
    if (!(c - L.piston_friction * sn > 0.0)) {
      cross_fail(fmt::format(
          "linkage.piston_friction = {} with the rod angle {} at wheel displacement {}: the piston would self-lock "
          "(cos(theta3) must exceed piston_friction * |sin(theta3)|; check linkage.crank_length, linkage.rod_length, "
          "linkage.pin_offset and {})",
          L.piston_friction, q(k.theta3_rad, Dimension::angle), q(W, Dimension::length), travel_keys()));
    }
    if (k.accumulator_displacement_m > d_p_max) {
      d_p_max = k.accumulator_displacement_m;
      W_at_max = W;
    }
    if (k.piston_displacement_m > d_m_max) {
      d_m_max = k.piston_displacement_m;
      W_at_d_m_max = W;
    }
  }
  if (!(d_p_max < p.gas.column_length_m)) {
    cross_fail(fmt::format(
        "gas.column_length = {}: the accumulator piston travels {} at wheel displacement {} (cylinders.main_diameter "
        "= {}, cylinders.accumulator_diameter = {}, motion.full_jounce = {}): the gas column would be exhausted",
        q(p.gas.column_length_m, Dimension::length), q(d_p_max, Dimension::length), q(W_at_max, Dimension::length),
        q(p.cylinders.main_diameter_m, Dimension::length), q(p.cylinders.accumulator_diameter_m, Dimension::length),
        q(fj, Dimension::length)));
  }
  // The main chamber of the time-domain model keeps oil over the travel.
  const double area = 0.25 * kPi * p.cylinders.main_diameter_m * p.cylinders.main_diameter_m;
  const double swept = area * d_m_max;
  if (!(p.hydraulics.main_volume_m3 - swept > 0.0)) {
    cross_fail(fmt::format(
        "hydraulics.main_volume = {}: the main piston (cylinders.main_diameter = {}) sweeps {} by its displacement {} "
        "at wheel displacement {} (linkage.crank_length = {}, linkage.rod_length = {}, linkage.pin_offset = {}, "
        "motion.full_jounce = {}, motion.full_rebound = {}), so the chamber volume V_m = V_m0 - A_m d_m would reach {}; "
        "it must stay positive over the travel",
        q(p.hydraulics.main_volume_m3, Dimension::volume), q(p.cylinders.main_diameter_m, Dimension::length),
        q(swept, Dimension::volume), q(d_m_max, Dimension::length), q(W_at_d_m_max, Dimension::length),
        q(L.crank_length_m, Dimension::length), q(L.rod_length_m, Dimension::length),
        q(L.pin_offset_m, Dimension::length), q(fj, Dimension::length), q(fr, Dimension::length),
        q(p.hydraulics.main_volume_m3 - swept, Dimension::volume)));
  }
  // A static load is carried only if gas pressure at SP pushes the wheel up
  // (the charge pressure is solved from it, linear in p_g0).
  if (p.gas.static_load_N.has_value()) {
    const Kinematics sp = solve_kinematics(lm, 0.0, 0.0);
    const double area = 0.25 * kPi * p.cylinders.main_diameter_m * p.cylinders.main_diameter_m;
    const double per_Pa = wheel_force_N(sp, area / sp.cos_theta3);
    if (!(per_Pa > 0.0)) {
      cross_fail(fmt::format(
          "gas.static_load = {}: at SP the gas pressure gives a wheel force of {:.6g} N/Pa, which must be > 0 "
          "(linkage.crank_angle = {}, linkage.arm_angle = {}, linkage.crank_length = {}, linkage.rod_length = {}, "
          "linkage.pin_offset = {}, cylinders.main_diameter = {}); the charge pressure cannot be solved from the load",
          q(*p.gas.static_load_N, Dimension::force), per_Pa, q(L.crank_angle_rad, Dimension::angle),
          q(L.arm_angle_rad, Dimension::angle), q(L.crank_length_m, Dimension::length),
          q(L.rod_length_m, Dimension::length), q(L.pin_offset_m, Dimension::length),
          q(p.cylinders.main_diameter_m, Dimension::length)));
    }
  }
}

// A default of the key table as a TOML value: a bare number stays bare.
std::string default_toml(const KeySpec& k) {
  double x = 0;
  const std::string_view v = k.default_value;
  const auto [ptr, ec] = parse_double(v.data(), v.data() + v.size(), x);
  const bool bare = k.dim != Dimension::choice && k.dim != Dimension::text && ec == std::errc() &&
                    ptr == v.data() + v.size();
  return bare ? std::string(v) : fmt::format("\"{}\"", v);
}

std::string toml_value(const RawValue& v) {
  if (!v.quoted) return v.text;
  std::string out = "\"";
  for (const char c : v.text) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}


// The parts of a condition "a=x|y&b": (key, alternatives or empty for "is set").
std::vector<std::pair<std::string_view, std::string_view>> condition_parts(std::string_view cond) {
  std::vector<std::pair<std::string_view, std::string_view>> out;
  while (!cond.empty()) {
    const auto amp = cond.find('&');
    const std::string_view part = cond.substr(0, amp);
    const auto eq = part.find('=');
    out.emplace_back(part.substr(0, eq), eq == std::string_view::npos ? std::string_view{} : part.substr(eq + 1));
    cond = amp == std::string_view::npos ? std::string_view{} : cond.substr(amp + 1);
  }
  return out;
}

bool is_alternative(std::string_view alternatives, std::string_view value) {
  while (!alternatives.empty()) {
    const auto bar = alternatives.find('|');
    if (alternatives.substr(0, bar) == value) return true;
    alternatives = bar == std::string_view::npos ? std::string_view{} : alternatives.substr(bar + 1);
  }
  return false;
}

}  // namespace

bool condition_holds(std::string_view applies_when, const std::function<std::string(std::string_view)>& choice_of,
                     const std::function<bool(std::string_view)>& is_set) {
  for (const auto& [key, alternatives] : condition_parts(applies_when)) {
    if (alternatives.empty() ? !is_set(key) : !is_alternative(alternatives, choice_of(key))) return false;
  }
  return true;
}

std::string condition_text(std::string_view applies_when) {
  std::string out;
  for (const auto& [key, alternatives] : condition_parts(applies_when)) {
    if (!out.empty()) out += " and ";
    if (alternatives.empty()) {
      out += fmt::format("{} given", key);
      continue;
    }
    std::string alts;
    std::string_view rest = alternatives;
    while (!rest.empty()) {
      const auto bar = rest.find('|');
      alts += fmt::format("{}\"{}\"", alts.empty() ? "" : " or ", rest.substr(0, bar));
      rest = bar == std::string_view::npos ? std::string_view{} : rest.substr(bar + 1);
    }
    out += fmt::format("{} = {}", key, alts);
  }
  return out;
}

namespace {

// Throws if a key given in `values` does not apply under their choices.
void check_applicable(const std::map<std::string, RawValue>& values, const KeySpec& s) {
  const auto it = values.find(std::string(s.key));
  if (it == values.end() || s.applies_when.empty()) return;
  const Reader r(values);
  // A bad value is reported as such first.
  if (s.dim == Dimension::choice) (void)r.choice(s.key);
  else if (s.dim == Dimension::text) (void)r.text(s.key);
  else (void)r.number(s.key);
  const auto choice_of = [&](std::string_view k) { return r.choice(k); };
  const auto is_set = [&](std::string_view k) { return r.has(k); };
  if (condition_holds(s.applies_when, choice_of, is_set)) return;
  std::string configured;
  for (const auto& [key, alternatives] : condition_parts(s.applies_when)) {
    if (!configured.empty()) configured += ", ";
    configured += alternatives.empty() ? fmt::format("{} not given", key)
                                       : fmt::format("{} = \"{}\"", key, r.choice(key));
  }
  throw InputError(fmt::format("{} = {} (from {}): applies only with {} (configured: {}); remove it or change the "
                               "configuration",
                               s.key, toml_value(it->second), it->second.origin, condition_text(s.applies_when),
                               configured));
}
}  // namespace

std::string_view source_name(Source s) {
  switch (s) {
    case Source::paper: return "paper";
    case Source::specification: return "specification";
    case Source::assumed: return "assumed";
    case Source::numerical: return "numerical";
  }
  return "";
}

std::span<const KeySpec> key_table() { return kKeys; }
std::span<const CrossCheck> cross_checks() { return kCrossChecks; }
std::string_view builtin_toml() { return kBuiltin; }

std::string reference_markdown() {
  // A Markdown table cell: '|' would end the cell.
  const auto cell = [](std::string_view text) {
    std::string out;
    for (const char c : text) {
      if (c == '|') out += '\\';
      out += c;
    }
    return out;
  };
  const auto bound = [](const KeySpec& k, double x) {
    if (std::isinf(x)) return std::string(x < 0 ? "-∞" : "∞");
    if (k.dim == Dimension::count) return fmt::format("{}", static_cast<long long>(x));
    return units::format_quantity(x, k.dim);
  };
  const auto allowed = [&](const KeySpec& k) {
    if (k.dim == Dimension::choice) {
      std::string out;
      std::string_view rest = k.choices;
      while (!rest.empty()) {
        const auto bar = rest.find('|');
        out += fmt::format("{}`{}`", out.empty() ? "" : ", ", rest.substr(0, bar));
        rest = bar == std::string_view::npos ? std::string_view{} : rest.substr(bar + 1);
      }
      return "one of " + out;
    }
    if (k.dim == Dimension::text) return std::string("a file path");
    const std::string interval = fmt::format("{}{}, {}{}", k.min_inclusive ? "[" : "(", bound(k, k.min),
                                             bound(k, k.max), k.max_inclusive ? "]" : ")");
    return k.dim == Dimension::count ? "whole number in " + interval : interval;
  };
  const auto default_text = [](const KeySpec& k) {
    if (!k.default_value.empty()) return fmt::format("`{}`", k.default_value);
    if (!k.derived.empty()) return fmt::format("derived: {}", k.derived);
    if (!k.exclusive_with.empty()) return fmt::format("not set (`{}` is)", k.exclusive_with);
    return std::string("required");
  };
  std::string out =
      "Keys are written `name = value` under `[section]` in a TOML file (`-c FILE`) or as "
      "`--set section.name=value`. A value is a string with a unit (`\"4 mm\"`, `\"14.5 MPa\"`) or a bare "
      "number, which is read in the SI unit of the key: `gas.charge_pressure = 145` is 145 Pa, not 145 bar, "
      "and is refused because it lies outside the physical range; a unit of another dimension is an error. "
      "Resolution: the built-in defaults, then the files in order, then `--set`. Allowed ranges are checked "
      "exactly as listed, in the display unit of the dimension: `(` `)` exclude the bound, `[` `]` include it; NaN "
      "and infinity are never allowed. Each range spans the physical values of the quantity and no more, so that a "
      "value in the wrong unit (a factor of 1000) falls outside; the column \"Why\" gives the reason and the "
      "exceptions. A key that applies only to some models is refused where it does not apply.\n\n"
      "| Key | Dimension | SI unit | Default | Allowed | Why | Source | Meaning |\n"
      "|---|---|---|---|---|---|---|---|\n";
  for (const auto& k : kKeys) {
    std::string meaning(k.doc);
    if (!k.exclusive_with.empty()) {
      meaning += fmt::format("; exclusive with `{}` (setting one removes the other)", k.exclusive_with);
    }
    if (!k.applies_when.empty()) meaning += fmt::format("; applies only with {}", condition_text(k.applies_when));
    const std::string_view si = units::si_unit(k.dim);
    out += fmt::format("| `{}` | {} | {} | {} | {} | {} | {} | {} |\n", k.key, units::dimension_name(k.dim),
                       si.empty() ? "-" : cell(si), cell(default_text(k)), cell(allowed(k)),
                       k.range_reason.empty() ? "-" : cell(k.range_reason), source_name(k.source), cell(meaning));
  }
  out += "\nCross-checks between keys (each error message names every key involved):\n\n";
  int n = 0;
  for (const auto& c : kCrossChecks) {
    std::string keys;
    std::string_view rest = c.keys;
    while (!rest.empty()) {
      const auto comma = rest.find(", ");
      keys += fmt::format("{}`{}`", keys.empty() ? "" : ", ", rest.substr(0, comma));
      rest = comma == std::string_view::npos ? std::string_view{} : rest.substr(comma + 2);
    }
    out += fmt::format("{}. {}: {}\n", ++n, keys, c.rule);
  }
  return out;
}

bool in_allowed_range(const KeySpec& s, double x) {
  const bool lo_ok = s.min_inclusive ? x >= s.min : x > s.min;
  const bool hi_ok = s.max_inclusive ? x <= s.max : x < s.max;
  return lo_ok && hi_ok;
}

std::string allowed_range_text(const KeySpec& s) { return range_text(s); }

const KeySpec* find_key(std::string_view key) {
  for (const auto& k : kKeys) {
    if (k.key == key) return &k;
  }
  return nullptr;
}

void check_value(std::string_view key, std::string_view text, std::string_view origin) {
  const KeySpec& s = spec_or_throw(key, origin);
  const RawValue raw{std::string(text), s.dim == Dimension::choice || s.dim == Dimension::text, std::string(origin)};
  if (s.dim == Dimension::choice) {
    checked_choice(s, raw);
  } else if (s.dim == Dimension::text) {
    checked_text(s, raw);
  } else {
    parse_checked(s, raw);
  }
}

Config Config::defaults() {
  Config c;
  c.merge_toml(kBuiltin, "built-in");
  return c;
}

Config Config::empty() { return Config{}; }

void Config::merge_layer(const std::map<std::string, RawValue>& layer) {
  for (const auto& [key, value] : layer) {
    const KeySpec& s = *find_key(key);
    if (!s.exclusive_with.empty()) {
      if (layer.count(std::string(s.exclusive_with)) != 0) {
        throw InputError(fmt::format("{}: {} and {} are given together; give exactly one of them", value.origin, key,
                                     s.exclusive_with));
      }
      values_.erase(std::string(s.exclusive_with));
    }
    values_[key] = value;
  }
}

void Config::merge_toml(std::string_view text, std::string_view origin, std::string_view base_dir) {
  toml::table table;
  try {
    table = toml::parse(text, std::string(origin));
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}:{}:{}: TOML syntax error: {}", origin, e.source().begin.line,
                                 e.source().begin.column, e.description()));
  }
  std::map<std::string, RawValue> layer;
  for (auto&& [section_key, node] : table) {
    const std::string section(section_key.str());
    if (!node.is_table() || !known_section(section)) {
      throw InputError(fmt::format("{}: unknown section [{}] (sections: {})", origin_of(origin, node.source()), section,
                                   known_sections()));
    }
    for (auto&& [name_key, value] : *node.as_table()) {
      const std::string key = section + "." + std::string(name_key.str());
      const std::string where = origin_of(origin, value.source());
      const KeySpec& s = spec_or_throw(key, where);
      RawValue raw;
      raw.origin = where;
      if (const auto* str = value.as_string()) {
        raw.text = str->get();
        raw.quoted = true;
      } else if (const auto* i = value.as_integer()) {
        raw.text = fmt::format("{}", i->get());
      } else if (const auto* f = value.as_floating_point()) {
        raw.text = units::format_number(f->get());
        if (!std::isfinite(f->get())) throw InputError(fmt::format("{} = {}: must be finite ({})", key, raw.text, where));
      } else if (const auto* arr = value.as_array(); arr != nullptr && s.dim == Dimension::length_list) {
        // A list of lengths: held as its comma-separated text, parsed at resolution.
        for (auto&& item : *arr) {
          if (!raw.text.empty()) raw.text += ", ";
          if (const auto* is = item.as_string()) {
            raw.text += is->get();
          } else if (const auto* ii = item.as_integer()) {
            raw.text += fmt::format("{}", ii->get());
          } else if (const auto* fi = item.as_floating_point()) {
            raw.text += units::format_number(fi->get());
          } else {
            throw InputError(fmt::format("{}: {} must be an array of lengths, e.g. [\"1.95 m\", \"-1.95 m\"]", where, key));
          }
        }
        raw.quoted = true;
      } else {
        throw InputError(fmt::format("{}: {} must be a number or a string with a unit, e.g. \"{}\"", where, key,
                                     s.default_value.empty() ? "1" : s.default_value));
      }
      if (s.dim == Dimension::choice && !raw.quoted) {
        throw InputError(fmt::format("{}: {} must be a string, one of {}", where, key, s.choices));
      }
      if (s.dim == Dimension::text) {
        if (!raw.quoted) throw InputError(fmt::format("{}: {} must be a string ({})", where, key, s.doc));
        // A relative path in a file is taken from the file's directory.
        const std::filesystem::path path(raw.text);
        if (!base_dir.empty() && !raw.text.empty() && path.is_relative()) {
          raw.text = (std::filesystem::path(base_dir) / path).lexically_normal().string();
        }
      }
      layer[key] = raw;
    }
  }
  merge_layer(layer);
}

void Config::merge_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw InputError(fmt::format("--config {}: is a folder, not a TOML file", path));
  }
  std::ifstream in(path);
  if (!in) throw InputError(fmt::format("--config {}: cannot open the file", path));
  std::stringstream buffer;
  buffer << in.rdbuf();
  merge_toml(buffer.str(), path, std::filesystem::path(path).parent_path().string());
}

void Config::set_value(std::string_view key, std::string_view value, std::string_view origin) {
  const KeySpec& s = spec_or_throw(key, origin);
  RawValue raw;
  raw.text = std::string(value);
  raw.origin = std::string(origin);
  // A value with a unit or a word is a string in TOML; a bare number is not.
  double dummy = 0;
  const auto* end = raw.text.data() + raw.text.size();
  const auto [ptr, ec] = parse_double(raw.text.data(), end, dummy);
  raw.quoted = s.dim == Dimension::choice || s.dim == Dimension::text || ec != std::errc() || ptr != end;
  std::map<std::string, RawValue> layer{{std::string(key), raw}};
  merge_layer(layer);
}

void Config::set(std::string_view assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string_view::npos) {
    throw InputError(fmt::format("--set {}: expected key=value, e.g. damper.orifice_diameter=\"4.5 mm\"", assignment));
  }
  auto trim = [](std::string_view s) {
    while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
    while (!s.empty() && s.back() == ' ') s.remove_suffix(1);
    return s;
  };
  const std::string_view key = trim(assignment.substr(0, eq));
  std::string_view value = trim(assignment.substr(eq + 1));
  if (value.size() >= 2 && ((value.front() == '"' && value.back() == '"') ||
                            (value.front() == '\'' && value.back() == '\''))) {
    value = value.substr(1, value.size() - 2);
  }
  set_value(key, value, "--set");
}

Config Config::from_values(std::map<std::string, RawValue> values) {
  for (const auto& [key, raw] : values) {
    const KeySpec& s = spec_or_throw(key, raw.origin);
    if (s.dim == Dimension::choice && !raw.quoted) {
      throw InputError(fmt::format("{}: {} must be a string, one of {}", raw.origin, key, s.choices));
    }
    if (!s.exclusive_with.empty() && values.count(std::string(s.exclusive_with)) != 0) {
      throw InputError(fmt::format("{}: {} and {} are given together; give exactly one of them", raw.origin, key,
                                   s.exclusive_with));
    }
  }
  Config c = empty();
  c.values_ = std::move(values);
  return c;
}

void Config::unset(std::string_view key) { values_.erase(std::string(key)); }

std::string Config::choice(std::string_view key) const { return Reader(values_).choice(key); }

void Config::check_applies(std::string_view key) const {
  if (const KeySpec* s = find_key(key)) check_applicable(values_, *s);
}

std::optional<RawValue> Config::get(std::string_view key) const {
  const auto it = values_.find(std::string(key));
  if (it == values_.end()) return std::nullopt;
  return it->second;
}

UnitParams Config::resolve() const {
  const Reader r(values_);
  for (const auto& k : kKeys) check_applicable(values_, k);
  UnitParams p;

  SpringParams& s = p.spring;
  s.outer_diameter_m = r.number("spring.outer_diameter");
  s.inner_diameter_m = r.number("spring.inner_diameter");
  s.thickness_m = r.number("spring.thickness");
  s.cone_height_m = r.number("spring.cone_height");
  s.youngs_modulus_Pa = r.number("spring.youngs_modulus");
  s.poisson_ratio = r.number("spring.poisson_ratio");
  s.parallel = r.count("spring.parallel");
  s.series = r.count("spring.series");
  s.friction = r.number("spring.friction");
  s.pre_deflection_m = r.number("spring.pre_deflection");
  const bool max_opening_given = r.has("spring.max_opening");
  s.max_opening_m = max_opening_given ? r.number("spring.max_opening")
                                      : s.series * s.cone_height_m - s.pre_deflection_m;
  check_spring(s, max_opening_given);

  DamperParams& d = p.damper;
  d.orifice_diameter_m = r.number("damper.orifice_diameter");
  d.exit_diameter_m = r.number("damper.exit_diameter");
  d.hole_diameter_m = r.number("damper.hole_diameter");
  d.C1 = r.number("damper.C1");
  d.C2 = r.number("damper.C2");
  d.C3 = r.number("damper.C3");
  d.C4 = r.number("damper.C4");
  d.oil_density_kg_m3 = r.number("damper.oil_density");
  d.eta_model = r.choice("damper.eta_model") == "quadratic" ? EtaModel::quadratic : EtaModel::exact;

  LinkageParams& L = p.linkage;
  L.arm_length_m = r.number("linkage.arm_length");
  L.arm_angle_rad = r.number("linkage.arm_angle");
  L.crank_angle_rad = r.number("linkage.crank_angle");
  L.crank_length_m = r.number("linkage.crank_length");
  L.rod_length_m = r.number("linkage.rod_length");
  L.pin_offset_m = r.has("linkage.pin_offset") ? r.number("linkage.pin_offset")
                                               : L.crank_length_m * std::sin(L.arm_angle_rad + L.crank_angle_rad);
  L.piston_friction = r.number("linkage.piston_friction");

  p.cylinders.main_diameter_m = r.number("cylinders.main_diameter");
  p.cylinders.accumulator_diameter_m = r.number("cylinders.accumulator_diameter");

  GasParams& g = p.gas;
  g.column_length_m = r.number("gas.column_length");
  g.polytropic_exponent = r.number("gas.polytropic_exponent");
  g.static_load_N = r.optional_number("gas.static_load");
  g.charge_pressure_Pa = r.optional_number("gas.charge_pressure");
  g.charge_position = r.choice("gas.charge_position") == "full_rebound" ? ChargePosition::full_rebound
                                                                        : ChargePosition::sp;
  if (g.static_load_N.has_value() == g.charge_pressure_Pa.has_value()) {
    throw InputError("gas.static_load, gas.charge_pressure: give exactly one of them (the charge pressure is solved "
                     "from the static load)");
  }
  g.model = r.choice("gas.model") == "nitrogen" ? GasModel::nitrogen : GasModel::polytropic;
  const std::string process = r.choice("gas.process");
  g.process = process == "isothermal"      ? GasProcess::isothermal
              : process == "heat_transfer" ? GasProcess::heat_transfer
                                           : GasProcess::adiabatic;
  g.charge_temperature_K = r.number("gas.charge_temperature");
  g.wall_temperature_K = r.has("gas.wall_temperature") ? r.number("gas.wall_temperature") : g.charge_temperature_K;
  g.thermal_time_constant_s = r.number("gas.thermal_time_constant");

  HydraulicsParams& h = p.hydraulics;
  h.vapour_pressure_Pa = r.number("hydraulics.vapour_pressure");
  h.bulk_modulus_Pa = r.number("hydraulics.bulk_modulus");
  h.main_volume_m3 = r.number("hydraulics.main_volume");
  h.transition_pressure_Pa = r.number("hydraulics.transition_pressure");

  MotionParams& mo = p.motion;
  mo.full_jounce_m = r.number("motion.full_jounce");
  mo.full_rebound_m = r.number("motion.full_rebound");
  const std::string kind = r.choice("motion.kind");
  mo.kind = kind == "sine" ? MotionKind::sine
            : kind == "chirp" ? MotionKind::chirp
            : kind == "file"  ? MotionKind::file
                              : MotionKind::paper;
  // motion.frequency has its default where it applies; motion.max_velocity
  // (the paper's motion only) replaces it when given.
  const auto v = r.optional_number("motion.max_velocity");
  if (v && r.has("motion.frequency")) {
    throw InputError("motion.frequency, motion.max_velocity: give exactly one of them");
  }
  if (mo.kind != MotionKind::file) {
    mo.frequency_Hz = v ? frequency_from_max_velocity_Hz(mo.full_jounce_m, mo.full_rebound_m, *v)
                        : r.number("motion.frequency");
  }
  if (mo.kind == MotionKind::sine || mo.kind == MotionKind::chirp) {
    mo.offset_m = r.number("motion.offset");
    mo.amplitude_m = r.number("motion.amplitude");
  }
  if (mo.kind == MotionKind::chirp) {
    mo.frequency_end_Hz = r.number("motion.frequency_end");
    mo.duration_s = r.number("motion.duration");
  }
  if (mo.kind == MotionKind::file) {
    mo.file = r.text("motion.file");
    mo.interpolation = r.choice("motion.interpolation") == "linear" ? MotionInterpolation::linear
                                                                     : MotionInterpolation::pchip;
  }

  SimulationParams& sim = p.simulation;
  sim.samples_per_cycle = r.count("simulation.samples_per_cycle");
  sim.cycles = r.count("simulation.cycles");
  sim.relative_tolerance = r.number("simulation.relative_tolerance");
  sim.absolute_tolerance =
      r.has("simulation.absolute_tolerance") ? r.number("simulation.absolute_tolerance") : sim.relative_tolerance;
  sim.output_rate_Hz = r.number("simulation.output_rate");

  // The vehicle's sections are read by resolve_vehicle(); every value given is checked here too.
  for (const auto& k : kKeys) {
    const std::string sec = section_of(k.key);
    if ((sec != "vehicle" && sec != "stops" && sec != "firing" && sec != "ride") || !r.has(k.key)) continue;
    if (k.dim == Dimension::choice) (void)r.choice(k.key);
    else if (k.dim == Dimension::length_list) (void)r.lengths(k.key);
    else if (k.dim == Dimension::text) (void)r.text(k.key);
    else (void)r.number(k.key);
  }
  check_travel(p);
  check_motion_within_travel(mo);
  if (g.model == GasModel::nitrogen) {  // the charge and the process over the travel within the equation of state
    const AccumulatorTravel travel = accumulator_travel_m(make_linkage(p.linkage, p.cylinders), p.motion);
    try {
      check_gas_charge(g, charge_pressure_Pa(p), g.charge_pressure_Pa ? "gas.charge_pressure" : "gas.static_load",
                       travel.min_m, travel.max_m);
    } catch (const InputError& e) {
      // Name every key the check depends on (the configuration reference's cross-check).
      const auto* check = std::find_if(kCrossChecks.begin(), kCrossChecks.end(),
                                       [](const CrossCheck& c) { return c.keys.starts_with("gas.model,"); });
      throw InputError(fmt::format("{} (keys involved: {})", e.what(), check->keys));
    }
  }
  return p;
}

VehicleConfig Config::resolve_vehicle() const {
  const Reader r(values_);
  VehicleConfig c;
  c.unit = resolve();
  VehicleParams& v = c.vehicle;
  v.stations_m = r.lengths("vehicle.stations");
  v.sides = r.count("vehicle.sides");
  v.unsprung_mass_kg = r.number("vehicle.unsprung_mass");
  v.pad_stiffness_N_m = r.number("vehicle.pad_stiffness");
  v.pad_damping_N_s_m = r.number("vehicle.pad_damping");
  v.contact_length_m = r.number("vehicle.contact_length");
  v.driver_position_m = r.number("vehicle.driver_position");
  v.unit_model = r.choice("vehicle.unit_model") == "linear" ? UnitModelKind::linear : UnitModelKind::isu;
  // Derived: the units carry the hull at SP; the Marder's pitch inertia scaled by the mass.
  const UnitModel unit = make_unit(c.unit);
  const double static_load_N =
      unit_forces(unit, solve_kinematics(unit.linkage, 0.0, 0.0), unit.gas.charge_pressure_Pa, 0.0).wheel_force_undamped_N;
  const double units_count = static_cast<double>(v.stations_m.size()) * v.sides;
  v.sprung_mass_kg =
      r.has("vehicle.sprung_mass") ? r.number("vehicle.sprung_mass") : units_count * static_load_N / kGravity_m_s2;
  v.pitch_inertia_kg_m2 =
      r.has("vehicle.pitch_inertia") ? r.number("vehicle.pitch_inertia") : 98183.0 * v.sprung_mass_kg / 25000.0;
  if (v.unit_model == UnitModelKind::linear) {
    v.linear_stiffness_N_m = r.optional_number("vehicle.linear_stiffness");
    v.linear_damping_N_s_m = r.number("vehicle.linear_damping");
  }
  StopParams& st = c.stops;
  st.stiffness_N_m = r.number("stops.stiffness");
  st.exponent = r.number("stops.exponent");
  st.reference_deflection_m = r.number("stops.reference_deflection");
  st.damping_N_s_m = r.number("stops.damping");
  FiringParams& f = c.firing;
  f.history = r.choice("firing.history") == "file" ? RecoilHistoryKind::file : RecoilHistoryKind::half_sine;
  f.impulse_N_s = r.number("firing.impulse");
  f.duration_s = r.number("firing.duration");
  if (f.history == RecoilHistoryKind::file) f.file = r.text("firing.file");
  f.trunnion_position_m = r.number("firing.trunnion_position");
  f.trunnion_height_m = r.number("firing.trunnion_height");
  f.elevation_rad = r.number("firing.elevation");
  RideParams& ride = c.ride;
  ride.absorbed_power_limit_W = r.number("ride.absorbed_power_limit");
  ride.shock_limit_m_s2 = r.number("ride.shock_limit");
  ride.sample_rate_Hz = r.number("ride.sample_rate");
  return c;
}

std::string Config::to_toml() const {
  const UnitParams p = resolve();
  const Reader r(values_);
  const auto applies = [&](const KeySpec& k) {
    return condition_holds(k.applies_when, [&](std::string_view key) { return r.choice(key); },
                           [&](std::string_view key) { return r.has(key); });
  };
  std::string out = "# isusim configuration, resolved (built-in defaults, then files, then --set).\n";
  std::string section;
  for (const auto& k : kKeys) {
    const std::string sec = section_of(k.key);
    if (sec != section) {
      out += fmt::format("\n[{}]\n", sec);
      section = sec;
    }
    const std::string name(k.key.substr(k.key.find('.') + 1));
    const auto it = values_.find(std::string(k.key));
    if (!applies(k)) {  // never set here (resolve() refuses it): shown with its default for reference
      if (k.default_value.empty()) {
        out += fmt::format("# {}: applies only with {}\n", name, condition_text(k.applies_when));
      } else {
        out += fmt::format("# {} = {}  # applies only with {}\n", name, default_toml(k),
                           condition_text(k.applies_when));
      }
      continue;
    }
    if (it != values_.end()) {
      out += fmt::format("{} = {}\n", name, toml_value(it->second));
      continue;
    }
    if (k.key == "simulation.absolute_tolerance") {
      out += fmt::format("# {} = {}  # derived: {}\n", name, units::format_number(p.simulation.absolute_tolerance),
                         k.derived);
      continue;
    }
    if (k.key == "motion.frequency" && r.has("motion.max_velocity")) {
      out += fmt::format("# {} = \"{:.9g} Hz\"  # follows from motion.max_velocity\n", name, p.motion.frequency_Hz);
    } else if (k.dim == Dimension::choice || (!k.applies_when.empty() && !k.default_value.empty())) {
      out += fmt::format("{} = {}\n", name, default_toml(k));
    } else if (k.key == "spring.max_opening") {
      out += fmt::format("# {} = \"{}\"  # derived: {}\n", name, q(p.spring.max_opening_m, k.dim), k.derived);
    } else if (k.key == "gas.wall_temperature") {
      out += fmt::format("# {} = \"{}\"  # derived: {}\n", name, q(p.gas.wall_temperature_K, k.dim), k.derived);
    } else if (k.key == "linkage.pin_offset") {
      out += fmt::format("# {} = \"{}\"  # derived: {}\n", name, q(p.linkage.pin_offset_m, k.dim), k.derived);
    } else if (k.key == "motion.max_velocity") {
      out += fmt::format("# {} = \"{:.6g} m/s\"  # follows from motion.frequency\n", name,
                         max_wheel_velocity_m_s(make_motion(p.motion)));
    } else if (k.key == "gas.charge_pressure") {
      out += fmt::format("# {} = \"{}\"  # solved from gas.static_load\n", name,
                         q(make_unit(p).gas.charge_pressure_Pa, k.dim));
    } else if (!k.exclusive_with.empty()) {
      out += fmt::format("# {}: not set ({} is given)\n", name, k.exclusive_with);
    } else if (!k.derived.empty()) {
      out += fmt::format("# {}: derived: {}\n", name, k.derived);
    }
  }
  return out;
}

Config load(const std::vector<std::string>& files, const std::vector<std::string>& assignments) {
  Config c = Config::defaults();
  for (const auto& f : files) c.merge_file(f);
  for (const auto& a : assignments) c.set(a);
  return c;
}

}  // namespace isusim::config
