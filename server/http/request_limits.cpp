#include "request_limits.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <exception>
#include <stdexcept>
#include <utility>

#include "funnelras/stop.h"
#include "json_body.h"
#include "problem_details.h"

// After the engine's headers: httplib.h pulls in <resolv.h>, whose `_res` macro would
// rewrite a parameter name inside Eigen's headers.
#include <httplib.h>

#include "connection_pool.h"

namespace funnelras::http {
namespace {

std::string FormatNumber(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", value);
  return buffer;
}

// The horizon, iterations and restarts over the limits.
std::vector<FieldError> WorkErrors(const AlgorithmParams& algorithm, const ServerLimits& limits) {
  std::vector<FieldError> errors;
  if (algorithm.horizon > limits.max_horizon) {
    errors.push_back({"/params/algorithm/horizon",
                      "horizon " + FormatNumber(algorithm.horizon) + " s: at most " +
                          FormatNumber(limits.max_horizon) + " s per request (--max-horizon)"});
  }
  if (algorithm.max_iterations > limits.max_iterations) {
    errors.push_back({"/params/algorithm/max_iterations",
                      std::to_string(algorithm.max_iterations) + " iterations: at most " +
                          std::to_string(limits.max_iterations) +
                          " iterations per request (--max-iterations)"});
  }
  if (algorithm.restarts > limits.max_restarts) {
    errors.push_back({"/params/algorithm/restarts", std::to_string(algorithm.restarts) +
                                                        " restarts: at most " +
                                                        std::to_string(limits.max_restarts) +
                                                        " restarts per request (--max-restarts)"});
  }
  return errors;
}

}  // namespace

void CheckLimits(const ServerLimits& limits) {
  if (limits.max_body_bytes == 0 || limits.max_obstacles == 0 || limits.max_starts == 0 ||
      !(limits.max_horizon > 0.0) || limits.max_iterations <= 0 || limits.max_restarts < 0 ||
      limits.budget.count() <= 0 || limits.max_response_numbers == 0) {
    throw std::invalid_argument("HttpServer: every limit must be positive (restarts may be 0)");
  }
}

nlohmann::json LimitsToJson(const ServerLimits& limits) {
  return {
      {"max_body_bytes", limits.max_body_bytes}, {"max_obstacles", limits.max_obstacles},
      {"max_starts", limits.max_starts},         {"max_horizon", limits.max_horizon},
      {"max_iterations", limits.max_iterations}, {"max_restarts", limits.max_restarts},
      {"budget_ms", limits.budget.count()},
      {"max_response_numbers", limits.max_response_numbers},
  };
}

std::vector<FieldError> SizeErrors(const nlohmann::json& scenario, const ServerLimits& limits) {
  std::vector<FieldError> errors;
  if (!scenario.is_object()) return errors;
  const auto check = [&](const char* key, std::size_t limit, const char* flag) {
    const auto it = scenario.find(key);
    const std::size_t count = it != scenario.end() && it->is_array() ? it->size() : 0;
    if (count <= limit) return;
    errors.push_back({std::string("/") + key, std::to_string(count) + " " + key + ": at most " +
                                                  std::to_string(limit) + " " + key +
                                                  " per request (" + flag + ")"});
  };
  check("obstacles", limits.max_obstacles, "--max-obstacles");
  check("starts", limits.max_starts, "--max-starts");
  return errors;
}

RequestBudget::RequestBudget(const ServerLimits& limits, const std::atomic<bool>& stopping)
    : begin_(StopCondition::Clock::now()),
      deadline_(begin_ + limits.budget),
      total_(limits.budget),
      stopping_(stopping),
      client_gone_(ConnectionPool::ClientGone()) {}

void RequestBudget::Shorten(std::chrono::milliseconds asked) {
  if (asked >= total_) return;
  deadline_ = begin_ + asked;
  total_ = asked;
  asked_ = true;
}

StopCondition RequestBudget::Leaving(std::chrono::milliseconds reserve) const {
  // The cancel flag is the server's own: Stop() ends a running synthesis early instead of
  // waiting out its budget, and the request still gets its partial answer. A client that
  // has gone (a page that aborted a stale request) gets nothing: its work stops.
  return StopCondition(deadline_ - reserve, &stopping_, client_gone_)
      .OrWhen(ticket_ ? &ticket_->superseded() : nullptr);
}

std::chrono::milliseconds RequestBudget::left() const {
  return std::chrono::duration_cast<std::chrono::milliseconds>(deadline_ -
                                                               StopCondition::Clock::now());
}

std::chrono::milliseconds EncodingReserve(const RequestBudget& budget) {
  return std::min(budget.total() / 10, std::chrono::milliseconds(200));
}

codec::ResultJsonOptions AnswerOptions(const ServerLimits& limits) {
  codec::ResultJsonOptions options;
  options.max_numbers = limits.max_response_numbers;
  options.max_numbers_source = "--max-response-numbers";
  return options;
}

std::optional<SynthesisResult> SynthesizeWithinLimits(const Problem& problem,
                                                      const ServerLimits& limits,
                                                      const StopCondition& stop,
                                                      const std::string& at,
                                                      httplib::Response& res) {
  if (RefusedOverWorkLimits(problem, limits, at, res)) return std::nullopt;
  // The request's budget is shared among its starts, so a hopeless one cannot leave the
  // others unattempted.
  SynthesisOptions options;
  options.share_time = true;
  return funnelras::Synthesize(problem, options, stop);
}

bool RefusedOverWorkLimits(const Problem& problem, const ServerLimits& limits,
                           const std::string& at, httplib::Response& res) {
  auto errors = WorkErrors(problem.scenario().params.algorithm, limits);
  if (errors.empty()) return false;
  SendProblem(res, {422, "limit-exceeded", "", errors.front().message,
                    Prefixed(at, std::move(errors))});
  return true;
}

void WarnIfStopped(SynthesisResult& result, const RequestBudget& budget, bool stopping) {
  if (!result.stopped) return;
  const std::string ms = std::to_string(budget.total().count());
  result.warnings.push_back(
      stopping ? std::string("stopped early: the server is shutting down; runs marked stopped "
                             "are partial")
      : budget.superseded()
          ? std::string("stopped early: a newer request of this session (") + kSessionHeader +
                ") superseded it; runs marked stopped are partial"
      : budget.asked()
          ? "stopped after the wall-clock budget of " + ms +
                " ms this request asked for (budget_ms); runs marked stopped are partial"
          : "stopped after the wall-clock budget of " + ms +
                " ms per request (--budget-ms); runs marked stopped are partial");
}

std::vector<FieldError> Prefixed(const std::string& at, std::vector<FieldError> errors) {
  for (auto& error : errors) error.pointer = at + error.pointer;
  return errors;
}

std::string ScenarioPointer(const nlohmann::json& body) {
  return body.is_object() && body.contains("scenario") ? "/scenario" : "";
}

std::optional<Problem> ProblemWithinSizeLimits(const nlohmann::json& body,
                                               const ServerLimits& limits,
                                               httplib::Response& res) {
  if (RefusedOverSizeLimits(body, limits, res)) return std::nullopt;
  const std::string at = ScenarioPointer(body);
  try {
    return codec::ProblemFromJson(at.empty() ? body : body["scenario"]);
  } catch (const ScenarioError& e) {
    SendProblem(res, {422, "invalid-scenario", "", e.what(), Prefixed(at, e.errors())});
  } catch (...) {
    SendProblem(res, UndecodableBody(std::current_exception()));
  }
  return std::nullopt;
}

std::optional<int> RunIndexOf(const nlohmann::json& value) {
  if (!value.is_number_integer() || value.get<long long>() < 0 ||
      value.get<long long>() > 1 << 20) {
    return std::nullopt;
  }
  return value.get<int>();
}

bool RefusedOverSizeLimits(const nlohmann::json& body, const ServerLimits& limits,
                           httplib::Response& res) {
  const std::string at = ScenarioPointer(body);
  auto errors = SizeErrors(at.empty() ? body : body["scenario"], limits);
  if (errors.empty()) return false;
  SendProblem(res, {422, "limit-exceeded", "", errors.front().message,
                    Prefixed(at, std::move(errors))});
  return true;
}

}  // namespace funnelras::http
