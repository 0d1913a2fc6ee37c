#pragma once
// An independent check of a run on its continuous trajectory. It never calls the
// synthesizer's segment hit test: it bounds the signed distance of the whole path between
// samples (the cubic Hermite dense output, see Trajectory::StateAt) to every obstacle and to
// the faces of the state space by branch and bound, re-evaluates the funnel from the run's
// circumvents, and re-checks the certificate of stay with the obstacles grown by the
// clearance.
//
// A verdict of ok() means: over [0, t_end] the path keeps at least Problem::clearance() from
// every obstacle (grown by the robot's radius) and from the faces of the state space, lies in
// its funnel, ends in the target and stays there from the reach time on, and at t_end the
// funnel lies in the target for good (Certify), so the state stays there forever.

#include <optional>
#include <string>
#include <vector>

#include "funnelras/problem.h"
#include "funnelras/run_result.h"
#include "funnelras/stop.h"

namespace funnelras {

/// The first obstacle (by time) the path comes closer to than the clearance.
struct ObstacleContact {
  int obstacle = -1;
  std::string obstacle_id;
  double t_enter = 0.0;  // first and last time closer than the clearance
  double t_exit = 0.0;
  double clearance = 0.0;  // the smallest gap to it (negative: inside)
};

struct Verification {
  bool avoids_obstacles = true;      // keeps the clearance from every obstacle
  bool stays_in_state_space = true;  // keeps the clearance from the faces of X
  bool reaches_target = true;
  bool stays_in_target = true;  // from the reach time to the end, and for good (Certify)
  bool inside_funnel = true;
  /// The stop condition fired before every check ran: nothing is verified (ok() is false),
  /// and the flags above say only what the checks that ran found.
  bool stopped = false;
  std::optional<ObstacleContact> contact;  // set when avoids_obstacles is false
  std::vector<std::string> violations;     // human sentences, one per failed check
  Metrics metrics;

  bool ok() const {
    return !stopped && avoids_obstacles && stays_in_state_space && reaches_target &&
           stays_in_target && inside_funnel;
  }
};

/// Re-checks a run against its problem (the user's arena, the clearance in force). Once
/// `stop` fires (polled every few hundred samples and pieces of the distance bounds) it
/// returns what it has, marked stopped.
Verification Verify(const Problem& problem, const RunResult& run, const StopCondition& stop = {});
Verification Verify(const Problem& problem, const std::vector<Circumvent>& circumvents,
                    const Trajectory& trajectory, const StopCondition& stop = {});

/// The metrics of a trajectory, measured on its continuous path: min_clearance is a lower
/// bound on the smallest gap between the robot and any obstacle, within clearance_tolerance
/// (ClearanceTolerance) of it; reach_time is the first sample from which the path stays in T.
/// Once `stop` fires the distance bound is left as wide as it is, and clearance_tolerance says
/// so (infinite when it fired before every piece of the path had a bound: min_clearance is
/// then the smallest gap at the samples measured).
Metrics ComputeMetrics(const Problem& problem, const Trajectory& trajectory,
                       const StopCondition& stop = {});

}  // namespace funnelras
