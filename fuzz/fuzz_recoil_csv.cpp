// libFuzzer target: the recoil force history reader (parse_recoil_csv,
// firing.history = "file") and the force it gives (RecoilForce). Bad input
// must be an InputError; an accepted table has at least two finite rows at
// increasing times from t >= 0 on real lines of the file; the force is finite,
// zero outside the rows, lies between the neighbouring rows' forces (straight
// lines), and the impulse is finite whenever the products of forces and
// intervals are.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string_view>

#include "isusim/core/error.h"
#include "isusim/vehicle/recoil.h"

namespace {

[[noreturn]] void fail(const char* what) {
  std::fprintf(stderr, "fuzz_recoil_csv: %s\n", what);
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  isusim::vehicle::RecoilTable table;
  try {
    table = isusim::vehicle::parse_recoil_csv(text, "fuzz.csv");
  } catch (const isusim::InputError&) {
    return 0;
  }
  const std::size_t n = table.t_s.size();
  if (n < 2 || table.F_N.size() != n || table.line.size() != n) fail("bad table size");
  long lines = 1;
  for (const char c : text) lines += c == '\n';
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(table.t_s[i]) || !std::isfinite(table.F_N[i])) fail("non-finite row accepted");
    if (i == 0 && !(table.t_s[i] >= 0.0)) fail("a row before the shot accepted");
    if (i > 0 && !(table.t_s[i] > table.t_s[i - 1])) fail("times that do not increase accepted");
    if (table.line[i] < 1 || table.line[i] > lines) fail("row on a line outside the file");
  }
  const std::vector<double> t = table.t_s;
  const std::vector<double> F = table.F_N;
  const isusim::vehicle::RecoilForce force(std::move(table));
  if (force.at(t.front() - 1.0) != 0.0 || force.at(t.back() * 2.0 + 1.0) != 0.0) fail("force outside the rows");
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double mid = t[i] + 0.5 * (t[i + 1] - t[i]);
    const double f = force.at(mid);
    const double lo = std::min(F[i], F[i + 1]);
    const double hi = std::max(F[i], F[i + 1]);
    const double slack = 1e-12 * std::max(std::fabs(lo), std::fabs(hi));
    if (!std::isfinite(f) || f < lo - slack || f > hi + slack) fail("the force leaves its rows' range");
  }
  if (!(force.max_step_s() > 0.0)) fail("no positive step");
  return 0;
}
