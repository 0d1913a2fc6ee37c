#pragma once
// What cpp-httplib 0.11.4 would take on trust, checked before it reads a body.

#include <cstddef>
#include <optional>

#include "httplib_fwd.h"
#include "problem_details.h"

namespace funnelras::http {

/// More header fields than any client of ours sends (a browser sends about 15).
inline constexpr std::size_t kMaxHeaderFields = 100;

/// The problem a request's head earns before routing, or nothing when it may go on.
/// cpp-httplib reads a chunked body of any size (--max-body bounds only a Content-Length),
/// reads "-1" or "abc" as a length, takes the first of two different lengths, keeps a decoded
/// NUL in the path (the file open stops there: "/index.html%00.png" served index.html as
/// image/png) and keeps any number of header fields; each of these is refused here (431, 411,
/// 400, 404).
std::optional<ProblemDetails> RefusedRequest(const httplib::Request& req);

}  // namespace funnelras::http
