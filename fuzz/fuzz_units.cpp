// libFuzzer target: the unit parser, units::parse_quantity, with each
// dimension. The first byte selects the dimension, the rest is the text. Bad
// input must be an InputError; an accepted value must be finite and print
// (format_quantity) as text that parses back to it within the 12 printed digits.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "isusim/core/error.h"
#include "isusim/core/units.h"

namespace {

using isusim::units::Dimension;
constexpr Dimension kDimensions[] = {
    Dimension::dimensionless, Dimension::count,     Dimension::length,   Dimension::angle,
    Dimension::pressure,      Dimension::force,     Dimension::density,  Dimension::flow,
    Dimension::frequency,     Dimension::velocity,  Dimension::time,     Dimension::temperature,
    Dimension::energy,        Dimension::power,     Dimension::stiffness, Dimension::choice,
    Dimension::volume,
};
constexpr std::size_t kCount = sizeof(kDimensions) / sizeof(kDimensions[0]);

[[noreturn]] void fail(const char* what, const std::string& detail) {
  std::fprintf(stderr, "fuzz_units: %s: %s\n", what, detail.c_str());
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const Dimension dim = kDimensions[data[0] % kCount];
  const std::string_view text(reinterpret_cast<const char*>(data + 1), size - 1);
  double x = 0;
  try {
    x = isusim::units::parse_quantity(text, dim, "fuzz.key");
  } catch (const isusim::InputError& e) {
    if (std::string_view(e.what()).find("fuzz.key") == std::string_view::npos) fail("message without the key", e.what());
    return 0;
  }
  if (!std::isfinite(x)) fail("non-finite value accepted", std::string(text));
  // Round trip through the display unit (12 significant digits); values whose
  // display would overflow are out of any configuration range.
  if (std::fabs(x) > 1e290) return 0;
  const std::string shown = isusim::units::format_quantity(x, dim);
  double y = 0;
  try {
    y = isusim::units::parse_quantity(shown, dim, "fuzz.key");
  } catch (const isusim::InputError& e) {
    fail("a printed quantity does not parse back", shown + " (" + e.what() + ")");
  }
  const double tol = 1e-11 * std::fmax(std::fabs(x), dim == Dimension::temperature ? 300.0 : 0.0) + 1e-300;
  if (!(std::fabs(y - x) <= tol)) fail("round trip changed the value", std::string(text) + " -> " + shown);
  return 0;
}
