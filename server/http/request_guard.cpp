#include "request_guard.h"

#include <algorithm>
#include <cctype>
#include <string>

#include "printable.h"

#include <httplib.h>

namespace funnelras::http {

std::optional<ProblemDetails> RefusedRequest(const httplib::Request& req) {
  // The server adds REMOTE_ADDR and REMOTE_PORT to the client's fields.
  if (req.headers.size() > kMaxHeaderFields + 2) {
    return ProblemDetails{431, "too-many-headers", "",
                          std::to_string(req.headers.size()) + " header fields: at most " +
                              std::to_string(kMaxHeaderFields) + " per request",
                          {}};
  }
  if (req.has_header("Transfer-Encoding")) {
    return ProblemDetails{411, "length-required", "",
                          "a request body must come with a Content-Length (Transfer-Encoding \"" +
                              Printable(req.get_header_value("Transfer-Encoding")) +
                              "\" is not accepted)",
                          {}};
  }
  const auto lengths = req.headers.equal_range("Content-Length");
  for (auto it = lengths.first; it != lengths.second; ++it) {
    const std::string& value = it->second;
    const bool digits = !value.empty() && value.size() <= 18 &&
                        std::all_of(value.begin(), value.end(),
                                    [](unsigned char c) { return std::isdigit(c) != 0; });
    if (!digits || value != lengths.first->second) {
      return ProblemDetails{400, "bad-request", "",
                            "invalid Content-Length \"" + Printable(value) +
                                "\": one length, in decimal digits",
                            {}};
    }
  }
  if (req.path.find('\0') != std::string::npos) {
    // Like every other path that names nothing: a 404, whatever the bytes around it.
    return ProblemDetails{404, "not-found", "",
                          "no route for " + Printable(req.method) + " " + Printable(req.path) +
                              ": a path holding a NUL byte (%00) names nothing",
                          {}};
  }
  return std::nullopt;
}

}  // namespace funnelras::http
