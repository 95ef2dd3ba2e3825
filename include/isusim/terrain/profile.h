// The ground under the vehicle (docs/model.md §12): a longitudinal elevation
// profile z(x), piecewise linear through its knots, flat beyond its ends (the
// height of the first knot before it, of the last after it).
//
// The vehicle asks, at every step and for every road wheel, for the ground
// height averaged over the contact length of the track pad centred on the
// wheel: mean_height() and contact() answer from the cumulative integral of
// the profile, C(x) = integral of z from the first knot to x, stored at the
// knots, so that an average is two lookups and a difference
// (C(x + L/2) - C(x - L/2)) / L; on a uniform profile a lookup is one
// division, on another a binary search.
//
// Sign conventions: x positive in the direction of travel, z positive up, both
// in m; a slope is dz/dx (dimensionless).
#pragma once

#include <cstddef>
#include <vector>

namespace isusim::terrain {

class Profile {
 public:
  /// Knots x_m (strictly increasing) and heights z_m, both finite, at least two.
  /// @throws InputError naming the first knot that breaks a rule.
  Profile(std::vector<double> x_m, std::vector<double> z_m);

  /// Knots x0 + j * spacing, j = 0 .. z_m.size() - 1 (at least two, spacing > 0).
  /// @throws InputError on a bad spacing, fewer than two heights or a non-finite one.
  static Profile uniform(double x0_m, double spacing_m, std::vector<double> z_m);

  /// The height z(x) (linear between knots, flat beyond the ends).
  double height(double x_m) const;

  /// The height averaged over [x - L/2, x + L/2]; L = 0 gives height(x).
  /// Precondition: contact_length_m >= 0 and finite (checked where the vehicle
  /// is configured, not here: this is called at every step).
  double mean_height(double x_m, double contact_length_m) const;

  /// The averaged height and its derivative along x: d/dx of mean_height,
  /// (z(x + L/2) - z(x - L/2)) / L, exact for the piecewise-linear profile
  /// (for L = 0 the slope of the segment under x). Moving at speed v, the
  /// ground under the pad rises at v * slope.
  struct Contact {
    double height_m = 0.0;
    double slope = 0.0;
  };
  Contact contact(double x_m, double contact_length_m) const;

  /// The same average over [x - L/2, x + L/2] of the smooth interpolant
  /// instead: the cubic spline through the knots with zero slope at both ends
  /// (C2 inside, C1 where it joins the flat ends), averaged exactly (its
  /// integral is piecewise quartic). Its height and slope have no kinks where a
  /// knot crosses an end of the pad (docs/model.md §12, "The smooth ground");
  /// L = 0 gives the spline and its slope at x.
  Contact smooth_contact(double x_m, double contact_length_m) const;

  /// The integral of z from the first knot to x (m^2), extended with the end
  /// heights beyond the ends (so negative before the first knot).
  double integral(double x_m) const;

  double x_begin_m() const { return x_.front(); }
  double x_end_m() const { return x_.back(); }
  const std::vector<double>& x_m() const { return x_; }
  const std::vector<double>& z_m() const { return z_; }
  std::size_t knots() const { return x_.size(); }
  /// True when the knots are equally spaced (lookups without a search).
  bool is_uniform() const { return uniform_; }

 private:
  // Index i of the segment [x_i, x_{i+1}] that holds x (clamped to the first
  // and last segments).
  std::size_t segment(double x_m) const;
  void build_integral();
  // The height at x and the integral of (z - z_ref) from the first knot to x.
  struct Point {
    double z;
    double c;
  };
  Point at(double x_m) const;
  // The same for the spline, and its slope.
  struct SplinePoint {
    double z;
    double slope;
    double c;
  };
  SplinePoint spline_at(double x_m) const;
  void build_spline();

  std::vector<double> x_;
  std::vector<double> z_;
  std::vector<double> c_;      // integral of (z - z_ref) from x_0 to each knot
  std::vector<double> slope_;  // dz/dx of each segment
  std::vector<double> m_;      // the spline's second derivative at each knot
  std::vector<double> cs_;     // integral of (spline - z_ref) from x_0 to each knot
  double z_ref_ = 0.0;     // the first height: keeps c_ small for profiles at a large altitude
  bool uniform_ = false;
  double inverse_spacing_ = 0.0;
};

}  // namespace isusim::terrain
