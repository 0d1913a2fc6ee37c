#pragma once
// POST /api/v1/robustness: the robustness study (funnelras/robustness_study.h) as a background
// job. The body is {"scenario", "result"?, "runs", "seed"?, "perturbations"?, "to_horizon"?} or,
// for one run replayed from its seed, {"scenario", "result"?, "replay": {"start", "seed"},
// "perturbations"?, …}; the answer is 202 with the job (jobs.h), whose result is the document
// `funnelras robustness` writes for the same options (funnel-ras-robustness/1).

#include "funnelras/http_server.h"
#include "httplib_fwd.h"
#include "jobs.h"

namespace funnelras::http {

/// The most perturbed runs per start, and in one study (runs × starts with a controller).
inline constexpr int kMaxRobustnessRuns = 10000;
inline constexpr long long kMaxStudyRuns = 40000;

class RobustnessRoute {
 public:
  /// `limits` and `jobs` must outlive the route.
  RobustnessRoute(const ServerLimits& limits, JobStore& jobs) : limits_(limits), jobs_(jobs) {}
  void Answer(const httplib::Request& req, httplib::Response& res) const;

 private:
  const ServerLimits& limits_;
  JobStore& jobs_;
};

}  // namespace funnelras::http
