#pragma once
// Scenarios of examples/ rebuilt in code, so the engine's tests need no JSON. The codec's
// examples_test checks that the files decode to the same values.

#include <memory>

#include "funnelras/run_result.h"
#include "funnelras/scenario.h"
#include <vector>

namespace funnelras::testing {

Obstacle BoxObstacle(std::string id, Vector lower, Vector upper);
Obstacle BallObstacle(std::string id, Vector center, double radius);
Vector Vec(std::initializer_list<double> values);

/// The paper's 5×5 arena with its defaults and the paper's rule, a target and no obstacles.
Scenario EmptyArena(Vector target_lower, Vector target_upper, Vector start);
Scenario PaperFig();      // two walls and a disc, three starts
Scenario Task1();         // one 1×1 block
Scenario Task1PaperMu();  // Task 1 with μ = 10 (Erratum 3)
Scenario Task2();         // a wall hanging from the top face
Scenario Task3();         // two blocks on the straight path

/// A guided-style run built by hand: leg k from where leg k − 1 switched to `targets[k]` (the
/// last one the scenario's own target), each in the whole state space with the scenario's ρ∞,
/// solved by the `search` strategy on its own problem (LegScenario) and chained as the guided
/// strategy chains them (docs/GUIDED.md). The guide's own legs never need a circumvent (its
/// boxes are free of the grown obstacles); these do where an obstacle is in a leg's way, so
/// α's restart at a switch is exercised. The one run (scenario.starts[0]) is a success when
/// every leg is one and Verify accepts the chain, its metrics Verify's.
SynthesisResult HandChain(const Scenario& scenario, const std::vector<Box>& targets);

/// Task 1 crossed by HandChain: leg 0 from the start to a box right of the block, leg 1 back
/// to a box left of it, leg 2 to the target; each leg's straight way crosses the block, so each
/// needs a circumvent, and with margin_height 0.8 the bump reaches past the funnel's far bound
/// (ψ < 0), so each leg's α rises (to about 0.5) from 0 at its own start.
Scenario Task1Chain(std::vector<Box>* targets);

}  // namespace funnelras::testing
