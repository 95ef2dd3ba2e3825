// isusim sweep: the Cartesian product of --vary axes, one cycle per case.
// Rows are streamed to OUT/sweep.csv as they complete (in case order); a case
// that fails is a row with its reason (exit status 4); SIGINT/SIGTERM stop the
// sweep at a row boundary (the rows so far are kept, exit status 128 + N).
#include <algorithm>
#include <fmt/format.h>
#include <iostream>
#include <thread>
#include <unistd.h>

#include "cli_common.h"
#include "isusim/core/error.h"

namespace isusim::cli {
namespace {

// Thrown by the row sink when a signal arrived: run_sweep stops its workers.
struct SweepInterrupted {
  int signal;
};

struct CaseFailure {
  long long index;
  std::string reason;
};

constexpr std::size_t kFailuresShown = 5;

}  // namespace

void add_sweep_command(CLI::App& app) {
  auto opts = std::make_shared<CommonOptions>();
  auto vary = std::make_shared<std::vector<std::string>>();
  auto threads = std::make_shared<int>(static_cast<int>(std::max(1U, std::thread::hardware_concurrency())));
  CLI::App* cmd = app.add_subcommand("sweep", "parametric study: a cycle for every combination of --vary values");
  add_common_options(cmd, *opts);
  cmd->add_option("--vary", *vary,
                  "KEY=FROM:TO:COUNT or KEY=V1,V2,..., e.g. --vary damper.orifice_diameter=\"3 mm:6 mm:13\" "
                  "(repeatable: one axis each)")
      ->required();
  cmd->add_option("--threads", *threads, "worker threads (default: all cores)");
  cmd->callback([opts, vary, threads]() {
    if (!(*threads >= 1 && *threads <= 1024)) {
      throw InputError(fmt::format("--threads = {}: must be from 1 to 1024", *threads));
    }
    std::vector<SweepAxis> axes;
    for (const auto& v : *vary) axes.push_back(parse_sweep_axis(v));
    const config::Config base = load_config(*opts);
    base.resolve();  // the base itself must be valid
    check_sweep_axes(base, axes);
    const std::size_t total = sweep_case_count(axes);
    if (total > 10000000) throw InputError(fmt::format("--vary: {} cases is more than the 10000000 allowed", total));

    const std::vector<std::string> columns = sweep_columns(axes);
    const std::size_t status_col = 1 + axes.size();
    const auto error_it = std::find(columns.begin(), columns.end(), "error");
    const std::size_t error_col = static_cast<std::size_t>(error_it - columns.begin());
    std::string header;
    for (std::size_t i = 0; i < columns.size(); ++i) header += (i ? "," : "") + columns[i];

    const GracefulStop graceful;  // a signal stops the sweep at the next row
    OutputStream csv(opts->out_dir, "sweep.csv");
    csv.write(header + "\n");
    const bool tty = isatty(STDERR_FILENO) != 0;
    std::size_t ok = 0;
    std::size_t failed = 0;
    std::vector<CaseFailure> failures;
    int stopped_by = 0;
    try {
      run_sweep(
          base, axes, *threads,
          [&](const std::vector<Cell>& row) {
            if (const int sig = interrupt_signal()) throw SweepInterrupted{sig};
            csv.write(sweep_csv_line(row, columns) + "\n");
            if (std::get<std::string>(row[status_col]) == "ok") {
              ++ok;
            } else {
              ++failed;
              if (failures.size() < kFailuresShown && error_col < row.size()) {
                const auto* reason = std::get_if<std::string>(&row[error_col]);
                failures.push_back({static_cast<long long>(std::get<double>(row[0])), reason ? *reason : ""});
              }
            }
          },
          [&](std::size_t done, std::size_t n) {
            if (!tty) return;
            const int width = 40;
            const int filled = static_cast<int>(width * done / n);
            std::cerr << fmt::format("\r[{:<{}}] {}/{}", std::string(static_cast<std::size_t>(filled), '#'), width,
                                     done, n)
                      << (done == n ? "\n" : "") << std::flush;
          });
    } catch (const SweepInterrupted& s) {
      stopped_by = s.signal;
      if (tty) std::cerr << "\n";
    }
    const std::string path = csv.commit();  // complete up to the last row written

    nlohmann::ordered_json summary{{"cases", total}, {"done", ok + failed}, {"ok", ok},
                                   {"failed", failed}, {"threads", *threads}, {"file", path}};
    if (stopped_by != 0) {
      summary["interrupted_by"] = signal_name(stopped_by);
      mark_interrupted(stopped_by);
    } else if (failed > 0) {
      set_exit_status(exit_failed_cases);
    }
    StudyResult result;
    result.summary = std::move(summary);
    finish(*opts, "sweep", result);

    if (failed > 0) {
      std::cerr << fmt::format("isusim: {} of {} cases failed (status = error in {}); the first {}:\n", failed,
                               ok + failed, path, failures.size());
      for (const auto& f : failures) std::cerr << fmt::format("  case {}: {}\n", f.index, f.reason);
    }
    if (stopped_by != 0) {
      std::cerr << fmt::format("isusim: interrupted by {} after {} of {} cases; {} holds the rows written so far\n",
                               signal_name(stopped_by), ok + failed, total, path);
    }
  });
}

}  // namespace isusim::cli
