#pragma once
// POST /api/v1/export: one run's controller as a dependency-free C99 header (text/x-c), from
// a scenario (synthesized first) or {scenario, result?, run?, prefix?, lang?}.

#include <atomic>

#include "funnelras/http_server.h"
#include "httplib_fwd.h"

namespace funnelras::http {

class ExportRoute {
 public:
  /// `limits` and `stopping` (raised by Stop()) must outlive the route.
  ExportRoute(const ServerLimits& limits, const std::atomic<bool>& stopping);

  /// Answers one request; safe from every worker at once.
  void Answer(const httplib::Request& req, httplib::Response& res) const;

 private:
  const ServerLimits& limits_;
  const std::atomic<bool>& stopping_;
};

}  // namespace funnelras::http
