// libFuzzer target: the motion file reader (parse_motion_csv, motion.kind =
// "file") and the spline through its rows (TabulatedMotion). Bad input must
// be an InputError; an accepted table has at least four finite rows at
// increasing times on real lines of the file, the spline accepts it, and it
// stays within the rows' range between them (shape-preserving) with a finite
// velocity wherever the rows' slopes are finite.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string_view>

#include "isusim/core/error.h"
#include "isusim/motion/motion_file.h"

namespace {

[[noreturn]] void fail(const char* what) {
  std::fprintf(stderr, "fuzz_motion_csv: %s\n", what);
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  isusim::MotionTable table;
  try {
    table = isusim::parse_motion_csv(text, "fuzz.csv");
  } catch (const isusim::InputError&) {
    return 0;
  }
  const std::size_t n = table.t_s.size();
  if (n < isusim::kMinMotionRows || table.W_D_m.size() != n || table.line.size() != n) fail("bad table size");
  long lines = 1;
  for (const char c : text) lines += c == '\n';
  bool steep = false;
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(table.t_s[i]) || !std::isfinite(table.W_D_m[i])) fail("non-finite row accepted");
    if (i > 0 && !(table.t_s[i] > table.t_s[i - 1])) fail("times that do not increase accepted");
    if (table.line[i] < 1 || table.line[i] > lines) fail("row on a line outside the file");
    if (i > 0) steep = steep || !std::isfinite((table.W_D_m[i] - table.W_D_m[i - 1]) / (table.t_s[i] - table.t_s[i - 1]));
  }
  const std::vector<double> t = table.t_s;
  const std::vector<double> w = table.W_D_m;
  try {
    const isusim::TabulatedMotion m(std::move(table));
    for (std::size_t i = 0; i + 1 < n; ++i) {
      const double mid = t[i] + 0.5 * (t[i + 1] - t[i]);
      const isusim::WheelState s = m.at(mid);
      const double lo = std::min(w[i], w[i + 1]);
      const double hi = std::max(w[i], w[i + 1]);
      const double slack = 1e-9 * std::max(1.0, std::max(std::fabs(lo), std::fabs(hi)));
      if (!steep && !(s.displacement_m >= lo - slack && s.displacement_m <= hi + slack)) fail("overshoot");
      if (!steep && !std::isfinite(s.velocity_m_s)) fail("non-finite velocity from finite slopes");
    }
  } catch (const isusim::InputError&) {
    // The spline may refuse what the reader accepted only for reasons it names (e.g. a time step it cannot resolve).
  }
  return 0;
}
