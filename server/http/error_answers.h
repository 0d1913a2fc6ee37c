#pragma once
// What cpp-httplib answers by itself (no route, a body too large, a malformed request), put
// in the shape every handler answers in: application/problem+json.

#include <cstddef>

#include "httplib_fwd.h"

namespace funnelras::http {

class RouteTable;

/// Rewrites the error cpp-httplib put in `res` as a problem: a method the path is not routed
/// for is a 405 with Allow, a broken multipart body to a JSON route a 415, 404 and 413 name the
/// path and the --max-body limit (`max_body_bytes`). Returns false, leaving `res` as it is,
/// when a handler already answered with a problem.
bool RestateAsProblem(const httplib::Request& req, httplib::Response& res,
                      const RouteTable& routes, std::size_t max_body_bytes);

}  // namespace funnelras::http
