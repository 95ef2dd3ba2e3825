#include "isusim/studies/calibration.h"

#include <Eigen/Dense>
#include <algorithm>
#include <ceres/ceres.h>
#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <functional>
#include <map>
#include <set>

#include "isusim/core/error.h"
#include "studies/least_squares.h"

namespace isusim {
namespace {

using least_squares::key_range;
using least_squares::Solve;

using units::Dimension;

// The numeric keys a fit may free: those of the damper valve (spring.*,
// damper.*), as fields of the resolved parameters.
double* field_of(UnitParams& p, std::string_view key) {
  static const std::map<std::string_view, std::function<double*(UnitParams&)>> kFields{
      {"spring.outer_diameter", [](UnitParams& u) { return &u.spring.outer_diameter_m; }},
      {"spring.inner_diameter", [](UnitParams& u) { return &u.spring.inner_diameter_m; }},
      {"spring.thickness", [](UnitParams& u) { return &u.spring.thickness_m; }},
      {"spring.cone_height", [](UnitParams& u) { return &u.spring.cone_height_m; }},
      {"spring.youngs_modulus", [](UnitParams& u) { return &u.spring.youngs_modulus_Pa; }},
      {"spring.poisson_ratio", [](UnitParams& u) { return &u.spring.poisson_ratio; }},
      {"spring.friction", [](UnitParams& u) { return &u.spring.friction; }},
      {"spring.pre_deflection", [](UnitParams& u) { return &u.spring.pre_deflection_m; }},
      {"spring.max_opening", [](UnitParams& u) { return &u.spring.max_opening_m; }},
      {"damper.orifice_diameter", [](UnitParams& u) { return &u.damper.orifice_diameter_m; }},
      {"damper.exit_diameter", [](UnitParams& u) { return &u.damper.exit_diameter_m; }},
      {"damper.hole_diameter", [](UnitParams& u) { return &u.damper.hole_diameter_m; }},
      {"damper.C1", [](UnitParams& u) { return &u.damper.C1; }},
      {"damper.C2", [](UnitParams& u) { return &u.damper.C2; }},
      {"damper.C3", [](UnitParams& u) { return &u.damper.C3; }},
      {"damper.C4", [](UnitParams& u) { return &u.damper.C4; }},
      {"damper.oil_density", [](UnitParams& u) { return &u.damper.oil_density_kg_m3; }},
  };
  const auto it = kFields.find(key);
  return it == kFields.end() ? nullptr : it->second(p);
}

// C1 and C3 are fitted in every calibration; --free names the others.
bool always_fitted(std::string_view key) { return key == "damper.C1" || key == "damper.C3"; }

// The keys --free accepts (C1 and C3 are always fitted, so not listed).
std::string fittable_keys() {
  std::string out;
  UnitParams p;
  for (const auto& k : config::key_table()) {
    if (field_of(p, k.key) != nullptr && !always_fitted(k.key)) {
      out += fmt::format("{}{}", out.empty() ? "" : ", ", k.key);
    }
  }
  return out;
}

// Keys that change the pressure drop before cracking (Eq. 19): in the
// sequential fit only C1 is fitted there.
bool changes_closed_drop(std::string_view key) {
  return key == "damper.C1" || key == "damper.C2" || key == "damper.orifice_diameter" ||
         key == "damper.exit_diameter" || key == "damper.oil_density";
}

// The configuration with the keys set to SI values.
config::Config with_values(const config::Config& base, const std::vector<std::string>& keys, const double* theta) {
  config::Config c = base;
  for (std::size_t k = 0; k < keys.size(); ++k) c.set_value(keys[k], fmt::format("{}", theta[k]), "calibrate");
  return c;
}

std::vector<BenchRowModel> evaluate(const config::Config& base, const std::vector<std::string>& keys,
                                    const double* theta, const std::vector<BenchPoint>& points) {
  const UnitParams p = with_values(base, keys, theta).resolve();
  return model_bench_points(make_damper(p.damper, p.spring), points);
}

// Before cracking, Eq. 19 signed like the flow: closed-form, differentiated
// automatically in C1.
struct ClosedResidual {
  double flow_m3_s;
  double measured_Pa;
  double half_rho;
  double area1_m2;
  double inv_c2a2_sq;
  template <typename T>
  bool operator()(const T* c1, T* residual) const {
    const T c1a1 = c1[0] * area1_m2;
    residual[0] = measured_Pa - half_rho * (1.0 / (c1a1 * c1a1) + inv_c2a2_sq) * flow_m3_s * std::fabs(flow_m3_s);
    return true;
  }
};

// Any point through the whole model (the bracketed root of the valve balance
// and the play operator's history): the residuals for a parameter vector,
// differentiated by central differences (least_squares.h).
ceres::CostFunction* sweep_cost(const config::Config& base, const std::vector<std::string>& keys,
                                const std::vector<BenchPoint>& points, const std::vector<std::size_t>& rows) {
  std::vector<std::pair<double, double>> ranges;
  for (const auto& k : keys) ranges.push_back(key_range(k));
  auto residuals = [&base, &keys, &points, &rows](const double* theta, double* r) {
    try {
      const std::vector<BenchRowModel> m = evaluate(base, keys, theta, points);
      for (std::size_t j = 0; j < rows.size(); ++j) r[j] = points[rows[j]].pressure_drop_Pa - m[rows[j]].pressure_drop_Pa;
      return true;
    } catch (const InputError&) {
      return false;  // a trial step outside the valid parameters: Ceres shortens it
    } catch (const NumericalError&) {
      return false;
    }
  };
  return new least_squares::FiniteDifferenceCost(residuals, std::move(ranges), static_cast<int>(rows.size()));
}

CalibrationStage stage_report(const Solve& s) {
  CalibrationStage st;
  st.name = s.name;
  st.points = s.points;
  st.parameters = s.parameters;
  st.iterations = s.iterations;
  st.converged = s.converged;
  st.rss_Pa2 = s.rss;
  st.message = s.message;
  return st;
}

Solve run(ceres::Problem& problem, const std::string& name, int points, int parameters) {
  return least_squares::solve(problem, "calibration stage " + name, points, parameters);
}

using least_squares::covariance;
using least_squares::set_bounds;

std::string row_list(const BenchData& data, const std::vector<std::size_t>& rows) {
  if (rows.empty()) return "none";
  std::string out;
  for (std::size_t k = 0; k < rows.size() && k < 8; ++k) out += fmt::format("{}{}", k ? ", " : "", data.points[rows[k]].line);
  if (rows.size() > 8) out += ", ...";
  return "lines " + out;
}

std::string flows_text(const DamperModel& m) {
  return fmt::format("cracking flow {:.4g} L/min (jounce), {:.4g} L/min (rebound); reseating {:.4g} / {:.4g} L/min",
                     crack_flow_m3_s(m, Direction::jounce) * 6e4, crack_flow_m3_s(m, Direction::rebound) * 6e4,
                     crack_flow_m3_s(m, Direction::jounce, Branch::unloading) * 6e4,
                     crack_flow_m3_s(m, Direction::rebound, Branch::unloading) * 6e4);
}

std::size_t informative(const BenchData& data, const std::vector<std::size_t>& rows) {
  std::size_t n = 0;
  for (const std::size_t i : rows) n += data.points[i].flow_m3_s != 0.0 ? 1 : 0;
  return n;
}

class Calibrator {
 public:
  Calibrator(const config::Config& base, const BenchData& data, const CalibrationOptions& options)
      : base_(base), data_(data), options_(options) {}

