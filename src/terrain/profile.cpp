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
  build_spline();
}

void Profile::build_spline() {
  // The clamped cubic spline (zero slope at both ends, joining the flat ends
  // with a continuous slope): the tridiagonal system for the second
  // derivatives M_i, h_{i-1} M_{i-1} + 2 (h_{i-1} + h_i) M_i + h_i M_{i+1} =
  // 6 (slope_i - slope_{i-1}), with the end rows 2 h M_0 + h M_1 = 6 slope_0
  // and h M_{n-2} + 2 h M_{n-1} = -6 slope_{n-2}; diagonally dominant, solved
  // by elimination without pivoting (Thomas).
  const std::size_t n = x_.size();
  std::vector<double> diag(n);
  std::vector<double> upper(n, 0.0);
  m_.assign(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const double h_lo = i > 0 ? x_[i] - x_[i - 1] : 0.0;
    const double h_hi = i + 1 < n ? x_[i + 1] - x_[i] : 0.0;
    const double s_lo = i > 0 ? slope_[i - 1] : 0.0;
    const double s_hi = i + 1 < n ? slope_[i] : 0.0;
    diag[i] = 2.0 * (h_lo + h_hi);
    upper[i] = h_hi;
    m_[i] = 6.0 * (s_hi - s_lo);
    if (i > 0) {
      const double f = h_lo / diag[i - 1];
      diag[i] -= f * upper[i - 1];
      m_[i] -= f * m_[i - 1];
    }
  }
  for (std::size_t i = n; i-- > 0;) {
    if (i + 1 < n) m_[i] -= upper[i] * m_[i + 1];
    m_[i] /= diag[i];
  }
  // Its integral of (s - z_ref) over each segment: h (Z_i + Z_i+1) / 2 - h^3 (M_i + M_i+1) / 24.
  cs_.assign(n, 0.0);
  for (std::size_t i = 1; i < n; ++i) {
    const double h = x_[i] - x_[i - 1];
    cs_[i] = cs_[i - 1] + 0.5 * h * ((z_[i - 1] - z_ref_) + (z_[i] - z_ref_)) - h * h * h * (m_[i - 1] + m_[i]) / 24.0;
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

Profile::SplinePoint Profile::spline_at(double x_m) const {
  if (!(x_m > x_.front())) return {z_.front(), 0.0, 0.0};
  if (x_m >= x_.back()) return {z_.back(), 0.0, cs_.back() + (x_m - x_.back()) * (z_.back() - z_ref_)};
  const std::size_t i = segment(x_m);
  const double h = x_[i + 1] - x_[i];
  const double a = x_m - x_[i];  // from the knot below
  const double b = h - a;        // to the knot above
  const double Mi = m_[i];
  const double Mj = m_[i + 1];
  const double Zi = z_[i] - z_ref_;
  const double Zj = z_[i + 1] - z_ref_;
  // s = M_i b^3/(6h) + M_i+1 a^3/(6h) + (Z_i/h - M_i h/6) b + (Z_i+1/h - M_i+1 h/6) a, and its integral from x_i.
  const double ci = Zi / h - Mi * h / 6.0;
  const double cj = Zj / h - Mj * h / 6.0;
  const double z = (Mi * b * b * b + Mj * a * a * a) / (6.0 * h) + ci * b + cj * a;
  const double slope = (Mj * a * a - Mi * b * b) / (2.0 * h) + cj - ci;
  const double hb = a * (h + b);  // h^2 - b^2
  const double c = cs_[i] + (Mi * hb * (h * h + b * b) + Mj * a * a * a * a) / (24.0 * h) + 0.5 * (ci * hb + cj * a * a);
  return {z_ref_ + z, slope, c};
}

Profile::Contact Profile::smooth_contact(double x_m, double contact_length_m) const {
  if (!(contact_length_m > 0.0)) {
    const SplinePoint p = spline_at(x_m);
    return {p.z, p.slope};
  }
  const double half = 0.5 * contact_length_m;
  const SplinePoint lo = spline_at(x_m - half);
  const SplinePoint hi = spline_at(x_m + half);
  return {z_ref_ + (hi.c - lo.c) / contact_length_m, (hi.z - lo.z) / contact_length_m};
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
