#include "export_route.h"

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

// What a wrapped body asks for beside the scenario.
struct Wanted {
  std::optional<int> run;
  std::string prefix = exporter::ExportOptions{}.prefix;
};

// The fields of {scenario, result, run, prefix, lang} other than scenario and result.
// @throws ScenarioError naming each bad one.
Wanted DecodeWanted(const Json& body) {
  FieldErrors errors;
  Wanted wanted;
  for (const auto& [key, value] : body.items()) {
    const std::string at = JsonPointerAppend("", key);
    if (key == "scenario" || key == "result") continue;
    if (key == "run") {
      wanted.run = RunIndexOf(value);
      if (!wanted.run) errors.Add(at, kNotARunIndex);
    } else if (key == "prefix") {
      const std::string why =
          value.is_string() ? exporter::PrefixProblem(value.get<std::string>()) : "expected a string";
      if (why.empty()) {
        wanted.prefix = value.get<std::string>();
      } else {
        errors.Add(at, why);
      }
    } else if (key == "lang") {
      if (value != "c") errors.Add(at, "expected \"c\", the one language exported");
    } else {
      errors.Add(at, "unknown field (expected scenario, result, run, prefix, lang)");
    }
  }
  errors.ThrowIfAny();
  return wanted;
}

}  // namespace

ExportRoute::ExportRoute(const ServerLimits& limits, const std::atomic<bool>& stopping)
    : limits_(limits), stopping_(stopping) {}

void ExportRoute::Answer(const httplib::Request& req, httplib::Response& res) const {
  const RequestBudget budget(limits_, stopping_);
  const std::optional<Json> body = ReadJsonBody(req, res, "/api/v1/export");
  if (!body) return;
  const Json& doc = *body;
  const std::string scenario_at = ScenarioPointer(doc);
  const bool wrapped = !scenario_at.empty();
  Wanted wanted;
  try {
    if (wrapped) wanted = DecodeWanted(doc);
  } catch (const ScenarioError& e) {
    SendProblem(res, {422, "invalid-options", "", e.what(), e.errors()});
    return;
  }
  const std::optional<Problem> problem = ProblemWithinSizeLimits(doc, limits_, res);
  if (!problem) return;
  // "no run succeeded" concerns the whole body unless a run was named.
  const std::string run_at = wanted.run ? "/run" : "";
  exporter::ExportRun run;
  try {
    if (wrapped && doc.contains("result")) {
      run = exporter::ChooseRun(doc["result"], *problem, wanted.run, "/result", run_at);
    } else {
      const std::string bad_index =
          exporter::RunIndexProblem(wanted.run, problem->scenario().starts.size());
      if (!bad_index.empty()) throw ScenarioError({{"/run", bad_index}});
      std::optional<SynthesisResult> result = SynthesizeWithinLimits(
          *problem, limits_, budget.Leaving(EncodingReserve(budget)), scenario_at, res);
      if (!result) return;
      run = exporter::ChooseRun(*result, wanted.run, run_at);
    }
  } catch (const ScenarioError& e) {
    const bool about_result = e.errors().front().pointer.rfind("/result", 0) == 0;
    SendProblem(res, {422, about_result ? "invalid-scenario" : "not-exportable", "",
                      e.errors().front().message, e.errors()});
    return;
  }
  exporter::ExportOptions options;
  options.prefix = wanted.prefix;
  options.source = "POST /api/v1/export";
  res.status = 200;
  res.set_header("Content-Disposition",
                 "attachment; filename=\"" + exporter::HeaderFileName(*problem) + "\"");
  res.set_content(exporter::ExportC(*problem, run, options), "text/x-c; charset=utf-8");
}

}  // namespace funnelras::http
