#pragma once
// Meeting params.controller.input_limit by tuning the circumvents' smoothness and time margin.

#include <cstddef>

#include "funnelras/problem.h"
#include "funnelras/run_result.h"
#include "funnelras/stop.h"
#include "funnelras/synthesize.h"
#include "strategy.h"

namespace funnelras::internal {

/// Algorithm 1 (by `strategy`) for start `index` under params.controller.input_limit: the
/// settings of InputTuningGrid in order, until a success whose largest input is under the
/// limit. When none is, the success with the smallest peak comes back marked failed, with the
/// reason; when none succeeds, the first setting's run as it is. The report says which.
RunResult RunWithInputLimit(const Problem& problem, SynthesisStrategy& strategy,
                            const SynthesisOptions& options, const StopCondition& stop,
                            std::size_t index);

}  // namespace funnelras::internal
