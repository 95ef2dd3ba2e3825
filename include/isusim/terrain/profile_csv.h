// Measured or exported profiles as CSV (docs/model.md §12, README "isusim
// terrain"): the format `isusim terrain` writes and reads back.
//
//   - a header naming the columns x_m and z_m (any order; other columns are
//     ignored), comma-separated; a UTF-8 byte-order mark, blank lines and
//     lines starting with '#' are skipped; line ends LF or CRLF;
//   - one row per knot: x_m strictly increasing, no step between two rows
//     longer than the stated largest gap (`max_gap_m`), every cell a finite
//     decimal number (no NaN, no infinity, nothing after the number);
//   - at least two rows, at most kMaxProfileKnots.
// Every error names the file, the line and the data row (1-based).
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

#include "isusim/terrain/profile.h"

namespace isusim::terrain {

/// The most knots a profile may have (memory and the FFT of the summary stay bounded).
inline constexpr std::size_t kMaxProfileKnots = std::size_t{1} << 22;

/// Parses profile CSV text; `source` names it in messages, `gap_option` names
/// the option that sets `max_gap_m` ("--max-gap").
/// @throws InputError naming the source, line, row and rule.
Profile parse_profile_csv(std::string_view text, std::string_view source, double max_gap_m,
                          std::string_view gap_option = "--max-gap");

/// The text of a profile file. @throws InputError if it cannot be read.
std::string read_profile_text(const std::string& path);

/// Reads and parses a profile file. @throws InputError if it cannot be read or parsed.
Profile read_profile_file(const std::string& path, double max_gap_m, std::string_view gap_option = "--max-gap");

}  // namespace isusim::terrain
