// A series from a CSV file: a header naming two columns (any order, further
// columns ignored), then rows of two finite numbers, the first strictly
// increasing (a time). The reader of the measured wheel motion (motion.file,
// docs/model.md §11) and of the recoil force history (firing.file, §14).
//
// Lines starting with '#' and blank lines are skipped; a UTF-8 byte-order mark
// is skipped; cells are split at commas, trimmed, and one pair of surrounding
// double quotes is removed (as spreadsheets write headers). Every error names
// the source, the row (counted from the first row after the header) and the
// line of the file.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace isusim {

/// One column of a series: its header name, its unit symbol and what it is.
struct SeriesColumn {
  std::string_view name;     ///< "t_s"
  std::string_view unit;     ///< "s"
  std::string_view meaning;  ///< "time in s"
};

struct Series {
  std::string source;      ///< the file, for messages
  std::vector<double> x;   ///< the first column, strictly increasing
  std::vector<double> y;
  std::vector<long> line;  ///< the line of each row in the file (1-based)
};

/// What a series must hold besides its two columns.
struct SeriesRules {
  std::size_t min_rows = 2;
  std::string_view min_rows_reason;  ///< why, for the message
};

/// @throws InputError naming the row and line: no header, a missing column, a
///         row with another number of cells than the header, a cell that is
///         not a finite number, a first column that does not increase, fewer
///         rows than `rules.min_rows`, an empty text.
Series parse_series_csv(std::string_view text, std::string_view source, const SeriesColumn& x, const SeriesColumn& y,
                        const SeriesRules& rules);

/// The text of a series file; `source` names it in messages.
/// @throws InputError if it cannot be opened or read.
std::string read_series_text(const std::string& path, std::string_view source);

}  // namespace isusim
