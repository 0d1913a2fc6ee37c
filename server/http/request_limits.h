#pragma once
// The bounds on one request (ServerLimits), checked and enforced: what a request may ask for,
// and the wall-clock budget its synthesis runs under. A bound hit is a 422 "limit-exceeded"
// whose errors name the field and the flag that sets the bound.

#include <atomic>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "funnelras/error.h"
#include "funnelras/http_server.h"
#include "funnelras/scenario.h"
#include "funnelras/synthesize.h"
#include "httplib_fwd.h"

namespace funnelras::http {

/// @throws std::invalid_argument if a limit is not positive (restarts may be 0).
void CheckLimits(const ServerLimits& limits);

/// The limits as GET /api/v1/health reports them.
nlohmann::json LimitsToJson(const ServerLimits& limits);

/// The obstacles and starts of a scenario document over the limits, counted before decoding
/// so an oversized request costs no decoding work. Empty when within them (or not an object:
/// decoding says what is wrong with it).
std::vector<FieldError> SizeErrors(const nlohmann::json& scenario, const ServerLimits& limits);

/// Synthesizes `scenario` within `limits`, stopping early (the partial result, marked
/// stopped) past the budget or once `stopping` turns true. Nothing, after answering 422, when
/// the work asked for is over the limits (checked on the decoded scenario, so a default the
/// request left out counts as well) or when the engine refuses the scenario. `at` prefixes
/// the problem's pointers ("/scenario" in a snapshot body).
std::optional<SynthesisResult> SynthesizeWithinLimits(const Problem& problem,
                                                      const ServerLimits& limits,
                                                      const std::atomic<bool>& stopping,
                                                      const std::string& at,
                                                      httplib::Response& res);

/// `errors` with `at` before each pointer.
std::vector<FieldError> Prefixed(const std::string& at, std::vector<FieldError> errors);

}  // namespace funnelras::http
