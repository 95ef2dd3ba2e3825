// isusim cycle / static: the quasi-static wheel-motion cycle (docs/model.md §7) and
// the unit's undamped spring characteristic.
#include <fmt/format.h>

#include "cli_common.h"
#include "isusim/core/error.h"
#include "isusim/design/loops.h"

namespace isusim::cli {

void add_cycle_command(CLI::App& app) {
  auto opts = std::make_shared<CommonOptions>();
  auto no_samples = std::make_shared<bool>(false);
  CLI::App* cmd = app.add_subcommand("cycle", "one wheel-motion cycle: wheel-force orbit, events, damping energy");
  add_common_options(cmd, *opts);
  cmd->add_flag("--no-samples", *no_samples, "write only the events and the summary");
  // Synthetic rig loops (docs/design.md): OUT/loops.csv for `isusim fit`.
  auto loops = std::make_shared<bool>(false);
  auto plan = std::make_shared<design::LoopPlan>();
  auto frequencies = std::make_shared<std::string>("0.5 Hz,1 Hz");
  auto amplitudes = std::make_shared<std::string>("1");
  cmd->add_flag("--bench-loops", *loops, "write synthetic rig loops OUT/loops.csv (test, t_s, W_D_m, F_w_N): the "
                                         "configured motion per test, the unit along it, force noise");
  cmd->add_option("--frequencies", *frequencies, "with --bench-loops: one test per frequency")->capture_default_str();
  cmd->add_option("--amplitudes", *amplitudes, "with --bench-loops: travel scales (each test at every frequency)")
      ->capture_default_str();
  cmd->add_option("--periods", plan->periods, "with --bench-loops: periods per test")->capture_default_str();
  cmd->add_option("--samples-per-period", plan->samples_per_period, "with --bench-loops: samples per period")
      ->capture_default_str();
  cmd->add_option("--noise", plan->noise, "with --bench-loops: force noise / the test's largest |F_w|")
      ->capture_default_str();
  cmd->add_option("--seed", plan->seed, "with --bench-loops: seed of the noise")->capture_default_str();
  cmd->callback([opts, no_samples, loops, plan, frequencies, amplitudes]() {
    const config::Config c = load_config(*opts);
    if (*loops) {
      design::LoopPlan p = *plan;
      const auto list = [](const std::string& text, units::Dimension dim, std::string_view option) {
        std::vector<double> out;
        std::string_view rest = text;
        while (true) {
          const auto comma = rest.find(',');
          out.push_back(parse_option_quantity(std::string(rest.substr(0, comma)), dim, option));
          if (comma == std::string_view::npos) break;
          rest.remove_prefix(comma + 1);
        }
        return out;
      };
      p.frequencies_Hz = list(*frequencies, units::Dimension::frequency, "--frequencies");
      p.amplitude_scales = list(*amplitudes, units::Dimension::dimensionless, "--amplitudes");
      finish(*opts, "loops", design::loops_study(design::synthesize_loops(c, p), p));
      return;
    }
    finish(*opts, "cycle", cycle_study(c.resolve(), !*no_samples));
  });
}

void add_static_command(CLI::App& app) {
  auto opts = std::make_shared<CommonOptions>();
  auto points = std::make_shared<int>(201);
  auto load = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand("static", "undamped wheel force, gas pressure, piston travel over the wheel travel");
  add_common_options(cmd, *opts);
  cmd->add_option("--points", *points, "points from full rebound to full jounce")->capture_default_str();
  cmd->add_option("--load", *load, "a wheel load, e.g. \"35 kN\": the static position (ride height) under it");
  cmd->callback([opts, points, load]() {
    if (!(*points >= 2 && *points <= 1000000)) {
      throw InputError(fmt::format("--points = {}: must be from 2 to 1000000", *points));
    }
    std::optional<double> load_N;
    if (!load->empty()) load_N = parse_option_quantity(*load, units::Dimension::force, "--load");
    finish(*opts, "static", static_study(load_config(*opts).resolve(), *points, load_N));
  });
}

}  // namespace isusim::cli