  CalibrationResult run_fit();

 private:
  // Current values of every fitted key.
  std::vector<double> values(const std::vector<std::string>& keys) const {
    std::vector<double> v;
    for (const auto& k : keys) v.push_back(current_.at(k));
    return v;
  }
  config::Config current_config() const {
    std::vector<std::string> keys;
    std::vector<double> v;
    for (const auto& [k, x] : current_) {
      keys.push_back(k);
      v.push_back(x);
    }
    return with_values(base_, keys, v.data());
  }
  std::vector<BenchRowModel> model_now() const {
    const UnitParams p = current_config().resolve();
    return model_bench_points(make_damper(p.damper, p.spring), data_.points);
  }
  std::vector<std::size_t> closed_rows(const std::vector<BenchRowModel>& m) const {
    std::vector<std::size_t> rows;
    for (std::size_t i = 0; i < m.size(); ++i) {
      if (m[i].mode == ValveMode::closed) rows.push_back(i);
    }
    return rows;
  }
  std::vector<std::size_t> complement(const std::vector<std::size_t>& rows) const {
    std::vector<std::size_t> out;
    std::size_t k = 0;
    for (std::size_t i = 0; i < data_.points.size(); ++i) {
      if (k < rows.size() && rows[k] == i) {
        ++k;
      } else {
        out.push_back(i);
      }
    }
    return out;
  }

