#include "funnelras/map_sweep.h"

#include <stdexcept>
#include <utility>

#include "funnelras/splitmix.h"
#include "funnelras/synthesize.h"
#include "funnelras/parallel_for.h"

namespace funnelras::sweep {
namespace {

// One cell: a copy of the scenario with the cell's centre as its only start and the cell's
// own seed, built and synthesized like any scenario (a start inside a grown obstacle comes back
// kRejected with the engine's reason).
MapCell SynthesizeCell(const Problem& problem, const MapGrid& grid, std::size_t cell,
                       const SweepOptions& options) {
  Scenario scenario = problem.scenario();
  const std::vector<int>& constrained = problem.model().constrained();
  Vector start = scenario.starts.front();
  const auto [a, b] = grid.Centre(cell);
  start[constrained[static_cast<std::size_t>(grid.components[0])]] = a;
  start[constrained[static_cast<std::size_t>(grid.components[1])]] = b;
  scenario.starts = {start};
  scenario.params.algorithm.seed = CellSeed(scenario.params.algorithm.seed, cell);

  SynthesisOptions synthesis;
  synthesis.run_budget = options.cell_budget;
  const StopCondition stop(std::nullopt, options.cancel);
  const RunResult run = Synthesize(Problem::Make(std::move(scenario)), synthesis, stop).runs.front();

  MapCell out;
  // Interrupted mid-cell: what it found is cut short by the user, not by the cell's budget.
  const bool cancelled = options.cancel != nullptr && options.cancel->load();
  out.status = cancelled && run.status == RunStatus::kStopped ? RunStatus::kNotAttempted
                                                               : run.status;
  if (out.status == RunStatus::kRejected || out.status == RunStatus::kNoPath) {
    out.reason = run.reason;
    return out;
  }
  if (out.status == RunStatus::kNotAttempted) return out;
  out.iterations = run.iterations;
  out.reach_time = run.metrics.reach_time;
  out.clearance = run.metrics.min_clearance;
  out.max_input = run.metrics.max_abs_input;
  return out;
}

}  // namespace

std::pair<double, double> MapGrid::Centre(std::size_t cell) const {
  const std::size_t side = static_cast<std::size_t>(n);
  const double column = static_cast<double>(cell % side) + 0.5;
  const double row = static_cast<double>(cell / side) + 0.5;
  return {lower[0] + column * (upper[0] - lower[0]) / n,
          lower[1] + row * (upper[1] - lower[1]) / n};
}

MapGrid MakeGrid(const Problem& problem, int n, int first, int second) {
  const int size = problem.model().constrained_size();
  if (n < 1 || first == second || first < 0 || second < 0 || first >= size || second >= size) {
    throw std::invalid_argument("MakeGrid: needs n >= 1 and two distinct components below " +
                                std::to_string(size));
  }
  MapGrid grid;
  grid.n = n;
  grid.components[0] = first;
  grid.components[1] = second;
  const Box& space = problem.scenario().state_space;
  for (int k = 0; k < 2; ++k) {
    grid.lower[k] = space.lower[grid.components[k]];
    grid.upper[k] = space.upper[grid.components[k]];
  }
  return grid;
}

std::uint64_t CellSeed(std::uint64_t scenario_seed, std::size_t cell) {
  return SplitMixSeed(scenario_seed, static_cast<std::uint64_t>(cell));
}

std::vector<MapCell> Sweep(const Problem& problem, const MapGrid& grid,
                           const SweepOptions& options) {
  std::vector<std::size_t> owned;
  for (std::size_t cell = 0; cell < grid.cell_count(); ++cell) {
    if (options.shard.Owns(cell)) owned.push_back(cell);
  }
  std::vector<MapCell> cells(owned.size());
  ParallelFor(owned.size(), options, [&](std::size_t k) {
    cells[k] = SynthesizeCell(problem, grid, owned[k], options);
  });
  return cells;
}

}  // namespace funnelras::sweep
