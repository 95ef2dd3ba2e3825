#include "isusim/motion/motion_file.h"

// Boost 1.74's pchip.hpp calls isnan unqualified: <math.h> declares it globally.
#include <math.h>  // NOLINT(modernize-deprecated-headers)

#include <algorithm>
#include <boost/math/interpolators/pchip.hpp>
#include <cmath>
#include <fmt/format.h>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "isusim/core/error.h"
#include "isusim/core/number.h"

namespace isusim {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

// The cells of one line: split at commas, trimmed, one pair of surrounding
// double quotes removed (as spreadsheets write headers).
std::vector<std::string_view> cells_of(std::string_view line) {
  std::vector<std::string_view> out;
  while (true) {
    const auto comma = line.find(',');
    std::string_view cell = trim(line.substr(0, comma));
    if (cell.size() >= 2 && cell.front() == '"' && cell.back() == '"') cell = cell.substr(1, cell.size() - 2);
    out.push_back(cell);
    if (comma == std::string_view::npos) break;
    line.remove_prefix(comma + 1);
  }
  return out;
}

// An excerpt of a cell for messages (a fuzzed line may be long or binary).
std::string shown(std::string_view cell) {
  std::string out;
  for (const char c : cell.substr(0, 40)) out += (c >= 32 && c < 127) ? c : '?';
  return cell.size() > 40 ? out + "..." : out;
}

bool parse_number(std::string_view cell, double& x) {
  const char* first = cell.data();
  const char* last = cell.data() + cell.size();
  if (first != last && *first == '+') ++first;
  const auto [ptr, ec] = parse_double(first, last, x);
  return ec == std::errc() && ptr == last && first != last && std::isfinite(x);
}

}  // namespace

MotionTable parse_motion_csv(std::string_view text, std::string_view source) {
  MotionTable t;
  t.source = std::string(source);
  if (text.size() >= 3 && text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);  // UTF-8 byte-order mark
  long line_no = 0;
  std::size_t time_col = 0;
  std::size_t disp_col = 0;
  std::size_t columns = 0;
  bool header = false;
  while (!text.empty()) {
    const auto nl = text.find('\n');
    const std::string_view raw = text.substr(0, nl);
    text = nl == std::string_view::npos ? std::string_view{} : text.substr(nl + 1);
    ++line_no;
    const std::string_view line = trim(raw);
    if (line.empty() || line.front() == '#') continue;
    const std::vector<std::string_view> cells = cells_of(line);
    if (!header) {
      double probe = 0;
      if (parse_number(cells.front(), probe)) {
        throw InputError(fmt::format("{}: line {}: no header: the first line must name the columns t_s,W_D_m "
                                     "(found \"{}\")",
                                     source, line_no, shown(line)));
      }
      const auto find = [&](std::string_view name) {
        const auto it = std::find(cells.begin(), cells.end(), name);
        if (it == cells.end()) {
          throw InputError(fmt::format("{}: line {}: the header \"{}\" has no column {} (expected t_s,W_D_m: time in s, "
                                       "wheel displacement from SP in m)",
                                       source, line_no, shown(line), name));
        }
        return static_cast<std::size_t>(it - cells.begin());
      };
      time_col = find("t_s");
      disp_col = find("W_D_m");
      columns = cells.size();
      header = true;
      continue;
    }
    const std::size_t row = t.t_s.size() + 1;
    if (cells.size() != columns) {
      throw InputError(fmt::format("{}: row {} (line {}): {} cell(s), the header has {}", source, row, line_no,
                                   cells.size(), columns));
    }
    double time = 0;
    double disp = 0;
    if (!parse_number(cells[time_col], time)) {
      throw InputError(fmt::format("{}: row {} (line {}): t_s = \"{}\" is not a finite number (seconds)", source, row,
                                   line_no, shown(cells[time_col])));
    }
    if (!parse_number(cells[disp_col], disp)) {
      throw InputError(fmt::format("{}: row {} (line {}): W_D_m = \"{}\" is not a finite number (metres)", source, row,
                                   line_no, shown(cells[disp_col])));
    }
    if (!t.t_s.empty() && !(time > t.t_s.back())) {
      throw InputError(fmt::format("{}: row {} (line {}): t_s = {} s does not increase (row {}: {} s); the times "
                                   "must increase from row to row",
                                   source, row, line_no, time, row - 1, t.t_s.back()));
    }
    t.t_s.push_back(time);
    t.W_D_m.push_back(disp);
    t.line.push_back(line_no);
  }
  if (!header) {
    throw InputError(fmt::format("{}: empty: expected a header line t_s,W_D_m and at least {} rows", source,
                                 kMinMotionRows));
  }
  if (t.t_s.size() < kMinMotionRows) {
    throw InputError(fmt::format("{}: {} row(s) after the header; at least {} are needed (the velocity is the "
                                 "derivative of a piecewise cubic through them)",
                                 source, t.t_s.size(), kMinMotionRows));
  }
  return t;
}

MotionTable read_motion_file(const std::string& path) {
  const std::string source = "motion.file = " + path;
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot open the file", source));
  std::stringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw InputError(fmt::format("{}: cannot read the file", source));
  return parse_motion_csv(buffer.str(), source);
}

struct TabulatedMotion::Spline {
  boost::math::interpolators::pchip<std::vector<double>> pchip;
};

TabulatedMotion::TabulatedMotion(MotionTable table) : table_(std::move(table)) {
  const auto& t = table_.t_s;
  if (t.size() < kMinMotionRows || t.size() != table_.W_D_m.size()) {
    throw InputError(fmt::format("{}: {} row(s); at least {} are needed", table_.source, t.size(), kMinMotionRows));
  }
  min_interval_s_ = std::numeric_limits<double>::infinity();
  for (std::size_t i = 1; i < t.size(); ++i) {
    if (!(t[i] > t[i - 1]) || !std::isfinite(t[i]) || !std::isfinite(table_.W_D_m[i])) {
      throw InputError(fmt::format("{}: row {}: the times must increase and every value be finite", table_.source,
                                   i + 1));
    }
    min_interval_s_ = std::min(min_interval_s_, t[i] - t[i - 1]);
  }
  std::vector<double> x = t;
  std::vector<double> y = table_.W_D_m;
  try {
    spline_ = std::make_unique<const Spline>(Spline{{std::move(x), std::move(y)}});
  } catch (const std::domain_error& e) {
    throw InputError(fmt::format("{}: {}", table_.source, e.what()));
  }
}

TabulatedMotion::~TabulatedMotion() = default;

WheelState TabulatedMotion::at(double t) const {
  const double tc = std::clamp(t, start_s(), end_s());
  return WheelState{spline_->pchip(tc), spline_->pchip.prime(tc)};
}

}  // namespace isusim
