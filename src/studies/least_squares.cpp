#include "studies/least_squares.h"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

#include "isusim/config/config.h"
#include "isusim/core/error.h"

namespace isusim::least_squares {

std::pair<double, double> key_range(const std::string& key) {
  const config::KeySpec* s = config::find_key(key);
  const double span = s->max - s->min;
  const double inset = 1e-9 * (std::isfinite(span) && span > 0 ? span : 1.0);
  return {s->min_inclusive ? s->min : s->min + inset, s->max_inclusive ? s->max : s->max - inset};
}

bool finite_difference_jacobian(const ResidualFn& f, std::span<const double> theta,
                                std::span<const std::pair<double, double>> ranges, std::span<const double> r0,
                                std::span<double> jacobian) {
  const std::size_t n = r0.size();
  const std::size_t p = theta.size();
  std::vector<double> x(theta.begin(), theta.end());
  std::vector<double> r1(n);
  std::vector<double> r2(n);
  for (std::size_t k = 0; k < p; ++k) {
    const double x0 = x[k];
    const double h = std::max(1e-5 * std::fabs(x0), 1e-8);
    const auto [lo, hi] = ranges[k];
    // The stencil: central, or one-sided (3 points, second order) at a bound.
    double a = 0;
    double b = 0;
    double c0 = 0;
    double ca = 0;
    double cb = 0;
    if (x0 - h >= lo && x0 + h <= hi) {
      a = x0 + h, b = x0 - h, ca = 0.5 / h, cb = -0.5 / h;
    } else if (x0 + 2 * h <= hi) {
      a = x0 + h, b = x0 + 2 * h, c0 = -1.5 / h, ca = 2.0 / h, cb = -0.5 / h;
    } else {
      a = x0 - h, b = x0 - 2 * h, c0 = 1.5 / h, ca = -2.0 / h, cb = 0.5 / h;
    }
    x[k] = a;
    const bool ok_a = f(x.data(), r1.data());
    x[k] = b;
    const bool ok_b = f(x.data(), r2.data());
    x[k] = x0;
    if (!ok_a || !ok_b) return false;
    for (std::size_t i = 0; i < n; ++i) jacobian[i * p + k] = c0 * r0[i] + ca * r1[i] + cb * r2[i];
  }
  return true;
}

FiniteDifferenceCost::FiniteDifferenceCost(ResidualFn f, std::vector<std::pair<double, double>> ranges, int residuals)
    : f_(std::move(f)), ranges_(std::move(ranges)) {
  set_num_residuals(residuals);
  mutable_parameter_block_sizes()->push_back(static_cast<int>(ranges_.size()));
}

bool FiniteDifferenceCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  if (!f_(parameters[0], residuals)) return false;
  if (jacobians == nullptr || jacobians[0] == nullptr) return true;
  const std::size_t n = static_cast<std::size_t>(num_residuals());
  const std::size_t p = ranges_.size();
  return finite_difference_jacobian(f_, std::span<const double>(parameters[0], p), ranges_,
                                    std::span<const double>(residuals, n), std::span<double>(jacobians[0], n * p));
}

ceres::Solver::Options solver_options() {
  ceres::Solver::Options o;
  o.linear_solver_type = ceres::DENSE_QR;
  o.max_num_iterations = 200;
  o.function_tolerance = 1e-15;
  o.gradient_tolerance = 1e-20;
  o.parameter_tolerance = 1e-13;
  o.logging_type = ceres::SILENT;
  o.minimizer_progress_to_stdout = false;
  o.num_threads = 1;
  return o;
}

void set_bounds(ceres::Problem& problem, double* theta, const std::vector<std::string>& keys) {
  for (std::size_t k = 0; k < keys.size(); ++k) {
    const auto [lo, hi] = key_range(keys[k]);
    problem.SetParameterLowerBound(theta, static_cast<int>(k), lo);
    problem.SetParameterUpperBound(theta, static_cast<int>(k), hi);
  }
}

