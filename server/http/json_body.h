#pragma once
// JSON in and out of a request: the media type a POST must carry, its body parsed, what the
// codec throws as the problem that says so, and a JSON answer.

#include <exception>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "httplib_fwd.h"
#include "problem_details.h"

namespace funnelras::http {

inline constexpr const char* kJson = "application/json";

/// "application/json; charset=utf-8" is JSON; "text/plain" and a missing header are not.
bool IsJsonMediaType(const std::string& content_type);

/// The JSON body of a POST to `route`, or nothing after answering 415 (not JSON by its
/// Content-Type) or 400 (not JSON text, the problem naming the byte).
std::optional<nlohmann::json> ReadJsonBody(const httplib::Request& req, httplib::Response& res,
                                           const char* route);

/// The 422 "invalid-scenario" for what decoding a body threw: the codec's field errors, or
/// for a check it forwards unnamed (std::invalid_argument, a JSON type error) one error at
/// pointer "". Anything else is rethrown.
ProblemDetails UndecodableBody(std::exception_ptr error);

/// Answers 200 with `body`.
void SendJson(httplib::Response& res, const nlohmann::json& body);
/// Answers 200 with `text`, JSON already written (WriteResultJson).
void SendJsonText(httplib::Response& res, const std::string& text);

}  // namespace funnelras::http
