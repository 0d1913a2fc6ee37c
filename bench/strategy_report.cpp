// Strategy report: a seeded generator of arena families, each solved by every strategy, with
// success rate, mean iterations, median synthesis time, median largest input and the number
// of successes the independent verifier rejects.
//   build/bench/strategy_report [ARENAS_PER_FAMILY [FAMILY]]   (default 50, every family)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "funnelras/synthesize.h"
#include "funnelras/verify.h"
#include "test_util.h"

namespace funnelras {
namespace {

using testing::Vec;

using Generator = std::function<Scenario(std::mt19937_64&)>;

double U(std::mt19937_64& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

/// Start on the left, target on the right, obstacles in between (2-D, omnidirectional robot).
Scenario Base(std::mt19937_64& rng) {
  Scenario s = testing::EmptyArena(Vec({0, 0}), Vec({1, 1}), Vec({0, 0, 0}));
  const double tx = U(rng, 3.8, 4.4), ty = U(rng, 0.3, 4.2);
  s.target.box = {Vec({tx, ty}), Vec({tx + 0.5, ty + 0.5})};
  s.starts = {Vec({U(rng, 0.3, 1.0), U(rng, 0.3, 4.7), 0.0})};
  return s;
}

std::string Id(const char* prefix, int j) { return std::string(prefix).append(std::to_string(j)); }

Scenario Boxes(std::mt19937_64& rng) {
  Scenario s = Base(rng);
  const int count = static_cast<int>(U(rng, 3, 8));
  for (int j = 0; j < count; ++j) {
    const double x = U(rng, 1.3, 3.2), y = U(rng, 0.2, 4.0), w = U(rng, 0.2, 0.6),
                 h = U(rng, 0.3, 1.2);
    s.obstacles.push_back(testing::BoxObstacle(Id("box", j), Vec({x, y}), Vec({x + w, y + h})));
  }
  return s;
}

Scenario Discs(std::mt19937_64& rng) {
  Scenario s = Base(rng);
  const int count = static_cast<int>(U(rng, 3, 8));
  for (int j = 0; j < count; ++j) {
    s.obstacles.push_back(testing::BallObstacle(
        Id("disc", j), Vec({U(rng, 1.5, 3.3), U(rng, 0.5, 4.5)}), U(rng, 0.2, 0.5)));
  }
  return s;
}

/// Walls touching the lower or the upper face, as in the paper's figure.
Scenario Walls(std::mt19937_64& rng) {
  Scenario s = Base(rng);
  const int count = static_cast<int>(U(rng, 2, 4));
  for (int j = 0; j < count; ++j) {
    const double x = 1.3 + 0.8 * j + U(rng, 0.0, 0.5);
    const double length = U(rng, 2.0, 3.2);
    const bool from_bottom = (j % 2 == 0) == (U(rng, 0, 1) < 0.5);
    s.obstacles.push_back(testing::BoxObstacle(Id("wall", j),
                                               Vec({x, from_bottom ? 0.0 : 5.0 - length}),
                                               Vec({x + 0.25, from_bottom ? length : 5.0})));
  }
  return s;
}

/// A corridor: two walls from both faces leaving a gap, plus a block beyond it.
Scenario Corridors(std::mt19937_64& rng) {
  Scenario s = Base(rng);
  const double x = U(rng, 1.6, 2.6), gap = U(rng, 0.8, 1.6), y = U(rng, 0.8, 4.2 - gap);
  s.obstacles.push_back(testing::BoxObstacle("lower", Vec({x, 0.0}), Vec({x + 0.3, y})));
  s.obstacles.push_back(testing::BoxObstacle("upper", Vec({x, y + gap}), Vec({x + 0.3, 5.0})));
  const double bx = x + U(rng, 0.6, 1.0), by = U(rng, 1.0, 3.5);
  s.obstacles.push_back(testing::BoxObstacle("block", Vec({bx, by}), Vec({bx + 0.3, by + 0.5})));
  return s;
}

/// The paper's own Tasks 1 and 3 drawn at random: `count` blocks centred near the path the
/// closed loop takes with no obstacle (simulated first), as Task 1's block and Task 3's two
/// blocks sit on it.
Generator BlocksOnThePath(int count) {
  return [count](std::mt19937_64& rng) {
    Scenario s = Base(rng);
    const RunResult free = Synthesize(s).runs[0];
    // Arc length along the free path, to place the blocks by the fraction of the way.
    const Trajectory& path = free.trajectory;
    std::vector<double> length(path.size(), 0.0);
    for (std::size_t k = 1; k < path.size(); ++k) {
      length[k] = length[k - 1] + (path.x[k].head(2) - path.x[k - 1].head(2)).norm();
    }
    const auto at = [&](double fraction) -> Vector {
      const auto it = std::lower_bound(length.begin(), length.end(), fraction * length.back());
      return path.x[static_cast<std::size_t>(it - length.begin())].head(2);
    };
    for (int j = 0; j < count; ++j) {
      const double along = count == 1 ? U(rng, 0.3, 0.6) : U(rng, 0.2, 0.35) + 0.3 * j;
      const Vector centre = at(along) + Vec({U(rng, -0.15, 0.15), U(rng, -0.15, 0.15)});
      const double half = 0.5 * U(rng, 0.4, 1.0);
      s.obstacles.push_back(testing::BoxObstacle(Id("block", j), centre.array() - half,
                                                 centre.array() + half));
    }
    return s;
  };
}

/// An n-D single integrator from one corner region to the other with hypercubes between.
Generator Cubes(int n) {
  return [n](std::mt19937_64& rng) {
    Scenario s;
    s.model.kind = "single_integrator";
    s.model.dimension = n;
    s.state_space = {Vector::Zero(n), Vector::Constant(n, 5.0)};
    Vector lo(n), start(n);
    for (int i = 0; i < n; ++i) {
      lo[i] = U(rng, 3.6, 4.3);
      start[i] = U(rng, 0.4, 1.2);
    }
    s.target.box = {lo, lo + Vector::Constant(n, 0.5)};
    s.starts = {start};
    s.params.funnel.rho_inf = 0.04;
    const int count = static_cast<int>(U(rng, 2, 6));
    for (int j = 0; j < count; ++j) {
      Vector c(n);
      for (int i = 0; i < n; ++i) c[i] = U(rng, 1.5, 3.0);
      s.obstacles.push_back(
          testing::BoxObstacle(Id("cube", j), c, c + Vector::Constant(n, U(rng, 0.4, 0.9))));
    }
    return s;
  };
}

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
  const SynthesisResult r = Synthesize(s);
  Outcome o;
  o.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  const RunResult& run = r.runs[0];
  o.success = run.status == RunStatus::kSuccess;
  o.iterations = run.iterations;
  o.max_input = run.metrics.max_abs_input;
  if (o.success) o.verifier_rejects = !Verify(s, run).ok();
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
  std::vector<std::pair<std::string, Generator>> families = {
      {"boxes", Boxes},         {"discs", Discs},       {"walls", Walls},
      {"corridors", Corridors}, {"cubes-3d", Cubes(3)}, {"cubes-4d", Cubes(4)},
      {"task1-like", BlocksOnThePath(1)}, {"task3-like", BlocksOnThePath(2)}};
  if (!only.empty()) {
    std::erase_if(families, [&](const auto& f) { return f.first != only; });
  }
  const std::vector<Strategy> strategies = {Strategy::kPaper, Strategy::kProjection,
                                            Strategy::kSearch};
  std::mt19937_64 rng(20261213);
  struct Tally {
    int runs = 0, successes = 0, rejected = 0, iterations = 0;
    std::vector<double> ms, inputs;
  };
  std::map<std::string, std::map<Strategy, Tally>> tallies;
  std::map<std::string, int> solvable, arenas;
  std::map<Strategy, int> solved_of_solvable;
  for (const auto& [family, generate] : families) {
    for (int made = 0; made < per_family;) {
      Scenario s = generate(rng);
      if (!Validate(s).empty() || StartProblem(s, 0)) continue;  // redraw invalid arenas
      ++made;
      ++arenas[family];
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
    total += arenas[family];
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
                  arenas[family], solvable[family], ToString(strategy),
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
