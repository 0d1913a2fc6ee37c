// Strategy report: the seeded arena families of tests/arenas.h, each solved by every strategy, with
// success rate, mean iterations, median synthesis time, median largest input and the number
// of successes the independent verifier rejects; then the maze families (issue 19), with per
// strategy the successes, the starts the guide finds no path for, the failures, the unsound
// successes and the median time per start.
//   build/bench/strategy_report [ARENAS_PER_FAMILY [FAMILY [MAZES_PER_FAMILY [BUDGET_MS]]]]
// (defaults 50, every family, 20, 2000: a maze run of paper, projection or search is stopped
// after BUDGET_MS and counted failed; FAMILY "-" is every family, "none" none of them).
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
  RunStatus status = RunStatus::kFailed;
  bool success = false;
  bool verifier_rejects = false;
  int iterations = 0;
  double ms = 0.0;
  double max_input = 0.0;
};

/// Every strategy as the paper has it: no restarts (Algorithm 1 has none), 50 iterations.
Outcome Solve(Scenario s, Strategy strategy, std::uint64_t seed,
              const SynthesisOptions& options = {}) {
  s.params.algorithm.strategy = strategy;
  s.params.algorithm.restarts = 0;
  s.params.algorithm.seed = seed;
  const auto t0 = std::chrono::steady_clock::now();
  const Problem problem = Problem::Make(s);
  const SynthesisResult r = Synthesize(problem, options);
  Outcome o;
  o.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  const RunResult& run = r.runs[0];
  o.status = run.status;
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

/// The maze families: every strategy on each maze; the guide's "no path" answers whether the
/// maze can be solved at all (at its grid's resolution).
void MazeReport(int per_family, int budget_ms) {
  const std::vector<Strategy> strategies(std::begin(kStrategies), std::end(kStrategies));
  arenas::SplitMix64 rng(20261217);
  struct Tally {
    int runs = 0, successes = 0, no_path = 0, failed = 0, unsound = 0;
    int successes_with_path = 0;  // successes on mazes the guide connects
    std::vector<double> ms;
  };
  SynthesisOptions budgeted;
  budgeted.run_budget = std::chrono::milliseconds(budget_ms);
  std::printf("\nmaze families: %d mazes each, paper/projection/search stopped after %d ms a "
              "start\n\n",
              per_family, budget_ms);
  std::printf("| family | mazes | guide finds a path | strategy | success | success where a path "
              "exists | no path | failed | unsound | median ms |\n");
  std::printf("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
  std::map<Strategy, Tally> overall;
  int all_mazes = 0, all_paths = 0;
  for (const auto& family : arenas::MazeFamilies()) {
    std::map<Strategy, Tally> tallies;
    int paths = 0;
    for (int made = 0; made < per_family; ++made) {
      const Scenario s = arenas::DrawValid(family, rng);
      std::map<Strategy, Outcome> outcomes;
      for (Strategy strategy : strategies) {
        outcomes[strategy] =
            Solve(s, strategy, 1, strategy == Strategy::kGuided ? SynthesisOptions{} : budgeted);
      }
      const bool path = outcomes[Strategy::kGuided].status != RunStatus::kNoPath;
      paths += path ? 1 : 0;
      for (Strategy strategy : strategies) {
        const Outcome& o = outcomes[strategy];
        for (Tally* t : {&tallies[strategy], &overall[strategy]}) {
          ++t->runs;
          t->ms.push_back(o.ms);
          t->successes += o.success ? 1 : 0;
          t->successes_with_path += o.success && path ? 1 : 0;
          t->no_path += o.status == RunStatus::kNoPath ? 1 : 0;
          t->failed += !o.success && o.status != RunStatus::kNoPath ? 1 : 0;
          t->unsound += o.verifier_rejects ? 1 : 0;
        }
      }
    }
    all_mazes += per_family;
    all_paths += paths;
    for (Strategy strategy : strategies) {
      const Tally& t = tallies[strategy];
      std::printf("| %s | %d | %d | %s | %d | %.0f%% | %d | %d | %d | %.1f |\n",
                  family.name.c_str(), per_family, paths, ToString(strategy), t.successes,
                  100.0 * t.successes_with_path / std::max(1, paths), t.no_path, t.failed,
                  t.unsound, Median(t.ms));
    }
  }
  for (Strategy strategy : strategies) {
    const Tally& t = overall[strategy];
    std::printf("| all | %d | %d | %s | %d | %.0f%% | %d | %d | %d | %.1f |\n", all_mazes,
                all_paths, ToString(strategy), t.successes,
                100.0 * t.successes_with_path / std::max(1, all_paths), t.no_path, t.failed,
                t.unsound, Median(t.ms));
  }
}

}  // namespace
}  // namespace funnelras

int main(int argc, char** argv) {
  using namespace funnelras;
  const int per_family = argc > 1 ? std::atoi(argv[1]) : 50;
  const std::string only = argc > 2 ? argv[2] : "-";
  const int mazes = argc > 3 ? std::atoi(argv[3]) : 20;
  const int budget_ms = argc > 4 ? std::atoi(argv[4]) : 2000;
  std::vector<arenas::Family> families = arenas::Families();
  if (only != "-") {
    std::erase_if(families, [&](const auto& f) { return f.name != only; });
  }
  const std::vector<Strategy> strategies(std::begin(kStrategies), std::end(kStrategies));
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
  if (mazes > 0) MazeReport(mazes, budget_ms);
  return 0;
}
