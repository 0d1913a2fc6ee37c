#pragma once
// Scenarios of examples/ rebuilt in code, so the engine's tests need no JSON. The codec's
// examples_test checks that the files decode to the same values.

#include <memory>

#include "funnelras/scenario.h"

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

}  // namespace funnelras::testing
