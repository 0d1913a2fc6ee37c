#include "iterations_route.h"

#include <cstddef>
#include <optional>
#include <string>
#include <utility>

#include "funnelras/codec.h"
#include "funnelras/error.h"
#include "funnelras/export.h"
#include "json_body.h"
#include "problem_details.h"
#include "request_limits.h"

// After the engine's headers: httplib.h pulls in <resolv.h>, whose `_res` macro would
// rewrite a parameter name inside Eigen's headers.
#include <httplib.h>

namespace funnelras::http {

namespace {

using Json = nlohmann::json;

inline constexpr const char* kIterationsFormat = "funnel-ras-iterations/1";

// The run of {scenario, run?} (default 0). @throws ScenarioError naming each bad field.
int DecodeRun(const Json& body) {
  FieldErrors errors;
  int run = 0;
  for (const auto& [key, value] : body.items()) {
    const std::string at = JsonPointerAppend("", key);
    if (key == "scenario") continue;
    if (key == "run") {
      const std::optional<int> index = RunIndexOf(value);
      if (!index) errors.Add(at, kNotARunIndex);
      run = index.value_or(0);
    } else {
      errors.Add(at, "unknown field (expected scenario, run)");
    }
  }
  errors.ThrowIfAny();
  return run;
}

// Each record's closed loop as a run of its own, so the codec thins and writes its samples
// (trajectory and funnel) as it does a result's.
SynthesisResult IterationLoops(const RunResult& run) {
  SynthesisResult loops;
  for (const auto& record : run.log) {
    RunResult loop;
    loop.start = run.start;
    if (record.trajectory) loop.trajectory = *record.trajectory;
    loops.runs.push_back(std::move(loop));
  }
  return loops;
}

}  // namespace

IterationsRoute::IterationsRoute(const ServerLimits& limits, const std::atomic<bool>& stopping)
    : limits_(limits), stopping_(stopping) {}

void IterationsRoute::Answer(const httplib::Request& req, httplib::Response& res) const {
  const RequestBudget budget(limits_, stopping_);
  const std::optional<Json> body = ReadJsonBody(req, res, "/api/v1/iterations");
  if (!body) return;
  const Json& doc = *body;
  const std::string scenario_at = ScenarioPointer(doc);
  const bool wrapped = !scenario_at.empty();
  int run = 0;
  try {
    if (wrapped) run = DecodeRun(doc);
  } catch (const ScenarioError& e) {
    SendProblem(res, {422, "invalid-options", "", e.what(), e.errors()});
    return;
  }
  const std::optional<Problem> problem = ProblemWithinSizeLimits(doc, limits_, res);
  if (!problem) return;
  const std::size_t starts = problem->scenario().starts.size();
  if (const std::string why = exporter::RunIndexProblem(run, starts); !why.empty()) {
    SendProblem(res, {422, "invalid-options", "", why, {{"/run", why}}});
    return;
  }
  // The one start only, as the whole synthesis runs it (its own random stream), the request's
  // whole budget going to it; encoded as a scenario of that start alone.
  Scenario one = problem->scenario();
  one.starts = {one.starts[static_cast<std::size_t>(run)]};
  const Problem alone = Problem::Make(std::move(one));
  if (RefusedOverWorkLimits(alone, limits_, scenario_at, res)) return;
  SynthesisOptions options;
  options.keep_iteration_trajectories = true;
  options.only_start = static_cast<std::size_t>(run);
  SynthesisResult result = Synthesize(*problem, options, budget.Leaving(EncodingReserve(budget)));
  WarnIfStopped(result, budget, stopping_.load());

  const codec::ResultJsonOptions encoding = AnswerOptions(limits_);
  const RunResult& synthesized = result.runs.front();
  Json encoded = codec::ResultToJson(alone.scenario(), result, encoding);
  Json& the_run = encoded["runs"][0];
  Json loops = codec::ResultToJson(alone.scenario(), IterationLoops(synthesized), encoding);
  Json iterations = std::move(the_run["log"]);
  for (std::size_t k = 0; k < iterations.size(); ++k) {
    Json& loop = loops["runs"][k];
    const bool kept = synthesized.log[k].trajectory.has_value();
    iterations[k]["trajectory"] = kept ? std::move(loop["trajectory"]) : Json(nullptr);
    iterations[k]["funnel"] = kept ? std::move(loop["funnel"]) : Json(nullptr);
  }
  // A rejected start says which field, in the scenario sent.
  const auto& rejected = problem->start_problem(static_cast<std::size_t>(run));
  Json warnings = std::move(encoded["warnings"]);
  for (auto& warning : loops["warnings"]) warnings.push_back(std::move(warning));
  SendJson(res, {{"format", kIterationsFormat},
                 {"run", run},
                 {"status", std::move(the_run["status"])},
                 {"reason", std::move(the_run["reason"])},
                 {"pointer", rejected ? Json(rejected->pointer) : Json(nullptr)},
                 {"circumvents", std::move(the_run["circumvents"])},
                 {"stopped", result.stopped},
                 {"iterations", std::move(iterations)},
                 {"warnings", std::move(warnings)}});
}

}  // namespace funnelras::http
