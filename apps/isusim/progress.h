// Progress of a long run on stderr (optimize, tolerance, fit): a bar redrawn
// in place on a terminal, otherwise one line per step of the run (at most one
// per percent of the total, so that a log stays short). Silent with --quiet.
#pragma once

#include <cstddef>
#include <mutex>
#include <string>

namespace isusim::cli {

class Progress {
 public:
  /// `label` starts each line ("tolerance"); `unit` names a step ("evaluations").
  Progress(std::string label, std::string unit, bool quiet);
  /// Reports `done` of `total` steps with a note (the best value so far).
  /// Thread-safe.
  void operator()(std::size_t done, std::size_t total, const std::string& note);
  /// Ends the bar's line on a terminal.
  void finish();

 private:
  std::string label_;
  std::string unit_;
  bool quiet_;
  bool tty_;
  long last_percent_ = -1;
  bool drawn_ = false;
  std::mutex mu_;
};

}  // namespace isusim::cli
