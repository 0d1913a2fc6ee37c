#include "funnelras/robustness_study.h"

#include "funnelras/export.h"

namespace funnelras::sweep {

namespace {

std::string NotTested(const std::string& status, const std::string& reason) {
  std::string why = "its run is " + status;
  if (!reason.empty()) why += ": " + reason;
  return why + " (no controller to perturb)";
}

StudyRun Simulate(const Problem& problem, const AdaptiveFunnel& funnel, const Vector& nominal,
                  std::size_t start, std::size_t run, std::uint64_t seed,
                  const StudyOptions& options, const PerturbedOptions& simulation) {
  StudyRun out;
  out.start = start;
  out.run = run;
  out.seed = seed;
  const PerturbationDraw draw = DrawPerturbation(problem, nominal, options.perturbations, seed);
  out.initial = draw.start;
  out.gain_error = draw.gain_error;
  const StopCondition stop(std::nullopt, options.cancel);
  out.result = SimulatePerturbed(problem, funnel, options.perturbations, draw, simulation, stop);
  out.attempted = out.result.failure != RobustFailure::kStopped;
  return out;
}

}  // namespace

std::vector<StudyStart> StartsFromSynthesis(const Problem& problem,
                                            const SynthesisResult& result) {
  std::vector<StudyStart> starts;
  for (std::size_t s = 0; s < result.runs.size(); ++s) {
    const RunResult& run = result.runs[s];
    StudyStart start;
    start.start = problem.scenario().starts[s];
    start.tested = run.status == RunStatus::kSuccess;
    if (start.tested) {
      start.circumvents = run.circumvents;
    } else {
      start.reason = NotTested(ToString(run.status), run.reason);
    }
    starts.push_back(std::move(start));
  }
  return starts;
}

std::vector<StudyStart> StartsFromResult(const Problem& problem, const nlohmann::json& result) {
  const std::size_t count = problem.scenario().starts.size();
  if (!result.is_object() || !result.contains("runs") || !result["runs"].is_array() ||
      result["runs"].size() != count) {
    throw ScenarioError({{"/runs", "expected a result document (funnel-ras-result/1) with one run "
                                   "per start of the scenario (" + std::to_string(count) + ")"}});
  }
  std::vector<StudyStart> starts;
  for (std::size_t s = 0; s < count; ++s) {
    const nlohmann::json& run = result["runs"][s];
    StudyStart start;
    start.start = problem.scenario().starts[s];
    const std::string status = run.is_object() && run.contains("status") && run["status"].is_string()
                                   ? run["status"].get<std::string>()
                                   : "unknown";
    if (status == "success") {
      // As export reads a controller: every digit of the circumvents, each field checked.
      start.circumvents = exporter::ChooseRun(result, problem, static_cast<int>(s)).circumvents;
      start.tested = true;
    } else {
      const std::string reason =
          run.is_object() && run.contains("reason") && run["reason"].is_string()
              ? run["reason"].get<std::string>()
              : "";
      start.reason = NotTested(status, reason);
    }
    starts.push_back(std::move(start));
  }
  return starts;
}

std::vector<StudyRun> RunStudy(const Problem& problem, const std::vector<StudyStart>& starts,
                               const StudyOptions& options) {
  const auto runs = static_cast<std::size_t>(options.runs);
  std::vector<std::pair<std::size_t, std::size_t>> owned;  // (start, run)
  for (std::size_t s = 0; s < starts.size(); ++s) {
    if (!starts[s].tested) continue;
    for (std::size_t r = 0; r < runs; ++r) {
      if (options.shard.Owns(s * runs + r)) owned.emplace_back(s, r);
    }
  }
  // The funnels are built once and shared read-only by the workers.
  std::vector<std::optional<AdaptiveFunnel>> funnels(starts.size());
  for (std::size_t s = 0; s < starts.size(); ++s) {
    if (starts[s].tested) funnels[s].emplace(BuildFunnel(problem, starts[s].circumvents));
  }
  std::vector<StudyRun> out(owned.size());
  for (std::size_t k = 0; k < owned.size(); ++k) {
    out[k].start = owned[k].first;
    out[k].run = owned[k].second;
    out[k].seed = RunSeed(options.seed, owned[k].first, owned[k].second);
  }
  ParallelFor(owned.size(), options, [&](std::size_t k) {
    const std::size_t s = owned[k].first;
    out[k] = Simulate(problem, *funnels[s], starts[s].start, s, owned[k].second, out[k].seed,
                      options, options.simulation);
  });
  return out;
}

StudyRun ReplayRun(const Problem& problem, const StudyStart& start, std::size_t start_index,
                   std::uint64_t seed, const StudyOptions& options) {
  PerturbedOptions simulation = options.simulation;
  simulation.keep_trajectory = true;
  const AdaptiveFunnel funnel = BuildFunnel(problem, start.circumvents);
  StudyRun run = Simulate(problem, funnel, start.start, start_index, 0, seed, options, simulation);
  return run;
}

}  // namespace funnelras::sweep
