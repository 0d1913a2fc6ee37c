#include "error_answers.h"

#include <algorithm>
#include <iterator>
#include <string>
#include <vector>

#include "httplib_workarounds.h"
#include "json_body.h"
#include "printable.h"
#include "request_guard.h"
#include "problem_details.h"
#include "route_table.h"

#include <httplib.h>

namespace funnelras::http {
namespace {

bool IsHttpMethod(const std::string& method) {
  static const char* const kMethods[] = {"GET",     "HEAD",    "POST",  "PUT",  "DELETE",
                                         "CONNECT", "OPTIONS", "TRACE", "PATCH"};
  return std::any_of(std::begin(kMethods), std::end(kMethods),
                     [&](const char* known) { return method == known; });
}

bool Contains(const std::vector<std::string>& methods, const std::string& method) {
  return std::find(methods.begin(), methods.end(), method) != methods.end();
}

}  // namespace

bool RestateAsProblem(const httplib::Request& req, httplib::Response& res,
                      const RouteTable& routes, std::size_t max_body_bytes) {
  if (res.get_header_value("Content-Type") == kProblemJson) return false;
  const std::string where = req.method + " " + req.path;
  // cpp-httplib reports a method with no handler for the path as 404 (or 400 for methods
  // it has no table for); a path we do route is a 405 with the methods it takes.
  if ((res.status == 404 || res.status == 400) && !req.path.empty() && IsHttpMethod(req.method)) {
    const auto allowed = routes.AllowedMethods(req.path);
    if (!allowed.empty() && !Contains(allowed, req.method)) {
      std::string allow;
      for (const auto& method : allowed) allow += (allow.empty() ? "" : ", ") + method;
      SendProblem(
          res,
          {405, "method-not-allowed", "", Printable(where) + ": allowed methods are " + allow, {}});
      res.set_header("Allow", allow);
      return true;
    }
  }
  switch (res.status) {
    case 404:
      SendProblem(res, {404, "not-found", "", "no route for " + Printable(where), {}});
      break;
    case 413: {
      SendProblem(res, BodyTooLarge(max_body_bytes));
      // The rest of the body was never read; the connection cannot carry another request.
      EndConnectionAfter(res);
      break;
    }
    case 400: {
      // cpp-httplib parses a multipart body itself and answers 400 when it is broken; to a
      // route that takes JSON that is the wrong media type whatever the parts hold.
      const std::string type = req.get_header_value("Content-Type");
      if (req.method == "POST" && req.has_header("Content-Type") && !IsJsonMediaType(type) &&
          Contains(routes.AllowedMethods(req.path), "POST")) {
        SendProblem(res, {415, "unsupported-media-type", "",
                          "POST " + Printable(req.path) + " takes application/json, got \"" +
                              Printable(type) + "\"",
                          {}});
        break;
      }
      SendProblem(res, {400, "bad-request", "", "malformed HTTP request", {}});
      // Where this request ends is unknown, so where the next one would begin is too.
      EndConnectionAfter(res);
      break;
    }
    default:
      SendProblem(res, {res.status,
                        res.status >= 500 ? "internal-error" : "http-error",
                        "",
                        StatusTitle(res.status),
                        {}});
      break;
  }
  return true;
}

}  // namespace funnelras::http
