#pragma once
// What cpp-httplib 0.11.4 would take on trust, checked before it reads a body.

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "httplib_fwd.h"
#include "problem_details.h"

namespace funnelras::http {

/// More header fields than any client of ours sends (a browser sends about 15).
inline constexpr std::size_t kMaxHeaderFields = 100;

/// The answer to a body over --max-body.
ProblemDetails BodyTooLarge(std::size_t max_body_bytes);

class RequestGuard {
 public:
  /// `hosts`: the names a request's Host may carry besides the loopback names and IP
  /// literals (the --host value and each --allow-host).
  RequestGuard(std::vector<std::string> hosts, std::size_t max_body_bytes);

  /// The problem a request's head earns before routing, or nothing when it may go on.
  /// cpp-httplib reads a chunked body of any size (--max-body bounds only a Content-Length),
  /// reads "-1" or "abc" as a length, takes the first of two different lengths, reads a body
  /// over the limit to its end before answering 413, keeps a decoded NUL in the path (the file
  /// open stops there: "/index.html%00.png" served index.html as image/png), keeps any number
  /// of header fields and answers any Host; each of these is refused here (431, 411, 400, 413,
  /// 404, 421).
  std::optional<ProblemDetails> Refused(const httplib::Request& req) const;

  /// Whether a Host header's name (without its port) is one this server answers to. A page
  /// on another name that resolves here (DNS rebinding) must not reach the API; an IP literal
  /// cannot be rebound, and *.localhost is resolved by the browser itself (RFC 6761).
  bool AllowsHost(const std::string& host_header) const;

 private:
  std::vector<std::string> hosts_;
  std::size_t max_body_bytes_;
};

}  // namespace funnelras::http
