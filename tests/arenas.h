#pragma once
// Seeded arena families shared by the strategy report (bench/strategy_report.cpp) and the
// oracle's soundness suite (tests/oracle_test.cpp), and the property suite's arenas.
//
// Every draw comes from SplitMix64 and one fixed map to doubles, never from a standard-library
// distribution (their output differs between standard libraries), so a seed names the same
// arenas with every compiler. Some families run the engine's synthesis while they are drawn
// (to place obstacles on the path the closed loop takes), so their arenas also depend on the
// engine's numerics.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "funnelras/scenario.h"

namespace funnelras::arenas {

/// SplitMix64 (Steele, Lea, Flood 2014): a 64-bit state, fully specified output.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  std::uint64_t Next();
  /// A double in [0, 1): the top 53 bits of Next() times 2^-53.
  double Unit() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }
  /// A double in [lo, hi).
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Unit(); }

 private:
  std::uint64_t state_;
};

using Generator = std::function<Scenario(SplitMix64&)>;

struct Family {
  std::string name;
  Generator generate;
};

/// Every family, in report order:
///  - boxes, discs: 3 to 7 boxes or discs between a start on the left and a target on the right;
///  - walls: 2 or 3 walls from the lower or the upper face, as in the paper's figure;
///  - corridors: a gap between two walls and a block beyond it;
///  - cubes-3d, cubes-4d: a single integrator among 2 to 5 hypercubes;
///  - task1-like, task3-like: one or two blocks centred near the path the closed loop takes with
///    no obstacle, as the paper's Task 1 and Task 3 place theirs;
///  - corner-graze: a box with a corner on, or within 1e-3 of, that free path (as paper-fig's
///    start (0.5, 4.5) runs along x + y = 5 through wall-2's corner (3, 2));
///  - steep-edge: a task1-like arena solved with k = 0.001, plus a small box with a corner 1e-3
///    to 2e-2 from that solution's trajectory where a circumvent's steep edge moves it fastest.
const std::vector<Family>& Families();

/// The maze families of issue 19, each arena the size of bench/maze-15.json (a 10 × 10 arena,
/// the paper's omnidirectional robot, the start near (0.5, 0.5), a 1 × 1 target in the far
/// corner), walls 0.2 thick:
///  - maze-corridors: 4 to 7 walls across the arena, alternately from the lower and the upper
///    face, each leaving a gap of 0.8 to 2 at its end, plus 0 to 6 short stubs;
///  - maze-rooms: a 3 × 3 grid of rooms, each inner wall with one door of 0.6 to 1.2 at a random
///    place, about one wall in five closed (so some starts have no path at all);
///  - maze-random: 15 walls of random length (1.5 to 5) and direction, kept off the start and
///    the target (some starts have no path);
///  - maze-spiral: a square spiral of 6 to 8 walls (1.4 to 1.7 apart) around the arena's
///    middle, turned or mirrored at random, with the 1 × 1 target in the dead end at its centre
///    instead of the far corner: the way in winds from the spiral's open outer end.
/// They are not in Families(): the oracle's soundness suite stays as it was.
const std::vector<Family>& MazeFamilies();

/// The family of that name. @throws std::invalid_argument for an unknown name.
const Family& FamilyNamed(const std::string& name);

/// The property suite's arena number `index` (tests/property_test.cpp, shared with the
/// exported controller's tests): a 5 × 5 arena with a 0.5 × 0.5 target, 1 to 4 boxes or discs
/// and one start, all drawn from `rng`; seed `index`, 20 iterations, 2 restarts. It may fail
/// Validate (the suite counts those).
Scenario PropertyArena(SplitMix64& rng, int index);

/// Draws from `family` until the arena passes Validate and its start passes StartProblem.
Scenario DrawValid(const Family& family, SplitMix64& rng);

}  // namespace funnelras::arenas
