// Measured force-displacement loops of a unit rig (docs/design.md, "isusim
// fit"): the CSV reader and the generator of synthetic loops with noise
// (`isusim cycle --bench-loops`).
//
// File format: comma-separated (or, as a spreadsheet saves it with a decimal
// comma, semicolon- or tab-separated), '#' lines and blank lines skipped, a header
// with the columns `test, t_s, W_D_m, F_w_N` (others are ignored). Each test
// (one per frequency or amplitude) is a contiguous block of rows with
// increasing t_s; its motion is its measured W_D(t), the velocity the
// derivative of the PCHIP interpolant through it (motion.h).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "isusim/config/config.h"
#include "isusim/studies/studies.h"

namespace isusim::design {

struct LoopTest {
  std::string name;
  std::vector<double> t_s;
  std::vector<double> W_D_m;
  std::vector<double> F_w_N;        ///< measured (with noise)
  std::vector<double> model_F_w_N;  ///< synthetic loops only: the model without noise
  std::vector<int> lines;           ///< of the file, for messages
};

struct LoopData {
  std::string source;
  std::vector<LoopTest> tests;
  std::size_t points() const;
};

/// Parses loop CSV text. @throws InputError naming the file, line and column
/// (missing or duplicate columns, a non-numeric or non-finite cell, a test
/// whose rows are not contiguous, times that do not increase, a test with
/// fewer than four samples, no rows).
LoopData parse_loops_csv(std::string_view text, std::string_view source);

/// Reads a loop file. @throws InputError if it cannot be opened or parsed.
LoopData read_loops_file(const std::string& path);

/// A synthetic rig programme: one test per frequency and amplitude scale.
struct LoopPlan {
  std::vector<double> frequencies_Hz{0.5, 1.0};
  std::vector<double> amplitude_scales{1.0};  ///< scales motion.full_jounce and motion.full_rebound
  int periods = 1;
  int samples_per_period = 200;
  double noise = 0.01;    ///< standard deviation of the force noise / the test's largest |F_w|
  std::uint64_t seed = 1;
  void check() const;     ///< @throws InputError naming the option
};

/// Synthetic loops: for each test the configured wheel motion (Eq. 9) at its
/// frequency and scaled travel, sampled at `samples_per_period` instants per
/// period from t = 0 over `periods` periods (both ends included); F_w is the
/// quasi-static unit along that sampled motion (run_sampled_motion, the model
/// `isusim fit` evaluates) plus Gaussian noise, seeded.
/// @throws InputError if the configuration does not resolve.
LoopData synthesize_loops(const config::Config& cfg, const LoopPlan& plan);

/// Table "loops" (test, t_s, W_D_m, F_w_N, model_F_w_N) and a summary of the plan.
StudyResult loops_study(const LoopData& data, const LoopPlan& plan);

}  // namespace isusim::design
