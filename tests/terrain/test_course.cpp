// Courses: the specifications and their errors, ISO 8608's classes, the
// random profiles against closed forms (the variance of the band, the
// moving-average detrend of a sine), their reproducibility, the RMS course,
// the half-round and a file cut to a length. The PSD of the profiles against
// an independent Welch estimate (SciPy) is in tests/python/test_terrain_ride.py.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "isusim/core/error.h"
#include "isusim/terrain/course.h"
#include "isusim/terrain/roughness.h"
#include "isusim/terrain/spectrum.h"

using namespace isusim;
using namespace isusim::terrain;

namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

CourseOptions with_length(double length_m) {
  CourseOptions o;
  o.length_m = length_m;
  return o;
}

}  // namespace

TEST(Course, ParsesEverySpecification) {
  EXPECT_EQ(parse_course("iso8608:D").iso_class, 'D');
  EXPECT_EQ(parse_course("iso8608:h").iso_class, 'H');
  EXPECT_DOUBLE_EQ(parse_course("rms:1.5in").value_m, 1.5 * 0.0254);
  EXPECT_DOUBLE_EQ(parse_course("halfround:8in").value_m, 8 * 0.0254);
  EXPECT_DOUBLE_EQ(parse_course("rms:0.02").value_m, 0.02);  // a bare number is m
  EXPECT_EQ(parse_course("file:a:b.txt").path, "a:b.txt");
  EXPECT_EQ(parse_course("runs/Profile.CSV").kind, CourseKind::file);
}

TEST(Course, RefusesBadSpecificationsNamingThem) {
  EXPECT_NE(error_of([] { parse_course("iso8608:J"); }).find("classes are A to H"), std::string::npos);
  EXPECT_NE(error_of([] { parse_course("iso8608:"); }).find("iso8608:"), std::string::npos);
  EXPECT_NE(error_of([] { parse_course("belgian-block"); }).find("unknown course"), std::string::npos);
  EXPECT_NE(error_of([] { parse_course(""); }).find("name a course"), std::string::npos);
  EXPECT_NE(error_of([] { parse_course("rms:0in"); }).find("must be > 0"), std::string::npos);
  EXPECT_NE(error_of([] { parse_course("rms:2 kg"); }).find("length"), std::string::npos);
  EXPECT_NE(error_of([] { parse_course("halfround:2m"); }).find("at most 1000 mm"), std::string::npos);
  EXPECT_NE(error_of([] { parse_course("file:"); }).find("give the path"), std::string::npos);
}

TEST(Course, RefusesOptionsOutOfRangeNamingThem) {
  EXPECT_NE(error_of([] { make_course("iso8608:D", CourseOptions{}); }).find("--length"), std::string::npos);
  CourseOptions o = with_length(100.0);
  o.spacing_m = 0.5;
  EXPECT_NE(error_of([&] { make_course("iso8608:D", o); }).find("--spacing = 0.5 m"), std::string::npos);
  o = with_length(100.0);
  o.detrend_length_m = 0.0;
  EXPECT_NE(error_of([&] { make_course("rms:1in", o); }).find("--detrend-length"), std::string::npos);
  o = with_length(1e6);
  EXPECT_NE(error_of([&] { make_course("iso8608:D", o); }).find("--length = 1000000 m"), std::string::npos);
  o = with_length(150e3);
  o.spacing_m = 0.01;
  EXPECT_NE(error_of([&] { make_course("iso8608:D", o); }).find("knots, more than"), std::string::npos);
  o = with_length(2.0);
  EXPECT_NE(error_of([&] { make_course("iso8608:D", o); }).find("longer than --detrend-length"), std::string::npos);
  o = with_length(10.1);
  EXPECT_NE(error_of([&] { make_course("halfround:8in", o); }).find("run-up"), std::string::npos);
  o = with_length(100.0);
  o.names.length = "length";
  o.length_m = -1.0;
  EXPECT_NE(error_of([&] { make_course("iso8608:D", o); }).find("length = -1 m"), std::string::npos);
}

TEST(Course, Iso8608ClassesAreTheStandardsMeansAndLimits) {
  const double means[] = {16, 64, 256, 1024, 4096, 16384, 65536, 262144};
  for (int i = 0; i < 8; ++i) {
    const char c = static_cast<char>('A' + i);
    EXPECT_DOUBLE_EQ(iso8608_class_mean_m3(c), means[i] * 1e-6);
    EXPECT_EQ(iso8608_class_of(means[i] * 1e-6), c);
    EXPECT_EQ(iso8608_class_of(means[i] * 1e-6 * 1.999), c);
    if (i < 7) {
      EXPECT_EQ(iso8608_class_of(means[i] * 1e-6 * 2.0), static_cast<char>(c + 1));
    }
  }
  EXPECT_EQ(iso8608_class_of(524288e-6), std::nullopt);
  EXPECT_DOUBLE_EQ(iso8608_class_limits('A').lower_m3, 0.0);
}

TEST(Course, TheGeneratorIsTheStandardsMt19937_64) {
  // [rand.predef]: the 10000th output of a default-constructed std::mt19937_64.
  std::mt19937_64 g;
  g.discard(9999);
  EXPECT_EQ(g(), 9981545732273789042ULL);
}

TEST(Course, SameSeedSameProfileOtherSeedOther) {
  const Course a = make_course("iso8608:E", with_length(200.0));
  const Course b = make_course("iso8608:E", with_length(200.0));
  CourseOptions o = with_length(200.0);
  o.seed = 2;
  const Course c = make_course("iso8608:E", o);
  EXPECT_EQ(a.profile.z_m(), b.profile.z_m());
  EXPECT_NE(a.profile.z_m(), c.profile.z_m());
  EXPECT_EQ(a.profile.knots(), 4001u);
  EXPECT_DOUBLE_EQ(a.profile.x_end_m(), 200.0);
}

