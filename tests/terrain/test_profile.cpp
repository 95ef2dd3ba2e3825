// The ground under a wheel: heights, averages over a contact length and their
// slopes against closed forms (linear ground, a triangle, a semicircle) and
// identities (uniform and searched lookups agree, the slope is the derivative
// of the average, an altitude offset passes through exactly).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "isusim/core/error.h"
#include "isusim/terrain/course.h"
#include "isusim/terrain/profile.h"

using namespace isusim;
using namespace isusim::terrain;

namespace {
Course class_e_50m() {
  CourseOptions o;
  o.length_m = 50.0;
  return make_course("iso8608:E", o);
}
}  // namespace

TEST(Profile, InterpolatesLinearlyAndIsFlatBeyondTheEnds) {
  const Profile p({0.0, 1.0, 3.0}, {0.0, 2.0, 1.0});
  EXPECT_DOUBLE_EQ(p.height(0.5), 1.0);
  EXPECT_DOUBLE_EQ(p.height(2.0), 1.5);
  EXPECT_DOUBLE_EQ(p.height(-4.0), 0.0);
  EXPECT_DOUBLE_EQ(p.height(10.0), 1.0);
  EXPECT_DOUBLE_EQ(p.integral(3.0), 1.0 + 3.0);  // trapezoids 1 and 3
  EXPECT_DOUBLE_EQ(p.integral(5.0), 4.0 + 2.0);  // flat at 1 beyond the end
}

TEST(Profile, AverageOfLinearGroundIsItsMidpointValue) {
  // z = 0.3 + 0.02 x on irregular knots: the average over [x - L/2, x + L/2] is z(x).
  std::vector<double> x, z;
  for (double xi = 0.0; xi <= 20.0; xi += 0.37 + 0.1 * std::sin(xi)) {
    x.push_back(xi);
    z.push_back(0.3 + 0.02 * xi);
  }
  const Profile p(x, z);
  for (double xi = 1.0; xi < 18.0; xi += 0.731) {
    EXPECT_NEAR(p.mean_height(xi, 0.25), 0.3 + 0.02 * xi, 1e-14);
    EXPECT_NEAR(p.contact(xi, 0.6).slope, 0.02, 1e-13);
  }
}

TEST(Profile, AverageOverATriangleIsItsArea) {
  const Profile p({0.0, 1.0, 2.0}, {0.0, 1.0, 0.0});
  // [0.5, 1.5]: two trapezoids of 0.375 each.
  EXPECT_DOUBLE_EQ(p.mean_height(1.0, 1.0), 0.75);
  // [-1, 3]: the whole triangle (area 1) and flat zero ground around it.
  EXPECT_DOUBLE_EQ(p.mean_height(1.0, 4.0), 0.25);
  // [1.5, 2.5]: 0.125 on the triangle, nothing after it.
  EXPECT_DOUBLE_EQ(p.mean_height(2.0, 1.0), 0.125);
}

TEST(Profile, SlopeIsTheDerivativeOfTheAverage) {
  const Course c = class_e_50m();
  const double L = 0.27, h = 1e-6;
  for (double x = 3.0; x < 45.0; x += 1.713) {
    const double fd = (c.profile.mean_height(x + h, L) - c.profile.mean_height(x - h, L)) / (2.0 * h);
    EXPECT_NEAR(c.profile.contact(x, L).slope, fd, 1e-6 * std::max(1.0, std::abs(fd))) << "x " << x;
  }
}

TEST(Profile, UniformLookupAgreesWithTheSearch) {
  std::vector<double> z;
  for (int j = 0; j < 2001; ++j) z.push_back(0.01 * std::sin(0.37 * j) + 1e-3 * j);
  const Profile uniform = Profile::uniform(-3.0, 0.05, z);
  const Profile searched(uniform.x_m(), uniform.z_m());
  ASSERT_TRUE(uniform.is_uniform());
  ASSERT_FALSE(searched.is_uniform());
  for (double x = -5.0; x < 100.0; x += 0.0137) {
    EXPECT_NEAR(uniform.mean_height(x, 0.3), searched.mean_height(x, 0.3), 1e-12);
    EXPECT_NEAR(uniform.height(x), searched.height(x), 1e-12);
  }
}

TEST(Profile, AnAltitudeOffsetPassesThroughExactly) {
  std::vector<double> z, zh;
  for (int j = 0; j < 200001; ++j) {
    z.push_back(0.02 * std::sin(0.013 * j));
    zh.push_back(z.back() + 1500.0);  // the same profile at 1500 m altitude
  }
  const Profile p = Profile::uniform(0.0, 0.05, z), q = Profile::uniform(0.0, 0.05, zh);
  for (double x : {3.0, 5000.0, 9999.9}) EXPECT_NEAR(q.mean_height(x, 0.25) - p.mean_height(x, 0.25), 1500.0, 1e-9);
}

