// Shared pieces of isusim's least-squares fits with Ceres Solver: the
// flow-bench calibration (calibration.cpp) and the fit to measured loops
// (src/design/fit.cpp). Private to the library (not under include/): Ceres
// and Eigen stay out of the public headers.
//
// - key_range: the allowed range of a configuration key as bounds of a fit;
// - finite_difference_jacobian / FiniteDifferenceCost: residuals that go
//   through the whole model (roots, the valve's history) differentiated by
//   central differences, one-sided at a bound;
// - solver_options, set_bounds, solve: one Ceres solve and the Jacobian and
//   residuals at its solution;
// - covariance: sigma^2 (J^T J)^-1, sigma^2 = RSS / (n - p), with a rank test.
#pragma once

#include <Eigen/Dense>
#include <ceres/ceres.h>
#include <functional>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace isusim::least_squares {

/// Allowed range of a key in SI (inclusive ends; an exclusive end is moved
/// inside by a relative 1e-9 of the range).
std::pair<double, double> key_range(const std::string& key);

/// Residuals r(theta) (n values); false where the model cannot be evaluated
/// (a trial step outside the valid parameters).
using ResidualFn = std::function<bool(const double* theta, double* residuals)>;

/// d r / d theta, row-major n x p. The model is solved to round-off, so a
/// relative step of 1e-5 (near eps^(1/3)) balances truncation and rounding;
/// where the central stencil would leave a key's range (a friction fitted to
/// zero), the second-order one-sided stencil inside the range is used.
/// `r0` holds the residuals at theta. Returns false if an evaluation failed.
bool finite_difference_jacobian(const ResidualFn& f, std::span<const double> theta,
                                std::span<const std::pair<double, double>> ranges, std::span<const double> r0,
                                std::span<double> jacobian);

/// A Ceres cost function: the n residuals of `f` in one block of p parameters.
class FiniteDifferenceCost : public ceres::CostFunction {
 public:
  FiniteDifferenceCost(ResidualFn f, std::vector<std::pair<double, double>> ranges, int residuals);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  ResidualFn f_;
  std::vector<std::pair<double, double>> ranges_;
};

/// Dense QR, tight tolerances, silent, one thread.
ceres::Solver::Options solver_options();

/// Bounds of each parameter: the key's allowed range.
void set_bounds(ceres::Problem& problem, double* theta, const std::vector<std::string>& keys);

/// One solve: its report, and the Jacobian and residuals at the solution.
struct Solve {
  std::string name;
  int points = 0;
  int parameters = 0;
  int iterations = 0;
  bool converged = false;
  std::string message;  ///< Ceres' termination message
  Eigen::MatrixXd jacobian;
  Eigen::VectorXd residuals;
  double rss = 0;       ///< sum of squared residuals (as Ceres sees them: after a robust loss)
};

/// Solves the problem. @throws NumericalError if Ceres finds no usable
/// solution or the model cannot be evaluated there.
Solve solve(ceres::Problem& problem, const std::string& name, int points, int parameters,
            const ceres::Solver::Options& options = solver_options());

/// The Jacobian of a problem's residuals at its current parameters.
/// @throws NumericalError if the model cannot be evaluated there.
Eigen::MatrixXd problem_jacobian(ceres::Problem& problem, const std::string& where);

/// sigma^2 (J^T J)^-1 with sigma^2 = RSS / (n - p).
/// @throws InputError naming the keys if a residual does not depend on a key
///         or J^T J is singular (the keys cannot be identified together).
Eigen::MatrixXd covariance(const Solve& s, const std::vector<std::string>& keys, const std::string& where);

}  // namespace isusim::least_squares
