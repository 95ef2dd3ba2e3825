#include "course_options.h"

#include <charconv>
#include <fmt/format.h>
#include <limits>

#include "cli_common.h"
#include "isusim/core/error.h"
#include "isusim/core/units.h"

namespace isusim::cli {

void add_course_options(CLI::App* command, CourseOptionText& t) {
  command->add_option("--length", t.length, "course length, e.g. 500m or \"2 km\" (a profile file: default its own)");
  command->add_option("--seed", t.seed, "seed of the random phases, a whole number (default 1)");
  command->add_option("--spacing", t.spacing, "knot spacing of generated courses and of the statistics (default 0.05m)");
  command->add_option("--run-up", t.run_up, "halfround: flat ground before the obstacle (default 10m)");
  command->add_option("--detrend-length", t.detrend_length,
                      "base length of the moving-average detrend of the RMS elevation (default 10ft)");
  command->add_option("--max-gap", t.max_gap, "profile file: the longest step allowed between rows (default 0.5m)");
}

terrain::CourseOptions parse_course_options(const CourseOptionText& t) {
  using units::Dimension;
  terrain::CourseOptions o;
  if (!t.length.empty()) o.length_m = parse_option_quantity(t.length, Dimension::length, "--length");
  if (!t.spacing.empty()) o.spacing_m = parse_option_quantity(t.spacing, Dimension::length, "--spacing");
  if (!t.run_up.empty()) o.run_up_m = parse_option_quantity(t.run_up, Dimension::length, "--run-up");
  if (!t.detrend_length.empty()) {
    o.detrend_length_m = parse_option_quantity(t.detrend_length, Dimension::length, "--detrend-length");
  }
  if (!t.max_gap.empty()) o.max_gap_m = parse_option_quantity(t.max_gap, Dimension::length, "--max-gap");
  if (!t.seed.empty()) {
    std::uint64_t seed = 0;
    const char* first = t.seed.data();
    const char* last = first + t.seed.size();
    const auto [end, ec] = std::from_chars(first, last, seed);
    if (ec != std::errc() || end != last) {
      throw InputError(fmt::format("--seed = \"{}\": must be a whole number from 0 to {}", excerpt(t.seed),
                                   std::numeric_limits<std::uint64_t>::max()));
    }
    o.seed = seed;
  }
  return o;
}

}  // namespace isusim::cli
