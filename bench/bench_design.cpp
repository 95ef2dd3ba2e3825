// The design commands' costs: one evaluation of a study's metrics (the
// configuration with the variables set, resolved, the cycle run, the summary
// read), and the 10 000-sample tolerance study of examples/tolerance-batch.toml
// (three toleranced variables: 10 000 x (3 + 2) = 50 000 cycles) on one and
// two threads.
#include <benchmark/benchmark.h>

#include "isusim/design/evaluate.h"
#include "isusim/design/tolerance.h"

using namespace isusim;
using namespace isusim::design;

namespace {

Study batch() { return read_study_file(ISUSIM_SOURCE_DIR "/examples/tolerance-batch.toml"); }

void BM_StudyEvaluation(benchmark::State& state) {
  const Study s = batch();
  const config::Config cfg = study_config(s, config::Config::defaults());
  const Evaluator eval(s, cfg, evaluated_metrics(s, Command::tolerance));
  const std::vector<double> x = start_values(s, cfg, Command::tolerance);
  for (auto _ : state) {
    MetricValues v = eval(x);
    benchmark::DoNotOptimize(v);
  }
}
BENCHMARK(BM_StudyEvaluation)->Unit(benchmark::kMicrosecond);

void BM_Tolerance10000(benchmark::State& state) {
  const Study s = batch();
  const config::Config cfg = study_config(s, config::Config::defaults());
  ToleranceOptions o;
  o.samples = 10000;
  o.threads = static_cast<int>(state.range(0));
  for (auto _ : state) {
    ToleranceResult r = tolerance_study(s, cfg, o);
    benchmark::DoNotOptimize(r);
  }
  state.counters["evaluations"] = 10000.0 * 5;
}
BENCHMARK(BM_Tolerance10000)->Arg(1)->Arg(2)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
