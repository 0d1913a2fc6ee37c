#include "funnelras/robustness_json.h"

#include <algorithm>
#include <map>

#include "funnelras/statistics.h"

namespace funnelras::sweep {

namespace {

SweepJson Numbers(const Vector& v) {
  SweepJson out = SweepJson::array();
  for (const double x : v) out.push_back(x);
  return out;
}

constexpr RobustFailure kFailures[] = {
    RobustFailure::kStart,          RobustFailure::kLeftFunnel, RobustFailure::kCollision,
    RobustFailure::kLeftStateSpace, RobustFailure::kNotInTarget, RobustFailure::kNumerical};

// Count, quantiles and a histogram of `values`; null when there are none.
SweepJson Distribution(std::vector<double> values) {
  if (values.empty()) return nullptr;
  std::sort(values.begin(), values.end());
  SweepJson quantiles;
  for (const auto& [name, q] : {std::pair{"min", 0.0}, std::pair{"p05", 0.05},
                                std::pair{"p25", 0.25}, std::pair{"median", 0.5},
                                std::pair{"p75", 0.75}, std::pair{"p95", 0.95},
                                std::pair{"max", 1.0}}) {
    quantiles[name] = Quantile(values, q);
  }
  const Histogram histogram = MakeHistogram(values, kHistogramBins);
  SweepJson out;
  out["count"] = values.size();
  out["quantiles"] = quantiles;
  out["histogram"] = {{"edges", histogram.edges}, {"counts", histogram.counts}};
  return out;
}

// The summary of one start's runs (in run order).
SweepJson Summary(std::size_t start, const std::vector<const SweepJson*>& runs) {
  std::size_t attempted = 0, successes = 0;
  std::map<std::string, std::size_t> failures;
  std::vector<double> reach_times, clearances, inputs;
  const SweepJson* first_failure = nullptr;
  const SweepJson* lowest = nullptr;
  for (const SweepJson* run : runs) {
    const std::string status = run->at("status").get<std::string>();
    if (status == "not_attempted") continue;
    ++attempted;
    if (status == "success") {
      ++successes;
      reach_times.push_back(run->at("reach_time").get<double>());
    } else {
      ++failures[run->at("failure").get<std::string>()];
      if (first_failure == nullptr) first_failure = run;
    }
    if (run->contains("clearance")) {
      const double clearance = run->at("clearance").get<double>();
      clearances.push_back(clearance);
      if (lowest == nullptr || clearance < lowest->at("clearance").get<double>()) lowest = run;
    }
    if (run->contains("max_input")) inputs.push_back(run->at("max_input").get<double>());
  }
  SweepJson summary;
  summary["runs"] = runs.size();
  summary["attempted"] = attempted;
  summary["success"] = successes;
  summary["success_rate"] =
      attempted == 0 ? SweepJson(nullptr)
                     : SweepJson(static_cast<double>(successes) / static_cast<double>(attempted));
  const Interval wilson = Wilson95(successes, attempted);
  summary["wilson95"] = {wilson.lower, wilson.upper};
  SweepJson by_kind = SweepJson::object();
  for (const RobustFailure kind : kFailures) {
    if (const auto it = failures.find(ToString(kind)); it != failures.end()) {
      by_kind[ToString(kind)] = it->second;
    }
  }
  summary["failures"] = by_kind;
  summary["reach_time"] = Distribution(reach_times);
  summary["clearance"] = Distribution(clearances);
  summary["max_input"] = Distribution(inputs);
  const SweepJson* worst = first_failure != nullptr ? first_failure : lowest;
  if (worst == nullptr) {
    summary["worst"] = nullptr;
  } else {
    SweepJson w = *worst;
    w["why"] = first_failure != nullptr ? "the first failed run" : "the lowest clearance";
    w["replay"] = "--replay " + worst->at("seed").get<std::string>() + " --start " +
                  std::to_string(start);
    summary["worst"] = w;
  }
  return summary;
}

// The run's own fields, in the order RunToJson and the replay write them.
void WriteRunFields(const StudyRun& run, SweepJson* json) {
  SweepJson& out = *json;
  out["start"] = run.start;
  out["run"] = run.run;
  out["seed"] = std::to_string(run.seed);
  if (!run.attempted) {
    out["status"] = "not_attempted";
    return;
  }
  const PerturbedRun& result = run.result;
  out["status"] = result.success ? "success" : "failed";
  if (!result.success) {
    out["failure"] = ToString(result.failure);
    out["reason"] = result.reason;
  }
  if (result.success) out["end"] = result.certified ? "certified" : "horizon";
  out["end_time"] = result.end_time;
  out["steps"] = result.steps;
  if (result.reach_time) out["reach_time"] = *result.reach_time;
  if (result.min_clearance) out["clearance"] = *result.min_clearance;
  if (result.failure != RobustFailure::kStart) out["max_input"] = result.max_abs_input;
  out["initial"] = Numbers(run.initial);
  out["gain_error"] = run.gain_error;
}

}  // namespace

SweepJson RobustnessHeader(const Problem& problem, const StudyOptions& options,
                           const std::string& source) {
  const Scenario& scenario = problem.scenario();
  const Perturbations& p = options.perturbations;
  SweepJson header;
  header["format"] = kRobustnessFormat;
  header["scenario"] = {{"name", scenario.name}, {"digest", ScenarioDigest(scenario)}};
  header["controller"] = {{"source", source}};
  header["study"] = {
      {"runs", options.runs},
      {"seed", std::to_string(options.seed)},
      {"horizon", scenario.params.algorithm.horizon},
      {"perturbations",
       {{"disturbance", p.disturbance},
        {"noise", p.noise},
        {"noise_hold", p.noise_hold},
        {"gain_error", p.gain_error},
        {"start_error", p.start_error}}},
      {"integration",
       {{"method", "dopri5"},
        {"rel_tol", options.simulation.rel_tol},
        {"abs_tol", options.simulation.abs_tol},
        {"max_step", options.simulation.max_step},
        {"max_steps", options.simulation.max_steps},
        {"stop_when_certified", options.simulation.stop_when_certified}}}};
  if (options.shard.count > 1) {
    header["shard"] = {{"index", options.shard.index}, {"count", options.shard.count}};
  }
  return header;
}

std::vector<SweepJson> StartEntries(const std::vector<StudyStart>& starts) {
  std::vector<SweepJson> out;
  for (std::size_t s = 0; s < starts.size(); ++s) {
    SweepJson entry;
    entry["index"] = s;
    entry["start"] = Numbers(starts[s].start);
    if (starts[s].tested) {
      entry["circumvents"] = starts[s].circumvents.size();
    } else {
      entry["skipped"] = starts[s].reason;
    }
    out.push_back(entry);
  }
  return out;
}

SweepJson RunToJson(const StudyRun& run) {
  SweepJson out;
  WriteRunFields(run, &out);
  return out;
}

std::string WriteRobustnessJson(SweepJson header, std::vector<SweepJson> starts,
                                const std::vector<SweepJson>& runs) {
  std::vector<std::vector<const SweepJson*>> of(starts.size());
  for (const SweepJson& run : runs) {
    const auto s = run.at("start").get<std::size_t>();
    if (s < of.size()) of[s].push_back(&run);
  }
  for (std::size_t s = 0; s < starts.size(); ++s) {
    if (!starts[s].contains("skipped")) starts[s]["summary"] = Summary(s, of[s]);
  }
  header["starts"] = starts;
  return WriteSweepFile(header, "runs", runs);
}

std::string WriteReplayJson(SweepJson header, const StudyRun& run) {
  SweepJson replay;
  WriteRunFields(run, &replay);
  replay.erase("run");  // a replay is known by its seed alone
  header["replay"] = replay;
  std::vector<SweepJson> samples;
  const PerturbedTrajectory& tr = *run.result.trajectory;
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    samples.push_back({{"t", tr.t[k]},
                       {"x", Numbers(tr.x[k])},
                       {"measured", Numbers(tr.measured[k])},
                       {"u", Numbers(tr.u[k])},
                       {"lower", Numbers(tr.lower[k])},
                       {"upper", Numbers(tr.upper[k])}});
  }
  return WriteSweepFile(header, "trajectory", samples);
}

std::string RunAndWriteStudy(const Problem& problem, const std::vector<StudyStart>& starts,
                             const StudyOptions& options, const std::string& source,
                             bool* complete) {
  const std::vector<StudyRun> runs = RunStudy(problem, starts, options);
  std::vector<SweepJson> json;
  json.reserve(runs.size());
  bool all = true;
  for (const StudyRun& run : runs) {
    json.push_back(RunToJson(run));
    if (!run.attempted) all = false;
  }
  if (complete != nullptr) *complete = all;
  return WriteRobustnessJson(RobustnessHeader(problem, options, source), StartEntries(starts),
                             json);
}

std::string ReplayAndWrite(const Problem& problem, const StudyStart& start,
                           std::size_t start_index, std::uint64_t seed, StudyOptions options,
                           const std::string& source) {
  options.shard = {};
  const StudyRun run = ReplayRun(problem, start, start_index, seed, options);
  SweepJson header = RobustnessHeader(problem, options, source);
  header["study"].erase("runs");
  return WriteReplayJson(header, run);
}

}  // namespace funnelras::sweep
