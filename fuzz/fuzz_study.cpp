// libFuzzer target: the design-study reader (parse_study_toml) and the checks
// of each command (check_study, which resolves the configuration at the start
// values and every override). Bad input must be an InputError; an accepted
// study must have finite values, bounds in order and registered metrics.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string_view>

#include "isusim/core/error.h"
#include "isusim/design/study.h"
#include "isusim/studies/registry.h"

namespace {

[[noreturn]] void fail(const char* what) {
  std::fprintf(stderr, "fuzz_study: %s\n", what);
  std::abort();
}

void check_ref(const isusim::design::MetricRef& r) {
  const isusim::RegisteredStudy* s = isusim::find_study(r.study);
  if (s == nullptr || !isusim::has_metric(*s, r.metric)) fail("accepted an unregistered study or metric");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace isusim::design;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  Study s;
  try {
    s = parse_study_toml(text, "fuzz.toml", "/nonexistent");
  } catch (const isusim::InputError&) {
    return 0;
  }
  for (const Variable& v : s.variables) {
    if (v.lower_si && !(*v.lower_si < *v.upper_si)) fail("bounds out of order accepted");
    for (const auto& x : {v.lower_si, v.upper_si, v.start_si, v.mean_si, v.sigma_si}) {
      if (x && !std::isfinite(*x)) fail("non-finite value accepted");
    }
    if (v.sigma_si && !(*v.sigma_si > 0)) fail("non-positive sigma accepted");
  }
  for (const auto& o : s.objectives) {
    check_ref(o.ref);
    if (!std::isfinite(o.target_si) || !(o.weight > 0)) fail("bad target or weight accepted");
  }
  for (const auto& c : s.constraints) {
    check_ref(c.ref);
    if (!std::isfinite(c.limit_si)) fail("non-finite limit accepted");
  }
  for (const auto& m : s.metrics) check_ref(m.ref);
  if (s.variables.size() > 8) return 0;  // bounded work per input
  for (const Command c : {Command::optimize, Command::tolerance, Command::fit}) {
    try {
      check_study(s, study_config(s, isusim::config::Config::defaults()), c);
    } catch (const isusim::InputError&) {
    }
  }
  return 0;
}
