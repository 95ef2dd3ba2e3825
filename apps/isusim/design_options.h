// Options shared by the design commands (optimize, tolerance, fit): the study
// file, --threads, --quiet, and the study's configuration (the common options,
// --plot among them, from cli_common.h).
#pragma once

#include <memory>
#include <string>

#include "cli_common.h"
#include "isusim/design/study.h"

namespace isusim::cli {

struct DesignOptions {
  CommonOptions common;
  std::string study_file;
  int threads = 1;
  bool quiet = false;
};

/// Adds the common options, STUDY (positional), --threads and --quiet.
void add_design_options(CLI::App* command, DesignOptions& o);

/// The study and its configuration: the base (built-in, -c, --set), then the
/// study's config files and [set]. @throws InputError naming the entry.
struct LoadedStudy {
  design::Study study;
  config::Config config = config::Config::empty();
};
LoadedStudy load_study(const DesignOptions& o);

/// Exit status 4 if `failed` evaluations > 0, then finish(): the tables, the
/// summary, the manifest, the figures with --plot.
void finish_design(const DesignOptions& o, std::string_view command, const StudyResult& r, std::size_t failed);

}  // namespace isusim::cli
