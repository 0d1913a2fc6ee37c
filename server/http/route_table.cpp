#include "route_table.h"

#include <exception>
#include <stdexcept>
#include <utility>

#include "problem_details.h"

#include <httplib.h>

#include "connection_pool.h"

namespace funnelras::http {
namespace {

// "/api/v1/examples/{name}" -> "/api/v1/examples/([^/]+)", so the route table and the
// OpenAPI document share one spelling of each path.
std::string PatternOf(const std::string& openapi_path) {
  static const std::regex kParameter(R"(\{[A-Za-z_][A-Za-z0-9_]*\})");
  return std::regex_replace(openapi_path, kParameter, "([^/]+)");
}

}  // namespace

RouteInfo RouteTable::Add(httplib::Server& server, const std::string& method,
                          const std::string& path, Handler handler) {
  // (The server's exception handler is a second net for anything thrown outside handlers.)
  auto guarded = [handler = std::move(handler)](const httplib::Request& req,
                                                httplib::Response& res) {
    ConnectionPool::RequestInHand();
    try {
      handler(req, res);
    } catch (...) {
      SendInternalError(res, std::current_exception());
    }
    ConnectionPool::Answering();
  };
  const std::string pattern = PatternOf(path);
  if (method == "GET") {
    server.Get(pattern, std::move(guarded));
  } else if (method == "POST") {
    server.Post(pattern, httplib::Server::Handler(std::move(guarded)));
  } else {
    throw std::logic_error("HttpServer: no registration for method " + method);
  }
  routes_.push_back({{method, path}, std::regex(pattern)});
  return routes_.back().info;
}

std::vector<std::string> RouteTable::AllowedMethods(const std::string& path) const {
  std::vector<std::string> allowed;
  for (const auto& route : routes_) {
    if (!std::regex_match(path, route.pattern)) continue;
    allowed.push_back(route.info.method);
    if (route.info.method == "GET") allowed.push_back("HEAD");
  }
  return allowed;
}

}  // namespace funnelras::http
