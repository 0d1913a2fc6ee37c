#include "guide.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <queue>
#include <tuple>

namespace funnelras::internal {
namespace {

using Index = std::vector<long>;  // a cell's position on the grid, per component

/// A uniform grid over the state space with each cell's verdict.
class Grid {
 public:
  Grid(const Box& space, const Vector& cell, const Index& count)
      : space_(space), cell_(cell), count_(count) {
    long total = 1;
    for (long c : count_) total *= c;
    free_.assign(static_cast<std::size_t>(total), true);
  }

  int dimension() const { return static_cast<int>(count_.size()); }
  std::size_t size() const { return free_.size(); }
  const Vector& cell() const { return cell_; }
  long count(int i) const { return count_[static_cast<std::size_t>(i)]; }

  std::size_t Linear(const Index& c) const {
    std::size_t k = 0;
    for (int i = dimension() - 1; i >= 0; --i) {
      k = k * static_cast<std::size_t>(count(i)) + static_cast<std::size_t>(c[static_cast<std::size_t>(i)]);
    }
    return k;
  }
  Index Cell(std::size_t k) const {
    Index c(count_.size());
    for (int i = 0; i < dimension(); ++i) {
      c[static_cast<std::size_t>(i)] = static_cast<long>(k % static_cast<std::size_t>(count(i)));
      k /= static_cast<std::size_t>(count(i));
    }
    return c;
  }
  /// The box of cells lo..hi (inclusive, per component).
  Box Span(const Index& lo, const Index& hi) const {
    Box b{Vector(dimension()), Vector(dimension())};
    for (int i = 0; i < dimension(); ++i) {
      const auto u = static_cast<std::size_t>(i);
      b.lower[i] = space_.lower[i] + static_cast<double>(lo[u]) * cell_[i];
      // The last cell ends on the face itself, not a rounding away from it.
      b.upper[i] = hi[u] + 1 == count(i) ? space_.upper[i]
                                         : space_.lower[i] + static_cast<double>(hi[u] + 1) * cell_[i];
    }
    return b;
  }
  Box CellBox(const Index& c) const { return Span(c, c); }

  bool free(std::size_t k) const { return free_[k]; }
  void Block(std::size_t k) { free_[k] = false; }

  /// Calls f on every cell of lo..hi; stops (and returns false) when f does.
  bool ForEach(const Index& lo, const Index& hi, const std::function<bool(const Index&)>& f) const {
    for (std::size_t i = 0; i < lo.size(); ++i) {
      if (lo[i] > hi[i]) return true;
    }
    Index c = lo;
    while (true) {
      if (!f(c)) return false;
      std::size_t i = 0;
      for (; i < c.size(); ++i) {
        if (++c[i] <= hi[i]) break;
        c[i] = lo[i];
      }
      if (i == c.size()) return true;
    }
  }

  /// The cells whose boxes may meet [lower, upper], clamped to the grid.
  std::pair<Index, Index> Covering(const Vector& lower, const Vector& upper) const {
    Index lo(count_.size()), hi(count_.size());
    for (int i = 0; i < dimension(); ++i) {
      const auto u = static_cast<std::size_t>(i);
      lo[u] = std::clamp(static_cast<long>(std::floor((lower[i] - space_.lower[i]) / cell_[i])) - 1,
                         0L, count(i) - 1);
      hi[u] = std::clamp(static_cast<long>(std::floor((upper[i] - space_.lower[i]) / cell_[i])) + 1,
                         0L, count(i) - 1);
    }
    return {lo, hi};
  }

