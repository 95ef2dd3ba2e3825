#include "design_options.h"

#include <fmt/format.h>
#include <iostream>
#include <thread>

#include "isusim/core/error.h"

namespace isusim::cli {

void add_design_options(CLI::App* command, DesignOptions& o) {
  add_common_options(command, o.common);
  command->add_option("study", o.study_file, "design study (TOML, docs/design.md)")->required();
  o.threads = static_cast<int>(std::max(1U, std::thread::hardware_concurrency()));
  command->add_option("--threads", o.threads, "worker threads (default: all cores; results do not depend on it)");
  command->add_flag("--quiet", o.quiet, "no progress on stderr");
}

LoadedStudy load_study(const DesignOptions& o) {
  if (!(o.threads >= 1 && o.threads <= 1024)) {
    throw InputError(fmt::format("--threads = {}: must be from 1 to 1024", o.threads));
  }
  LoadedStudy s;
  const config::Config base = load_config(o.common);
  s.study = design::read_study_file(o.study_file);
  s.config = design::study_config(s.study, base);
  return s;
}

void finish_design(const DesignOptions& o, std::string_view command, const StudyResult& r, std::size_t failed) {
  if (failed > 0) {
    std::cerr << fmt::format("isusim {}: {} evaluation(s) failed (their rows say why); exit status 4\n", command, failed);
    set_exit_status(exit_failed_cases);
  }
  finish(o.common, command, r);
}

}  // namespace isusim::cli