namespace {

Eigen::MatrixXd dense(const ceres::CRSMatrix& crs) {
  Eigen::MatrixXd j = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int r = 0; r < crs.num_rows; ++r) {
    for (int k = crs.rows[static_cast<std::size_t>(r)]; k < crs.rows[static_cast<std::size_t>(r) + 1]; ++k) {
      j(r, crs.cols[static_cast<std::size_t>(k)]) = crs.values[static_cast<std::size_t>(k)];
    }
  }
  return j;
}

}  // namespace

Solve solve(ceres::Problem& problem, const std::string& name, int points, int parameters,
            const ceres::Solver::Options& options) {
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  Solve out;
  out.name = name;
  out.points = points;
  out.parameters = parameters;
  out.iterations = static_cast<int>(summary.iterations.size()) - 1;
  out.converged = summary.termination_type == ceres::CONVERGENCE;
  out.message = summary.message;
  if (!summary.IsSolutionUsable()) {
    throw NumericalError(fmt::format("{}: Ceres found no usable solution: {}", name, summary.message));
  }
  double cost = 0;
  std::vector<double> res;
  ceres::CRSMatrix crs;
  if (!problem.Evaluate(ceres::Problem::EvaluateOptions(), &cost, &res, nullptr, &crs)) {
    throw NumericalError(fmt::format("{}: the model cannot be evaluated at the solution", name));
  }
  out.jacobian = dense(crs);
  out.residuals = Eigen::Map<Eigen::VectorXd>(res.data(), static_cast<Eigen::Index>(res.size()));
  out.rss = out.residuals.squaredNorm();
  return out;
}

Eigen::MatrixXd problem_jacobian(ceres::Problem& problem, const std::string& where) {
  double ignored = 0;
  ceres::CRSMatrix crs;
  if (!problem.Evaluate(ceres::Problem::EvaluateOptions(), &ignored, nullptr, nullptr, &crs)) {
    throw NumericalError(fmt::format("{}: the model cannot be evaluated at the solution", where));
  }
  return dense(crs);
}

Eigen::MatrixXd covariance(const Solve& s, const std::vector<std::string>& keys, const std::string& where) {
  const Eigen::Index n = s.jacobian.rows();
  const Eigen::Index p = s.jacobian.cols();
  const Eigen::MatrixXd jtj = s.jacobian.transpose() * s.jacobian;
  // Scale to unit diagonal so that the rank test does not depend on the units.
  Eigen::VectorXd d = jtj.diagonal().cwiseSqrt();
  std::string names;
  for (const auto& k : keys) names += fmt::format("{}{}", names.empty() ? "" : ", ", k);
  for (Eigen::Index k = 0; k < p; ++k) {
    if (!(d(k) > 0.0)) {
      throw InputError(fmt::format("{}: the points do not depend on {} (zero sensitivity): it cannot be fitted "
                                   "from them",
                                   where, keys[static_cast<std::size_t>(k)]));
    }
  }
  const Eigen::MatrixXd scaled = d.asDiagonal().inverse() * jtj * d.asDiagonal().inverse();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(scaled);
  const double lo = eig.eigenvalues().minCoeff();
  const double hi = eig.eigenvalues().maxCoeff();
  // Central differences are accurate to ~1e-8 relative: a smaller reciprocal
  // condition number is indistinguishable from an exact dependence.
  if (!(lo > 1e-8 * hi)) {
    throw InputError(fmt::format("{}: {} cannot be identified together from these points (J^T J is singular, "
                                 "scaled condition number {:.3g})",
                                 where, names, hi / std::max(lo, 1e-300)));
  }
  if (!(n > p)) {
    throw InputError(fmt::format("{}: {} point(s) for {} parameter(s): a standard error needs more points than "
                                 "parameters",
                                 where, n, p));
  }
  const double sigma2 = s.rss / static_cast<double>(n - p);
  return sigma2 * (d.asDiagonal().inverse() * scaled.inverse() * d.asDiagonal().inverse());
}

}  // namespace isusim::least_squares