 private:
  Box space_;
  Vector cell_;
  Index count_;
  std::vector<bool> free_;
};

/// Whether `shape` might meet `box`: its bounding box meets it, and the box's centre is no
/// farther from the shape than the box's half-diagonal.
bool MayMeet(const Shape& shape, const Box& bounds, const Box& box) {
  if (!bounds.Overlaps(box)) return false;
  return shape.SignedDistance(box.center()) <= 0.5 * (box.upper - box.lower).norm();
}

/// The cells per component of the grid whose longest side has `divisions` cells (the others
/// as near that cell size as their length allows), and the cell's sides.
std::pair<Index, Vector> Cells(const Box& space, int divisions) {
  const Vector extent = space.upper - space.lower;
  const double side = extent.maxCoeff() / divisions;
  Index count(static_cast<std::size_t>(space.dimension()));
  Vector cell(space.dimension());
  for (int i = 0; i < space.dimension(); ++i) {
    const auto u = static_cast<std::size_t>(i);
    count[u] = std::max(1L, static_cast<long>(std::ceil(extent[i] / side - 1e-9)));
    cell[i] = extent[i] / static_cast<double>(count[u]);
  }
  return {count, cell};
}

std::optional<Grid> MakeGrid(const Box& space, const std::vector<const Shape*>& obstacles,
                             int divisions, long max_cells) {
  const auto [count, cell] = Cells(space, divisions);
  double total = 1.0;
  for (const long c : count) total *= static_cast<double>(c);
  if (total > static_cast<double>(max_cells)) return std::nullopt;
  Grid grid(space, cell, count);
  for (const Shape* shape : obstacles) {
    const Box bounds = shape->BoundingBox();
    const auto [lo, hi] = grid.Covering(bounds.lower, bounds.upper);
    grid.ForEach(lo, hi, [&](const Index& c) {
      const std::size_t k = grid.Linear(c);
      if (grid.free(k) && MayMeet(*shape, bounds, grid.CellBox(c))) grid.Block(k);
      return true;
    });
  }
  return grid;
}

/// The cells lying wholly inside `target` (lo > hi on some component when there are none).
std::pair<Index, Index> CellsInside(const Grid& grid, const Box& space, const Box& target) {
  Index lo(static_cast<std::size_t>(grid.dimension())), hi(lo.size());
  for (int i = 0; i < grid.dimension(); ++i) {
    const auto u = static_cast<std::size_t>(i);
    const double h = grid.cell()[i];
    lo[u] = std::max(0L, static_cast<long>(std::ceil((target.lower[i] - space.lower[i]) / h - 1e-9)));
    hi[u] = std::min(grid.count(i) - 1,
                     static_cast<long>(std::floor((target.upper[i] - space.lower[i]) / h + 1e-9)) - 1);
  }
  return {lo, hi};
}

/// A* over face-neighbour moves of unit cost, to any free cell of lo..hi; L1 heuristic.
std::vector<std::size_t> AStar(const Grid& grid, std::size_t from, const Index& lo,
                               const Index& hi) {
  const auto heuristic = [&](const Index& c) {
    long h = 0;
    for (std::size_t i = 0; i < c.size(); ++i) h += std::max({0L, lo[i] - c[i], c[i] - hi[i]});
    return h;
  };
  const auto in_goal = [&](const Index& c) { return heuristic(c) == 0; };
  constexpr long kUnseen = -1;
  std::vector<long> cost(grid.size(), kUnseen);
  std::vector<std::size_t> parent(grid.size(), 0);
  // (f, −g, cell): the smallest estimate first, among equals the deepest.
  using Entry = std::tuple<long, long, std::size_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  cost[from] = 0;
  open.emplace(heuristic(grid.Cell(from)), 0, from);
  while (!open.empty()) {
    const auto [f, minus_g, k] = open.top();
    open.pop();
    if (-minus_g != cost[k]) continue;  // a stale entry
    Index c = grid.Cell(k);
    if (in_goal(c)) {
      std::vector<std::size_t> path{k};
      while (path.back() != from) path.push_back(parent[path.back()]);
      std::reverse(path.begin(), path.end());
      return path;
    }
    for (int i = 0; i < grid.dimension(); ++i) {
      for (long step : {-1L, 1L}) {
        const auto u = static_cast<std::size_t>(i);
        Index n = c;
        n[u] += step;
        if (n[u] < 0 || n[u] >= grid.count(i)) continue;
        const std::size_t m = grid.Linear(n);
        if (!grid.free(m)) continue;
        const long g = cost[k] + 1;
        if (cost[m] != kUnseen && cost[m] <= g) continue;
        cost[m] = g;
        parent[m] = k;
        open.emplace(g + heuristic(n), -g, m);
      }
    }
  }
  return {};
}

/// Whether every cell of lo..hi is free.
bool AllFree(const Grid& grid, const Index& lo, const Index& hi) {
  return grid.ForEach(lo, hi, [&](const Index& c) { return grid.free(grid.Linear(c)); });
}

/// lo..hi grown a layer of cells at a time on every side while the layer is free and the box
/// within `limit` cells a side.
void Dilate(const Grid& grid, const std::optional<double>& limit, Index* lo, Index* hi) {
  for (bool grew = true; grew;) {
    grew = false;
    for (int i = 0; i < grid.dimension(); ++i) {
      const auto u = static_cast<std::size_t>(i);
      for (int side = 0; side < 2; ++side) {
        if (limit && static_cast<double>((*hi)[u] - (*lo)[u] + 2) > *limit) continue;
        Index llo = *lo, lhi = *hi;
        if (side == 0) {
          if ((*lo)[u] == 0) continue;
          llo[u] = lhi[u] = (*lo)[u] - 1;
        } else {
          if ((*hi)[u] + 1 == grid.count(i)) continue;
          llo[u] = lhi[u] = (*hi)[u] + 1;
        }
        if (!AllFree(grid, llo, lhi)) continue;
        (side == 0 ? (*lo)[u] : (*hi)[u]) = llo[u];
        grew = true;
      }
    }
  }
}

/// The path's cells merged into free boxes (see the header).
GuidePath Simplify(const Grid& grid, const std::vector<std::size_t>& path, const Vector& start,
                   const GuideOptions& options) {
  GuidePath out;
  out.cell = grid.cell();
  out.waypoints.push_back(start);
  std::optional<double> limit;
  if (options.max_box_cells) limit = options.max_box_cells(grid.cell());
  std::vector<std::pair<Index, Index>> boxes;
  std::size_t i = 0;
  while (true) {
    Index lo = grid.Cell(path[i]), hi = lo;
    std::size_t j = i;
    // Merging always takes the next cell: face neighbours span a free box of two cells.
    while (j + 1 < path.size()) {
      Index nlo = lo, nhi = hi;
      const Index next = grid.Cell(path[j + 1]);
      bool fits = true;
      for (std::size_t d = 0; d < next.size(); ++d) {
        nlo[d] = std::min(nlo[d], next[d]);
        nhi[d] = std::max(nhi[d], next[d]);
        fits = fits && (!limit || static_cast<double>(nhi[d] - nlo[d] + 1) <= *limit);
      }
      if (j > i && (!fits || !AllFree(grid, nlo, nhi))) break;
      lo = nlo;
      hi = nhi;
      ++j;
    }
    Dilate(grid, limit, &lo, &hi);
    boxes.emplace_back(lo, hi);
    out.boxes.push_back(grid.Span(lo, hi));
    out.waypoints.push_back(grid.CellBox(grid.Cell(path[j])).center());
    if (j + 1 >= path.size()) break;
    i = j;
  }
  // Each junction: where consecutive boxes overlap (at least the path cell they share).
  for (std::size_t k = 0; k + 1 < boxes.size(); ++k) {
    Index lo = boxes[k].first, hi = boxes[k].second;
    for (std::size_t d = 0; d < lo.size(); ++d) {
      lo[d] = std::max(lo[d], boxes[k + 1].first[d]);
      hi[d] = std::min(hi[d], boxes[k + 1].second[d]);
    }
    out.junctions.push_back(grid.Span(lo, hi));
  }
  return out;
}

/// The finest grid's divisions of the longest side: in more dimensions the cell budget allows
/// fewer (a cube's divisions per side, the budget's n-th root).
int FinestDivisions(const Box& space, const GuideOptions& options) {
  const double fits = std::floor(
      std::pow(static_cast<double>(options.max_cells), 1.0 / std::max(1, space.dimension())) +
      1e-9);
  return std::max(2, std::min(options.finest_divisions, static_cast<int>(fits)));
}

}  // namespace

bool BoxFree(const Box& box, const std::vector<const Shape*>& obstacles) {
  return std::none_of(obstacles.begin(), obstacles.end(), [&](const Shape* shape) {
    return MayMeet(*shape, shape->BoundingBox(), box);
  });
}

Vector FinestCell(const Box& space, const GuideOptions& options) {
  return Cells(space, FinestDivisions(space, options)).second;
}

std::optional<GuidePath> FindGuide(const Box& space, const std::vector<const Shape*>& obstacles,
                                   const Vector& start, const Box& target,
                                   const GuideOptions& options) {
  const int most = FinestDivisions(space, options);
  for (int divisions = std::min(options.coarsest_divisions, most);;
       divisions = std::min(2 * divisions, most)) {
    const auto grid = MakeGrid(space, obstacles, divisions, options.max_cells);
    if (!grid) break;
    const bool finest = divisions >= most;
    Index from(static_cast<std::size_t>(space.dimension()));
    for (int i = 0; i < space.dimension(); ++i) {
      from[static_cast<std::size_t>(i)] = std::clamp(
          static_cast<long>(std::floor((start[i] - space.lower[i]) / grid->cell()[i])), 0L,
          grid->count(i) - 1);
    }
    const std::size_t k = grid->Linear(from);
    const auto [lo, hi] = CellsInside(*grid, space, target);
    bool none = false;
    for (std::size_t i = 0; i < lo.size(); ++i) none = none || lo[i] > hi[i];
    // A blocked start cell, or a target that holds no whole cell of this grid: a finer one may
    // do.
    if (grid->free(k) && !none) {
      const auto path = AStar(*grid, k, lo, hi);
      if (!path.empty()) return Simplify(*grid, path, start, options);
    }
    if (finest) break;
  }
  return std::nullopt;
}

}  // namespace funnelras::internal
