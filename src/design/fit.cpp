#include "isusim/design/fit.h"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <memory>

#include "studies/least_squares.h"
#include "isusim/core/error.h"
#include "isusim/motion/motion.h"
#include "isusim/quasistatic/cycle.h"

namespace isusim::design {
namespace {

using json = nlohmann::ordered_json;

// The residuals of every sample of every test at a parameter vector, and
// their Jacobian, computed once per parameter vector and shared by the
// one-residual blocks Ceres evaluates in turn.
class LoopModel {
 public:
  LoopModel(const Study& study, const config::Config& cfg, const LoopData& data, std::vector<std::pair<double, double>> ranges,
            int threads)
      : study_(study), cfg_(cfg), data_(data), ranges_(std::move(ranges)), threads_(threads) {
    for (const LoopTest& t : data.tests) {
      motions_.push_back(sampled_motion(t.t_s, t.W_D_m, data.source + " test \"" + t.name + "\""));
      offsets_.push_back(n_);
      n_ += t.t_s.size();
    }
  }

  std::size_t residuals() const { return n_; }
  std::size_t parameters() const { return ranges_.size(); }
  int evaluations() const { return evaluations_; }

  // Model forces of every sample (all tests), or the error that stopped it.
  std::string forces(const double* theta, std::vector<double>& F) {
    ++evaluations_;
    F.assign(n_, 0.0);
    UnitModel m;
    try {
      m = make_unit(with_variables(cfg_, study_, std::vector<double>(theta, theta + parameters())).resolve());
    } catch (const InputError& e) {
      return e.what();
    }
    std::vector<std::string> errors(data_.tests.size());
    parallel_for(data_.tests.size(), threads_, [&](std::size_t k) {
      try {
        const std::vector<CycleSample> s = run_sampled_motion(m, motions_[k], false);
        if (const CycleSample* c = first_cavitating_sample(m, s)) {
          errors[k] = fmt::format("test \"{}\": the oil cavitates at t = {:.6g} s (the main-cylinder pressure "
                                  "{:.6g} MPa is below the vapour pressure): the model does not hold there",
                                  data_.tests[k].name, c->t_s, c->p_Pa * 1e-6);
          return;
        }
        for (std::size_t i = 0; i < s.size(); ++i) F[offsets_[k] + i] = s[i].F_w_N;
      } catch (const InputError& e) {
        errors[k] = fmt::format("test \"{}\": {}", data_.tests[k].name, e.what());
      } catch (const NumericalError& e) {
        errors[k] = fmt::format("test \"{}\": {}", data_.tests[k].name, e.what());
      }
    });
    for (const auto& e : errors) {
      if (!e.empty()) return e;
    }
    return {};
  }

  bool residual_vector(const double* theta, double* r) {
    std::vector<double> F;
    if (!forces(theta, F).empty()) return false;
    for (std::size_t k = 0; k < data_.tests.size(); ++k) {
      const LoopTest& t = data_.tests[k];
      for (std::size_t i = 0; i < t.F_w_N.size(); ++i) r[offsets_[k] + i] = t.F_w_N[i] - F[offsets_[k] + i];
    }
    return true;
  }

  // The cached residuals at theta (nullptr if the model fails there).
  const double* residuals_at(const double* theta) {
    if (!same(theta, r_theta_)) {
      r_theta_.assign(theta, theta + parameters());
      r_.assign(n_, 0.0);
      r_ok_ = residual_vector(theta, r_.data());
      j_theta_.clear();
    }
    return r_ok_ ? r_.data() : nullptr;
  }

  // The cached Jacobian at theta, row-major n x p (nullptr if it fails).
  const double* jacobian_at(const double* theta) {
    const double* r = residuals_at(theta);
    if (r == nullptr) return nullptr;
    if (!same(theta, j_theta_)) {
      j_theta_.assign(theta, theta + parameters());
      j_.assign(n_ * parameters(), 0.0);
      const least_squares::ResidualFn f = [this](const double* x, double* out) { return residual_vector(x, out); };
      j_ok_ = least_squares::finite_difference_jacobian(f, std::span<const double>(theta, parameters()), ranges_,
                                                        std::span<const double>(r, n_), j_);
    }
    return j_ok_ ? j_.data() : nullptr;
  }

  std::size_t offset(std::size_t test) const { return offsets_[test]; }
  const std::vector<SampledMotion>& motions() const { return motions_; }

 private:
  bool same(const double* theta, const std::vector<double>& cached) const {
    return cached.size() == parameters() && std::equal(cached.begin(), cached.end(), theta);
  }

