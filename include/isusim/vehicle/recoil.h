// The gun's recoil force along the barrel (docs/model.md §14, "Gun firing"):
// a half-sine of an impulse over a duration, or a force history from a CSV
// file (firing.file: a header t_s,F_N; rows of time from the shot, increasing,
// the first >= 0, and force, N) joined by straight lines and zero before its
// first row and after its last. Immutable once built.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "isusim/config/vehicle_params.h"

namespace isusim::vehicle {

/// The rows of a force history file.
struct RecoilTable {
  std::string source;         ///< the file, for messages
  std::vector<double> t_s;    ///< strictly increasing, the first >= 0
  std::vector<double> F_N;    ///< finite
  std::vector<long> line;     ///< the line of each row in the file (1-based)
};

/// Parses the text of a force history; `source` names it in messages.
/// @throws InputError naming the row and line: no header, a missing column,
///         a cell that is not a finite number, a time that does not increase
///         or is negative, fewer than two rows, no rows at all.
RecoilTable parse_recoil_csv(std::string_view text, std::string_view source);

/// @throws InputError as parse_recoil_csv, or if the file cannot be read.
RecoilTable read_recoil_file(const std::string& path);

class RecoilForce {
 public:
  RecoilForce() = default;
  /// The half-sine of `f`, or the history of f.file (read here).
  /// @throws InputError as read_recoil_file.
  explicit RecoilForce(const FiringParams& f);
  /// From a parsed table. @throws InputError as parse_recoil_csv for a table not built by it.
  explicit RecoilForce(RecoilTable table);

  /// The force along the barrel at t (from the shot), N; positive pushes the
  /// trunnion rearward. Zero before the shot and after the history ends.
  double at(double t_s) const;
  /// Its time integral, N s (the half-sine's J; a file's trapezoid sum, exact
  /// for the straight lines joining its rows).
  double impulse_N_s() const { return impulse_N_s_; }
  /// The time after which the force is zero, s.
  double end_s() const { return end_s_; }
  /// The longest integration step that resolves the history, s: a tenth of
  /// the half-sine, or the shortest interval of a file's rows.
  double max_step_s() const { return max_step_s_; }
  double peak_N() const { return peak_N_; }
  /// "half-sine" or the file's source.
  const std::string& source() const { return source_; }

 private:
  RecoilHistoryKind kind_ = RecoilHistoryKind::half_sine;
  double impulse_N_s_ = 0;
  double duration_s_ = 0;     ///< the half-sine's
  double end_s_ = 0;
  double max_step_s_ = 0;
  double peak_N_ = 0;
  std::string source_;
  RecoilTable table_;
};

}  // namespace isusim::vehicle
