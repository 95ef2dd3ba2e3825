// What the vehicle pays for the ground and the ride metrics. Run:
//   bench_terrain --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
// BM_ContactUniform / BM_ContactSearched: Profile::contact (height averaged
// over a 0.25 m pad and its slope) at 12 wheels, on a 2 km class-E course with
// uniform knots (a division finds the segment) and the same knots searched
// (a profile file); per call = time / 12.
// BM_MakeCourse: generating a class-E course of 2 km (40001 knots, one FFT of 2^16).
// BM_AbsorbedPower / BM_WeightedRmsWk: the metric of a 60 s record at 1 kHz
// (60000 samples plus the settling padding, FFTs of 2^16 and 2^17).
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "isusim/ride/ride_metrics.h"
#include "isusim/terrain/course.h"

namespace {

const isusim::terrain::Course& course() {
  static const isusim::terrain::Course c = [] {
    isusim::terrain::CourseOptions o;
    o.length_m = 2000.0;
    return isusim::terrain::make_course("iso8608:E", o);
  }();
  return c;
}

// 12 wheels: 6 stations 0.78 m apart, both sides on the same profile.
void contact_loop(benchmark::State& state, const isusim::terrain::Profile& p) {
  const double stations[] = {1.95, 1.17, 0.39, -0.39, -1.17, -1.95};
  double x = 10.0;
  for (auto _ : state) {
    double sum = 0.0;
    for (int side = 0; side < 2; ++side) {
      for (const double s : stations) {
        const auto c = p.contact(x + s, 0.25);
        sum += c.height_m + c.slope;
      }
    }
    benchmark::DoNotOptimize(sum);
    x += 0.011;  // 11 m/s at 1 ms steps
    if (x > 1990.0) x = 10.0;
  }
  state.counters["per_call"] = benchmark::Counter(12.0, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void BM_ContactUniform(benchmark::State& state) { contact_loop(state, course().profile); }

void BM_ContactSearched(benchmark::State& state) {
  static const isusim::terrain::Profile searched(course().profile.x_m(), course().profile.z_m());
  contact_loop(state, searched);
}

void BM_MakeCourse(benchmark::State& state) {
  isusim::terrain::CourseOptions o;
  o.length_m = 2000.0;
  for (auto _ : state) {
    const auto c = isusim::terrain::make_course("iso8608:E", o);
    benchmark::DoNotOptimize(c.profile.z_m().back());
  }
}

std::vector<double> record() {
  std::vector<double> a(60000);
  for (std::size_t j = 0; j < a.size(); ++j) {
    const double t = 1e-3 * static_cast<double>(j);
    a[j] = std::sin(2 * M_PI * 1.3 * t) + 0.3 * std::sin(2 * M_PI * 7.1 * t);
  }
  return a;
}

void BM_AbsorbedPower(benchmark::State& state) {
  const std::vector<double> a = record();
  for (auto _ : state) benchmark::DoNotOptimize(isusim::ride::absorbed_power_W(a, 1e-3));
}

void BM_WeightedRmsWk(benchmark::State& state) {
  const std::vector<double> a = record();
  for (auto _ : state) benchmark::DoNotOptimize(isusim::ride::weighted_rms_m_s2(a, 1e-3));
}

}  // namespace

BENCHMARK(BM_ContactUniform);
BENCHMARK(BM_ContactSearched);
BENCHMARK(BM_MakeCourse)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_AbsorbedPower)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WeightedRmsWk)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
