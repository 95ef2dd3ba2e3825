#include "isusim/design/loops.h"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <map>

#include "isusim/core/error.h"
#include "isusim/design/sampling.h"
#include "isusim/io/csv.h"
#include "isusim/motion/motion.h"
#include "isusim/quasistatic/cycle.h"

namespace isusim::design {

std::size_t LoopData::points() const {
  std::size_t n = 0;
  for (const auto& t : tests) n += t.t_s.size();
  return n;
}

LoopData parse_loops_csv(std::string_view text, std::string_view source) {
  LoopData data;
  data.source = std::string(source);
  const CsvText csv = read_csv_records(text, source);
  const std::vector<CsvRecord>& records = csv.records;
  const bool decimal_comma = csv.separator != ',';
  if (records.empty()) throw InputError(fmt::format("{}: empty file (no header, no rows)", source));
  const std::vector<std::string>& header = records.front().cells;
  static constexpr std::string_view kColumns[] = {"test", "t_s", "W_D_m", "F_w_N"};
  std::size_t col[4] = {0, 0, 0, 0};
  for (std::size_t c = 0; c < 4; ++c) {
    std::size_t found = header.size();
    for (std::size_t h = 0; h < header.size(); ++h) {
      if (header[h] != kColumns[c]) continue;
      if (found != header.size()) {
        throw InputError(fmt::format("{}: column \"{}\" appears twice", source, kColumns[c]));
      }
      found = h;
    }
    if (found == header.size()) {
      throw InputError(fmt::format("{} line {}: no column \"{}\" (a loop file has the columns test, t_s, W_D_m, "
                                   "F_w_N: SI, the wheel displacement positive upward from SP)",
                                   source, records.front().line, kColumns[c]));
    }
    col[c] = found;
  }
  std::map<std::string, std::size_t> index;
  for (std::size_t r = 1; r < records.size(); ++r) {
    const CsvRecord& rec = records[r];
    if (rec.cells.size() != header.size()) {
      throw InputError(fmt::format("{} line {}: {} cells for the {} columns of the header", source, rec.line,
                                   rec.cells.size(), header.size()));
    }
    const std::string& name = rec.cells[col[0]];
    if (name.empty()) throw InputError(fmt::format("{} line {}, column test: empty test name", source, rec.line));
    if (data.tests.empty() || data.tests.back().name != name) {
      if (index.count(name) != 0) {
        throw InputError(fmt::format("{} line {}: test \"{}\" continues after another test; the rows of a test must "
                                     "be contiguous",
                                     source, rec.line, name));
      }
      index[name] = data.tests.size();
      data.tests.push_back(LoopTest{name, {}, {}, {}, {}, {}});
    }
    LoopTest& t = data.tests.back();
    const double time = parse_csv_number(rec.cells[col[1]], decimal_comma, source, rec.line, "t_s");
    if (!t.t_s.empty() && !(time > t.t_s.back())) {
      throw InputError(fmt::format("{} line {}, column t_s: t = {} s does not increase (test \"{}\", previous "
                                   "t = {} s)",
                                   source, rec.line, time, name, t.t_s.back()));
    }
    t.t_s.push_back(time);
    t.W_D_m.push_back(parse_csv_number(rec.cells[col[2]], decimal_comma, source, rec.line, "W_D_m"));
    t.F_w_N.push_back(parse_csv_number(rec.cells[col[3]], decimal_comma, source, rec.line, "F_w_N"));
    t.lines.push_back(rec.line);
  }
  if (data.tests.empty()) throw InputError(fmt::format("{}: no data rows after the header", source));
  for (const LoopTest& t : data.tests) {
    if (t.t_s.size() < 4) {
      throw InputError(fmt::format("{}: test \"{}\" has {} sample(s) (line {}); a measured motion needs at least 4",
                                   source, t.name, t.t_s.size(), t.lines.front()));
    }
  }
  return data;
}

LoopData read_loops_file(const std::string& path) { return parse_loops_csv(read_text_file(path, "loop file", "loop CSV file"), path); }

void LoopPlan::check() const {
  if (frequencies_Hz.empty()) throw InputError("--frequencies: give at least one frequency");
  for (const double f : frequencies_Hz) {
    if (!(f >= 1e-3 && f <= 1000)) {
      throw InputError(fmt::format("--frequencies: {} Hz must be from 0.001 Hz to 1000 Hz", f));
    }
  }
  if (amplitude_scales.empty()) throw InputError("--amplitudes: give at least one amplitude scale");
  for (const double a : amplitude_scales) {
    if (!(a > 0.0 && a <= 1.0)) throw InputError(fmt::format("--amplitudes: {} must be > 0 and <= 1", a));
  }
  if (!(periods >= 1 && periods <= 1000)) throw InputError(fmt::format("--periods = {}: must be from 1 to 1000", periods));
  if (!(samples_per_period >= 4 && samples_per_period <= 1000000)) {
    throw InputError(fmt::format("--samples = {}: must be from 4 to 1000000", samples_per_period));
  }
  if (!(noise >= 0.0 && noise <= 1.0)) throw InputError(fmt::format("--noise = {}: must be from 0 to 1", noise));
}

LoopData synthesize_loops(const config::Config& cfg, const LoopPlan& plan) {
  plan.check();
  const UnitParams base = cfg.resolve();
  LoopData data;
  data.source = "synthetic";
  Random rng(plan.seed);
  for (const double a : plan.amplitude_scales) {
    for (const double f : plan.frequencies_Hz) {
      config::Config c = cfg;
      c.set_value("motion.frequency", units::format_number(f), "--frequencies");
      c.set_value("motion.full_jounce", units::format_number(a * base.motion.full_jounce_m), "--amplitudes");
      c.set_value("motion.full_rebound", units::format_number(a * base.motion.full_rebound_m), "--amplitudes");
      const UnitModel m = make_unit(c.resolve());
      LoopTest t;
      t.name = a == 1.0 ? fmt::format("{} Hz", units::format_number(f))
                        : fmt::format("{} Hz x {}", units::format_number(f), units::format_number(a));
      const int n = plan.periods * plan.samples_per_period;
      for (int i = 0; i <= n; ++i) {
        const double time = static_cast<double>(i) / (f * plan.samples_per_period);
        t.t_s.push_back(time);
        t.W_D_m.push_back(wheel_displacement_m(m.motion, time));  // Eq. 9
        t.lines.push_back(0);
      }
      const SampledMotion motion = sampled_motion(t.t_s, t.W_D_m, t.name);
      const std::vector<CycleSample> s = run_sampled_motion(m, motion, false);
      if (const CycleSample* cav = first_cavitating_sample(m, s)) {
        throw InputError(fmt::format("synthetic loops, test {}: the oil cavitates at t = {:.6g} s (the main-cylinder "
                                     "pressure falls below the vapour pressure): the model does not hold there",
                                     t.name, cav->t_s));
      }
      double peak = 0;
      for (const CycleSample& x : s) {
        t.model_F_w_N.push_back(x.F_w_N);
        peak = std::max(peak, std::fabs(x.F_w_N));
      }
      for (const double F : t.model_F_w_N) t.F_w_N.push_back(F + plan.noise * peak * rng.normal());
      data.tests.push_back(std::move(t));
    }
  }
  return data;
}

StudyResult loops_study(const LoopData& data, const LoopPlan& plan) {
  StudyResult r;
  Table t({"test", "t_s", "W_D_m", "F_w_N", "model_F_w_N"});
  t.reserve(data.points());
  nlohmann::ordered_json tests = nlohmann::ordered_json::array();
  for (const LoopTest& test : data.tests) {
    for (std::size_t i = 0; i < test.t_s.size(); ++i) {
      t.add_row({test.name, test.t_s[i], test.W_D_m[i], test.F_w_N[i],
                 i < test.model_F_w_N.size() ? test.model_F_w_N[i] : test.F_w_N[i]});
    }
    tests.push_back({{"test", test.name}, {"points", test.t_s.size()}});
  }
  r.tables["loops"] = std::move(t);
  auto& j = r.summary;
  j["tests"] = tests;
  j["points"] = data.points();
  j["periods"] = plan.periods;
  j["samples_per_period"] = plan.samples_per_period;
  j["noise"] = plan.noise;
  j["seed"] = plan.seed;
  return r;
}

}  // namespace isusim::design
