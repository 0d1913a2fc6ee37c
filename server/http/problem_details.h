#pragma once
// Errors as application/problem+json (RFC 9457): a status, a title, a detail and the list of
// {pointer, message} that names each bad field (the codec's ErrorsToJson).

#include <exception>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "funnelras/error.h"
#include "httplib_fwd.h"

namespace funnelras::http {

inline constexpr const char* kProblemJson = "application/problem+json";

/// One problem. `type` is the slug after "urn:funnelras:problem:" ("limit-exceeded"); an
/// empty `title` is the status's reason phrase.
struct ProblemDetails {
  int status = 500;
  std::string type;
  std::string title;
  std::string detail;
  std::vector<FieldError> errors;
};

/// The reason phrase of an HTTP status ("Unprocessable Content"), or "Client Error" /
/// "Server Error" for one without a phrase of its own here.
const char* StatusTitle(int status);

/// The body of `problem` as application/problem+json holds it.
nlohmann::json ProblemBody(const ProblemDetails& problem);

/// Answers `problem`: its status, and the body as application/problem+json.
void SendProblem(httplib::Response& res, const ProblemDetails& problem);

/// The 500 for an exception that escaped a handler (`error` may be null), with its what()
/// when it is a std::exception.
ProblemDetails InternalError(std::exception_ptr error);

/// Answers InternalError(error).
void SendInternalError(httplib::Response& res, std::exception_ptr error);

}  // namespace funnelras::http
