// Engine figures: synthesis of paper-fig, one closed-loop simulation, and scaling with the
// number of obstacles, of constrained components and with the horizon.
//   build/bench/engine_bench --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include "funnelras/synthesize.h"
#include "funnelras/verify.h"
#include "test_util.h"

namespace funnelras {
namespace {

using testing::Vec;

void ReportSimulation(benchmark::State& state, const SimulationResult& sim) {
  state.counters["steps"] = sim.steps;
  state.counters["rhs_evals"] = static_cast<double>(sim.rhs_evaluations);
  state.counters["evals"] = static_cast<double>(sim.evaluations);
}

// Algorithm 1 on the paper's figure: three starts, every iteration, every simulation; the
// argument is the number of threads the starts run on (SynthesisOptions::threads). Wall time
// is what a caller waits (UseRealTime).
void BM_SynthesizePaperFig(benchmark::State& state) {
  const Scenario s = testing::PaperFig();
  SynthesisOptions options;
  options.threads = static_cast<std::size_t>(state.range(0));
  int iterations = 0;
  for (auto _ : state) {
    const SynthesisResult r = Synthesize(s, options);
    iterations = 0;
    for (const auto& run : r.runs) iterations += static_cast<int>(run.log.size());
    benchmark::DoNotOptimize(r);
  }
  state.counters["simulations"] = iterations;
}
BENCHMARK(BM_SynthesizePaperFig)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

// One closed-loop simulation: paper-fig's first start with the two circumvents it needs.
void BM_SimulateOne(benchmark::State& state) {
  const Scenario s = testing::PaperFig();
  const Problem problem = Problem::Make(s);
  const RunResult run = Synthesize(problem).runs[0];
  const AdaptiveFunnel funnel = BuildFunnel(problem, run.circumvents);
  SimulationResult sim;
  for (auto _ : state) {
    sim = Simulate({.model = problem.model(),
                    .funnel = funnel,
                    .gain = 1.0,
                    .x0 = run.start,
                    .horizon = 20.0,
                    .target = s.target.box,
                    .obstacles = s.obstacles});
    benchmark::DoNotOptimize(sim);
  }
  state.counters["circumvents"] = static_cast<double>(run.circumvents.size());
  ReportSimulation(state, sim);
}
BENCHMARK(BM_SimulateOne)->Unit(benchmark::kMicrosecond);

// The continuous verifier on each of paper-fig's three successes (every success passes it, so
// its cost is part of every synthesis): compare with BM_SynthesizePaperFig.
void BM_VerifyPaperFig(benchmark::State& state) {
  const Problem problem = Problem::Make(testing::PaperFig());
  const SynthesisResult r = Synthesize(problem);
  std::size_t samples = 0;
  for (const auto& run : r.runs) samples += run.trajectory.size();
  for (auto _ : state) {
    for (const auto& run : r.runs) {
      const Verification v = Verify(problem, run);
      benchmark::DoNotOptimize(v);
    }
  }
  state.counters["samples"] = static_cast<double>(samples);
}
BENCHMARK(BM_VerifyPaperFig)->Unit(benchmark::kMillisecond);

// The same without a circumvent: the reach funnel alone.
void BM_SimulateReachOnly(benchmark::State& state) {
  const Scenario s = testing::PaperFig();
  const Problem problem = Problem::Make(s);
  const AdaptiveFunnel funnel = BuildFunnel(problem, {});
  SimulationResult sim;
  for (auto _ : state) {
    sim = Simulate({.model = problem.model(),
                    .funnel = funnel,
                    .gain = 1.0,
                    .x0 = s.starts[0],
                    .horizon = 20.0,
                    .target = s.target.box,
                    .obstacles = s.obstacles});
    benchmark::DoNotOptimize(sim);
  }
  ReportSimulation(state, sim);
}
BENCHMARK(BM_SimulateReachOnly)->Unit(benchmark::kMicrosecond);

// One Algorithm 1 iteration (simulate, hit-test every obstacle, metrics) with N obstacles
// placed off the path, so the work per obstacle is measured without changing the trajectory.
void BM_IterationVsObstacles(benchmark::State& state) {
  Scenario s = testing::EmptyArena(Vec({4.0, 3.5}), Vec({4.5, 4.0}), Vec({1.0, 2.0, 0.0}));
  const auto count = static_cast<int>(state.range(0));
  for (int j = 0; j < count; ++j) {
    const double x = 0.2 + 4.6 * (j % 16) / 16.0;
    const double y = 0.1 + 0.05 * (j / 16);
    s.obstacles.push_back(testing::BallObstacle(std::string("b").append(std::to_string(j)), Vec({x, y}), 0.02));
  }
  s.params.algorithm.max_iterations = 0;
  s.params.algorithm.restarts = 0;
  for (auto _ : state) {
    const SynthesisResult r = Synthesize(s);
    if (r.runs[0].status != RunStatus::kSuccess) state.SkipWithError("path hit an obstacle");
    benchmark::DoNotOptimize(r);
  }
  state.SetComplexityN(count);
}
BENCHMARK(BM_IterationVsObstacles)
    ->RangeMultiplier(2)
    ->Range(1, 64)
    ->Unit(benchmark::kMicrosecond)
    ->Complexity();

// Synthesis for an n-D single integrator with one hypercube on the diagonal path, by the
// default strategy (search) and by projection (the second argument 1).
void BM_SynthesizeVsComponents(benchmark::State& state) {
  const auto n = static_cast<int>(state.range(0));
  Scenario s;
  if (state.range(1) == 1) s.params.algorithm.strategy = Strategy::kProjection;
  s.model.kind = "single_integrator";
  s.model.dimension = n;
  s.state_space = {Vector::Zero(n), Vector::Constant(n, 5.0)};
  s.target.box = {Vector::Constant(n, 4.0), Vector::Constant(n, 4.5)};
  s.obstacles = {testing::BoxObstacle("cube", Vector::Constant(n, 2.0), Vector::Constant(n, 2.8))};
  s.starts = {Vector::Constant(n, 0.5)};
  s.params.funnel.rho_inf = 0.04;
  int circumvents = 0;
  bool success = false;
  for (auto _ : state) {
    const SynthesisResult r = Synthesize(s);
    circumvents = r.runs[0].iterations;
    success = r.runs[0].status == RunStatus::kSuccess;
    benchmark::DoNotOptimize(r);
  }
  state.counters["circumvents"] = circumvents;
  state.counters["success"] = success ? 1 : 0;
}
BENCHMARK(BM_SynthesizeVsComponents)
    ->ArgsProduct({{2, 4, 6, 8, 16, 30}, {0, 1}})
    ->ArgNames({"n", "projection"})
    ->Unit(benchmark::kMillisecond);

// One simulation integrated to the horizon (no early stop), for horizons 5 to 40 s.
void BM_SimulateVsHorizon(benchmark::State& state) {
  const Scenario s = testing::PaperFig();
  const Problem problem = Problem::Make(s);
  const RunResult run = Synthesize(problem).runs[0];
  const AdaptiveFunnel funnel = BuildFunnel(problem, run.circumvents);
  SimulationOptions options;
  options.stop_when_certified = false;
  const auto horizon = static_cast<double>(state.range(0));
  SimulationResult sim;
  for (auto _ : state) {
    sim = Simulate({.model = problem.model(),
                    .funnel = funnel,
                    .gain = 1.0,
                    .x0 = run.start,
                    .horizon = horizon,
                    .target = s.target.box,
                    .obstacles = s.obstacles},
                   options);
    benchmark::DoNotOptimize(sim);
  }
  ReportSimulation(state, sim);
}
BENCHMARK(BM_SimulateVsHorizon)->Arg(5)->Arg(10)->Arg(20)->Arg(40)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace funnelras

BENCHMARK_MAIN();
