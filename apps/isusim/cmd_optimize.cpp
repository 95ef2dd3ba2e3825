// isusim optimize: the variables of a design study that meet its objectives
// under its constraints (NLopt; docs/design.md).
#include <fmt/format.h>
#include <iostream>

#include "design_options.h"
#include "isusim/design/optimize.h"
#include "progress.h"

namespace isusim::cli {

void add_optimize_command(CLI::App& app) {
  auto o = std::make_shared<DesignOptions>();
  auto opt = std::make_shared<design::OptimizeOptions>();
  auto method = std::make_shared<std::string>("cobyla");
  CLI::App* cmd = app.add_subcommand("optimize", "design by target: the variables that meet the study's objectives "
                                                 "under its constraints (NLopt)");
  add_design_options(cmd, *o);
  cmd->add_flag("--global", opt->global, "global search (DIRECT-L over the whole range), then local refinement");
  cmd->add_option("--method", *method, "local method: cobyla (constraints) or bobyqa (constraints as penalties)")
      ->capture_default_str();
  cmd->add_option("--max-evals", opt->max_evaluations, "evaluation budget of one optimisation")->capture_default_str();
  cmd->add_option("--xtol", opt->xtol, "stop when a step is below this fraction of each variable's range")
      ->capture_default_str();
  cmd->add_option("--ftol", opt->ftol, "also stop when the objective changes by less than this between steps (0: off)")
      ->capture_default_str();
  cmd->add_option("--pareto", opt->pareto_points, "two objectives: N points of the Pareto front (epsilon-constraint)");
  cmd->callback([o, opt, method]() {
    const LoadedStudy s = load_study(*o);
    design::OptimizeOptions options = *opt;
    options.method = design::parse_local_method(*method, "--method");
    options.threads = o->threads;
    Progress progress("optimize", "evaluations", o->quiet);
    const design::OptimizeResult r = design::optimize_study(
        s.study, s.config, options, [&](std::size_t d, std::size_t t, const std::string& n) { progress(d, t, n); });
    progress.finish();
    const std::string toml = write_file(o->common.out_dir, "optimum.toml", r.optimum_toml);
    finish_design(*o, "optimize", r.result, static_cast<std::size_t>(r.failed_evaluations));
    if (!o->common.json) std::cout << "wrote " << toml << "\n";
  });
}

}  // namespace isusim::cli
