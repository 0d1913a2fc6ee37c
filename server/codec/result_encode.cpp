// Synthesis results to result documents (funnel-ras-result/1) as nlohmann trees. The server and
// the command line write the same document as text with WriteResultJson (result_write.cpp),
// which a test holds to this one.

#include <string>
#include <utility>
#include <vector>

#include "encode.h"
#include "funnelras/codec.h"
#include "result_parts.h"

namespace funnelras::codec {
namespace {

using internal::EncodeSamples;
using internal::EncodeTimes;
using internal::Finite;
using nlohmann::json;

json EncodeRun(const RunResult& run, const ResultJsonOptions& options,
               const internal::Publishing& publishing, const internal::Published& published) {
  json out;
  out["start"] = internal::EncodeVector(run.start, "start");
  out["status"] = internal::StatusName(run);
  out["reason"] = run.reason.empty() ? json(nullptr) : json(run.reason);
  if (!run.pointer.empty()) out["pointer"] = run.pointer;
  out["iterations"] = run.iterations;
  out["attempts"] = run.attempts;
  out["end"] = ToString(run.end);
  out["stopped"] = internal::WasStopped(run);
  out["circumvents"] = internal::EncodeCircumvents(run.circumvents);

  const Trajectory& trajectory = run.trajectory;
  const auto& keep = published.keep;
  json times = EncodeTimes(trajectory.t, keep);
  out["trajectory"] = {{"t", times},
                       {"x", EncodeSamples(trajectory.x, keep, "state")},
                       {"u", EncodeSamples(trajectory.u, keep, "input")}};
  if (published.deviation) {
    out["trajectory"]["tolerance"] = Finite(*published.deviation, "trajectory tolerance");
  }
  out["funnel"] = {{"t", std::move(times)},
                   {"lower", EncodeSamples(trajectory.lower, keep, "funnel bound")},
                   {"upper", EncodeSamples(trajectory.upper, keep, "funnel bound")}};
  out["metrics"] = internal::EncodeMetrics(run.metrics);
  if (run.input_limit) out["input_limit"] = internal::EncodeInputLimit(*run.input_limit);
  if (!run.legs.empty()) out["legs"] = internal::EncodeLegs(run.legs, run.trajectory);
  out["log"] = internal::EncodeLog(run.log, options, publishing);
  return out;
}

}  // namespace

nlohmann::json ResultToJson(const Scenario& scenario, const SynthesisResult& result,
                            const ResultJsonOptions& options) {
  const internal::ResultPlan plan = internal::PlanResult(scenario, result, options);
  json warnings = json::array();
  for (const auto& warning : result.warnings) warnings.push_back(warning);
  json out = {{"format", kResultFormat},
              {"name", scenario.name},
              {"timing", {{"total_ms", Finite(result.total_ms, "total_ms")}}},
              {"stopped", result.stopped}};
  if (plan.thinned) {
    out["thinned"] = *plan.thinned;
    warnings.push_back(*plan.thinned_warning);
  }
  json runs = json::array();
  for (std::size_t k = 0; k < result.runs.size(); ++k) {
    runs.push_back(EncodeRun(result.runs[k], options, plan.publishing, plan.runs[k]));
  }
  out["runs"] = std::move(runs);
  out["warnings"] = std::move(warnings);
  return out;
}

}  // namespace funnelras::codec
