// Evaluations per second on one core, and where an evaluation's time goes.
//   build/bench/evaluation_bench --benchmark_counters_tabular=true
// BM_Evaluate/<morphology>/<steps>: random genomes (a fixed set of 32, cycled) at d = 0;
// counters: evals/s, us/step (per simulated step: early-stopped evaluations simulate fewer), and the
// shares of time in ODE's dWorldStep, in ODE's collision detection (with our near callback), in our
// own per-step code (sensors, CTRNN, motors, fitness, integrity checks) and in world build/teardown.
// BM_ScriptedWalk/<morphology>: the scripted gait, 1000 steps, a robot that moves all the time.
// Like every chainlab process it pins glibc's libm choice first (common/numerics_pin.h); with
// CHAINLAB_NATIVE_LIBM=1 it keeps glibc's own choice, so bench/numerics_cost.sh measures the pin.
#include <benchmark/benchmark.h>

#include <cstdio>

#include <vector>

#include "common/genome.h"
#include "common/numerics_pin.h"
#include "common/rng.h"
#include "worker/evaluate.h"
#include "worker/ode_runtime.h"
#include "worker/scripted.h"

namespace chainlab {
namespace {

void SetProfileCounters(benchmark::State& state, const EvaluationProfile& p, long evaluations) {
  const double total = p.build_seconds + p.collide_seconds + p.step_seconds + p.own_seconds;
  state.counters["evals/s"] = benchmark::Counter(static_cast<double>(evaluations), benchmark::Counter::kIsRate);
  state.counters["us/step"] = 1e6 * total / static_cast<double>(p.steps);
  state.counters["steps/eval"] = static_cast<double>(p.steps) / static_cast<double>(evaluations);
  state.counters["ode_step%"] = 100 * p.step_seconds / total;
  state.counters["collide%"] = 100 * p.collide_seconds / total;
  state.counters["own%"] = 100 * p.own_seconds / total;
  state.counters["build%"] = 100 * p.build_seconds / total;
  state.counters["own/ode"] = 100 * (p.own_seconds + p.build_seconds) / (p.step_seconds + p.collide_seconds);
}

void BM_Evaluate(benchmark::State& state) {
  if (!InitOde().ok()) state.SkipWithError("ODE is not usable");
  const Morphology morphology = state.range(0) == 0 ? Morphology::kQuadruped : Morphology::kHexapod;
  const int steps = static_cast<int>(state.range(1));
  std::vector<Genome> genomes;
  Rng rng(2008);
  for (int i = 0; i < 32; ++i) {
    genomes.push_back(RandomGenome(GenomeShape::For(morphology, NeuronLayout::kStandard), PaperRanges(), rng));
  }
  EvaluationProfile profile;
  SimulationOptions options;
  options.profile = &profile;
  long evaluations = 0;
  for (auto _ : state) {
    EvaluationInput input;
    input.morphology = morphology;
    input.genome = genomes[evaluations % genomes.size()];
    input.steps = steps;
    benchmark::DoNotOptimize(Evaluate(input, options));
    ++evaluations;
  }
  SetProfileCounters(state, profile, evaluations);
}
BENCHMARK(BM_Evaluate)
    ->ArgNames({"hexapod", "steps"})
    ->Args({0, 100})
    ->Args({0, 1000})
    ->Args({1, 100})
    ->Args({1, 1000})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);

void BM_ScriptedWalk(benchmark::State& state) {
  if (!InitOde().ok()) state.SkipWithError("ODE is not usable");
  const Morphology morphology = state.range(0) == 0 ? Morphology::kQuadruped : Morphology::kHexapod;
  EvaluationProfile profile;
  SimulationOptions options;
  options.profile = &profile;
  long evaluations = 0;
  for (auto _ : state) {
    auto walk = MakeScriptedController(ScriptedBehaviour::kWalk, morphology, NeuronLayout::kStandard);
    benchmark::DoNotOptimize(
        Simulate(morphology, NeuronLayout::kStandard, *walk, 3.0, 1000, 0, TouchRule::kTargetOnly, options));
    ++evaluations;
  }
  SetProfileCounters(state, profile, evaluations);
}
BENCHMARK(BM_ScriptedWalk)->ArgNames({"hexapod"})->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->MinTime(2.0);

}  // namespace
}  // namespace chainlab

int main(int argc, char** argv) {
  if (chainlab::Status pinned = chainlab::PinNumerics(argv); !pinned.ok()) {
    std::fprintf(stderr, "%s\n", pinned.message().c_str());
  }
  std::fprintf(stderr, "glibc's libm choice: %s\n", chainlab::NumericsPinned() ? "pinned" : "native");
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
