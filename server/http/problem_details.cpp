#include "problem_details.h"

#include <nlohmann/json.hpp>
#include <utility>

#include "funnelras/codec.h"

// After the engine's headers: httplib.h pulls in <resolv.h>, whose `_res` macro would
// rewrite a parameter name inside Eigen's headers.
#include <httplib.h>

namespace funnelras::http {
namespace {

using Json = nlohmann::json;

constexpr const char* kProblemTypePrefix = "urn:funnelras:problem:";

}  // namespace

const char* StatusTitle(int status) {
  switch (status) {
    case 400:
      return "Bad Request";
    case 404:
      return "Not Found";
    case 405:
      return "Method Not Allowed";
    case 408:
      return "Request Timeout";
    case 411:
      return "Length Required";
    case 413:
      return "Content Too Large";
    case 414:
      return "URI Too Long";
    case 415:
      return "Unsupported Media Type";
    case 416:
      return "Range Not Satisfiable";
    case 422:
      return "Unprocessable Content";
    case 431:
      return "Request Header Fields Too Large";
    case 500:
      return "Internal Server Error";
    case 501:
      return "Not Implemented";
    case 503:
      return "Service Unavailable";
    default:
      return status >= 500 ? "Server Error" : "Client Error";
  }
}

Json ProblemBody(const ProblemDetails& problem) {
  return {
      {"type", kProblemTypePrefix + problem.type},
      {"title", problem.title.empty() ? StatusTitle(problem.status) : problem.title},
      {"status", problem.status},
      {"detail", problem.detail},
      {"errors", codec::ErrorsToJson(problem.errors)},
  };
}

void SendProblem(httplib::Response& res, const ProblemDetails& problem) {
  res.status = problem.status;
  res.set_content(ProblemBody(problem).dump(-1, ' ', false, Json::error_handler_t::replace),
                  kProblemJson);
}

ProblemDetails InternalError(std::exception_ptr error) {
  try {
    if (error) std::rethrow_exception(std::move(error));
  } catch (const std::exception& e) {
    return {500, "internal-error", "", std::string("internal error: ") + e.what(), {}};
  } catch (...) {
  }
  return {500, "internal-error", "", "internal error", {}};
}

void SendInternalError(httplib::Response& res, std::exception_ptr error) {
  SendProblem(res, InternalError(std::move(error)));
}

}  // namespace funnelras::http
