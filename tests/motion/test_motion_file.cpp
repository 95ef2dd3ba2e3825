// Motion files (parse_motion_csv, the shape-preserving spline) and the
// time-domain motion kinds (sine, chirp, the travel check).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "isusim/config/config.h"
#include "isusim/core/conventions.h"
#include "isusim/core/error.h"
#include "isusim/motion/motion_file.h"
#include "isusim/motion/wheel_input.h"

using namespace isusim;

namespace {

std::string error_of(std::string_view text) {
  try {
    parse_motion_csv(text, "test.csv");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& s, std::string_view what) { return s.find(what) != std::string::npos; }

}  // namespace

TEST(MotionFile, ReadsCommentsQuotesCrLfAndExtraColumns) {
  const MotionTable t = parse_motion_csv(
      "\xEF\xBB\xBF# a bump at 5 m/s\n\n\"W_D_m\",\"t_s\",\"force_N\"\r\n0,0,1\r\n0.01,0.1,2\n# note\n0.02,0.2,3\n0.01,0.3,4\n",
      "f.csv");
  ASSERT_EQ(t.t_s.size(), 4u);
  EXPECT_EQ(t.t_s[2], 0.2);
  EXPECT_EQ(t.W_D_m[2], 0.02);
  EXPECT_EQ(t.line[2], 7);  // the comment and the blank line count
}

TEST(MotionFile, BadFilesNameTheRowAndLine) {
  EXPECT_TRUE(contains(error_of(""), "empty")) << error_of("");
  EXPECT_TRUE(contains(error_of("# only a comment\n"), "empty"));
  EXPECT_TRUE(contains(error_of("0,0\n0.1,0.01\n"), "no header")) << error_of("0,0\n");
  EXPECT_TRUE(contains(error_of("time,W_D_m\n0,0\n"), "no column t_s"));
  const std::string header = "t_s,W_D_m\n";
  const std::string nan = error_of(header + "0,0\n0.1,nan\n0.2,0\n0.3,0\n");
  EXPECT_TRUE(contains(nan, "row 2 (line 3)")) << nan;
  EXPECT_TRUE(contains(nan, "W_D_m = \"nan\"")) << nan;
  const std::string word = error_of(header + "0,0\nfast,0\n");
  EXPECT_TRUE(contains(word, "row 2 (line 3)")) << word;
  EXPECT_TRUE(contains(word, "t_s = \"fast\"")) << word;
  const std::string back = error_of(header + "0,0\n0.1,0\n0.1,0\n0.3,0\n");
  EXPECT_TRUE(contains(back, "row 3 (line 4)")) << back;
  EXPECT_TRUE(contains(back, "does not increase")) << back;
  const std::string cells = error_of(header + "0,0\n0.1\n");
  EXPECT_TRUE(contains(cells, "row 2 (line 3): 1 cell(s)")) << cells;
  EXPECT_TRUE(contains(error_of(header + "0,0\n0.1,0\n0.2,0\n"), "3 row(s)"));
  EXPECT_TRUE(contains(error_of(header), "0 row(s)"));
}

// The spline reproduces a straight line and its slope exactly, stays within
// each pair of samples (no overshoot), and its derivative is the velocity.
TEST(MotionFile, ShapePreservingSplineAndItsDerivative) {
  MotionTable line;
  line.source = "line";
  for (int i = 0; i < 6; ++i) {
    line.t_s.push_back(0.1 * i);
    line.W_D_m.push_back(0.01 + 0.02 * 0.1 * i);
    line.line.push_back(i + 2);
  }
  const TabulatedMotion straight(line);
  for (const double t : {0.0, 0.05, 0.23, 0.5}) {
    EXPECT_NEAR(straight.at(t).displacement_m, 0.01 + 0.02 * t, 1e-15);
    EXPECT_NEAR(straight.at(t).velocity_m_s, 0.02, 1e-13);
  }
  // A step-like profile: a cubic spline through it would overshoot the plateaus.
  MotionTable step;
  step.source = "step";
  const double ys[] = {0.0, 0.0, 0.0, 0.05, 0.05, 0.05};
  for (int i = 0; i < 6; ++i) {
    step.t_s.push_back(i * 0.1 + (i > 2 ? 0.05 : 0.0));  // uneven spacing
    step.W_D_m.push_back(ys[i]);
    step.line.push_back(i + 2);
  }
  const TabulatedMotion plateau(step);
  double previous = -1.0;
  for (int k = 0; k <= 1000; ++k) {
    const double t = plateau.end_s() * k / 1000.0;
    const WheelState w = plateau.at(t);
    EXPECT_GE(w.displacement_m, 0.0 - 1e-15);
    EXPECT_LE(w.displacement_m, 0.05 + 1e-15);
    EXPECT_GE(w.displacement_m, previous - 1e-15);  // monotone data, monotone interpolant
    previous = w.displacement_m;
    if (k > 0 && k < 1000) {  // the velocity is the derivative of the displacement
      const double h = 1e-7;
      const double fd = (plateau.at(t + h).displacement_m - plateau.at(t - h).displacement_m) / (2 * h);
      EXPECT_NEAR(w.velocity_m_s, fd, 1e-5 * (1.0 + std::fabs(fd)));
    }
  }
  EXPECT_EQ(plateau.at(-1.0).displacement_m, 0.0);  // clamped to the file's span
  EXPECT_EQ(plateau.at(9.0).displacement_m, 0.05);
  EXPECT_NEAR(plateau.min_interval_s(), 0.1, 1e-15);
}

TEST(MotionKinds, ChirpFrequencyRunsLinearly) {
  const ChirpMotion c{0.0, 0.01, 0.5, 10.0, 10.0};
  // The instantaneous frequency phi'/(2 pi) from the velocity's envelope: W' = A phi' cos(phi).
  for (const double t : {0.0, 2.5, 7.0, 10.0}) {
    const double f = 0.5 + 9.5 * t / 10.0;
    const double h = 1e-6;
    const double dphi = (chirp_phase_rad(c, t + h) - chirp_phase_rad(c, t - h)) / (2 * h);
    EXPECT_NEAR(dphi / (2.0 * kPi), f, 1e-6);
    const WheelState w = chirp_state(c, t);
    EXPECT_NEAR(w.velocity_m_s, 0.01 * dphi * std::cos(chirp_phase_rad(c, t)), 1e-9);
  }
  const auto t_quarter = chirp_time_of_phase_s(c, 0.5 * kPi);
  ASSERT_TRUE(t_quarter.has_value());
  EXPECT_NEAR(chirp_phase_rad(c, *t_quarter), 0.5 * kPi, 1e-12);
  EXPECT_FALSE(chirp_time_of_phase_s(c, 1e6).has_value());  // beyond the sweep
}

TEST(MotionKinds, SineBeyondTheTravelIsAnErrorNamingTimeAndPosition) {
  config::Config c = config::Config::defaults();
  c.set("motion.kind=sine");
  c.set("motion.frequency=2 Hz");
  c.set("motion.amplitude=150 mm");  // below -W_FR = -120.2 mm at the trough
  try {
    c.resolve();
    FAIL() << "accepted";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_TRUE(contains(m, "motion.amplitude")) << m;
    EXPECT_TRUE(contains(m, "motion.full_rebound")) << m;
    EXPECT_TRUE(contains(m, "W_D = -150 mm")) << m;
    EXPECT_TRUE(contains(m, "t = 0.375 s")) << m;  // 3/4 of the 0.5 s period
  }
}
