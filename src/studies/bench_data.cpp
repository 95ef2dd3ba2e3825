#include "isusim/studies/bench_data.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fmt/format.h>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "isusim/core/error.h"
#include "isusim/core/number.h"
#include "isusim/core/units.h"
#include "isusim/io/csv.h"

namespace isusim {
namespace {

struct UnitToken {
  std::string_view token;  // as in the header
  std::string_view symbol; // as units::parse_quantity knows it
};

constexpr UnitToken kFlowUnits[] = {
    {"m3_s", "m^3/s"}, {"L_min", "L/min"}, {"l_min", "l/min"}, {"L_s", "L/s"}, {"l_s", "L/s"}, {"cm3_s", "cm^3/s"},
};
constexpr UnitToken kPressureUnits[] = {
    {"Pa", "Pa"}, {"kPa", "kPa"}, {"MPa", "MPa"}, {"bar", "bar"}, {"psi", "psi"},
};

template <std::size_t N>
std::string tokens_of(const UnitToken (&table)[N]) {
  std::string out;
  for (const auto& t : table) out += fmt::format("{}{}", out.empty() ? "" : ", ", t.token);
  return out;
}

// SI factor of the unit suffix of a column, or throws naming the column.
template <std::size_t N>
double column_factor(std::string_view column, std::string_view unit, const UnitToken (&table)[N],
                     units::Dimension dim, std::string_view source, std::string_view example) {
  for (const auto& t : table) {
    if (t.token == unit) return units::parse_quantity(fmt::format("1 {}", t.symbol), dim, column);
  }
  if (unit.empty()) {
    throw InputError(fmt::format("{}: column \"{}\" has no unit; write it in the header, e.g. {}", source,
                                 visible(column), example));
  }
  throw InputError(fmt::format("{}: column \"{}\": unknown {} unit \"{}\" (accepted: {})", source, visible(column),
                               units::dimension_name(dim), visible(unit), tokens_of(table)));
}

// If `name` starts with one of the prefixes, the rest (the unit token).
std::optional<std::string_view> unit_after(std::string_view name, std::initializer_list<std::string_view> prefixes) {
  for (const auto p : prefixes) {
    if (name == p.substr(0, p.size() - 1)) return std::string_view{};  // "flow" without a unit
    if (name.starts_with(p)) return name.substr(p.size());
  }
  return std::nullopt;
}

double parse_cell(const std::string& text, bool decimal_comma, std::string_view source, int line,
                  std::string_view column) {
  return parse_csv_number(text, decimal_comma, source, line, column);
}

ValveMode mode_of(Direction dir, Branch branch, double s, double s_max) {
  const bool j = dir == Direction::jounce;
  if (s <= 0.0) return ValveMode::closed;
  if (s >= s_max) return j ? ValveMode::jounce_choked : ValveMode::rebound_choked;
  if (branch == Branch::loading) return j ? ValveMode::jounce_loading : ValveMode::rebound_loading;
  return j ? ValveMode::jounce_unloading : ValveMode::rebound_unloading;
}

}  // namespace

PressureSign parse_pressure_sign(std::string_view text, std::string_view option) {
  if (text == "auto") return PressureSign::automatic;
  if (text == "signed") return PressureSign::signed_like_flow;
  if (text == "magnitude") return PressureSign::magnitude;
  throw InputError(fmt::format("{} = \"{}\": must be auto, signed or magnitude", option, text));
}

NoiseScale parse_noise_scale(std::string_view text, std::string_view option) {
  if (text == "full-scale") return NoiseScale::full_scale;
  if (text == "point") return NoiseScale::point;
  throw InputError(fmt::format("{} = \"{}\": must be full-scale or point", option, text));
}

std::string_view noise_scale_name(NoiseScale s) { return s == NoiseScale::full_scale ? "full-scale" : "point"; }

BenchData parse_bench_csv(std::string_view text, std::string_view source, PressureSign sign,
                          std::string_view sign_name) {
  BenchData data;
  char separator = ',';
  data.source = std::string(source);
  std::vector<std::string> header;
  std::size_t flow_col = 0;
  std::size_t p_col = 0;
  std::optional<std::size_t> branch_col;
  double flow_factor = 1;
  double p_factor = 1;

  const CsvText csv = read_csv_records(text, source);
  separator = csv.separator;
  for (const CsvRecord& record : csv.records) {
    const int line_no = record.line;
    const std::string_view line = record.text;
    const std::vector<std::string>& cells = record.cells;
    if (header.empty()) {
      header = cells;
      std::optional<std::size_t> fc;
      std::optional<std::size_t> pc;
      for (std::size_t c = 0; c < header.size(); ++c) {
        const std::string& name = header[c];
        if (name.empty()) {
          throw InputError(fmt::format("{} line {}: column {} has no name (header \"{}\")", source, line_no, c + 1,
                                       visible(line)));
        }
        for (std::size_t k = 0; k < c; ++k) {
          if (header[k] == name) throw InputError(fmt::format("{}: column \"{}\" appears twice", source, name));
        }
        if (const auto u = unit_after(name, {"flow_", "Q0_"})) {
          if (fc) throw InputError(fmt::format("{}: two flow columns, \"{}\" and \"{}\"", source, header[*fc], name));
          flow_factor = column_factor(name, *u, kFlowUnits, units::Dimension::flow, source, "flow_L_min");
          fc = c;
        } else if (const auto u2 = unit_after(name, {"pressure_drop_", "p_d_"})) {
          if (pc) {
            throw InputError(fmt::format("{}: two pressure-drop columns, \"{}\" and \"{}\"", source, header[*pc], name));
          }
          p_factor = column_factor(name, *u2, kPressureUnits, units::Dimension::pressure, source, "pressure_drop_MPa");
          pc = c;
        } else if (name == "branch") {
          branch_col = c;
        }
      }
      if (!fc) {
        throw InputError(fmt::format("{}: no flow column (header \"{}\"); expected flow_<unit>, e.g. flow_L_min or "
                                     "flow_m3_s",
                                     source, visible(line)));
      }
      if (!pc) {
        throw InputError(fmt::format("{}: no pressure-drop column (header \"{}\"); expected pressure_drop_<unit>, "
                                     "e.g. pressure_drop_MPa or pressure_drop_Pa",
                                     source, visible(line)));
      }
      flow_col = *fc;
      p_col = *pc;
      data.flow_column = header[flow_col];
      data.pressure_column = header[p_col];
      data.has_branch = branch_col.has_value();
      continue;
    }
    if (cells.size() != header.size()) {
      throw InputError(fmt::format("{} line {}: {} cells for the {} columns of the header", source, line_no,
                                   cells.size(), header.size()));
    }
    BenchPoint pt;
    pt.line = line_no;
    const bool decimal_comma = separator != ',';
    pt.flow_m3_s = parse_cell(cells[flow_col], decimal_comma, source, line_no, header[flow_col]) * flow_factor;
    pt.pressure_drop_Pa = parse_cell(cells[p_col], decimal_comma, source, line_no, header[p_col]) * p_factor;
    if (branch_col) {
      const std::string& b = cells[*branch_col];
      if (b == "loading") {
        pt.branch = Branch::loading;
      } else if (b == "unloading") {
        pt.branch = Branch::unloading;
      } else {
        throw InputError(fmt::format("{} line {}, column branch: \"{}\" must be loading or unloading", source,
                                     line_no, b));
      }
    }
    data.points.push_back(pt);
  }
  if (header.empty()) throw InputError(fmt::format("{}: empty file (no header, no points)", source));
  if (data.points.empty()) throw InputError(fmt::format("{}: no data rows after the header", source));

  // The sign convention of the pressure drop. A positive flow (jounce) always
  // has a positive drop; a slightly negative one is measurement noise.
  if (sign == PressureSign::automatic) {
    int negative = 0;
    int positive = 0;
    for (const auto& pt : data.points) {
      if (pt.flow_m3_s < 0.0 && pt.pressure_drop_Pa < 0.0) ++negative;
      if (pt.flow_m3_s < 0.0 && pt.pressure_drop_Pa > 0.0) ++positive;
    }
    if (negative > 0 && negative == positive) {
      throw InputError(fmt::format("{}: column {}: the rows of negative (rebound) flow have as many negative as "
                                   "positive pressure drops ({} each); say which convention the file uses with "
                                   "{} signed|magnitude",
                                   source, data.pressure_column, negative, sign_name));
    }
    sign = negative > positive ? PressureSign::signed_like_flow : PressureSign::magnitude;
  }
  if (sign == PressureSign::magnitude) {
    data.pressure_was_magnitude = true;
    for (auto& pt : data.points) {
      if (pt.flow_m3_s < 0.0) pt.pressure_drop_Pa = -pt.pressure_drop_Pa;
    }
  }
  return data;
}

BenchData read_bench_file(const std::string& path, PressureSign sign, std::string_view sign_name) {
  return parse_bench_csv(read_text_file(path, "bench file", "bench CSV file"), path, sign, sign_name);
}

std::vector<BenchRowModel> model_bench_points(const DamperModel& m, const std::vector<BenchPoint>& points) {
  std::vector<BenchRowModel> out;
  out.reserve(points.size());
  ValveState v;
  for (const auto& pt : points) {
    BenchRowModel r;
    const double q = std::fabs(pt.flow_m3_s);
    Direction dir = direction_of(pt.flow_m3_s);
    if (pt.branch) {
      r.opening_m = steady_opening_m(m, q, dir, *pt.branch);
      r.mode = mode_of(dir, *pt.branch, r.opening_m, m.max_opening_m);
    } else {
      v = update_valve(m, v, pt.flow_m3_s);
      dir = v.direction;
      r.opening_m = v.opening_m;
      r.mode = v.mode;
    }
    const double sign = dir == Direction::jounce ? 1.0 : -1.0;
    r.pressure_drop_Pa = sign * damper_flow(m, q, dir, r.opening_m).pressure_drop_Pa;
    out.push_back(r);
  }
  return out;
}

double bench_max_flow_m3_s(const DamperModel& m, const BenchPlan& plan) {
  if (plan.max_flow_m3_s) return *plan.max_flow_m3_s;
  return 3.0 * std::max(crack_flow_m3_s(m, Direction::jounce), crack_flow_m3_s(m, Direction::rebound));
}

std::vector<double> bench_plan_flows(const BenchPlan& plan, double qmax) {
  if (!(plan.points_per_leg >= 2 && plan.points_per_leg <= 1000000)) {
    throw InputError(fmt::format("--points = {}: a bench leg needs from 2 to 1000000 flows", plan.points_per_leg));
  }
  if (!(qmax > 0.0) || !std::isfinite(qmax)) {
    throw InputError(fmt::format("--max-flow = {} m^3/s: must be > 0", qmax));
  }
  if (!(plan.min_flow_m3_s >= 0.0 && plan.min_flow_m3_s < qmax)) {
    throw InputError(fmt::format("--min-flow = {} m^3/s: must be >= 0 and below --max-flow = {} m^3/s",
                                 plan.min_flow_m3_s, qmax));
  }
  const int n = plan.points_per_leg;
  std::vector<double> rising(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    rising[static_cast<std::size_t>(k)] = plan.min_flow_m3_s + (qmax - plan.min_flow_m3_s) * k / (n - 1);
  }
  std::vector<double> flows;
  auto push = [&](double q) {
    if (flows.empty() || flows.back() != q) flows.push_back(q);
  };
  for (const double sign : {1.0, -1.0}) {
    for (const double q : rising) push(sign * q);
    for (auto it = rising.rbegin(); it != rising.rend(); ++it) push(sign * *it);
  }
  return flows;
}

BenchData synthesize_bench(const UnitParams& p, const BenchPlan& plan) {
  if (!(plan.noise >= 0.0 && plan.noise < 1.0)) {
    throw InputError(fmt::format("--noise = {}: the relative noise must be from 0 to below 1", plan.noise));
  }
  const DamperModel m = make_damper(p.damper, p.spring);
  const std::vector<double> flows = bench_plan_flows(plan, bench_max_flow_m3_s(m, plan));
  BenchData data;
  data.source = "synthetic";
  for (std::size_t i = 0; i < flows.size(); ++i) {
    BenchPoint pt;
    pt.flow_m3_s = flows[i];
    pt.line = static_cast<int>(i) + 2;
    data.points.push_back(pt);
  }
  const std::vector<BenchRowModel> model = model_bench_points(m, data.points);
  double full_scale = 0;
  for (const auto& r : model) full_scale = std::max(full_scale, std::fabs(r.pressure_drop_Pa));
  std::mt19937_64 rng(plan.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (std::size_t i = 0; i < model.size(); ++i) {
    const double scale = plan.noise_scale == NoiseScale::full_scale ? full_scale : std::fabs(model[i].pressure_drop_Pa);
    data.points[i].pressure_drop_Pa = model[i].pressure_drop_Pa + plan.noise * scale * normal(rng);
  }
  return data;
}

StudyResult bench_study(const UnitParams& p, const BenchPlan& plan) {
  const DamperModel m = make_damper(p.damper, p.spring);
  const BenchData data = synthesize_bench(p, plan);
  const std::vector<BenchRowModel> model = model_bench_points(m, data.points);
  StudyResult r;
  auto& j = r.summary;
  j["C1"] = p.damper.C1;
  j["C2"] = p.damper.C2;
  j["C3"] = p.damper.C3;
  j["C4"] = p.damper.C4;
  j["points"] = static_cast<int>(data.points.size());
  j["points_per_leg"] = plan.points_per_leg;
  j["min_flow_m3_s"] = plan.min_flow_m3_s;
  j["max_flow_m3_s"] = bench_max_flow_m3_s(m, plan);
  j["noise"] = plan.noise;
  j["noise_scale"] = std::string(noise_scale_name(plan.noise_scale));
  j["seed"] = plan.seed;
  for (const Direction dir : {Direction::jounce, Direction::rebound}) {
    const std::string d(direction_name(dir));
    j["crack_flow_" + d + "_m3_s"] = crack_flow_m3_s(m, dir, Branch::loading);
    j["reseat_flow_" + d + "_m3_s"] = crack_flow_m3_s(m, dir, Branch::unloading);
    j["choke_flow_" + d + "_m3_s"] = choke_flow_m3_s(m, dir, Branch::loading);
  }
  int closed = 0;
  for (const auto& row : model) closed += row.mode == ValveMode::closed ? 1 : 0;
  j["points_closed"] = closed;
  j["points_open"] = static_cast<int>(model.size()) - closed;

  Table t({"flow_m3_s", "pressure_drop_Pa", "model_pressure_drop_Pa", "opening_m", "mode"});
  t.reserve(data.points.size());
  for (std::size_t i = 0; i < data.points.size(); ++i) {
    t.add_row({data.points[i].flow_m3_s, data.points[i].pressure_drop_Pa, model[i].pressure_drop_Pa,
               model[i].opening_m, std::string(mode_name(model[i].mode))});
  }
  r.tables["bench"] = std::move(t);
  return r;
}

}  // namespace isusim