  const Study& study_;
  const config::Config& cfg_;
  const LoopData& data_;
  std::vector<std::pair<double, double>> ranges_;
  int threads_;
  std::vector<SampledMotion> motions_;
  std::vector<std::size_t> offsets_;
  std::size_t n_ = 0;
  int evaluations_ = 0;
  std::vector<double> r_theta_;
  std::vector<double> r_;
  bool r_ok_ = false;
  std::vector<double> j_theta_;
  std::vector<double> j_;
  bool j_ok_ = false;
};

// One sample's residual: a row of the shared model.
class SampleResidual : public ceres::CostFunction {
 public:
  SampleResidual(LoopModel* model, std::size_t row) : model_(model), row_(row) {
    set_num_residuals(1);
    mutable_parameter_block_sizes()->push_back(static_cast<int>(model->parameters()));
  }
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const double* r = model_->residuals_at(parameters[0]);
    if (r == nullptr) return false;
    residuals[0] = r[row_];
    if (jacobians == nullptr || jacobians[0] == nullptr) return true;
    const double* J = model_->jacobian_at(parameters[0]);
    if (J == nullptr) return false;
    const std::size_t p = model_->parameters();
    std::copy(J + row_ * p, J + (row_ + 1) * p, jacobians[0]);
    return true;
  }

 private:
  LoopModel* model_;
  std::size_t row_;
};

class Progress : public ceres::IterationCallback {
 public:
  Progress(const ProgressFn& f, int total) : f_(f), total_(total) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    if (f_) {
      f_(static_cast<std::size_t>(std::min(s.iteration, total_)), static_cast<std::size_t>(total_),
         fmt::format("rms {:.6g} N", std::sqrt(2.0 * s.cost / std::max(n_, 1.0))));
    }
    return ceres::SOLVER_CONTINUE;
  }
  void set_points(std::size_t n) { n_ = static_cast<double>(n); }

 private:
  const ProgressFn& f_;
  int total_;
  double n_ = 1;
};

ceres::LossFunction* make_loss(Loss l, double scale) {
  switch (l) {
    case Loss::none: return nullptr;
    case Loss::huber: return new ceres::HuberLoss(scale);
    case Loss::cauchy: return new ceres::CauchyLoss(scale);
    case Loss::soft_l1: return new ceres::SoftLOneLoss(scale);
  }
  return nullptr;
}

}  // namespace

void FitOptions::check() const {
  if (!(threads >= 1 && threads <= 1024)) throw InputError(fmt::format("--threads = {}: must be from 1 to 1024", threads));
  if (!(max_iterations >= 1 && max_iterations <= 100000)) {
    throw InputError(fmt::format("--max-iterations = {}: must be from 1 to 100000", max_iterations));
  }
  if (loss_scale_N && !(*loss_scale_N > 0.0)) {
    throw InputError(fmt::format("--loss-scale = {} N: must be > 0", *loss_scale_N));
  }
}

