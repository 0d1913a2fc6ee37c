#pragma once
// POST /api/v1/iterations {scenario, run?} (or a bare scenario: run 0): Algorithm 1 run again for
// one start, answering each iteration's closed loop (its trajectory, input and funnel) beside that
// iteration's log entry, for the studio's iteration inspector. A result keeps only the last
// iteration's trajectory; synthesis is deterministic, so running the one start again gives the log
// the result holds.

#include <atomic>

#include "funnelras/http_server.h"
#include "httplib_fwd.h"

namespace funnelras::http {

class IterationsRoute {
 public:
  /// `limits` and `stopping` (raised by Stop()) must outlive the route.
  IterationsRoute(const ServerLimits& limits, const std::atomic<bool>& stopping);

  /// Answers one request; safe from every worker at once.
  void Answer(const httplib::Request& req, httplib::Response& res) const;

 private:
  const ServerLimits& limits_;
  const std::atomic<bool>& stopping_;
};

}  // namespace funnelras::http
