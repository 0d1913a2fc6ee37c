#include "api_handlers.h"

#include <exception>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <utility>

#include "funnelras/arena_bounds.h"
#include "funnelras/codec.h"
#include "funnelras/error.h"
#include "funnelras/scenario.h"
#include "funnelras/synthesize.h"
#include "funnelras/version.h"
#include "json_body.h"
#include "problem_details.h"
#include "request_limits.h"
#include "synthesize_query.h"
#include "synthesis_stream.h"

// After the engine's headers: httplib.h pulls in <resolv.h>, whose `_res` macro would
// rewrite a parameter name inside Eigen's headers.
#include <httplib.h>

namespace funnelras::http {

using Json = nlohmann::json;

ApiHandlers::ApiHandlers(const ServerOptions& options, int threads,
                         const std::atomic<bool>& stopping)
    : options_(options), threads_(threads), stopping_(stopping), examples_(options.examples_dir) {}

void ApiHandlers::Root(httplib::Response& res) const {
  const std::filesystem::path& web = options_.web_dir;
  SendProblem(res, {404,
                    "not-found",
                    "",
                    web.empty() ? std::string("no front-end: no web directory (--web DIR)")
                                : "no front-end: " + (web / "index.html").string() +
                                      " not found (--web DIR)",
                    {}});
}

void ApiHandlers::Health(httplib::Response& res, const Json& load) const {
  SendJson(res, {
                    {"status", "ok"},
                    {"service", "funnelras"},
                    {"version", kVersion},
                    {"formats",
                     {{"scenario", codec::kScenarioFormat}, {"result", codec::kResultFormat}}},
                    {"threads", threads_},
#ifdef FUNNELRAS_HAVE_RENDER
                    {"renderer", true},
#else
                    {"renderer", false},
#endif
                    {"limits", LimitsToJson(options_.limits)},
                    {"load", load},
                });
}

void ApiHandlers::Readme(httplib::Response& res) const {
  const std::filesystem::path& path = options_.readme_path;
  std::ifstream in(path, std::ios::binary);
  if (path.empty() || !in) {
    SendProblem(res, {404, "not-found", "",
                      path.empty() ? std::string("no README is served (--readme FILE)")
                                   : "no README: " + path.string() + " cannot be read (--readme FILE)",
                      {}});
    return;
  }
  std::ostringstream text;
  text << in.rdbuf();
  res.status = 200;
  res.set_header("Cache-Control", "no-cache");
  res.set_content(text.str(), "text/markdown; charset=utf-8");
}

void ApiHandlers::ListExamples(httplib::Response& res) const { SendJson(res, examples_.List()); }

void ApiHandlers::GetExample(const httplib::Request& req, httplib::Response& res) const {
  const std::string name = req.matches[1].str();
  const auto text = examples_.Find(name);
  if (!text) {
    SendProblem(res, {404, "not-found", "", "no example named \"" + name + "\"", {}});
    return;
  }
  try {
    (void)codec::ParseJson(*text);
  } catch (const ScenarioError&) {
    // Not its text: the parser's message quotes the bytes it stopped at.
    SendProblem(res, {500, "internal-error", "",
                      "example \"" + name + "\" cannot be served: its file is not valid JSON",
                      {}});
    return;
  }
  res.status = 200;
  res.set_content(*text, kJson);
}

void ApiHandlers::Synthesize(const httplib::Request& req, httplib::Response& res,
                             std::shared_ptr<CpuSlots::Lease> slot,
                             std::shared_ptr<const Sessions::Ticket> ticket) const {
  // The budget covers the whole answer: parsing, synthesis and encoding.
  RequestBudget budget(options_.limits, stopping_);
  budget.InSession(std::move(ticket));
  const std::optional<Json> body = ReadJsonBody(req, res, "/api/v1/synthesize");
  if (!body) return;
  // After the media type's check: cpp-httplib reads a form-encoded body into the parameters.
  ProblemDetails refused;
  const std::optional<SynthesizeQuery> query = ReadSynthesizeQuery(req, &refused);
  if (!query) {
    SendProblem(res, refused);
    return;
  }
  if (query->budget) budget.Shorten(*query->budget);
  const Json& doc = *body;
  if (auto errors = SizeErrors(doc, options_.limits); !errors.empty()) {
    SendProblem(res, {422, "limit-exceeded", "", errors.front().message, std::move(errors)});
    return;
  }
  std::optional<Problem> problem;
  try {
    problem.emplace(codec::ProblemFromJson(doc));
  } catch (...) {
    SendProblem(res, UndecodableBody(std::current_exception()));
    return;
  }
  if (RefusedOverWorkLimits(*problem, options_.limits, "", res)) return;
  codec::ResultJsonOptions answer = AnswerOptions(options_.limits);
  ApplySampling(*query, problem->scenario(), answer);
  // The starts run side by side on the slots free now besides this one.
  const std::size_t starts = problem->scenario().starts.size();
  std::vector<CpuSlots::Lease> spare = slot && starts > 1 ? slot->Spare(starts - 1)
                                                           : std::vector<CpuSlots::Lease>{};
  if (WantsStream(req)) {
    AnswerAsStream(req, res,
                   std::make_shared<StreamedSynthesis>(StreamedSynthesis{
                       std::move(*problem), budget, options_.limits, stopping_, answer,
                       std::move(slot), std::move(spare)}));
    return;
  }
  SynthesisOptions options;
  options.threads = 1 + spare.size();
  SynthesisResult result = funnelras::Synthesize(
      *problem, options, budget.Leaving(EncodingReserve(budget)));
  spare.clear();
  WarnIfStopped(result, budget, stopping_.load());
  SendJsonText(res, codec::WriteResultJson(problem->scenario(), result, answer));
}

void ApiHandlers::Bounds(const httplib::Request& req, httplib::Response& res) const {
  const std::optional<Json> body = ReadJsonBody(req, res, "/api/v1/bounds");
  if (!body) return;
  if (auto errors = SizeErrors(*body, options_.limits); !errors.empty()) {
    SendProblem(res, {422, "limit-exceeded", "", errors.front().message, std::move(errors)});
    return;
  }
  // The arena's problems refuse the request, not the values the bounds are for: those are
  // decoded as a value far inside any arena's bounds (their type still checked, left as sent
  // when it is not a number).
  Json probe = *body;
  if (probe.is_object() && probe.value("params", Json::object()).is_object()) {
    for (const auto& [group, name] : {std::pair{"funnel", "rho_inf"}, {"adaptation", "mu"}}) {
      Json& params = probe["params"];
      if (params.contains(group) && !params[group].is_object()) continue;
      if (params[group].contains(name) && !params[group][name].is_number()) continue;
      params[group][name] = 1e-9;
    }
  }
  Scenario scenario;
  try {
    scenario = codec::ScenarioFromJson(probe);
  } catch (...) {
    SendProblem(res, UndecodableBody(std::current_exception()));
    return;
  }
  Json bounds = Json::array();
  for (const ArenaBound& bound : ArenaBounds(scenario)) {
    Json entry = {{"pointer", bound.pointer}, {"below", bound.upper}, {"why", bound.why},
                  {"see", bound.see}};
    if (const auto fix = RoundBelow(bound.upper)) entry["fix"] = *fix;
    bounds.push_back(std::move(entry));
  }
  SendJson(res, {{"bounds", std::move(bounds)}});
}

}  // namespace funnelras::http
