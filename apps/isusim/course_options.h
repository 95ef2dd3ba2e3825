// The options that lay out a course (terrain/course.h), shared by the commands
// that drive over one: --length, --seed, --spacing, --run-up,
// --detrend-length, --max-gap.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "isusim/terrain/course.h"

namespace isusim::cli {

struct CourseOptionText {
  std::string length;
  std::string seed;
  std::string spacing;
  std::string run_up;
  std::string detrend_length;
  std::string max_gap;
};

/// Adds the options to a command (text, parsed by parse_course_options).
void add_course_options(CLI::App* command, CourseOptionText& text);

/// The options in SI; absent ones keep the defaults of terrain::CourseOptions.
/// @throws InputError naming the option.
terrain::CourseOptions parse_course_options(const CourseOptionText& text);

}  // namespace isusim::cli
