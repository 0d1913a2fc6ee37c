#pragma once
// What every job route shares: a posted job's body checked and its scenario decoded, the
// answer to a submission (202 with the job, or 503 when the queue is full), and the routes of
// a job once posted: GET /api/v1/jobs/{id}, GET /api/v1/jobs/{id}/result and
// POST /api/v1/jobs/{id}/cancel.

#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "funnelras/http_server.h"
#include "funnelras/problem.h"
#include "httplib_fwd.h"
#include "jobs.h"

namespace funnelras::http {

/// The body of a POST to `route` that holds "scenario", within the request limits; or nothing
/// after answering the problem (400, 413, 415, 422 naming /scenario).
std::optional<nlohmann::json> ReadJobBody(const httplib::Request& req, httplib::Response& res,
                                          const char* route, const ServerLimits& limits);

/// The body's scenario as a problem within the work limits; or nothing after answering the 422
/// whose errors are under /scenario.
std::shared_ptr<const Problem> JobProblem(const nlohmann::json& body, const ServerLimits& limits,
                                          httplib::Response& res);

/// `value` when it is a whole number in [lowest, highest].
std::optional<int> WholeIn(const nlohmann::json& value, int lowest, int highest);

/// Answers a submission: 202 with the job and its URL in Location, or 503 with Retry-After when
/// `id` is empty (the queue was full).
void SendSubmitted(const JobStore& jobs, const std::optional<std::string>& id,
                   httplib::Response& res);

void AnswerJobStatus(const JobStore& jobs, const httplib::Request& req, httplib::Response& res);
void AnswerJobResult(const JobStore& jobs, const httplib::Request& req, httplib::Response& res);
void AnswerJobCancel(JobStore& jobs, const httplib::Request& req, httplib::Response& res);

}  // namespace funnelras::http
