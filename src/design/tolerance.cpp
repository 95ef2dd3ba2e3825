#include "isusim/design/tolerance.h"

#include <algorithm>
#include <boost/math/distributions/normal.hpp>
#include <cmath>
#include <fmt/format.h>
#include <limits>

#include "isusim/core/error.h"

namespace isusim::design {
namespace {

using json = nlohmann::ordered_json;


// A column name for a metric: unique even when one metric is asked at two overrides.
std::string metric_column(const std::vector<MetricRef>& refs, std::size_t i) {
  std::size_t same = 0;
  for (const auto& r : refs) same += r.study == refs[i].study && r.metric == refs[i].metric ? 1 : 0;
  if (same == 1) return refs[i].study + "." + refs[i].metric;
  return fmt::format("metric{}_{}.{}", i + 1, refs[i].study, refs[i].metric);
}

// The study, after checking that tolerance can use it with these options.
const Study& checked(const Study& study, const config::Config& cfg, const ToleranceOptions& options) {
  options.check();
  check_study(study, cfg, Command::tolerance);
  return study;
}

}  // namespace


void ToleranceOptions::check() const {
  if (!(samples >= 2 && samples <= 10000000)) {
    throw InputError(fmt::format("--samples = {}: must be from 2 to 10000000", samples));
  }
  if (!(bootstrap >= 0 && bootstrap <= 100000)) {
    throw InputError(fmt::format("--bootstrap = {}: must be from 0 to 100000", bootstrap));
  }
  if (!(confidence > 0.0 && confidence < 1.0)) {
    throw InputError(fmt::format("--confidence = {}: must be > 0 and < 1", confidence));
  }
  if (!(bins >= 1 && bins <= 10000)) throw InputError(fmt::format("--bins = {}: must be from 1 to 10000", bins));
  if (!(threads >= 1 && threads <= 1024)) throw InputError(fmt::format("--threads = {}: must be from 1 to 1024", threads));
}

double tolerance_value(const Variable& v, double mean, double u) {
  if (v.distribution == Distribution::uniform) return *v.lower_si + u * (*v.upper_si - *v.lower_si);
  // Normal, truncated to [lower, upper] (if given) and the key's allowed range.
  const config::KeySpec* spec = config::find_key(v.key);
  double a = spec->min;
  double b = spec->max;
  if (v.lower_si) {
    a = std::max(a, *v.lower_si);
    b = std::min(b, *v.upper_si);
  }
  const double sigma = *v.sigma_si;
  const boost::math::normal_distribution<double> phi;
  const auto cdf = [&](double x) {
    if (x == -std::numeric_limits<double>::infinity()) return 0.0;
    if (x == std::numeric_limits<double>::infinity()) return 1.0;
    return boost::math::cdf(phi, (x - mean) / sigma);
  };
  const double pa = cdf(a);
  const double pb = cdf(b);
  double p = pa + u * (pb - pa);
  p = std::clamp(p, std::numeric_limits<double>::min(), 1.0 - 0x1.0p-53);
  double x = mean + sigma * boost::math::quantile(phi, p);
  // An exclusive bound of the key stays excluded.
  if (!(x > spec->min) && !spec->min_inclusive) x = std::nextafter(spec->min, spec->max);
  if (!(x < spec->max) && !spec->max_inclusive) x = std::nextafter(spec->max, spec->min);
  return std::clamp(x, a, b);
}

void ToleranceRows::append(const ToleranceRows& next) {
  if (next.first != first + count) {
    throw InputError(fmt::format("tolerance rows: rows from {} cannot follow rows {} to {}", next.first, first,
                                 first + count));
  }
  values.insert(values.end(), next.values.begin(), next.values.end());
  errors.insert(errors.end(), next.errors.begin(), next.errors.end());
  count += next.count;
}

TolerancePlan::TolerancePlan(const Study& study, const config::Config& cfg, const ToleranceOptions& options)
    : study_(checked(study, cfg, options)),
      options_(options),
      means_(start_values(study, cfg, Command::tolerance)),
      refs_(evaluated_metrics(study, Command::tolerance)),
      eval_(study, cfg, refs_),
      design_(saltelli_design(study.variables.size(), options.samples, options.sampling, options.seed)),
      n_(options.samples),
      blocks_(design_.blocks(options.sensitivity)) {}

std::vector<double> TolerancePlan::inputs(std::size_t row) const {
  const std::size_t k = study_.variables.size();
  std::vector<double> u(k);
  design_.row(row / n_, row % n_, u);
  std::vector<double> x(k);
  for (std::size_t i = 0; i < k; ++i) x[i] = tolerance_value(study_.variables[i], means_[i], u[i]);
  return x;
}

ToleranceRows TolerancePlan::evaluate(std::size_t first, std::size_t count, const ProgressFn& progress) const {
  const std::size_t total = evaluations();
  if (!(first <= total && count <= total - first)) {
    throw InputError(fmt::format("tolerance rows {} to {}: the study has rows 0 to {}", first, first + count,
                                 total - 1));
  }
  const std::size_t m = refs_.size();
  ToleranceRows out;
  out.first = first;
  out.count = count;
  out.values.assign(count * m, std::numeric_limits<double>::quiet_NaN());
  out.errors.resize(count);
  const std::size_t report_every = std::max<std::size_t>(1, count / 1000);
  parallel_for(
      count, options_.threads,
      [&](std::size_t i) {
        const MetricValues mv = eval_(inputs(first + i));
        std::copy(mv.values.begin(), mv.values.end(), out.values.begin() + static_cast<std::ptrdiff_t>(i * m));
        out.errors[i] = mv.error;
      },
      [&](std::size_t done) {
        if (progress && (done % report_every == 0 || done == count)) progress(done, count, "");
      });
  return out;
}

ToleranceResult tolerance_study(const Study& study, const config::Config& cfg, const ToleranceOptions& options,
                                const ProgressFn& progress) {
  const TolerancePlan plan(study, cfg, options);
  return plan.assemble(plan.evaluate(0, plan.evaluations(), progress));
}

ToleranceResult TolerancePlan::assemble(const ToleranceRows& rows) const {
  const Study& study = study_;
  const ToleranceOptions& options = options_;
  const std::vector<double>& means = means_;
  const std::vector<MetricRef>& refs = refs_;
  const std::size_t k = study.variables.size();
  const std::size_t n = n_;
  const std::size_t m = refs.size();
  const std::size_t total = evaluations();
  if (rows.first != 0 || rows.count != total || rows.values.size() != total * m || rows.errors.size() != total) {
    throw InputError(fmt::format("tolerance: {} rows from row {} given, the study has {} rows", rows.count,
                                 rows.first, total));
  }
  const std::vector<double>& values = rows.values;
  std::vector<unsigned char> failed(total, 0);
  for (std::size_t r = 0; r < total; ++r) failed[r] = rows.errors[r].empty() ? 0 : 1;
  std::size_t failures = 0;
  for (const unsigned char f : failed) failures += f;

  ToleranceResult out;
  out.evaluations = total;
  out.failed_evaluations = failures;
  json& j = out.result.summary;
  j["study"] = study.source;
  j["samples"] = n;
  j["sampling"] = sampling_name(options.sampling);
  j["seed"] = options.seed;
  j["sensitivity"] = options.sensitivity;
  j["evaluations"] = total;
  j["failed_evaluations"] = failures;
  json vars = json::array();
  for (std::size_t i = 0; i < k; ++i) {
    const Variable& v = study.variables[i];
    json e{{"key", v.key}, {"distribution", v.distribution == Distribution::normal ? "normal" : "uniform"}};
    if (v.distribution == Distribution::normal) {
      e["mean"] = means[i];
      e["sigma"] = *v.sigma_si;
    }
    if (v.lower_si) {
      e["lower"] = *v.lower_si;
      e["upper"] = *v.upper_si;
    }
    vars.push_back(e);
  }
  j["variables"] = vars;

  // Per metric: the distribution over the rows of A, the indices from all blocks.
  const auto column = [&](std::size_t block, std::size_t metric) {
    std::vector<double> c(n);
    for (std::size_t r = 0; r < n; ++r) c[r] = values[(block * n + r) * m + metric];
    return c;
  };
  Table hist({"metric", "bin", "lower", "upper", "count"});
  Table sens({"metric", "variable", "first_order", "first_order_low", "first_order_high", "total", "total_low",
              "total_high"});
  json metrics = json::array();
  for (std::size_t q = 0; q < m; ++q) {
    const std::vector<double> yA = column(0, q);
    const SampleStatistics st = describe(yA, options.bins);
    const std::string name = metric_column(refs, q);
    // No successful evaluation: no statistics (null), not zeros.
    const auto stat = [&](double v) { return st.count > 0 ? json(v) : json(nullptr); };
    json e{{"name", name},         {"study", refs[q].study}, {"metric", refs[q].metric},
           {"at", refs[q].at_json()}, {"count", st.count},    {"mean", stat(st.mean)},
           {"std", stat(st.std_dev)}, {"min", stat(st.min)},   {"max", stat(st.max)}};
    json pct = json::object();
    for (std::size_t p = 0; p < st.percentile_levels.size(); ++p) {
      pct[fmt::format("p{}", static_cast<int>(st.percentile_levels[p]))] =
          st.count > 0 ? json(st.percentiles[p]) : json(nullptr);
    }
    e["percentiles"] = pct;
    for (std::size_t b = 0; b < st.bin_counts.size(); ++b) {
      hist.add_row({name, static_cast<double>(b + 1), st.bin_edges[b], st.bin_edges[b + 1],
                    static_cast<double>(st.bin_counts[b])});
    }
    if (options.sensitivity) {
      std::vector<std::vector<double>> yAB;
      for (std::size_t i = 0; i < k; ++i) yAB.push_back(column(2 + i, q));
      const SensitivityResult s =
          saltelli_indices(yA, column(1, q), yAB, options.bootstrap, options.confidence, options.seed + q);
      e["variance"] = s.variance;
      e["sensitivity_rows"] = s.rows;
      e["sensitivity_defined"] = s.defined;
      json idx = json::array();
      for (std::size_t i = 0; i < k; ++i) {
        const SobolIndex& si = s.indices[i];
        idx.push_back(json{{"variable", study.variables[i].key}, {"first_order", si.first},
                           {"first_order_ci", json::array({si.first_low, si.first_high})}, {"total", si.total},
                           {"total_ci", json::array({si.total_low, si.total_high})}});
        sens.add_row({name, study.variables[i].key, si.first, si.first_low, si.first_high, si.total, si.total_low,
                      si.total_high});
      }
      e["indices"] = idx;
    }
    metrics.push_back(e);
  }
  j["metrics"] = metrics;
  j["confidence"] = options.confidence;
  j["bootstrap"] = options.bootstrap;

  // The share of the sample that meets every constraint.
  if (!study.constraints.empty()) {
    const std::size_t c0 = study.objectives.size();
    std::size_t ok_rows = 0;
    std::size_t meets = 0;
    json per = json::array();
    std::vector<std::size_t> each(study.constraints.size(), 0);
    for (std::size_t r = 0; r < n; ++r) {
      if (failed[r]) continue;
      ++ok_rows;
      bool all = true;
      for (std::size_t c = 0; c < study.constraints.size(); ++c) {
        const Constraint& con = study.constraints[c];
        const double v = values[r * m + c0 + c];
        const bool meet = con.relation == Relation::at_most ? v <= con.limit_si : v >= con.limit_si;
        each[c] += meet ? 1 : 0;
        all = all && meet;
      }
      meets += all ? 1 : 0;
    }
    for (std::size_t c = 0; c < study.constraints.size(); ++c) {
      const Constraint& con = study.constraints[c];
      per.push_back(json{{"study", con.ref.study}, {"metric", con.ref.metric}, {"at", con.ref.at_json()},
                         {"op", relation_text(con.relation)}, {"limit", con.limit_si},
                         {"fraction", ok_rows > 0 ? static_cast<double>(each[c]) / static_cast<double>(ok_rows) : 0.0}});
    }
    j["yield"] = ok_rows > 0 ? static_cast<double>(meets) / static_cast<double>(ok_rows) : 0.0;
    j["constraints"] = per;
  }

  // The sample itself (the rows of A).
  std::vector<std::string> cols{"sample"};
  for (const Variable& v : study.variables) cols.push_back(v.key + units::column_suffix(v.dim));
  for (std::size_t q = 0; q < m; ++q) cols.push_back(metric_column(refs, q));
  cols.emplace_back("status");
  cols.emplace_back("error");
  Table samples(cols);
  samples.reserve(n);
  for (std::size_t r = 0; r < n; ++r) {
    std::vector<Cell> row{static_cast<double>(r + 1)};
    for (const double x : inputs(r)) row.emplace_back(x);
    for (std::size_t q = 0; q < m; ++q) {
      const double v = values[r * m + q];
      row.push_back(std::isfinite(v) ? Cell(v) : Cell(std::string()));
    }
    row.emplace_back(std::string(failed[r] ? "error" : "ok"));
    row.emplace_back(rows.errors[r]);
    samples.add_row(std::move(row));
  }
  out.result.tables["samples"] = std::move(samples);
  out.result.tables["histograms"] = std::move(hist);
  if (options.sensitivity) out.result.tables["sensitivity"] = std::move(sens);
  return out;
}

}  // namespace isusim::design
