#pragma once
// The robustness study: each start's synthesized controller held fixed (its circumvents) and
// simulated N times under seeded perturbations (funnelras/robustness.h), the runs spread over a
// pool of threads. Run r of start s draws everything from RunSeed(seed, s, r), so the study is
// the same whatever the thread count and any run can be replayed from its seed.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "funnelras/problem.h"
#include "funnelras/robustness.h"
#include "funnelras/synthesize.h"
#include "funnelras/parallel_for.h"
#include "funnelras/shard.h"

namespace funnelras::sweep {


/// One start of the scenario and the controller its run found, if any.
struct StudyStart {
  Vector start;
  std::vector<Circumvent> circumvents;
  bool tested = false;  // a successful run to perturb
  std::string reason;   // why not (the run's status and reason)
};

/// The controllers of a synthesis: every successful run's circumvents.
std::vector<StudyStart> StartsFromSynthesis(const Problem& problem, const SynthesisResult& result);

/// The same from a result document (funnel-ras-result/1), read as `funnelras export` reads it
/// (every digit of the circumvents). @throws ScenarioError naming the field.
std::vector<StudyStart> StartsFromResult(const Problem& problem, const nlohmann::json& result);

struct StudyOptions : PoolOptions {
  Perturbations perturbations;
  int runs = 0;            // per start
  std::uint64_t seed = 1;
  /// Which runs: run r of start s is item s · runs + r of the study, owned by the shard as
  /// in the map (a stride over all starts' runs).
  Shard shard;
  PerturbedOptions simulation;
};

/// One perturbed run as the study keeps it.
struct StudyRun {
  std::size_t start = 0;
  std::size_t run = 0;
  std::uint64_t seed = 0;
  bool attempted = false;  // false: interrupted before it began (or cut short by the cancel)
  Vector initial;          // the drawn start
  double gain_error = 0.0;
  PerturbedRun result;
};

/// The runs the shard owns of every tested start, in (start, run) order; the cancel flag of
/// `options` also stops the run in progress (it then comes back not attempted).
std::vector<StudyRun> RunStudy(const Problem& problem, const std::vector<StudyStart>& starts,
                               const StudyOptions& options);

/// One run from its seed alone, with its trajectory (--replay).
StudyRun ReplayRun(const Problem& problem, const StudyStart& start, std::size_t start_index,
                   std::uint64_t seed, const StudyOptions& options);

}  // namespace funnelras::sweep
