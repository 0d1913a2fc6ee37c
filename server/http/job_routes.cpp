#include "job_routes.h"

#include <exception>

#include "funnelras/codec.h"
#include "funnelras/error.h"
#include "json_body.h"
#include "problem_details.h"
#include "request_limits.h"

// After the engine's headers: httplib.h pulls in <resolv.h>, whose `_res` macro would
// rewrite a parameter name inside Eigen's headers.
#include <httplib.h>

namespace funnelras::http {
namespace {

using Json = nlohmann::json;

// The id in the path, /api/v1/jobs/{id}/…
std::string JobId(const httplib::Request& req) { return req.matches[1].str(); }

void SendUnknownJob(httplib::Response& res, const std::string& id) {
  SendProblem(res, {404, "not-found", "",
                    "no job \"" + id + "\" (finished jobs are kept only for a while)", {}});
}

}  // namespace

std::optional<Json> ReadJobBody(const httplib::Request& req, httplib::Response& res,
                                const char* route, const ServerLimits& limits) {
  std::optional<Json> body = ReadJsonBody(req, res, route);
  if (!body) return std::nullopt;
  if (!body->is_object() || !body->contains("scenario")) {
    SendProblem(res, {422, "invalid-options", "", "the body needs a scenario",
                      {{"/scenario", "required: the scenario (funnel-ras/1)"}}});
    return std::nullopt;
  }
  if (RefusedOverSizeLimits(*body, limits, res)) return std::nullopt;
  return body;
}

std::shared_ptr<const Problem> JobProblem(const Json& body, const ServerLimits& limits,
                                          httplib::Response& res) {
  std::shared_ptr<const Problem> problem;
  try {
    problem = std::make_shared<const Problem>(codec::ProblemFromJson(body.at("scenario")));
  } catch (const ScenarioError& e) {
    SendProblem(res, {422, "invalid-scenario", "", e.what(), Prefixed("/scenario", e.errors())});
    return nullptr;
  } catch (...) {
    SendProblem(res, UndecodableBody(std::current_exception()));
    return nullptr;
  }
  if (RefusedOverWorkLimits(*problem, limits, "/scenario", res)) return nullptr;
  return problem;
}

std::optional<int> WholeIn(const Json& value, int lowest, int highest) {
  if (!value.is_number_integer()) return std::nullopt;
  const long long v = value.get<long long>();
  if (v < lowest || v > highest) return std::nullopt;
  return static_cast<int>(v);
}

void SendSubmitted(const JobStore& jobs, const std::optional<std::string>& id,
                   httplib::Response& res) {
  if (!id) {
    res.set_header("Retry-After", "10");
    SendProblem(res, {503, "busy", "", "the job queue is full: try again when a job has finished",
                      {}});
    return;
  }
  res.set_header("Location", "/api/v1/jobs/" + *id);
  res.status = 202;
  res.set_content(jobs.Status(*id)->dump(), kJson);
}

void AnswerJobStatus(const JobStore& jobs, const httplib::Request& req, httplib::Response& res) {
  const std::string id = JobId(req);
  const auto status = jobs.Status(id);
  if (!status) return SendUnknownJob(res, id);
  SendJson(res, *status);
}

void AnswerJobResult(const JobStore& jobs, const httplib::Request& req, httplib::Response& res) {
  const std::string id = JobId(req);
  std::string text;
  switch (jobs.Result(id, &text)) {
    case JobStore::Fetch::kUnknown:
      return SendUnknownJob(res, id);
    case JobStore::Fetch::kNotFinished:
      return SendProblem(res, {409, "not-finished", "",
                               "job \"" + id + "\" has not finished: poll /api/v1/jobs/" + id, {}});
    case JobStore::Fetch::kFailed:
      return SendProblem(res, {409, "job-failed", "",
                               "job \"" + id + "\" failed: " + jobs.Status(id)->value("error", ""),
                               {}});
    case JobStore::Fetch::kReady:
      return SendJsonText(res, text);
  }
}

void AnswerJobCancel(JobStore& jobs, const httplib::Request& req, httplib::Response& res) {
  const std::string id = JobId(req);
  if (!jobs.Cancel(id)) return SendUnknownJob(res, id);
  res.status = 202;
  res.set_content(jobs.Status(id)->dump(), kJson);
}

}  // namespace funnelras::http
