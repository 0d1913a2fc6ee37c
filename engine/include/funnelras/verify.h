#pragma once
// An independent check of a run: it re-reads the trajectory with its own geometry (signed
// distances on a finer resampling of the dense output, never the synthesizer's segment hit
// test) and re-evaluates the funnel from the run's circumvents.

#include <string>
#include <vector>

#include "funnelras/scenario.h"
#include "funnelras/synthesize.h"

namespace funnelras {

struct Verification {
  bool avoids_obstacles = true;
  bool stays_in_state_space = true;
  bool reaches_target = true;
  bool stays_in_target = true;  // from the reach time to the end, and for good (Certify)
  bool inside_funnel = true;
  std::vector<std::string> violations;  // human sentences, one per failed check
  Metrics metrics;

  bool ok() const {
    return avoids_obstacles && stays_in_state_space && reaches_target && stays_in_target &&
           inside_funnel;
  }
};

/// Re-checks a run against its scenario. @pre the run's trajectory is not empty.
Verification Verify(const Scenario& scenario, const RunResult& run);

/// The metrics of a trajectory (shared by the synthesizer's result and the verifier).
Metrics ComputeMetrics(const Scenario& scenario, const Trajectory& trajectory);

}  // namespace funnelras
