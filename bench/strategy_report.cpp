// Strategy report: the seeded arena families of tests/arenas.h, each solved by every strategy, with
// success rate, mean iterations, median synthesis time, median largest input and the number
// of successes the independent verifier rejects.
//   build/bench/strategy_report [ARENAS_PER_FAMILY [FAMILY]]   (default 50, every family)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "arenas.h"
#include "funnelras/synthesize.h"
#include "funnelras/verify.h"

namespace funnelras {
namespace {

struct Outcome {
  bool success = false;
  bool verifier_rejects = false;
  int iterations = 0;
  double ms = 0.0;
  double max_input = 0.0;
};

/// Every strategy as the paper has it: no restarts (Algorithm 1 has none), 50 iterations.
Outcome Solve(Scenario s, Strategy strategy, std::uint64_t seed) {
  s.params.algorithm.strategy = strategy;
  s.params.algorithm.restarts = 0;
  s.params.algorithm.seed = seed;
  const auto t0 = std::chrono::steady_clock::now();
  const Problem problem = Problem::Make(s);
  const SynthesisResult r = Synthesize(problem);
  Outcome o;
  o.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  const RunResult& run = r.runs[0];
  o.success = run.status == RunStatus::kSuccess;
  o.iterations = run.iterations;
  o.max_input = run.metrics.max_abs_input;
  if (o.success) o.verifier_rejects = !Verify(problem, run).ok();
  return o;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace
}  // namespace funnelras

int main(int argc, char** argv) {
  using namespace funnelras;
  const int per_family = argc > 1 ? std::atoi(argv[1]) : 50;
  const std::string only = argc > 2 ? argv[2] : "";
  std::vector<arenas::Family> families = arenas::Families();
  if (!only.empty()) {
    std::erase_if(families, [&](const auto& f) { return f.name != only; });
  }
  const std::vector<Strategy> strategies = {Strategy::kPaper, Strategy::kProjection,
                                            Strategy::kSearch};
  arenas::SplitMix64 rng(20261213);
  struct Tally {
    int runs = 0, successes = 0, rejected = 0, iterations = 0;
    std::vector<double> ms, inputs;
  };
  std::map<std::string, std::map<Strategy, Tally>> tallies;
  std::map<std::string, int> solvable, arena_count;
  std::map<Strategy, int> solved_of_solvable;
  for (const auto& [family, generate] : families) {
    for (int made = 0; made < per_family;) {
      Scenario s = generate(rng);
      if (!Validate(s).empty() || StartProblem(s, 0)) continue;  // redraw invalid arenas
      ++made;
      ++arena_count[family];
      bool any = false;
      std::map<Strategy, bool> ok;
      for (Strategy strategy : strategies) {
        const Outcome o = Solve(s, strategy, 1);
        Tally& t = tallies[family][strategy];
        ++t.runs;
        t.ms.push_back(o.ms);
        if (o.success) {
          ++t.successes;
          t.iterations += o.iterations;
          t.inputs.push_back(o.max_input);
          t.rejected += o.verifier_rejects ? 1 : 0;
        }
        ok[strategy] = o.success;
        any = any || o.success;
      }
      // The paper's rule with 20 seeds counts as one more strategy for "solvable".
      for (std::uint64_t seed = 2; seed <= 20 && !any; ++seed) {
        any = Solve(s, Strategy::kPaper, seed).success;
      }
      if (any) {
        ++solvable[family];
        for (Strategy strategy : strategies) solved_of_solvable[strategy] += ok[strategy] ? 1 : 0;
      }
    }
  }
  std::printf(
      "| family | arenas | solvable | strategy | success | mean iterations | median ms | "
      "median max input | verifier rejects |\n");
  std::printf("| --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
  std::map<Strategy, Tally> overall;
  int total_solvable = 0, total = 0;
  for (const auto& [family, generate] : families) {
    total += arena_count[family];
    total_solvable += solvable[family];
    for (Strategy strategy : strategies) {
      const Tally& t = tallies[family][strategy];
      Tally& o = overall[strategy];
      o.runs += t.runs;
      o.successes += t.successes;
      o.rejected += t.rejected;
      o.iterations += t.iterations;
      o.ms.insert(o.ms.end(), t.ms.begin(), t.ms.end());
      o.inputs.insert(o.inputs.end(), t.inputs.begin(), t.inputs.end());
      std::printf("| %s | %d | %d | %s | %.0f%% | %.2f | %.2f | %.0f | %d |\n", family.c_str(),
                  arena_count[family], solvable[family], ToString(strategy),
                  100.0 * t.successes / std::max(1, t.runs),
                  t.successes ? static_cast<double>(t.iterations) / t.successes : 0.0, Median(t.ms),
                  Median(t.inputs), t.rejected);
    }
  }
  for (Strategy strategy : strategies) {
    const Tally& o = overall[strategy];
    std::printf("| all | %d | %d | %s | %.0f%% | %.2f | %.2f | %.0f | %d |\n", total,
                total_solvable, ToString(strategy), 100.0 * o.successes / std::max(1, o.runs),
                o.successes ? static_cast<double>(o.iterations) / o.successes : 0.0, Median(o.ms),
                Median(o.inputs), o.rejected);
  }
  std::printf("\nof the %d arenas some strategy solves (paper with 20 seeds counted as one):\n",
              total_solvable);
  for (Strategy strategy : strategies) {
    std::printf(
        "  %-10s solves %.1f%%, median time %.2fx the paper's\n", ToString(strategy),
        100.0 * solved_of_solvable[strategy] / std::max(1, total_solvable),
        Median(overall[strategy].ms) / std::max(1e-9, Median(overall[Strategy::kPaper].ms)));
  }
  return 0;
}
