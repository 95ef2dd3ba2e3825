#include "isusim/io/csv.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <sstream>

#include "isusim/core/error.h"
#include "isusim/core/number.h"

namespace isusim {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

// Splits one CSV line at `separator`; cells may be double-quoted ("" is a
// quote inside).
std::vector<std::string> split_csv(std::string_view line, char separator, std::string_view source, int line_no) {
  std::vector<std::string> cells;
  std::string cell;
  bool quoted = false;
  bool was_quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        cell += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        cell += c;
      }
    } else if (c == '"') {
      quoted = true;
      was_quoted = true;
    } else if (c == separator) {
      cells.push_back(was_quoted ? cell : std::string(trim(cell)));
      cell.clear();
      was_quoted = false;
    } else {
      cell += c;
    }
  }
  if (quoted) throw InputError(fmt::format("{} line {}: unterminated quoted cell", source, line_no));
  cells.push_back(was_quoted ? cell : std::string(trim(cell)));
  return cells;
}

// The separator of a file, from its header line: ',' unless the header has no
// comma but semicolons (a spreadsheet saved with a decimal comma, e.g. German
// or French settings) or tabs.
char separator_of(std::string_view header) {
  std::size_t commas = 0;
  std::size_t semicolons = 0;
  std::size_t tabs = 0;
  bool quoted = false;
  for (const char c : header) {
    if (c == '"') quoted = !quoted;
    if (quoted) continue;
    commas += c == ',' ? 1 : 0;
    semicolons += c == ';' ? 1 : 0;
    tabs += c == '\t' ? 1 : 0;
  }
  if (commas == 0 && semicolons > 0) return ';';
  if (commas == 0 && tabs > 0) return '\t';
  return ',';
}

}  // namespace

std::string visible(std::string_view text) {
  std::string out;
  for (std::size_t i = 0; i < text.size() && out.size() < 200; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    const std::string_view rest = text.substr(i);
    if (rest.starts_with("\xEF\xBB\xBF")) {
      out += "<U+FEFF byte-order mark>";
      i += 2;
    } else if (rest.starts_with("\xC2\xA0")) {
      out += "<U+00A0 no-break space>";
      i += 1;
    } else if (rest.starts_with("\xE2\x80\x8B")) {
      out += "<U+200B zero-width space>";
      i += 2;
    } else if (c < 0x20 || c == 0x7F) {
      out += fmt::format("\\x{:02X}", c);
    } else {
      out += static_cast<char>(c);
    }
  }
  return out.size() < 200 ? out : out + "…";
}

CsvText read_csv_records(std::string_view text, std::string_view source) {
  // A spreadsheet's "CSV UTF-8" starts with a byte-order mark; UTF-16 ("Unicode text") is not CSV.
  if (text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3);
  if (text.starts_with("\xFF\xFE") || text.starts_with("\xFE\xFF")) {
    throw InputError(fmt::format("{}: the file is UTF-16 text (it starts with the byte-order mark {}); save it as "
                                 "CSV (comma- or semicolon-separated, UTF-8)",
                                 source, text.starts_with("\xFF\xFE") ? "FF FE" : "FE FF"));
  }
  CsvText out;
  int line_no = 0;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t end = std::min(text.find('\n', pos), text.size());
    const std::string_view line = trim(text.substr(pos, end - pos));
    pos = end + 1;
    ++line_no;
    if (line.empty() || line.front() == '#') continue;
    if (out.records.empty()) out.separator = separator_of(line);
    out.records.push_back(CsvRecord{line_no, std::string(line), split_csv(line, out.separator, source, line_no)});
  }
  return out;
}

double parse_csv_number(const std::string& text, bool decimal_comma, std::string_view source, int line,
                        std::string_view column) {
  if (text.empty()) throw InputError(fmt::format("{} line {}, column {}: empty cell", source, line, column));
  std::string cell = text;
  if (decimal_comma && cell.find(',') != std::string::npos) {
    if (cell.find('.') != std::string::npos || std::count(cell.begin(), cell.end(), ',') > 1) {
      throw InputError(fmt::format("{} line {}, column {}: \"{}\" mixes ',' and '.' (digit grouping is not read; "
                                   "save the numbers without thousands separators)",
                                   source, line, column, visible(text)));
    }
    std::replace(cell.begin(), cell.end(), ',', '.');
  }
  double v = 0;
  const char* first = cell.data();
  const char* last = cell.data() + cell.size();
  if (first != last && *first == '+') ++first;
  const auto [ptr, ec] = parse_double(first, last, v);
  if (ec != std::errc() || ptr != last) {
    throw InputError(fmt::format("{} line {}, column {}: \"{}\" is not a number", source, line, column, visible(text)));
  }
  if (!std::isfinite(v)) {
    throw InputError(fmt::format("{} line {}, column {}: \"{}\" is not finite", source, line, column, visible(text)));
  }
  return v;
}

std::string read_text_file(const std::string& path, std::string_view what, std::string_view kind) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(fmt::format("{}: is a folder, not a {}", path, kind));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot open the {}", path, what));
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

}  // namespace isusim
