// isusim transient / response: the unit in the time domain (docs/model.md §11):
// the configured wheel motion run through the compressible-oil model, and the
// frequency response to a sine about SP.
#include <algorithm>
#include <fmt/format.h>
#include <thread>

#include "cli_common.h"
#include "isusim/core/error.h"
#include "isusim/studies/transient_study.h"

namespace isusim::cli {

void add_transient_command(CLI::App& app) {
  auto opts = std::make_shared<CommonOptions>();
  auto no_samples = std::make_shared<bool>(false);
  CLI::App* cmd = app.add_subcommand(
      "transient", "the unit in the time domain along the configured motion (motion.kind): samples, valve events, "
                   "energies and their balance");
  add_common_options(cmd, *opts);
  cmd->add_flag("--no-samples", *no_samples, "write only the events and the summary");
  cmd->callback([opts, no_samples]() {
    finish(*opts, "transient", transient_study(load_config(*opts).resolve(), !*no_samples));
  });
}

void add_response_command(CLI::App& app) {
  auto opts = std::make_shared<CommonOptions>();
  auto frequencies = std::make_shared<std::string>(kDefaultResponseFrequencies);
  auto amplitude = std::make_shared<std::string>("10 mm");
  auto threads = std::make_shared<int>(static_cast<int>(std::max(1U, std::thread::hardware_concurrency())));
  CLI::App* cmd = app.add_subcommand(
      "response", "frequency response to a sine about SP: dynamic stiffness, loss angle, energy per cycle, "
                  "equivalent damping, peak forces (the last of simulation.cycles periods)");
  add_common_options(cmd, *opts);
  cmd->add_option("--frequencies", *frequencies,
                  "FROM:TO:COUNT (log-spaced, both ends included) or a list F1,F2,..., e.g. \"0.1 Hz:20 Hz:30\"")
      ->capture_default_str();
  cmd->add_option("--amplitude", *amplitude, "amplitude of the sine, e.g. \"10 mm\"")->capture_default_str();
  cmd->add_option("--threads", *threads, "worker threads (default: all cores)");
  cmd->callback([opts, frequencies, amplitude, threads]() {
    const std::vector<double> f = parse_frequencies(*frequencies, "--frequencies");
    const double A = parse_option_quantity(*amplitude, units::Dimension::length, "--amplitude");
    const UnitParams p = load_config(*opts).resolve();
    finish(*opts, "response", response_study(p, f, A, *threads, "--amplitude"));
  });
}

}  // namespace isusim::cli
