// The studies of isusim, shared by the command line and the Python package:
// each turns validated parameters into tables (CSV columns) and a summary
// (JSON object) with the key names of the command reference.
#pragma once

#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "isusim/config/config.h"
#include "isusim/quasistatic/cycle.h"
#include "isusim/config/params.h"
#include "isusim/io/table.h"

namespace isusim {

struct StudyResult {
  nlohmann::ordered_json summary;
  std::map<std::string, Table> tables;  ///< file stem -> table ("spring", "damper", "cycle", "events", ...)
};

/// The files of a result, as the command `command` writes them into its folder:
/// each table as <stem>.csv, then the summary as <command>.json (indented, a
/// final newline). Shared by the command line and isusim.distributed, whose
/// files are byte for byte the same. @throws NumericalError as Table::write_csv.
std::vector<std::pair<std::string, std::string>> result_files(std::string_view command, const StudyResult& result);

/// The disc-spring stack: characteristic from free to flat (`points` rows),
/// pre-load, flat force, stresses; with `at_deflection_m`, one spring evaluated there.
StudyResult spring_study(const UnitParams& p, std::optional<double> at_deflection_m = std::nullopt, int points = 201);

/// The damper's p-Q characteristic swept 0 -> +Qmax -> 0 -> -Qmax -> 0
/// (`points_per_leg` steps per leg) through the valve state; Qmax defaults to 1.2
/// times the larger choking flow. With `at_flow_m3_s`, the steady branches there.
StudyResult damper_study(const UnitParams& p, std::optional<double> max_flow_m3_s = std::nullopt,
                         std::optional<double> at_flow_m3_s = std::nullopt, int points_per_leg = 400);

/// The quasi-static cycle: samples (if `keep_samples`), events and summary.
StudyResult cycle_study(const UnitParams& p, bool keep_samples = true);

/// Summary object of a cycle (the JSON keys of `isusim cycle`).
nlohmann::ordered_json cycle_summary_json(const UnitModel& m, const CycleResult& r);

/// The undamped spring characteristic over the travel; with `load_N`, the
/// static position (ride height) under that wheel load, the gas settled at the
/// charge temperature (docs/model.md §3).
/// @throws InputError if the unit cannot carry the load within its travel.
StudyResult static_study(const UnitParams& p, int points = 201, std::optional<double> load_N = std::nullopt);

/// One swept key and its values as text ("3 mm", ...).
struct SweepAxis {
  std::string key;
  std::vector<std::string> values;
  std::string origin = "--vary";  ///< where the axis was given, for messages ("--vary", "sweep(vary=...)")
};

/// Parses "KEY=3 mm:6 mm:13" (inclusive range, count) or "KEY=0.5 Hz,0.7 Hz";
/// `origin` names where it was given in messages and in the cases' values.
/// @throws InputError naming the key on a malformed range or list.
SweepAxis parse_sweep_axis(std::string_view option, std::string_view origin = "--vary");

/// Checks the axes before any work: each key once, no two keys that override
/// each other (gas.static_load and gas.charge_pressure), and each key applicable
/// under the base's choices unless an axis varies them.
/// @throws InputError naming the key(s).
void check_sweep_axes(const config::Config& base, const std::vector<SweepAxis>& axes);

/// Column names of the sweep table for these axes.
std::vector<std::string> sweep_columns(const std::vector<SweepAxis>& axes);

/// The row of case `index` of the product (the last axis varies fastest): the
/// case number, the axes' values in SI (choice words as text), then the status
/// and results, or status "error" and the message (the result cells empty).
std::vector<Cell> sweep_case(const config::Config& base, const std::vector<SweepAxis>& axes, std::size_t index);

/// A sweep row as one line of sweep.csv (no newline): what `isusim sweep`
/// writes and what the distributed sweep's workers return.
/// @throws NumericalError naming the column if a number is not finite.
std::string sweep_csv_line(const std::vector<Cell>& row, const std::vector<std::string>& columns);

/// The cases [first, first + count) of a sweep as the lines of sweep.csv.
struct SweepChunk {
  std::string csv;  ///< one line per case, each ending in "\n", in case order
  std::size_t ok = 0;
  std::size_t failed = 0;
  struct Failure {
    std::size_t index;
    std::string reason;
  };
  std::vector<Failure> failures;  ///< the first `max_failures` failed cases of the chunk
};

/// Computes one chunk of a sweep on the calling thread; the axes must have
/// passed check_sweep_axes. A chunk's lines are those of the same cases of the
/// whole sweep, however the cases are split.
/// @throws InputError if the range is not within the product.
SweepChunk sweep_chunk(const config::Config& base, const std::vector<SweepAxis>& axes, std::size_t first,
                       std::size_t count, std::size_t max_failures = 5);

/// Runs the Cartesian product of the axes over `base` on `threads` threads.
/// Rows are delivered to `sink` in case order (whatever the thread count);
/// memory does not grow with the number of cases. A case that fails is a row
/// with status "error" and the message. `progress(done, total)` is called from
/// the delivering thread.
void run_sweep(const config::Config& base, const std::vector<SweepAxis>& axes, int threads,
               const std::function<void(const std::vector<Cell>&)>& sink,
               const std::function<void(std::size_t, std::size_t)>& progress = {});

/// Number of cases of the product.
std::size_t sweep_case_count(const std::vector<SweepAxis>& axes);

/// Convenience: the whole sweep as a table.
Table sweep_table(const config::Config& base, const std::vector<SweepAxis>& axes, int threads);

}  // namespace isusim
