// What ResultToJson and WriteResultJson share: the samples each run writes (thinned for
// display with a stated bound, under the response cap) and the small parts of a run.

#include "result_parts.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>

#include "encode.h"
#include "funnelras/model.h"
#include "funnelras/thinning.h"

namespace funnelras::codec::internal {

using nlohmann::json;

namespace {

double MaxAbs(const Vector& vector) {
  return vector.size() == 0 ? 0.0 : vector.cwiseAbs().maxCoeff();
}

// Samples kept for the input plots when a trajectory is thinned to at most `max_samples`: the
// time range is split into equal buckets; each bucket keeps its first sample and the one with the
// largest max|u_k|, so the input peaks of steep circumvent edges survive; the last sample is always
// kept.
std::vector<std::size_t> ThinnedIndices(const Trajectory& trajectory, std::size_t max_samples) {
  const std::size_t n = trajectory.size();
  // First, peak and last need three samples at least.
  const std::size_t limit = std::max<std::size_t>(max_samples, 3);
  std::vector<std::size_t> keep;
  if (n <= limit) {
    keep.resize(n);
    for (std::size_t k = 0; k < n; ++k) keep[k] = k;
    return keep;
  }
  // Two samples per bucket plus the last one must fit in max_samples.
  const std::size_t buckets = (limit - 1) / 2;
  const double t0 = trajectory.t.front();
  const double span = trajectory.t.back() - t0;
  const bool have_u = trajectory.u.size() == n;
  std::size_t current = std::numeric_limits<std::size_t>::max();
  std::size_t first = 0;
  std::size_t peak = 0;
  double peak_value = -1.0;
  auto flush = [&]() {
    if (current == std::numeric_limits<std::size_t>::max()) return;
    keep.push_back(first);
    if (peak != first) keep.push_back(peak);
  };
  for (std::size_t k = 0; k < n; ++k) {
    std::size_t bucket = 0;
    if (span > 0.0) {
      const double position = (trajectory.t[k] - t0) / span * static_cast<double>(buckets);
      bucket = position <= 0.0 ? 0 : std::min(buckets - 1, static_cast<std::size_t>(position));
    }
    const double magnitude = have_u ? MaxAbs(trajectory.u[k]) : 0.0;
    if (bucket != current) {
      flush();
      current = bucket;
      first = k;
      peak = k;
      peak_value = magnitude;
    } else if (magnitude > peak_value) {
      peak = k;
      peak_value = magnitude;
    }
  }
  flush();
  if (keep.back() != n - 1) keep.push_back(n - 1);
  return keep;
}

}  // namespace

const std::array<double, 64> kPowers = [] {
  std::array<double, 64> powers{};
  for (int i = 0; i < 64; ++i) powers[static_cast<std::size_t>(i)] = std::pow(10.0, i - 32);
  return powers;
}();

double Rounded(double value, int digits) { return RoundToDigits(value, digits).value(); }

json EncodeSamples(const std::vector<Vector>& samples, const std::vector<std::size_t>& keep,
                   const char* what) {
  json out = json::array();
  for (std::size_t k : keep) {
    json row = json::array();
    for (Eigen::Index i = 0; i < samples[k].size(); ++i) {
      row.push_back(Rounded(Finite(samples[k][i], what), kSampleDigits));
    }
    out.push_back(std::move(row));
  }
  return out;
}

json EncodeTimes(const std::vector<double>& t, const std::vector<std::size_t>& keep) {
  json out = json::array();
  for (std::size_t k : keep) out.push_back(Rounded(Finite(t[k], "time"), kTimeDigits));
  return out;
}

namespace {

void CheckSize(const std::vector<Vector>& samples, std::size_t n, const char* what) {
  if (samples.size() != n) {
    throw std::logic_error("codec: trajectory has " + std::to_string(n) + " times but " +
                           std::to_string(samples.size()) + " " + what);
  }
}

json EncodeCircumvent(const Circumvent& c) {
  return {{"obstacle", c.obstacle_id},
          {"obstacle_index", c.obstacle},
          {"dim", c.dim},
          {"side", ToString(c.side)},
          {"t_enter", Finite(c.t_enter, "circumvent t_enter")},
          {"t_exit", Finite(c.t_exit, "circumvent t_exit")},
          {"center", Finite(c.center, "circumvent center")},
          {"radius", Finite(c.radius, "circumvent radius")},
          {"height", Finite(c.height, "circumvent height")},
          {"base", Finite(c.base, "circumvent base")},
          {"smoothness", Finite(c.smoothness, "circumvent smoothness")}};
}

}  // namespace

Publishing PublishingFor(const Scenario& scenario, const ResultJsonOptions& options) {
  Publishing out;
  try {
    out.constrained = MakeModel(scenario.model)->constrained();
  } catch (const std::invalid_argument&) {
    return out;
  }
  const Box& x = scenario.state_space;
  if (x.lower.size() > 0 && x.lower.size() == x.upper.size()) {
    out.tolerance = options.path_tolerance * (x.upper - x.lower).maxCoeff();
  }
  return out;
}

namespace {

constexpr std::size_t kNoCap = std::numeric_limits<std::size_t>::max();

// Whether the error-bounded thinning can read the trajectory's path.
bool Thinnable(const Trajectory& trajectory, const Publishing& publishing) {
  if (publishing.constrained.empty() || trajectory.empty()) return false;
  const int highest =
      *std::max_element(publishing.constrained.begin(), publishing.constrained.end());
  return trajectory.xdot.size() == trajectory.size() &&
         std::all_of(trajectory.x.begin(), trajectory.x.end(),
                     [highest](const Vector& x) { return x.size() > highest; }) &&
         std::all_of(trajectory.xdot.begin(), trajectory.xdot.end(),
                     [highest](const Vector& x) { return x.size() > highest; });
}

// Both samples of every switch between a guided run's legs (the end of one leg and the start
// of the next, one state at one time with two funnels) join `keep`, whatever the thinning says:
// the path does not move there, so the thinning would drop one, and a leg would lose the end or
// the start of its funnel (the studio's tube and the snapshot draw each leg's funnel apart).
void KeepLegEnds(const std::vector<Leg>& legs, std::size_t n, std::vector<std::size_t>* keep) {
  for (const Leg& leg : legs) {
    for (const std::size_t s : {leg.first_sample, leg.last_sample}) {
      if (s < n) keep->push_back(s);
    }
  }
  std::sort(keep->begin(), keep->end());
  keep->erase(std::unique(keep->begin(), keep->end()), keep->end());
}

// The samples to write: the input plots' buckets and the legs' ends, and what the
// error-bounded thinning adds to them so the polyline through all of them stays within the
// tolerance of the path. Under a cap of `cap` samples the buckets take half of it and the
// thinning the rest.
Published PublishedSamples(const Trajectory& trajectory, const std::vector<Leg>& legs,
                           const ResultJsonOptions& options, const Publishing& publishing,
                           std::size_t cap = kNoCap) {
  Published out;
  const bool thins = Thinnable(trajectory, publishing);
  out.keep = ThinnedIndices(trajectory, cap == kNoCap ? options.max_samples
                                        : thins       ? std::max<std::size_t>(3, cap / 2)
                                                      : cap);
  KeepLegEnds(legs, trajectory.size(), &out.keep);
  if (!thins) return out;
  ThinnedPath path =
      ThinPath(trajectory, publishing.constrained, publishing.tolerance, out.keep, cap);
  out.keep = std::move(path.keep);
  // Rounding each coordinate to kSampleDigits moves a point by at most this much more.
  double largest = 0.0;
  for (std::size_t k : out.keep) {
    for (int i : publishing.constrained) largest = std::max(largest, std::abs(trajectory.x[k][i]));
  }
  out.deviation = path.deviation +
                  0.5e-6 * largest * std::sqrt(static_cast<double>(publishing.constrained.size()));
  return out;
}

json EncodeLogEntry(const IterationRecord& record, const ResultJsonOptions& options,
                    const Publishing& publishing) {
  json out = {{"attempt", record.attempt}, {"iteration", record.iteration}};
  if (record.hit) {
    out["hit"] = {{"obstacle", record.hit->obstacle_id},
                  {"t_enter", Finite(record.hit->t_enter, "hit t_enter")},
                  {"t_exit", Finite(record.hit->t_exit, "hit t_exit")}};
  } else {
    out["hit"] = nullptr;
  }
  if (record.choice) {
    out["choice"] = {{"dim", record.choice->dim},
                     {"side", ToString(record.choice->side)},
                     {"why", record.choice->why}};
  } else {
    out["choice"] = nullptr;
  }
  out["outcome"] = record.outcome;
  if (options.include_iteration_trajectories && record.trajectory) {
    const Trajectory& trajectory = *record.trajectory;
    CheckSize(trajectory.x, trajectory.size(), "states");
    const auto keep = PublishedSamples(trajectory, {}, options, publishing).keep;
    out["trajectory"] = {{"t", EncodeTimes(trajectory.t, keep)},
                         {"x", EncodeSamples(trajectory.x, keep, "state")}};
  }
  return out;
}

// Every column of a run's trajectory has a sample per time.
void CheckSizes(const Trajectory& trajectory) {
  const std::size_t n = trajectory.size();
  CheckSize(trajectory.x, n, "states");
  CheckSize(trajectory.u, n, "inputs");
  CheckSize(trajectory.lower, n, "lower funnel bounds");
  CheckSize(trajectory.upper, n, "upper funnel bounds");
}

// The numbers one kept sample of a run writes: its state, its input, both funnel bounds.
std::size_t NumbersPerSample(const Trajectory& trajectory) {
  if (trajectory.empty()) return 0;
  return static_cast<std::size_t>(trajectory.x[0].size() + trajectory.u[0].size() +
                                  trajectory.lower[0].size() + trajectory.upper[0].size());
}

// The samples per run that keep the runs' numbers within `max_numbers` (the largest count N
// with Σ min(kept, N) · numbers per sample within it, at least 3), or nothing when they fit.
std::optional<std::size_t> SamplesCap(const std::vector<std::size_t>& kept,
                                      const std::vector<std::size_t>& per_sample,
                                      std::size_t max_numbers, std::size_t* total) {
  const auto numbers = [&](std::size_t cap) {
    std::size_t sum = 0;
    for (std::size_t k = 0; k < kept.size(); ++k) sum += std::min(kept[k], cap) * per_sample[k];
    return sum;
  };
  *total = numbers(kNoCap);
  if (max_numbers == 0 || *total <= max_numbers) return std::nullopt;
  std::size_t fits = 3, over = *std::max_element(kept.begin(), kept.end());
  while (over > fits + 1) {
    const std::size_t mid = fits + (over - fits) / 2;
    (numbers(mid) <= max_numbers ? fits : over) = mid;
  }
  return fits;
}

}  // namespace

ResultPlan PlanResult(const Scenario& scenario, const SynthesisResult& result,
                      const ResultJsonOptions& options) {
  return PlanRuns(PublishingFor(scenario, options), result.runs, options);
}

ResultPlan PlanRuns(const Publishing& publishing, std::span<const RunResult> runs,
                    const ResultJsonOptions& options) {
  ResultPlan plan;
  plan.publishing = publishing;
  std::vector<std::size_t> kept, per_sample;
  for (const auto& run : runs) {
    CheckSizes(run.trajectory);
    plan.runs.push_back(PublishedSamples(run.trajectory, run.legs, options, plan.publishing));
    kept.push_back(plan.runs.back().keep.size());
    per_sample.push_back(NumbersPerSample(run.trajectory));
  }
  const std::optional<std::size_t> cap =
      SamplesCap(kept, per_sample, options.max_numbers, &plan.numbers);
  if (!cap) return plan;
  for (std::size_t k = 0; k < runs.size(); ++k) {
    if (kept[k] > *cap) {
      plan.runs[k] =
          PublishedSamples(runs[k].trajectory, runs[k].legs, options, plan.publishing, *cap);
    }
  }
  NoteThinned(plan, *cap, plan.numbers, options);
  return plan;
}

void NoteThinned(ResultPlan& plan, std::size_t samples, std::size_t numbers,
                 const ResultJsonOptions& options) {
  plan.capped_samples = samples;
  const std::string source =
      options.max_numbers_source.empty() ? "" : " (" + options.max_numbers_source + ")";
  plan.thinned = {{"max_samples", samples},
                  {"max_numbers", options.max_numbers},
                  {"reason", "response cap: at most " + std::to_string(options.max_numbers) +
                                 " numbers" + source + " in the trajectories and funnels, " +
                                 "which would hold " + std::to_string(numbers)}};
  plan.thinned_warning = "the response cap binds: every trajectory is thinned to at most " +
                         std::to_string(samples) + " samples (at most " +
                         std::to_string(options.max_numbers) + " numbers" + source +
                         "); trajectory.tolerance says how far each drawn path may stray";
}

const char* StatusName(const RunResult& run) {
  return ToString(run.status == RunStatus::kStopped ? RunStatus::kFailed : run.status);
}

bool WasStopped(const RunResult& run) {
  return run.status == RunStatus::kStopped || run.status == RunStatus::kNotAttempted;
}

json EncodeCircumvents(const std::vector<Circumvent>& circumvents) {
  json out = json::array();
  for (const auto& c : circumvents) out.push_back(EncodeCircumvent(c));
  return out;
}

json EncodeMetrics(const Metrics& m) {
  return {{"reach_time",
           m.reach_time && std::isfinite(*m.reach_time) ? json(*m.reach_time) : json(nullptr)},
          // Absent when the arena has no obstacles: there is nothing to be clear of.
          {"min_clearance",
           m.min_clearance ? json(Finite(*m.min_clearance, "min_clearance")) : json(nullptr)},
          // Null when the path's curve cannot be bounded (its derivatives overflow a double).
          {"clearance_tolerance",
           std::isfinite(m.clearance_tolerance) ? json(m.clearance_tolerance) : json(nullptr)},
          {"max_abs_input", Finite(m.max_abs_input, "max_abs_input")},
          {"control_effort", Finite(m.control_effort, "control_effort")},
          {"min_funnel_margin", Finite(m.min_funnel_margin, "min_funnel_margin")}};
}

json EncodeInputLimit(const InputLimitReport& r) {
  return {{"limit", Finite(r.limit, "input limit")},
          {"met", r.met},
          {"peak", Finite(r.peak, "input peak")},
          {"smoothness", Finite(r.chosen.smoothness, "tuned smoothness")},
          {"margin_time", Finite(r.chosen.margin_time, "tuned margin_time")},
          {"tried", r.tried},
          {"succeeded", r.succeeded}};
}

json EncodeLegs(const std::vector<Leg>& legs, const Trajectory& trajectory) {
  json out = json::array();
  const auto box = [](const Box& b, const char* what) {
    return json{{"lower", EncodeVector(b.lower, what)}, {"upper", EncodeVector(b.upper, what)}};
  };
  for (const Leg& leg : legs) {
    out.push_back({{"state_space", box(leg.state_space, "leg state space")},
                   {"target", box(leg.target, "leg target")},
                   {"rho_inf", Finite(leg.rho_inf, "leg rho_inf")},
                   // Every digit (the samples are rounded and may be thinned away): with the
                   // rest, what rebuilds the leg's problem exactly (LegScenario).
                   {"start", EncodeVector(trajectory.x.at(leg.first_sample), "leg start")},
                   {"circumvents", EncodeCircumvents(leg.circumvents)},
                   {"t_begin", Finite(leg.t_begin, "leg t_begin")},
                   {"t_switch", Finite(leg.t_switch, "leg t_switch")}});
  }
  return out;
}

json EncodeLog(const std::vector<IterationRecord>& log, const ResultJsonOptions& options,
               const Publishing& publishing) {
  json out = json::array();
  for (const auto& record : log) out.push_back(EncodeLogEntry(record, options, publishing));
  return out;
}

}  // namespace funnelras::codec::internal
