#include "request_guard.h"

#include <arpa/inet.h>

#include <algorithm>
#include <cctype>
#include <string>
#include <utility>

#include "printable.h"

#include <httplib.h>

namespace funnelras::http {
namespace {

std::string Lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

// "name:port", "[v6]:port" or "name" → the name (brackets dropped), lower case, no final dot.
std::string HostName(const std::string& header) {
  std::string name;
  if (!header.empty() && header.front() == '[') {
    const auto close = header.find(']');
    name = header.substr(1, close == std::string::npos ? std::string::npos : close - 1);
  } else {
    name = header.substr(0, header.find(':'));
  }
  if (!name.empty() && name.back() == '.') name.pop_back();
  return Lower(name);
}

bool IsIpLiteral(const std::string& name) {
  unsigned char address[16];
  return inet_pton(AF_INET, name.c_str(), address) == 1 ||
         inet_pton(AF_INET6, name.c_str(), address) == 1;
}

bool EndsWith(const std::string& text, const std::string& suffix) {
  return text.size() >= suffix.size() &&
         text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

ProblemDetails BodyTooLarge(std::size_t max_body_bytes) {
  const std::string message = "the request body exceeds the limit of " +
                              std::to_string(max_body_bytes) + " bytes (--max-body)";
  return {413, "body-too-large", "", message, {{"", message}}};
}

RequestGuard::RequestGuard(std::vector<std::string> hosts, std::size_t max_body_bytes)
    : max_body_bytes_(max_body_bytes) {
  hosts_.push_back("localhost");
  for (auto& host : hosts) hosts_.push_back(HostName(host));
}

bool RequestGuard::AllowsHost(const std::string& host_header) const {
  const std::string name = HostName(host_header);
  if (name.empty()) return false;
  if (IsIpLiteral(name) || EndsWith(name, ".localhost")) return true;
  return std::find(hosts_.begin(), hosts_.end(), name) != hosts_.end();
}

std::optional<ProblemDetails> RequestGuard::Refused(const httplib::Request& req) const {
  // The server adds REMOTE_ADDR and REMOTE_PORT to the client's fields.
  if (req.headers.size() > kMaxHeaderFields + 2) {
    return ProblemDetails{431, "too-many-headers", "",
                          std::to_string(req.headers.size()) + " header fields: at most " +
                              std::to_string(kMaxHeaderFields) + " per request",
                          {}};
  }
  if (req.get_header_value_count("Host") > 1) {
    return ProblemDetails{400, "bad-request", "", "a request names one Host, got " +
                                                      std::to_string(req.get_header_value_count("Host")),
                          {}};
  }
  if (!req.has_header("Host")) {
    if (req.version == "HTTP/1.1") {
      return ProblemDetails{400, "bad-request", "", "an HTTP/1.1 request must carry a Host header",
                            {}};
    }
  } else if (const std::string host = req.get_header_value("Host"); !AllowsHost(host)) {
    std::string names;
    for (const auto& name : hosts_) names += (names.empty() ? "" : ", ") + name;
    return ProblemDetails{421, "misdirected-request", "Misdirected Request",
                          "this server does not answer to the host \"" + Printable(host) +
                              "\" (it answers to " + names +
                              ", *.localhost and IP addresses; --allow-host NAME adds one)",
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
  if (lengths.first != lengths.second &&
      std::stoull(lengths.first->second) > max_body_bytes_) {
    return BodyTooLarge(max_body_bytes_);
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
