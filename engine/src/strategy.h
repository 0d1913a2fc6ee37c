#pragma once
// A strategy searches for one start's controller (params.algorithm.strategy; scenario's
// Strategy documents each).

#include <memory>

#include "funnelras/params.h"
#include "funnelras/run_result.h"
#include "run_context.h"

namespace funnelras::internal {

class SynthesisStrategy {
 public:
  virtual ~SynthesisStrategy() = default;
  /// The run for context.start(): a success, or the best it found with the reason it failed.
  virtual RunResult Run(RunContext& context) = 0;
};

std::unique_ptr<SynthesisStrategy> MakePaperStrategy();       // paper.cpp
std::unique_ptr<SynthesisStrategy> MakeProjectionStrategy();  // projection.cpp
std::unique_ptr<SynthesisStrategy> MakeSearchStrategy();      // search.cpp
std::unique_ptr<SynthesisStrategy> MakeGuidedStrategy();      // guided.cpp
std::unique_ptr<SynthesisStrategy> MakeStrategy(Strategy strategy);

}  // namespace funnelras::internal
