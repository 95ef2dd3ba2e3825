// A measured wheel motion from a CSV file (motion.kind = "file",
// docs/model.md §11): W_D(t) at increasing instants, interpolated by the
// shape-preserving piecewise-cubic Hermite spline (PCHIP: Fritsch-Butland
// slopes, the weighted harmonic mean of the neighbouring secants, zero where
// they change sign), whose derivative is the wheel velocity. Between two
// samples the spline stays within their values (no overshoot), so a motion
// whose samples lie within the travel stays within it.
//
// The file: lines starting with '#' and blank lines are skipped; the first
// other line is the header naming the columns t_s and W_D_m (any order,
// further columns ignored); each following line is one row of numbers (time
// in s, strictly increasing; displacement from SP in m, positive up). Every
// error names the row (counted from the first row after the header) and the
// line of the file.
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "isusim/motion/motion.h"

namespace isusim {

/// The rows of a motion file.
struct MotionTable {
  std::string source;            ///< the file, for messages
  std::vector<double> t_s;       ///< strictly increasing
  std::vector<double> W_D_m;
  std::vector<long> line;        ///< the line of each row in the file (1-based)
};

/// Fewest rows of a motion: the spline needs four.
inline constexpr std::size_t kMinMotionRows = 4;

/// Parses the text of a motion file; `source` names it in messages.
/// @throws InputError naming the row and line: no header, a missing column,
///         a cell that is not a finite number, a time that does not increase,
///         fewer than kMinMotionRows rows, no rows at all.
MotionTable parse_motion_csv(std::string_view text, std::string_view source);

/// Reads and parses a motion file. @throws InputError as parse_motion_csv, or
/// if the file cannot be read.
MotionTable read_motion_file(const std::string& path);

/// The spline through a motion table; immutable.
class TabulatedMotion {
 public:
  /// @throws InputError as parse_motion_csv for a table not built by it.
  explicit TabulatedMotion(MotionTable table);
  ~TabulatedMotion();
  TabulatedMotion(const TabulatedMotion&) = delete;
  TabulatedMotion& operator=(const TabulatedMotion&) = delete;

  /// W_D and its derivative at t; t is clamped to [start_s(), end_s()].
  WheelState at(double t_s) const;
  double start_s() const { return table_.t_s.front(); }
  double end_s() const { return table_.t_s.back(); }
  /// The shortest interval between two rows.
  double min_interval_s() const { return min_interval_s_; }
  const MotionTable& table() const { return table_; }

 private:
  struct Spline;
  MotionTable table_;
  double min_interval_s_ = 0;
  std::unique_ptr<const Spline> spline_;
};

}  // namespace isusim