TEST(Course, AWholePeriodHoldsTheVarianceOfTheSpectrum) {
  // Over its period P = N dx the sum of cosines has the variance sum A_k^2 / 2
  // = sum Gd(k / P) / P over the band (Parseval): every amplitude is right.
  // That sum is the band's integral to the rectangle rule: with P = 819 m
  // within 6 % (its first bins, where Gd is steepest, start at 0.0122 cycles/m).
  const double dx = 0.05;
  const std::size_t n = 1 << 14;  // the period the generator chooses for these samples
  const double P = static_cast<double>(n) * dx;
  RoadSpectrum s;
  s.gd_n0_m3 = iso8608_class_mean_m3('C');
  const std::vector<double> z = random_profile_heights(s, n, dx, 3);
  double mean = 0.0, var = 0.0;
  for (double v : z) mean += v;
  mean /= static_cast<double>(n);
  for (double v : z) var += (v - mean) * (v - mean);
  var /= static_cast<double>(n);
  double sum = 0.0;  // Gd(n) = Gd(n0) (n / n0)^-2 at n = k / P inside [0.011, 2.83]
  for (std::size_t k = 1; k < n / 2; ++k) {
    const double nk = static_cast<double>(k) / P;
    if (nk >= 0.011 && nk <= 2.83) sum += 256e-6 * std::pow(nk / 0.1, -2.0) / P;
  }
  EXPECT_NEAR(var / sum, 1.0, 1e-9);
  EXPECT_LT(std::abs(mean), 1e-12);
  EXPECT_NEAR(sum / band_variance_m2(s), 1.0, 0.06);
}

TEST(Course, DetrendOfASineIsTheMovingAveragesComplement) {
  // z = A sin(2 pi n x): the centred average over Ld keeps sin(pi n Ld) / (pi n Ld) of it.
  // The samples span 600 m, whole periods of every n.
  const double A = 0.02, dx = 0.01, Ld = 3.0;
  for (double n : {0.05, 0.2, 0.33, 1.0, 2.5}) {
    std::vector<double> z;
    for (int j = 0; j <= 60300; ++j) z.push_back(A * std::sin(2 * M_PI * n * j * dx));
    const Profile p = Profile::uniform(0.0, dx, z);
    const double u = M_PI * n * Ld;
    const double expected = A / std::sqrt(2.0) * std::abs(1.0 - std::sin(u) / u);
    // at the knots the profile is the sine; its average differs from the
    // sine's by the trapezoid rule, (2 pi n dx)^2 / 12 of the average
    EXPECT_NEAR(detrended_rms_m(p, Ld, dx), expected, 1e-3 * expected) << "n " << n;
  }
}

TEST(Course, RmsCourseHasTheStatedDetrendedRms) {
  for (const char* spec : {"rms:0.5in", "rms:1.5in", "rms:4in"}) {
    const Course c = make_course(spec, with_length(500.0));
    const double target = parse_course(spec).value_m;
    EXPECT_NEAR(detrended_rms_m(c.profile, 3.048, 0.05), target, 1e-12 * target) << spec;
    ASSERT_TRUE(c.spectrum);
    // The spectrum's level scales with the square of the RMS.
    const Course base = make_course("rms:1in", with_length(500.0));
    EXPECT_NEAR(c.spectrum->gd_n0_m3 / base.spectrum->gd_n0_m3, std::pow(target / 0.0254, 2), 1e-9) << spec;
  }
}

TEST(Course, WelchEstimateOfASineHoldsItsVariance) {
  // Parseval: the integral of the one-sided PSD is the variance (A^2 / 2).
  const double A = 0.01, dx = 0.05, n = 0.3;
  std::vector<double> z;
  for (int j = 0; j < 40000; ++j) z.push_back(A * std::sin(2 * M_PI * n * j * dx));
  const PsdEstimate e = welch_psd(z, dx, 2048);
  double total = 0.0, peak = 0.0, at = 0.0;
  const double dn = e.n_cycles_per_m[1] - e.n_cycles_per_m[0];
  for (std::size_t k = 0; k < e.psd_m3.size(); ++k) {
    total += e.psd_m3[k] * dn;
    if (e.psd_m3[k] > peak) {
      peak = e.psd_m3[k];
      at = e.n_cycles_per_m[k];
    }
  }
  EXPECT_NEAR(total, A * A / 2, 0.01 * A * A / 2);
  EXPECT_NEAR(at, n, dn);
  EXPECT_EQ(e.segments, 38u);
}

TEST(Course, FileCourseIsCutToTheLength) {
  const std::filesystem::path path = std::filesystem::temp_directory_path() / "isusim_test_course_profile.csv";
  {
    std::ofstream f(path);
    f << "x_m,z_m\n100,0\n100.4,0.4\n100.8,0\n101.2,0.4\n";
  }
  CourseOptions o;
  o.length_m = 0.6;
  const Course c = make_course("file:" + path.string(), o);
  EXPECT_NEAR(c.length_m, 0.6, 1e-12);
  EXPECT_NEAR(c.profile.height(100.6), 0.2, 1e-12);
  EXPECT_EQ(c.profile.knots(), 3u);
  o.length_m = 5.0;
  EXPECT_NE(error_of([&] { make_course("file:" + path.string(), o); }).find("is only 1.2"), std::string::npos);
  std::filesystem::remove(path);
}
