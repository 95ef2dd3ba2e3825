// The vehicle in the time domain: 30 s of an ISO 8608 class-E course at
// 40 km/h, the built-in vehicle (6 stations x 2 sides = 12 units, one
// integrated per station), from its static equilibrium. Run:
//   bench_vehicle --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
// Counters: real_time_factor (simulated s per wall s), cpu_real_time_factor
// (simulated s per CPU s of the process: the figure on a shared machine),
// cpu_ms_per_s (CPU ms per simulated s), steps and RHS evaluations per
// simulated second, restarts (valve events that change the rates),
// valve_events.
// BM_RideClassE/0: the default tolerances (simulation.relative_tolerance = 1e-6);
// /1: relative_tolerance = 1e-4; /2: the linear unit (vehicle.unit_model = "linear").
#include <benchmark/benchmark.h>

#include <chrono>
#include <ctime>
#include <string>
#include <vector>

#include "isusim/config/config.h"
#include "isusim/studies/vehicle_study.h"
#include "isusim/terrain/course.h"
#include "isusim/vehicle/simulate.h"

namespace {

void BM_RideClassE(benchmark::State& state) {
  std::vector<std::string> sets;
  if (state.range(0) == 1) sets.push_back("simulation.relative_tolerance=1e-4");
  if (state.range(0) == 2) sets.push_back("vehicle.unit_model=linear");
  const isusim::VehicleConfig c = isusim::config::load({}, sets).resolve_vehicle();
  const isusim::vehicle::VehicleModel v = isusim::vehicle::make_vehicle(c);
  const double V = 40.0 / 3.6;
  isusim::terrain::CourseOptions o;
  o.length_m = 30.0 * V;
  const isusim::terrain::Course course = isusim::terrain::make_course("iso8608:E", o);
  isusim::vehicle::Excitation ex;
  ex.profile = &course.profile;
  ex.speed_m_s = V;
  ex.smooth_ground = true;  // as isusim ride does for a random course
  ex.start_x_m = course.profile.x_begin_m();
  isusim::vehicle::SimulationOptions so;
  so.duration_s = 30.0;
  isusim::vehicle::SimulationResult r;
  double wall = 0;
  double cpu = 0;
  const auto cpu_now = [] {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
  };
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = cpu_now();
    r = isusim::vehicle::simulate(v, ex, so);
    cpu += cpu_now() - c0;
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    benchmark::DoNotOptimize(r.energy.residual_J);
  }
  const double iters = static_cast<double>(state.iterations());
  state.counters["real_time_factor"] = so.duration_s * iters / wall;
  state.counters["cpu_real_time_factor"] = so.duration_s * iters / cpu;
  state.counters["cpu_ms_per_s"] = 1e3 * cpu / (so.duration_s * iters);
  state.counters["valve_events"] = static_cast<double>(r.valve_events);
  state.counters["steps_per_s"] = static_cast<double>(r.steps) / so.duration_s;
  state.counters["rhs_per_s"] = static_cast<double>(r.rhs_evaluations) / so.duration_s;
  state.counters["restarts"] = static_cast<double>(r.restarts);
  state.counters["energy_rel"] = r.energy.relative_residual;
}
BENCHMARK(BM_RideClassE)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