TEST(Profile, HalfroundHoldsTheAreaOfASemicircle) {
  CourseOptions o;
  o.length_m = 30.0;
  const double r = 8 * 0.0254;
  const Course c = make_course("halfround:8in", o);
  EXPECT_DOUBLE_EQ(c.obstacle_begin_m, 10.0);
  EXPECT_DOUBLE_EQ(c.obstacle_end_m, 10.0 + 2 * r);
  // A window over the whole obstacle: pi r^2 / 2 over its length; the
  // 256-chord polygon falls short by 1 - sin(t)/t of the segment angles, 2.5e-5.
  const double L = 2.0;
  const double exact = M_PI * r * r / 2.0 / L;
  EXPECT_NEAR(c.profile.mean_height(10.0 + r, L), exact, 3e-5 * exact);
  EXPECT_GT(exact - c.profile.mean_height(10.0 + r, L), 2e-5 * exact);  // inscribed: a little less
  EXPECT_DOUBLE_EQ(c.profile.height(10.0 + r), r);  // the top is a knot
  EXPECT_DOUBLE_EQ(c.profile.height(9.99), 0.0);
  EXPECT_DOUBLE_EQ(c.profile.height(10.0 + 2 * r + 0.01), 0.0);
}

TEST(Profile, RefusesKnotsThatAreNotAProfile) {
  auto message = [](auto f) {
    try {
      f();
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message([] { Profile({0.0}, {0.0}); }).find("at least two"), std::string::npos);
  EXPECT_NE(message([] { Profile({0.0, 1.0, 1.0}, {0.0, 0.0, 0.0}); }).find("knot 2"), std::string::npos);
  EXPECT_NE(message([] { Profile({0.0, 1.0}, {0.0, NAN}); }).find("not finite"), std::string::npos);
  EXPECT_NE(message([] { Profile::uniform(0.0, 0.0, {0.0, 1.0}); }).find("spacing"), std::string::npos);
}

// The smooth ground (docs/model.md §12): the clamped cubic spline reproduces a
// cubic whose slope is zero at both ends, z = H (3 u^2 - 2 u^3), u = x / D, so
// its average over a pad is the cubic's, integral H D (u^3 - u^4 / 2); the
// ground is flat at 0 before the first knot.
TEST(Profile, SmoothAverageOfAClampedCubicIsItsClosedForm) {
  const double H = 0.4, D = 6.0;
  std::vector<double> x, z;
  for (double xi = 0.0; xi <= D + 1e-12; xi += (x.size() % 3 == 0 ? 0.07 : 0.11)) {
    x.push_back(xi);
    z.push_back(H * (3.0 * std::pow(xi / D, 2) - 2.0 * std::pow(xi / D, 3)));
  }
  x.push_back(D);
  z.push_back(H);
  if (x[x.size() - 1] - x[x.size() - 2] < 1e-3) {  // no sliver at the end
    x.erase(x.end() - 2);
    z.erase(z.end() - 2);
  }
  const Profile p(x, z);
  const auto cubic = [&](double xi) { return xi <= 0.0 ? 0.0 : H * (3.0 * std::pow(xi / D, 2) - 2.0 * std::pow(xi / D, 3)); };
  const auto F = [&](double xi) { return xi <= 0.0 ? 0.0 : H * D * (std::pow(xi / D, 3) - 0.5 * std::pow(xi / D, 4)); };
  const double L = 0.25;
  for (double xi : {0.05, 0.9, 2.345, 3.0, 4.71, 5.8}) {
    const Profile::Contact c = p.smooth_contact(xi, L);
    const double a = xi - L / 2, b = xi + L / 2;
    EXPECT_NEAR(c.height_m, (F(b) - F(a)) / L, 1e-12) << "x " << xi;
    EXPECT_NEAR(c.slope, (cubic(b) - cubic(a)) / L, 1e-12) << "x " << xi;
    EXPECT_NEAR(p.smooth_contact(xi, 0.0).height_m, cubic(xi), 1e-12) << "x " << xi;
  }
}

// Its point: where a knot crosses an end of the pad the rate of change of the
// slope is continuous (the piecewise-linear average's jumps there by the
// change of the segments' slopes over L).
TEST(Profile, SmoothAverageHasNoKinkWhereAKnotCrossesThePadEdge) {
  const Course c = class_e_50m();
  const double L = 0.25, e = 1e-6;
  const std::vector<double>& xk = c.profile.x_m();
  double jump_linear = 0, jump_smooth = 0;
  for (std::size_t k = 100; k < 800; k += 37) {
    const double x = xk[k] - L / 2;  // the pad's front edge on knot k
    const auto curvature = [&](auto contact, double at) {
      return (contact(at + e).slope - contact(at - e).slope) / (2.0 * e);
    };
    const auto lin = [&](double s) { return c.profile.contact(s, L); };
    const auto smo = [&](double s) { return c.profile.smooth_contact(s, L); };
    jump_linear = std::max(jump_linear, std::abs(curvature(lin, x + 2 * e) - curvature(lin, x - 2 * e)));
    jump_smooth = std::max(jump_smooth, std::abs(curvature(smo, x + 2 * e) - curvature(smo, x - 2 * e)));
    // The slope is still the derivative of the average.
    const double fd = (c.profile.smooth_contact(x + 1e-6, L).height_m - c.profile.smooth_contact(x - 1e-6, L).height_m) / 2e-6;
    EXPECT_NEAR(c.profile.smooth_contact(x, L).slope, fd, 1e-6 * std::max(1.0, std::abs(fd)));
  }
  std::printf("largest jump of d(slope)/dx at a knot crossing: %.3g (linear) %.3g (smooth) 1/m\n", jump_linear,
              jump_smooth);
  EXPECT_GT(jump_linear, 0.1);                 // 1/m: a kink of the slope
  EXPECT_LT(jump_smooth, 1e-3 * jump_linear);  // continuous to the differences' resolution
}
