// Cost of one full default cycle (2000 samples per period, 2 periods) with each
// gas model (a nitrogen cycle against a polytropic one). Run:
//   bench_gas --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
// BM_Cycle: run_cycle on a model built once (what a study repeats);
// BM_UnitAndCycle: make_unit (charge, nitrogen process curve) and run_cycle,
// what one case of a sweep costs.
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "isusim/config/config.h"
#include "isusim/quasistatic/cycle.h"

namespace {

isusim::UnitParams params(int gas) {
  isusim::config::Config c = isusim::config::Config::defaults();
  static const char* const kProcess[] = {"", "adiabatic", "isothermal", "heat_transfer"};
  if (gas > 0) {
    c.set("gas.model=nitrogen");
    c.set(std::string("gas.process=") + kProcess[gas]);
  }
  return c.resolve();
}

const char* label(int gas) {
  static const char* const kLabel[] = {"polytropic", "nitrogen adiabatic", "nitrogen isothermal",
                                       "nitrogen heat_transfer (tau 1 s)"};
  return kLabel[gas];
}

void BM_Cycle(benchmark::State& state) {
  const int gas = static_cast<int>(state.range(0));
  const isusim::UnitModel m = isusim::make_unit(params(gas));
  for (auto _ : state) {
    isusim::CycleResult r = isusim::run_cycle(m, isusim::CycleOptions{false});
    benchmark::DoNotOptimize(r.summary.energy_J);
  }
  state.SetLabel(label(gas));
}

void BM_UnitAndCycle(benchmark::State& state) {
  const int gas = static_cast<int>(state.range(0));
  const isusim::UnitParams p = params(gas);
  for (auto _ : state) {
    const isusim::UnitModel m = isusim::make_unit(p);
    isusim::CycleResult r = isusim::run_cycle(m, isusim::CycleOptions{false});
    benchmark::DoNotOptimize(r.summary.energy_J);
  }
  state.SetLabel(label(gas));
}

}  // namespace

BENCHMARK(BM_Cycle)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_UnitAndCycle)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
