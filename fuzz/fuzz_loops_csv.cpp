// libFuzzer target: the loop CSV reader (parse_loops_csv) and the sampled
// motion of each test (the PCHIP velocity). Bad input must be an InputError;
// accepted tests have at least four finite samples at increasing times, on
// real lines of the file, and a finite velocity at every sample.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string_view>

#include "isusim/core/error.h"
#include "isusim/design/loops.h"
#include "isusim/motion/motion.h"

namespace {

[[noreturn]] void fail(const char* what) {
  std::fprintf(stderr, "fuzz_loops_csv: %s\n", what);
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  isusim::design::LoopData loops;
  try {
    loops = isusim::design::parse_loops_csv(text, "fuzz.csv");
  } catch (const isusim::InputError&) {
    return 0;
  }
  if (loops.tests.empty()) fail("accepted a file without tests");
  long lines = 1;
  for (const char c : text) lines += c == '\n';
  for (const auto& t : loops.tests) {
    if (t.t_s.size() < 4) fail("accepted a test with fewer than four samples");
    for (std::size_t i = 0; i < t.t_s.size(); ++i) {
      if (!std::isfinite(t.t_s[i]) || !std::isfinite(t.W_D_m[i]) || !std::isfinite(t.F_w_N[i])) fail("non-finite");
      if (i > 0 && !(t.t_s[i] > t.t_s[i - 1])) fail("times that do not increase accepted");
      if (t.lines[i] < 1 || t.lines[i] > lines) fail("sample on a line outside the file");
    }
    try {
      const isusim::SampledMotion m = isusim::sampled_motion(t.t_s, t.W_D_m, t.name);
      for (const double v : m.V_m_s) {
        // Finite unless the data's slopes overflow (differences of huge numbers over tiny times).
        if (!std::isfinite(v) && std::isfinite(t.W_D_m.back() - t.W_D_m.front())) {
          bool steep = false;
          for (std::size_t i = 1; i < t.t_s.size(); ++i) {
            steep = steep || !std::isfinite((t.W_D_m[i] - t.W_D_m[i - 1]) / (t.t_s[i] - t.t_s[i - 1]));
          }
          if (!steep) fail("non-finite velocity from finite slopes");
        }
      }
    } catch (const isusim::InputError&) {
      fail("a test the reader accepted is not a sampled motion");
    }
  }
  return 0;
}
