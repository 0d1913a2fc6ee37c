#pragma once
// The "where it works" map: Algorithm 1 from every cell centre of an N×N grid over two
// constrained components, on a pool of threads. Each cell is its own synthesis, seeded from the
// scenario's seed and the cell's index, so the cells do not depend on the thread count.

#include <atomic>
#include <chrono>
#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "funnelras/problem.h"
#include "funnelras/run_result.h"
#include "funnelras/parallel_for.h"
#include "funnelras/shard.h"

namespace funnelras::sweep {

/// The grid: `n` × `n` cells over constrained components `components` (indices into the
/// model's constrained components, the arena's axes) spanning the state space. Cell c =
/// row · n + column; the column runs along components[0], the row along components[1], both
/// from the lower bound; a cell's centre is lower + (k + ½)(upper − lower)/n.
struct MapGrid {
  int components[2] = {0, 1};
  int n = 0;
  double lower[2] = {0.0, 0.0};
  double upper[2] = {0.0, 0.0};

  std::size_t cell_count() const { return static_cast<std::size_t>(n) * static_cast<std::size_t>(n); }
  /// The centre of cell `cell` in the two components. @pre cell < cell_count().
  std::pair<double, double> Centre(std::size_t cell) const;
};

/// The grid over `components` of the problem's state space.
/// @pre n >= 1, both components distinct and below the model's constrained_size().
MapGrid MakeGrid(const Problem& problem, int n, int first, int second);

/// One cell's outcome, compact: no trajectory, no controller.
struct MapCell {
  RunStatus status = RunStatus::kNotAttempted;
  int iterations = 0;
  std::optional<double> reach_time;
  std::optional<double> clearance;  // the run's smallest clearance to any obstacle
  std::optional<double> max_input;  // largest |u_k|
  std::string reason;               // why a rejected start was rejected
};

/// The pool (its threads, the cancel flag, progress) and the cells' own settings. A cancel
/// stops the sweep: the cell in progress and the later ones come back kNotAttempted.
struct SweepOptions : PoolOptions {
  /// Each cell's own bound (SynthesisOptions::run_budget): a cell it stops is kStopped.
  std::chrono::milliseconds cell_budget{250};
  Shard shard;  // which cells: c with c mod count == index
};

/// The seed of cell `cell`'s synthesis: splitmix64 of the scenario's seed and the index.
std::uint64_t CellSeed(std::uint64_t scenario_seed, std::size_t cell);

/// Synthesizes from the centre of every cell the shard owns, in cell order; the other state
/// components are those of the scenario's first start. @pre the scenario has a start of the
/// model's state size (the codec's decoder refuses any other).
std::vector<MapCell> Sweep(const Problem& problem, const MapGrid& grid, const SweepOptions& options);

}  // namespace funnelras::sweep
