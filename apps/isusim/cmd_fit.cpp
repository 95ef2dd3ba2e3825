// isusim fit: a study's variables fitted to measured force-displacement loops
// of a unit rig (Ceres; docs/design.md).
#include <fmt/format.h>
#include <iostream>

#include "design_options.h"
#include "isusim/core/error.h"
#include "isusim/design/fit.h"
#include "progress.h"

namespace isusim::cli {

void add_fit_command(CLI::App& app) {
  auto o = std::make_shared<DesignOptions>();
  auto loops = std::make_shared<std::string>();
  auto opt = std::make_shared<design::FitOptions>();
  auto loss = std::make_shared<std::string>();
  auto loss_scale = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand("fit", "fit a study's variables to measured force-displacement loops (Ceres)");
  cmd->add_option("loops", *loops, "loop CSV: test, t_s, W_D_m, F_w_N (docs/design.md)")->required();
  add_design_options(cmd, *o);
  cmd->add_option("--loss", *loss, "robust loss: none, huber, cauchy or soft_l1 (default: the study's [fit] loss)");
  cmd->add_option("--loss-scale", *loss_scale, "residual scale of the robust loss, e.g. \"500 N\"");
  cmd->add_option("--max-iterations", opt->max_iterations, "Ceres iterations")->capture_default_str();
  cmd->callback([o, loops, opt, loss, loss_scale]() {
    const LoadedStudy s = load_study(*o);
    const design::LoopData data = design::read_loops_file(*loops);
    design::FitOptions options = *opt;
    options.threads = o->threads;
    if (!loss->empty()) options.loss = design::parse_loss(*loss, "--loss");
    if (!loss_scale->empty()) {
      options.loss_scale_N = parse_option_quantity(*loss_scale, units::Dimension::force, "--loss-scale");
    }
    Progress progress("fit", "iterations", o->quiet);
    const design::FitResult r = design::fit_study(
        s.study, s.config, data, options, [&](std::size_t d, std::size_t t, const std::string& n) { progress(d, t, n); });
    progress.finish();
    const std::string toml = write_file(o->common.out_dir, "fitted.toml", r.fitted_toml);
    finish_design(*o, "fit", r.result, 0);
    if (!o->common.json) std::cout << "wrote " << toml << "\n";
  });
}

}  // namespace isusim::cli
