#pragma once
// POST /api/v1/map: the where-it-works map (funnelras/map_sweep.h) as a background job. The
// body is {"scenario": …, "grid": N, "components": [i, j], "cell_budget_ms": B}; the answer is
// 202 with the job (jobs.h), whose result is the map in the format funnel-ras-map/1, the same
// document `funnelras map` writes for that scenario and grid.

#include "funnelras/http_server.h"
#include "httplib_fwd.h"
#include "jobs.h"

namespace funnelras::http {

/// The largest grid a request may ask for (N × N cells), and the largest cell budget.
inline constexpr int kMaxMapGrid = 100;
inline constexpr int kMaxCellBudgetMs = 2000;

class MapRoute {
 public:
  /// `limits` and `jobs` must outlive the route.
  MapRoute(const ServerLimits& limits, JobStore& jobs) : limits_(limits), jobs_(jobs) {}
  void Answer(const httplib::Request& req, httplib::Response& res) const;

 private:
  const ServerLimits& limits_;
  JobStore& jobs_;
};

}  // namespace funnelras::http