  Solve fit_closed(const std::vector<std::size_t>& rows, int round);
  Solve fit_sweep(const std::vector<std::string>& keys, const std::vector<std::size_t>& rows, const std::string& name,
                  const config::Config& fixed);
  void check_count(const std::vector<std::size_t>& rows, std::size_t parameters, const std::string& what,
                   const std::string& keys) const;

  const config::Config& base_;
  const BenchData& data_;
  const CalibrationOptions& options_;
  std::map<std::string, double> current_;  // fitted keys -> SI value
  CalibrationResult result_;
};

void Calibrator::check_count(const std::vector<std::size_t>& rows, std::size_t parameters, const std::string& what,
                             const std::string& keys) const {
  const std::size_t need = parameters + 2;
  if (informative(data_, rows) >= need) return;
  const UnitParams p = current_config().resolve();
  throw InputError(fmt::format("{}: {} point(s) with non-zero flow {} ({}); at least {} are needed to fit {} with a "
                               "standard error. The model with damper.C1 = {:.6g} has {}",
                               data_.source, informative(data_, rows), what, row_list(data_, rows), need, keys,
                               current_.at("damper.C1"), flows_text(make_damper(p.damper, p.spring))));
}

Solve Calibrator::fit_closed(const std::vector<std::size_t>& rows, int round) {
  check_count(rows, 1, "before cracking", "damper.C1");
  const UnitParams p = current_config().resolve();
  const double a1 = 0.25 * kPi * p.damper.orifice_diameter_m * p.damper.orifice_diameter_m;
  const double c2a2 = p.damper.C2 * 0.25 * kPi * p.damper.exit_diameter_m * p.damper.exit_diameter_m;
  double c1 = current_.at("damper.C1");
  ceres::Problem problem;
  for (const std::size_t i : rows) {
    const BenchPoint& pt = data_.points[i];
    auto* cost = new ceres::AutoDiffCostFunction<ClosedResidual, 1, 1>(new ClosedResidual{
        pt.flow_m3_s, pt.pressure_drop_Pa, 0.5 * p.damper.oil_density_kg_m3, a1, 1.0 / (c2a2 * c2a2)});
    problem.AddResidualBlock(cost, nullptr, &c1);
  }
  set_bounds(problem, &c1, {"damper.C1"});
  Solve s = run(problem, fmt::format("closed (round {})", round), static_cast<int>(rows.size()), 1);
  current_["damper.C1"] = c1;
  result_.stages.push_back(stage_report(s));
  return s;
}

Solve Calibrator::fit_sweep(const std::vector<std::string>& keys, const std::vector<std::size_t>& rows,
                            const std::string& name, const config::Config& fixed) {
  std::vector<double> theta = values(keys);
  auto* cost = sweep_cost(fixed, keys, data_.points, rows);
  ceres::Problem problem;
  problem.AddResidualBlock(cost, nullptr, theta.data());
  set_bounds(problem, theta.data(), keys);
  Solve s = run(problem, name, static_cast<int>(rows.size()), static_cast<int>(keys.size()));
  for (std::size_t k = 0; k < keys.size(); ++k) current_[keys[k]] = theta[k];
  result_.stages.push_back(stage_report(s));
  return s;
}

CalibrationResult Calibrator::run_fit() {
  const auto t0 = std::chrono::steady_clock::now();
  const UnitParams p0 = base_.resolve();

  // The keys and their start values.
  std::vector<std::string> free_keys;
  for (const auto& k : options_.free_keys) {
    UnitParams scratch;
    if (always_fitted(k)) continue;  // fitted anyway: freeing it changes nothing
    if (config::find_key(k) == nullptr || field_of(scratch, k) == nullptr) {
      throw InputError(fmt::format("{} {}: not a numeric key of the damper valve; allowed: {} (damper.C1 and "
                                   "damper.C3 are always fitted)",
                                   options_.free_name, excerpt(k), fittable_keys()));
    }
    if (std::find(free_keys.begin(), free_keys.end(), k) != free_keys.end()) {
      throw InputError(fmt::format("{} {}: given twice", options_.free_name, k));
    }
    if (!options_.joint && changes_closed_drop(k)) {
      throw InputError(fmt::format("{} {}: it changes the pressure drop before cracking, where the sequential fit "
                                   "determines C1 alone; fit it together with C1 using {}",
                                   options_.free_name, k, options_.joint_name));
    }
    free_keys.push_back(k);
  }
  UnitParams start = p0;
  for (const std::string k : {"damper.C1", "damper.C3"}) current_[k] = *field_of(start, k);
  for (const auto& k : free_keys) current_[k] = *field_of(start, k);
  std::map<std::string, double> initial = current_;

  // Sequential fit (also the start of the joint one).
  std::vector<std::string> open_keys{"damper.C3"};
  for (const auto& k : free_keys) {
    if (!changes_closed_drop(k)) open_keys.push_back(k);
  }
  const DamperModel m0 = make_damper(p0.damper, p0.spring);
  double q_low = std::numeric_limits<double>::infinity();
  for (const Direction d : {Direction::jounce, Direction::rebound}) {
    for (const Branch b : {Branch::loading, Branch::unloading}) q_low = std::min(q_low, crack_flow_m3_s(m0, d, b));
  }
  std::vector<std::size_t> closed;
  for (std::size_t i = 0; i < data_.points.size(); ++i) {
    if (std::fabs(data_.points[i].flow_m3_s) < q_low) closed.push_back(i);
  }

  std::vector<std::vector<std::size_t>> history;
  Solve closed_fit;
  Solve open_fit;
  std::vector<std::size_t> open;
  int round = 0;
  bool stable = true;
  for (;;) {
    ++round;
    if (round > options_.max_rounds) {
      throw NumericalError(fmt::format("{}: the before/after-cracking classification did not settle in {} rounds",
                                       data_.source, options_.max_rounds));
    }
    closed_fit = fit_closed(closed, round);
    std::vector<std::size_t> next = closed_rows(model_now());
    if (next != closed) {
      const auto seen = std::find(history.begin(), history.end(), next);
      if (seen == history.end()) {
        history.push_back(closed);
        closed = std::move(next);
        continue;
      }
      // The sets cycle: keep the smallest closed set of the cycle (the points
      // that are before cracking in every member) and stop.
      std::vector<std::size_t> smallest = closed;
      for (auto it = seen; it != history.end(); ++it) {
        if (it->size() < smallest.size()) smallest = *it;
      }
      closed = smallest;
      stable = false;
      ++round;
      closed_fit = fit_closed(closed, round);
    }
    open = complement(closed);
    check_count(open, open_keys.size(), "after cracking", fmt::format("{} key(s) after cracking", open_keys.size()));
    std::vector<std::string> fixed_keys;
    std::vector<double> fixed_values;
    for (const auto& [k, x] : current_) {
      if (std::find(open_keys.begin(), open_keys.end(), k) == open_keys.end()) {
        fixed_keys.push_back(k);
        fixed_values.push_back(x);
      }
    }
    const config::Config fixed = with_values(base_, fixed_keys, fixed_values.data());
    open_fit = fit_sweep(open_keys, open, "open", fixed);
    if (!stable) break;
    // Free spring keys move the cracking flows: classify again.
    next = closed_rows(model_now());
    if (next == closed) break;
    history.push_back(closed);
    closed = std::move(next);
  }
  result_.classification_rounds = round;
  result_.classification_stable = stable;

  CalibrationResult& r = result_;
  r.method = options_.joint ? "joint" : "sequential";
  std::vector<std::string> all_keys{"damper.C1"};
  for (const auto& k : open_keys) all_keys.push_back(k);
  for (const auto& k : free_keys) {
    if (changes_closed_drop(k)) all_keys.push_back(k);
  }
  std::map<std::string, double> stderrs;
  std::map<std::string, std::string> stage_of;
  if (!options_.joint) {
    const Eigen::MatrixXd c1 = covariance(closed_fit, {"damper.C1"}, data_.source + ", before cracking");
    const Eigen::MatrixXd c2 = covariance(open_fit, open_keys, data_.source + ", after cracking");
    stderrs["damper.C1"] = std::sqrt(c1(0, 0));
    stage_of["damper.C1"] = "closed";
    for (std::size_t k = 0; k < open_keys.size(); ++k) {
      stderrs[open_keys[k]] = std::sqrt(c2(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(k)));
      stage_of[open_keys[k]] = "open";
    }
    // C3 with the uncertainty of the C1 it was fitted with: the open-stage
    // estimate moves by G dC1, G = -(J2^T J2)^-1 J2^T J1 (J1 = d r_open / d C1).
    std::vector<std::string> keys_c1 = open_keys;
    keys_c1.insert(keys_c1.begin(), "damper.C1");
    std::vector<double> theta = values(keys_c1);
    auto* cost = sweep_cost(base_, keys_c1, data_.points, open);
    ceres::Problem problem;
    problem.AddResidualBlock(cost, nullptr, theta.data());
    const Eigen::MatrixXd j = least_squares::problem_jacobian(problem, "calibration");
    const Eigen::MatrixXd j1 = j.col(0);
    const Eigen::MatrixXd j2 = j.rightCols(j.cols() - 1);
    const Eigen::MatrixXd g = -(j2.transpose() * j2).ldlt().solve(j2.transpose() * j1);
    const Eigen::MatrixXd total = c2 + g * c1(0, 0) * g.transpose();
    r.C3_stderr_with_C1 = std::sqrt(total(0, 0));
  } else {
    // Joint: every key on every point, from the sequential solution.
    std::vector<std::size_t> every(data_.points.size());
    for (std::size_t i = 0; i < every.size(); ++i) every[i] = i;
    check_count(every, all_keys.size(), "in the file", fmt::format("{} key(s) jointly", all_keys.size()));
    const Solve joint = fit_sweep(all_keys, every, "joint", base_);
    const Eigen::MatrixXd c = covariance(joint, all_keys, data_.source + ", joint fit");
    for (std::size_t k = 0; k < all_keys.size(); ++k) {
      stderrs[all_keys[k]] = std::sqrt(c(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(k)));
      stage_of[all_keys[k]] = "joint";
    }
  }

  for (const auto& k : all_keys) {
    FittedParameter fp;
    fp.key = k;
    fp.dim = config::find_key(k)->dim;
    fp.initial = initial.at(k);
    fp.value = current_.at(k);
    fp.stderr_value = stderrs.at(k);
    fp.stage = stage_of.at(k);
    const auto [lo, hi] = key_range(k);
    fp.at_bound = fp.value <= lo || fp.value >= hi;
    r.parameters.push_back(fp);
  }
  r.C1 = current_.at("damper.C1");
  r.C3 = current_.at("damper.C3");
  r.C1_stderr = stderrs.at("damper.C1");
  r.C3_stderr = stderrs.at("damper.C3");
  if (options_.joint) r.C3_stderr_with_C1 = r.C3_stderr;

  // Final model, classification and residuals.
  r.calibrated = current_config();
  const std::vector<BenchRowModel> m = model_now();
  double rss = 0;
  double rss_closed = 0;
  double rss_open = 0;
  for (std::size_t i = 0; i < m.size(); ++i) {
    CalibrationPoint cp;
    const BenchPoint& pt = data_.points[i];
    cp.line = pt.line;
    cp.flow_m3_s = pt.flow_m3_s;
    cp.pressure_drop_Pa = pt.pressure_drop_Pa;
    cp.model_pressure_drop_Pa = m[i].pressure_drop_Pa;
    cp.residual_Pa = pt.pressure_drop_Pa - m[i].pressure_drop_Pa;
    cp.opening_m = m[i].opening_m;
    cp.mode = m[i].mode;
    const bool is_closed = std::binary_search(closed.begin(), closed.end(), i);
    cp.fitted_in = options_.joint ? "joint" : (is_closed ? "closed" : "open");
    const double r2 = cp.residual_Pa * cp.residual_Pa;
    rss += r2;
    (m[i].mode == ValveMode::closed ? rss_closed : rss_open) += r2;
    (m[i].mode == ValveMode::closed ? r.points_closed : r.points_open) += 1;
    r.points.push_back(cp);
  }
  r.rms_residual_Pa = std::sqrt(rss / static_cast<double>(m.size()));
  r.rms_closed_Pa = r.points_closed > 0 ? std::sqrt(rss_closed / r.points_closed) : 0.0;
  r.rms_open_Pa = r.points_open > 0 ? std::sqrt(rss_open / r.points_open) : 0.0;
  r.converged = stable;
  for (const auto& s : r.stages) {
    r.iterations += s.iterations;
    r.converged = r.converged && s.converged;
  }
  r.pressure_was_magnitude = data_.pressure_was_magnitude;
  r.source = data_.source;
  r.fit_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace

CalibrationResult calibrate(const config::Config& base, const BenchData& data, const CalibrationOptions& options) {
  if (data.points.empty()) throw InputError(fmt::format("{}: no bench points", data.source));
  Calibrator c(base, data, options);
  return c.run_fit();
}

StudyResult calibration_study(const CalibrationResult& r) {
  StudyResult out;
  auto& j = out.summary;
  j["source"] = r.source;
  j["method"] = r.method;
  j["pressure_sign"] = r.pressure_was_magnitude ? "magnitude" : "signed";
  j["C1"] = r.C1;
  j["C1_stderr"] = r.C1_stderr;
  j["C3"] = r.C3;
  j["C3_stderr"] = r.C3_stderr;
  j["C3_stderr_with_C1"] = r.C3_stderr_with_C1;
  const UnitParams p = r.calibrated.resolve();
  j["C2"] = p.damper.C2;
  j["C4"] = p.damper.C4;
  nlohmann::ordered_json params = nlohmann::ordered_json::array();
  for (const auto& fp : r.parameters) {
    params.push_back({{"key", fp.key}, {"value", fp.value}, {"stderr", fp.stderr_value}, {"initial", fp.initial},
                      {"unit", std::string(units::si_unit(fp.dim))}, {"stage", fp.stage},
                      {"at_bound", fp.at_bound}});
  }
  j["parameters"] = params;
  j["rms_residual_Pa"] = r.rms_residual_Pa;
  j["rms_closed_Pa"] = r.rms_closed_Pa;
  j["rms_open_Pa"] = r.rms_open_Pa;
  j["points"] = static_cast<int>(r.points.size());
  j["points_closed"] = r.points_closed;
  j["points_open"] = r.points_open;
  const DamperModel m = make_damper(p.damper, p.spring);
  for (const Direction dir : {Direction::jounce, Direction::rebound}) {
    const std::string d(direction_name(dir));
    j["crack_flow_" + d + "_m3_s"] = crack_flow_m3_s(m, dir, Branch::loading);
    j["reseat_flow_" + d + "_m3_s"] = crack_flow_m3_s(m, dir, Branch::unloading);
  }
  j["classification_rounds"] = r.classification_rounds;
  j["classification_stable"] = r.classification_stable;
  j["iterations"] = r.iterations;
  j["converged"] = r.converged;
  nlohmann::ordered_json stages = nlohmann::ordered_json::array();
  for (const auto& s : r.stages) {
    stages.push_back({{"stage", s.name}, {"points", s.points}, {"parameters", s.parameters},
                      {"iterations", s.iterations}, {"converged", s.converged}, {"rss_Pa2", s.rss_Pa2}});
  }
  j["stages"] = stages;
  j["fit_time_s"] = r.fit_time_s;

  Table t({"line", "flow_m3_s", "pressure_drop_Pa", "model_pressure_drop_Pa", "residual_Pa", "opening_m", "mode",
           "fitted_in"});
  t.reserve(r.points.size());
  for (const auto& cp : r.points) {
    t.add_row({static_cast<double>(cp.line), cp.flow_m3_s, cp.pressure_drop_Pa, cp.model_pressure_drop_Pa,
               cp.residual_Pa, cp.opening_m, std::string(mode_name(cp.mode)), cp.fitted_in});
  }
  out.tables["calibration"] = std::move(t);
  return out;
}

std::string calibrated_toml(const CalibrationResult& r) {
  std::string head = fmt::format("# Calibrated by isusim calibrate from {} ({} fit, {} points, rms residual {:.6g} "
                                 "Pa):\n",
                                 r.source, r.method, r.points.size(), r.rms_residual_Pa);
  for (const auto& fp : r.parameters) {
    head += fmt::format("#   {} = {} +- {} {}\n", fp.key, fp.value, fp.stderr_value, units::si_unit(fp.dim));
  }
  return head + r.calibrated.to_toml();
}

}  // namespace isusim
