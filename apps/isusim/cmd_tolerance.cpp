// isusim tolerance: the spread of a study's metrics under the tolerances of
// its variables, and the Sobol' indices that say which tolerance matters
// (docs/design.md).
#include <fmt/format.h>

#include "design_options.h"
#include "isusim/design/tolerance.h"
#include "progress.h"

namespace isusim::cli {

void add_tolerance_command(CLI::App& app) {
  auto o = std::make_shared<DesignOptions>();
  auto opt = std::make_shared<design::ToleranceOptions>();
  auto sampling = std::make_shared<std::string>("sobol");
  auto no_sensitivity = std::make_shared<bool>(false);
  CLI::App* cmd = app.add_subcommand("tolerance", "tolerance analysis: metrics' distribution and Sobol' sensitivity "
                                                  "indices under the variables' tolerances");
  add_design_options(cmd, *o);
  cmd->add_option("--samples", opt->samples, "samples n (the sensitivity indices cost n (k + 2) evaluations)")
      ->capture_default_str();
  cmd->add_option("--seed", opt->seed, "seed of the sampling and the bootstrap")->capture_default_str();
  cmd->add_option("--sampling", *sampling, "sobol or lhs (Latin hypercube)")->capture_default_str();
  cmd->add_flag("--no-sensitivity", *no_sensitivity, "only the distribution (n evaluations)");
  cmd->add_option("--bootstrap", opt->bootstrap, "bootstrap resamples of the indices' intervals")->capture_default_str();
  cmd->add_option("--confidence", opt->confidence, "probability of those intervals")->capture_default_str();
  cmd->add_option("--bins", opt->bins, "histogram bins per metric")->capture_default_str();
  cmd->callback([o, opt, sampling, no_sensitivity]() {
    const LoadedStudy s = load_study(*o);
    design::ToleranceOptions options = *opt;
    options.sampling = design::parse_sampling(*sampling, "--sampling");
    options.sensitivity = !*no_sensitivity;
    options.threads = o->threads;
    Progress progress("tolerance", "evaluations", o->quiet);
    const design::ToleranceResult r = design::tolerance_study(
        s.study, s.config, options, [&](std::size_t d, std::size_t t, const std::string& n) { progress(d, t, n); });
    progress.finish();
    finish_design(*o, "tolerance", r.result, r.failed_evaluations);
  });
}

}  // namespace isusim::cli
