#include "isusim/terrain/profile.h"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <utility>

#include "isusim/core/error.h"
#include "isusim/core/units.h"

namespace isusim::terrain {

using units::format_number;

Profile::Profile(std::vector<double> x_m, std::vector<double> z_m) : x_(std::move(x_m)), z_(std::move(z_m)) {
  if (x_.size() != z_.size()) {
    throw InputError(fmt::format("profile: {} positions x_m but {} heights z_m: give one height per position",
                                 x_.size(), z_.size()));
  }
  if (x_.size() < 2) throw InputError(fmt::format("profile: {} knot(s): a profile needs at least two", x_.size()));
  for (std::size_t i = 0; i < x_.size(); ++i) {
    if (!std::isfinite(x_[i])) throw InputError(fmt::format("profile: knot {}: x_m = {} is not finite", i, x_[i]));
    if (!std::isfinite(z_[i])) throw InputError(fmt::format("profile: knot {}: z_m = {} is not finite", i, z_[i]));
    if (i > 0 && !(x_[i] > x_[i - 1])) {
      throw InputError(fmt::format("profile: knot {}: x_m = {} m is not greater than the previous {} m: "
                                   "the knots must increase strictly in x",
                                   i, format_number(x_[i]), format_number(x_[i - 1])));
    }
  }
  build_integral();
}

Profile Profile::uniform(double x0_m, double spacing_m, std::vector<double> z_m) {
  if (!(spacing_m > 0.0) || !std::isfinite(spacing_m)) {
    throw InputError(fmt::format("profile: spacing = {} m: must be a finite length > 0", format_number(spacing_m)));
  }
  if (!std::isfinite(x0_m)) throw InputError(fmt::format("profile: first x_m = {} is not finite", x0_m));
  std::vector<double> x(z_m.size());
  for (std::size_t j = 0; j < x.size(); ++j) x[j] = x0_m + static_cast<double>(j) * spacing_m;
  Profile p(std::move(x), std::move(z_m));
  p.uniform_ = true;
  p.inverse_spacing_ = 1.0 / spacing_m;
  return p;
}

void Profile::build_integral() {
  // Trapezoids of (z - z_ref): exact for the piecewise-linear profile.
  z_ref_ = z_.front();
  c_.assign(x_.size(), 0.0);
  slope_.assign(x_.size() - 1, 0.0);
  for (std::size_t i = 1; i < x_.size(); ++i) {
    c_[i] = c_[i - 1] + 0.5 * (x_[i] - x_[i - 1]) * ((z_[i - 1] - z_ref_) + (z_[i] - z_ref_));
    slope_[i - 1] = (z_[i] - z_[i - 1]) / (x_[i] - x_[i - 1]);
  }
}

std::size_t Profile::segment(double x_m) const {
  const std::size_t last = x_.size() - 2;  // index of the last segment
  if (uniform_) {
    const double j = std::floor((x_m - x_.front()) * inverse_spacing_);
    if (!(j > 0.0)) return 0;  // also NaN
    if (j >= static_cast<double>(last)) return last;
    return static_cast<std::size_t>(j);
  }
  if (!(x_m > x_.front())) return 0;
  const auto it = std::upper_bound(x_.begin(), x_.end(), x_m);
  const auto i = static_cast<std::size_t>(it - x_.begin());
  return std::min(i == 0 ? 0 : i - 1, last);
}

Profile::Point Profile::at(double x_m) const {
  // Before the first knot the ground is flat at z_ref (nothing to integrate);
  // after the last, flat at the last height.
  if (!(x_m > x_.front())) return {z_.front(), 0.0};
  if (x_m >= x_.back()) return {z_.back(), c_.back() + (x_m - x_.back()) * (z_.back() - z_ref_)};
  const std::size_t i = segment(x_m);
  const double h = x_m - x_[i];
  const double dz = slope_[i] * h;
  // The height, and the integral to the knot plus the trapezoid from it to x.
  return {z_[i] + dz, c_[i] + h * ((z_[i] - z_ref_) + 0.5 * dz)};
}

double Profile::height(double x_m) const { return at(x_m).z; }

double Profile::integral(double x_m) const { return at(x_m).c + (x_m - x_.front()) * z_ref_; }

double Profile::mean_height(double x_m, double contact_length_m) const {
  if (!(contact_length_m > 0.0)) return height(x_m);
  const double half = 0.5 * contact_length_m;
  return z_ref_ + (at(x_m + half).c - at(x_m - half).c) / contact_length_m;
}

Profile::Contact Profile::contact(double x_m, double contact_length_m) const {
  if (!(contact_length_m > 0.0)) {
    const bool inside = x_m > x_.front() && x_m < x_.back();
    return {height(x_m), inside ? slope_[segment(x_m)] : 0.0};
  }
  // Two lookups: the ends of the pad.
  const double half = 0.5 * contact_length_m;
  const Point lo = at(x_m - half);
  const Point hi = at(x_m + half);
  return {z_ref_ + (hi.c - lo.c) / contact_length_m, (hi.z - lo.z) / contact_length_m};
}

}  // namespace isusim::terrain
