// Reading CSV data files (flow-bench points, measured loops): records with
// their line numbers, the separator of a spreadsheet's export, numeric cells
// with messages that name the file, the line and the column.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace isusim {

/// One record of a CSV text: its line (1-based), the line as written (trimmed)
/// and its cells.
struct CsvRecord {
  int line = 0;
  std::string text;
  std::vector<std::string> cells;
};

struct CsvText {
  char separator = ',';  ///< ',' or, from the header line, ';' or a tab (decimal comma)
  std::vector<CsvRecord> records;
};

/// The records of CSV text: a UTF-8 byte-order mark is skipped; blank lines
/// and lines starting with '#' are skipped; the separator is ',' unless the
/// header (the first record) has no comma but semicolons (a spreadsheet saved
/// with a decimal comma) or tabs; cells may be double-quoted ("" is a quote
/// inside), unquoted cells are trimmed of blanks.
/// @throws InputError naming `source` on UTF-16 text or an unterminated quote (with its line).
CsvText read_csv_records(std::string_view text, std::string_view source);

/// A numeric cell; with `decimal_comma` (a file separated by ';' or tabs) a
/// comma is the decimal separator ("12,5"). @throws InputError naming the
/// source, line and column if it is empty, not a number or not finite.
double parse_csv_number(const std::string& cell, bool decimal_comma, std::string_view source, int line,
                        std::string_view column);

/// Text of a file shown in a message with the characters one cannot see made
/// visible: control bytes as \xNN, a byte-order mark, no-break or zero-width
/// spaces by name; at most about 200 characters.
std::string visible(std::string_view text);

/// The contents of a file. @throws InputError "PATH: is a folder, not a KIND"
/// or "PATH: cannot open the WHAT".
std::string read_text_file(const std::string& path, std::string_view what, std::string_view kind);

}  // namespace isusim
