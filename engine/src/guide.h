#pragma once
// The global guide of the `guided` strategy: a grid A* over the free space of the arena the
// robot's centre sees (the obstacles grown by the robot's radius and the clearance), in any
// number of constrained components, from a start to the target box.
//
// The grid's cells are boxes; a cell is free when no grown obstacle meets it (tested soundly:
// an obstacle whose bounding box misses the cell, or whose signed distance at the cell's centre
// exceeds its half-diagonal, cannot meet it). Moves go between cells that share a face, so two
// consecutive cells of a path span a free box. The path is then simplified into free boxes:
// each box is the bounding box of a run of path cells, all free, grown while it stays free
// (a waypoint is dropped when its neighbours' box is free: they see each other through free
// space). Consecutive boxes share one cell, the junction, where the next leg begins.

#include <functional>
#include <optional>
#include <vector>

#include "funnelras/geometry.h"

namespace funnelras::internal {

struct GuideOptions {
  /// The finest cell tried is the state space's longest side over this many (the last grid).
  int finest_divisions = 256;
  /// The first (coarsest) grid: the longest side over this many; halved until a path is found.
  int coarsest_divisions = 32;
  /// No grid of more cells than this is searched: in n dimensions both the coarsest and the
  /// finest divisions are at most its n-th root.
  long max_cells = 1L << 18;
  /// The most cells a box may span on any component, given the grid's cell (the legs' funnels
  /// must close on a target of about a cell: eqn:perform's bound on ρ∞). Unset: unlimited.
  std::function<double(const Vector& cell)> max_box_cells;
};

/// A path through the free space as boxes, from the start's box to the target's.
struct GuidePath {
  Vector cell;               // the side of a cell, per component
  std::vector<Box> boxes;    // free boxes, one per leg; the last one holds a cell inside T
  std::vector<Box> junctions;  // junctions[k]: where boxes[k] and boxes[k + 1] overlap
  std::vector<Vector> waypoints;  // the start, each shared path cell's centre, the last cell's
};

/// Whether no shape of `obstacles` meets `box` (sound: true only when that is certain).
bool BoxFree(const Box& box, const std::vector<const Shape*>& obstacles);

/// A path of free boxes from `start` to a free cell inside `target`, on the coarsest grid that
/// has one (see GuideOptions), or nothing when even the finest grid tried has none: no path in
/// the free space at that resolution. `space`, `target` and the obstacles are in the centre's
/// coordinates (the arena of Problem::arena()).
/// @pre start, space and target have the same dimension as every obstacle.
std::optional<GuidePath> FindGuide(const Box& space, const std::vector<const Shape*>& obstacles,
                                   const Vector& start, const Box& target,
                                   const GuideOptions& options = {});

/// The finest cell side FindGuide tries, per component (what "no path" was decided at).
Vector FinestCell(const Box& space, const GuideOptions& options);

}  // namespace funnelras::internal