FitResult fit_study(const Study& study, const config::Config& cfg, const LoopData& data, const FitOptions& options,
                    const ProgressFn& progress) {
  options.check();
  check_study(study, cfg, Command::fit);
  const Loss loss = options.loss.value_or(study.fit.loss);
  const std::optional<double> loss_scale = options.loss_scale_N ? options.loss_scale_N : study.fit.loss_scale_N;
  if (loss != Loss::none && !loss_scale) {
    throw InputError(fmt::format("loss = \"{}\" needs a loss scale (a force), e.g. --loss-scale \"500 N\"",
                                 loss_name(loss)));
  }
  std::vector<std::string> keys;
  std::vector<std::pair<double, double>> ranges;
  for (const Variable& v : study.variables) {
    keys.push_back(v.key);
    ranges.push_back(v.lower_si ? std::pair{*v.lower_si, *v.upper_si} : least_squares::key_range(v.key));
  }
  const std::vector<double> start = start_values(study, cfg, Command::fit);
  for (std::size_t i = 0; i < keys.size(); ++i) {
    if (!(start[i] >= ranges[i].first && start[i] <= ranges[i].second)) {
      throw InputError(fmt::format("{}: start {} is outside the fit's range", study.variables[i].where,
                                   units::format_quantity(start[i], study.variables[i].dim)));
    }
  }
  LoopModel model(study, cfg, data, ranges, options.threads);
  const std::size_t n = model.residuals();
  const std::size_t p = keys.size();
  if (!(n >= p + 2)) {
    throw InputError(fmt::format("{}: {} sample(s) for {} variable(s); a fit with standard errors needs at least {}",
                                 data.source, n, p, p + 2));
  }
  {
    std::vector<double> F;
    const std::string e = model.forces(start.data(), F);
    if (!e.empty()) throw InputError(fmt::format("{}: the model cannot follow the loops at the start values: {}", data.source, e));
  }

  // The problem: one residual block per sample, the loss per sample.
  std::vector<double> theta = start;
  ceres::Problem::Options po;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  std::unique_ptr<ceres::LossFunction> loss_fn(make_loss(loss, loss_scale.value_or(1.0)));
  for (std::size_t i = 0; i < n; ++i) problem.AddResidualBlock(new SampleResidual(&model, i), loss_fn.get(), theta.data());
  for (std::size_t k = 0; k < p; ++k) {
    problem.SetParameterLowerBound(theta.data(), static_cast<int>(k), ranges[k].first);
    problem.SetParameterUpperBound(theta.data(), static_cast<int>(k), ranges[k].second);
  }
  ceres::Solver::Options so = least_squares::solver_options();
  so.max_num_iterations = options.max_iterations;
  Progress cb(progress, options.max_iterations);
  cb.set_points(n);
  so.callbacks.push_back(&cb);
  const least_squares::Solve s = least_squares::solve(problem, "fit " + data.source, static_cast<int>(n),
                                                      static_cast<int>(p), so);
  const Eigen::MatrixXd cov = least_squares::covariance(s, keys, data.source);

  // The result.
  FitResult out;
  out.keys = keys;
  out.values = theta;
  out.converged = s.converged;
  for (std::size_t k = 0; k < p; ++k) out.stderrs.push_back(std::sqrt(cov(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(k))));
  std::vector<double> F;
  const std::string err = model.forces(theta.data(), F);
  if (!err.empty()) throw NumericalError(fmt::format("{}: the model fails at the fitted values: {}", data.source, err));

  json& j = out.result.summary;
  j["source"] = data.source;
  j["study"] = study.source;
  j["model"] = study.fit.model;
  j["loss"] = loss_name(loss);
  if (loss_scale && loss != Loss::none) j["loss_scale_N"] = *loss_scale;
  json values = json::object();
  json stderrs = json::object();
  json initial = json::object();
  json text = json::object();
  json at_bound = json::object();
  for (std::size_t k = 0; k < p; ++k) {
    values[keys[k]] = theta[k];
    stderrs[keys[k]] = out.stderrs[k];
    initial[keys[k]] = start[k];
    text[keys[k]] = fmt::format("{} +- {}", units::format_quantity(theta[k], study.variables[k].dim),
                                units::format_quantity(out.stderrs[k], study.variables[k].dim));
    at_bound[keys[k]] = theta[k] <= ranges[k].first || theta[k] >= ranges[k].second;
  }
  j["values"] = values;
  j["stderr"] = stderrs;
  j["values_text"] = text;
  j["initial"] = initial;
  j["at_bound"] = at_bound;
  // Correlations from (J^T J)^-1 itself (the covariance without sigma^2, so
  // that noise-free loops, RSS = 0, still have them).
  const Eigen::MatrixXd inv = (s.jacobian.transpose() * s.jacobian).inverse();
  json corr = json::array();
  for (std::size_t a = 0; a < p; ++a) {
    json row = json::array();
    for (std::size_t b = 0; b < p; ++b) {
      const auto ia = static_cast<Eigen::Index>(a);
      const auto ib = static_cast<Eigen::Index>(b);
      row.push_back(inv(ia, ib) / std::sqrt(inv(ia, ia) * inv(ib, ib)));
    }
    corr.push_back(row);
  }
  j["keys"] = keys;
  j["correlation"] = corr;
  Table t({"test", "t_s", "W_D_m", "V_m_s", "F_w_N", "model_F_w_N", "residual_N"});
  t.reserve(n);
  double rss = 0;
  json tests = json::array();
  for (std::size_t k = 0; k < data.tests.size(); ++k) {
    const LoopTest& lt = data.tests[k];
    double test_rss = 0;
    double worst = 0;
    for (std::size_t i = 0; i < lt.t_s.size(); ++i) {
      const double model_F = F[model.offset(k) + i];
      const double r = lt.F_w_N[i] - model_F;
      test_rss += r * r;
      worst = std::max(worst, std::fabs(r));
      t.add_row({lt.name, lt.t_s[i], lt.W_D_m[i], model.motions()[k].V_m_s[i], lt.F_w_N[i], model_F, r});
    }
    rss += test_rss;
    tests.push_back(json{{"test", lt.name}, {"points", lt.t_s.size()},
                         {"rms_residual_N", std::sqrt(test_rss / static_cast<double>(lt.t_s.size()))},
                         {"max_abs_residual_N", worst}});
  }
  j["rms_residual_N"] = std::sqrt(rss / static_cast<double>(n));
  j["tests"] = tests;
  j["points"] = n;
  j["parameters"] = p;
  j["iterations"] = s.iterations;
  j["model_evaluations"] = model.evaluations();
  j["converged"] = s.converged;
  j["message"] = s.message;
  out.result.tables["residuals"] = std::move(t);

  std::string head = fmt::format("# Fitted by isusim fit to {} ({} tests, {} samples, rms residual {:.6g} N, {}):\n",
                                 data.source, data.tests.size(), n, std::sqrt(rss / static_cast<double>(n)),
                                 s.converged ? "converged" : "not converged");
  for (std::size_t k = 0; k < p; ++k) head += fmt::format("#   {} = {} +- {} {}\n", keys[k], theta[k], out.stderrs[k], units::si_unit(study.variables[k].dim));
  out.fitted_toml = head + with_variables(cfg, study, theta).to_toml();
  return out;
}

}  // namespace isusim::design
