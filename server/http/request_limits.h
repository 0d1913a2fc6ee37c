#pragma once
// The bounds on one request (ServerLimits), checked and enforced: what a request may ask for,
// the wall-clock budget its whole answer is due in, and the size of that answer. A bound hit
// is a 422 "limit-exceeded" whose errors name the field and the flag that sets the bound.

#include <atomic>
#include <chrono>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "funnelras/codec.h"
#include "funnelras/error.h"
#include "funnelras/http_server.h"
#include "funnelras/problem.h"
#include "funnelras/scenario.h"
#include "funnelras/stop.h"
#include "funnelras/synthesize.h"
#include "httplib_fwd.h"
#include "sessions.h"

namespace funnelras::http {

/// @throws std::invalid_argument if a limit is not positive (restarts may be 0).
void CheckLimits(const ServerLimits& limits);

/// The limits as GET /api/v1/health reports them.
nlohmann::json LimitsToJson(const ServerLimits& limits);

/// The obstacles and starts of a scenario document over the limits, counted before decoding
/// so an oversized request costs no decoding work. Empty when within them (or not an object:
/// decoding says what is wrong with it).
std::vector<FieldError> SizeErrors(const nlohmann::json& scenario, const ServerLimits& limits);

/// Where the scenario of a body sits: "/scenario" in a wrapped body ({"scenario": …, …}), ""
/// when the body is the scenario itself.
std::string ScenarioPointer(const nlohmann::json& body);

/// Answers 422 "limit-exceeded" and returns true when the scenario of `body` (at
/// ScenarioPointer) has more obstacles or starts than the limits allow.
bool RefusedOverSizeLimits(const nlohmann::json& body, const ServerLimits& limits,
                           httplib::Response& res);

/// The Problem of a body's scenario (the body itself, or its "scenario" at ScenarioPointer), or
/// nothing after answering 422: more obstacles or starts than the limits allow
/// (limit-exceeded), or a scenario that does not decode (invalid-scenario, each field's pointer
/// in the body).
std::optional<Problem> ProblemWithinSizeLimits(const nlohmann::json& body,
                                               const ServerLimits& limits,
                                               httplib::Response& res);

/// A request's "run": the index of a run, a whole number from 0 (at most 2^20), or nothing.
std::optional<int> RunIndexOf(const nlohmann::json& value);
inline constexpr const char* kNotARunIndex = "expected the index of a run, a whole number from 0";

/// The wall-clock budget of one request (--budget-ms), from when its handler began: its whole
/// answer (parsing, synthesis, then encoding or drawing) is due by the deadline. A stop
/// condition made here also fires once the server is stopping, and once the client has gone
/// (when made on an I/O thread of the connection pool).
class RequestBudget {
 public:
  RequestBudget(const ServerLimits& limits, const std::atomic<bool>& stopping);
  /// Brings the deadline forward to `asked` after the handler began, when that is sooner (a
  /// request's own ?budget_ms).
  void Shorten(std::chrono::milliseconds asked);
  /// Whether the request's own budget (Shorten) set the deadline, not --budget-ms.
  bool asked() const { return asked_; }
  /// Ends the work too once a newer request of `ticket`'s session supersedes this one (kept
  /// alive with the budget; nullptr: the request is in no session).
  void InSession(std::shared_ptr<const Sessions::Ticket> ticket) { ticket_ = std::move(ticket); }
  /// Whether a newer request of its session has superseded this one.
  bool superseded() const { return ticket_ && ticket_->superseded().load(); }
  /// Fires `reserve` before the deadline: the time kept for the work that follows.
  StopCondition Leaving(std::chrono::milliseconds reserve) const;
  /// What is left of the budget (negative once past the deadline).
  std::chrono::milliseconds left() const;
  std::chrono::milliseconds total() const { return total_; }

 private:
  StopCondition::Clock::time_point begin_;
  StopCondition::Clock::time_point deadline_;
  std::chrono::milliseconds total_;
  bool asked_ = false;
  const std::atomic<bool>& stopping_;
  const std::atomic<bool>* client_gone_;  // see ConnectionPool::ClientGone
  std::shared_ptr<const Sessions::Ticket> ticket_;
};

/// What synthesis leaves of a request's budget for encoding its answer: a tenth, at most
/// 200 ms (an answer within --max-response-numbers encodes in a few tens of ms).
std::chrono::milliseconds EncodingReserve(const RequestBudget& budget);

/// How answers are encoded here: the codec's defaults, with the response cap
/// (--max-response-numbers).
codec::ResultJsonOptions AnswerOptions(const ServerLimits& limits);

/// Answers 422 and returns true when the work `problem` asks for (horizon, iterations,
/// restarts, on the decoded scenario, so a default the request left out counts as well) is
/// over `limits`. `at` prefixes the problem's pointers ("/scenario" in a snapshot body).
bool RefusedOverWorkLimits(const Problem& problem, const ServerLimits& limits,
                           const std::string& at, httplib::Response& res);

/// Synthesizes `scenario` within `limits`, stopping early (the partial result, marked
/// stopped) once `stop` fires (a RequestBudget's). Nothing, after answering 422, when the
/// work asked for is over the limits (checked on the decoded scenario, so a default the
/// request left out counts as well) or when the engine refuses the scenario. `at` prefixes
/// the problem's pointers ("/scenario" in a snapshot body).
std::optional<SynthesisResult> SynthesizeWithinLimits(const Problem& problem,
                                                      const ServerLimits& limits,
                                                      const StopCondition& stop,
                                                      const std::string& at,
                                                      httplib::Response& res);

/// Adds to a result cut short the warning that says why: the server is stopping (`stopping`),
/// a newer request of its session superseded it, or the budget (the request's budget_ms, or
/// --budget-ms) ran out.
void WarnIfStopped(SynthesisResult& result, const RequestBudget& budget, bool stopping);

/// `errors` with `at` before each pointer.
std::vector<FieldError> Prefixed(const std::string& at, std::vector<FieldError> errors);

}  // namespace funnelras::http
