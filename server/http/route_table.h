#pragma once
// The routes a server answers, spelled as the OpenAPI document spells them
// ("/api/v1/examples/{name}"), and the methods each path takes (for 405 and Allow).

#include <functional>
#include <regex>
#include <string>
#include <vector>

#include "funnelras/http_server.h"
#include "httplib_fwd.h"

namespace funnelras::http {

class RouteTable {
 public:
  using Handler = std::function<void(const httplib::Request&, httplib::Response&)>;

  /// Registers `handler` on `server` for `method` and `path`; "{name}" in the path matches
  /// one segment, handed to the handler as req.matches[1]. An exception never leaves the
  /// handler: the client gets a 500 problem and the worker lives on. Returns the route.
  /// @throws std::logic_error for a method other than GET and POST.
  RouteInfo Add(httplib::Server& server, const std::string& method,
                const std::string& path, Handler handler);

  /// The methods `path` is routed for, with HEAD beside each GET; empty for no route.
  std::vector<std::string> AllowedMethods(const std::string& path) const;

 private:
  struct Route {
    RouteInfo info;
    std::regex pattern;
  };
  std::vector<Route> routes_;
};

}  // namespace funnelras::http
