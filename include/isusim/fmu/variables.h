// The variables of the isusim FMU (docs/fmu.md): the independent time, the
// wheel's position and velocity as inputs, the unit's outputs, and one
// parameter per numeric configuration key that describes the unit. One table,
// built from a resolved configuration, gives both the archive's
// modelDescription.xml and the binary's value references, so that the two
// cannot disagree.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "isusim/config/config.h"

namespace isusim::fmu {

enum class Causality { independent, input, output, parameter };
enum class ValueType { float64, int32 };

struct Variable {
  std::string name;          ///< the FMI name: W_D, F_w, damper.orifice_diameter, ...
  std::uint32_t value_reference = 0;
  ValueType type = ValueType::float64;
  Causality causality = Causality::output;
  bool continuous = true;    ///< variability continuous (else discrete for outputs, fixed for parameters)
  std::string unit;          ///< FMI unit name ("m", "m/s", "N", "Pa", "m3/s", ...); empty: dimensionless
  std::string description;
  double start = 0;          ///< inputs and parameters
  std::optional<double> min; ///< parameters: the key's allowed range (inclusive or not: the FMU checks)
  std::optional<double> max;
  std::string key;           ///< parameters: the configuration key
  units::Dimension dimension = units::Dimension::dimensionless;
};

/// Value references of the fixed variables; parameters follow from
/// kFirstParameter in the order of the key table.
namespace vr {
inline constexpr std::uint32_t time = 0;
inline constexpr std::uint32_t W_D = 1;
inline constexpr std::uint32_t W_D_dot = 2;
inline constexpr std::uint32_t F_w = 3;
inline constexpr std::uint32_t p_m = 4;
inline constexpr std::uint32_t p_g = 5;
inline constexpr std::uint32_t Q0 = 6;
inline constexpr std::uint32_t s_dm = 7;
inline constexpr std::uint32_t mode = 8;
inline constexpr std::uint32_t E_damping = 9;
inline constexpr std::uint32_t W_input = 10;
inline constexpr std::uint32_t kFirstParameter = 100;
}  // namespace vr

/// Whether a configuration key is an FMU parameter: every numeric key
/// (dimension neither choice nor text) except those of the prescribed motion
/// and of the output sampling of `isusim transient` (in a co-simulation the
/// master owns the motion and the communication points); the travel keys
/// motion.full_jounce and motion.full_rebound are parameters (the model is
/// checked over the travel).
bool is_fmu_parameter(const config::KeySpec& key);

/// The FMI unit name of a dimension's SI unit ("m^3/s" -> "m3/s"); empty for
/// dimensionless values and counts.
std::string fmi_unit(units::Dimension dim);

/// The variables for a configuration (`cfg` resolved; its resolved
/// parameters give the start values of derived keys), in value-reference order.
/// @throws InputError if the configuration does not resolve.
std::vector<Variable> fmu_variables(const config::Config& cfg);

/// The valve modes as the mode output numbers them (0 closed, 1 jounce
/// loading, ...), for the documentation in the model description.
std::string mode_numbering();

}  // namespace isusim::fmu
