#include "arenas.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "funnelras/synthesize.h"
#include "test_util.h"

namespace funnelras::arenas {

std::uint64_t SplitMix64::Next() {
  std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

namespace {

using testing::Vec;

std::string Id(const char* prefix, int j) { return std::string(prefix).append(std::to_string(j)); }

/// Start on the left, target on the right, obstacles in between (2-D, omnidirectional robot).
Scenario Base(SplitMix64& rng) {
  Scenario s = testing::EmptyArena(Vec({0, 0}), Vec({1, 1}), Vec({0, 0, 0}));
  const double tx = rng.Uniform(3.8, 4.4);
  const double ty = rng.Uniform(0.3, 4.2);
  s.target.box = {Vec({tx, ty}), Vec({tx + 0.5, ty + 0.5})};
  const double sx = rng.Uniform(0.3, 1.0);
  const double sy = rng.Uniform(0.3, 4.7);
  s.starts = {Vec({sx, sy, 0.0})};
  return s;
}

Scenario Boxes(SplitMix64& rng) {
  Scenario s = Base(rng);
  const int count = static_cast<int>(rng.Uniform(3, 8));
  for (int j = 0; j < count; ++j) {
    const double x = rng.Uniform(1.3, 3.2);
    const double y = rng.Uniform(0.2, 4.0);
    const double w = rng.Uniform(0.2, 0.6);
    const double h = rng.Uniform(0.3, 1.2);
    s.obstacles.push_back(testing::BoxObstacle(Id("box", j), Vec({x, y}), Vec({x + w, y + h})));
  }
  return s;
}

Scenario Discs(SplitMix64& rng) {
  Scenario s = Base(rng);
  const int count = static_cast<int>(rng.Uniform(3, 8));
  for (int j = 0; j < count; ++j) {
    const double x = rng.Uniform(1.5, 3.3);
    const double y = rng.Uniform(0.5, 4.5);
    const double r = rng.Uniform(0.2, 0.5);
    s.obstacles.push_back(testing::BallObstacle(Id("disc", j), Vec({x, y}), r));
  }
  return s;
}

/// Walls touching the lower or the upper face, as in the paper's figure.
Scenario Walls(SplitMix64& rng) {
  Scenario s = Base(rng);
  const int count = static_cast<int>(rng.Uniform(2, 4));
  for (int j = 0; j < count; ++j) {
    const double x = 1.3 + 0.8 * j + rng.Uniform(0.0, 0.5);
    const double length = rng.Uniform(2.0, 3.2);
    const bool from_bottom = (j % 2 == 0) == (rng.Unit() < 0.5);
    s.obstacles.push_back(testing::BoxObstacle(Id("wall", j),
                                               Vec({x, from_bottom ? 0.0 : 5.0 - length}),
                                               Vec({x + 0.25, from_bottom ? length : 5.0})));
  }
  return s;
}

/// A corridor: two walls from both faces leaving a gap, plus a block beyond it.
Scenario Corridors(SplitMix64& rng) {
  Scenario s = Base(rng);
  const double x = rng.Uniform(1.6, 2.6);
  const double gap = rng.Uniform(0.8, 1.6);
  const double y = rng.Uniform(0.8, 4.2 - gap);
  s.obstacles.push_back(testing::BoxObstacle("lower", Vec({x, 0.0}), Vec({x + 0.3, y})));
  s.obstacles.push_back(testing::BoxObstacle("upper", Vec({x, y + gap}), Vec({x + 0.3, 5.0})));
  const double bx = x + rng.Uniform(0.6, 1.0);
  const double by = rng.Uniform(1.0, 3.5);
  s.obstacles.push_back(testing::BoxObstacle("block", Vec({bx, by}), Vec({bx + 0.3, by + 0.5})));
  return s;
}

/// The position (constrained components) of a full omnidirectional state.
Eigen::Vector2d Position(const Vector& x) { return {x[0], x[1]}; }

/// Arc length along a trajectory's samples, to place things by the fraction of the way.
std::vector<double> ArcLength(const Trajectory& path) {
  std::vector<double> length(path.size(), 0.0);
  for (std::size_t k = 1; k < path.size(); ++k) {
    length[k] = length[k - 1] + (Position(path.x[k]) - Position(path.x[k - 1])).norm();
  }
  return length;
}

/// The sample a fraction of the way along a path.
std::size_t SampleAt(const Trajectory& path, const std::vector<double>& length, double fraction) {
  const auto it = std::lower_bound(length.begin(), length.end(), fraction * length.back());
  return std::min(static_cast<std::size_t>(it - length.begin()), path.size() - 1);
}

/// The paper's own Tasks 1 and 3 drawn at random: `count` blocks centred near the path the
/// closed loop takes with no obstacle (simulated first), as Task 1's block and Task 3's two
/// blocks sit on it.
Generator BlocksOnThePath(int count) {
  return [count](SplitMix64& rng) {
    Scenario s = Base(rng);
    const Trajectory path = Synthesize(s).runs[0].trajectory;
    const std::vector<double> length = ArcLength(path);
    for (int j = 0; j < count; ++j) {
      const double along = count == 1 ? rng.Uniform(0.3, 0.6) : rng.Uniform(0.2, 0.35) + 0.3 * j;
      const double dx = rng.Uniform(-0.15, 0.15);
      const double dy = rng.Uniform(-0.15, 0.15);
      const Vector centre = path.x[SampleAt(path, length, along)].head(2) + Vec({dx, dy});
      const double half = 0.5 * rng.Uniform(0.4, 1.0);
      s.obstacles.push_back(
          testing::BoxObstacle(Id("block", j), centre.array() - half, centre.array() + half));
    }
    return s;
  };
}

/// An n-D single integrator from one corner region to the other with hypercubes between.
Generator Cubes(int n) {
  return [n](SplitMix64& rng) {
    Scenario s;
    s.model.kind = "single_integrator";
    s.model.dimension = n;
    s.state_space = {Vector::Zero(n), Vector::Constant(n, 5.0)};
    Vector lo(n), start(n);
    for (int i = 0; i < n; ++i) {
      lo[i] = rng.Uniform(3.6, 4.3);
      start[i] = rng.Uniform(0.4, 1.2);
    }
    s.target.box = {lo, lo + Vector::Constant(n, 0.5)};
    s.starts = {start};
    s.params.funnel.rho_inf = 0.04;
    const int count = static_cast<int>(rng.Uniform(2, 6));
    for (int j = 0; j < count; ++j) {
      Vector c(n);
      for (int i = 0; i < n; ++i) c[i] = rng.Uniform(1.5, 3.0);
      const double side = rng.Uniform(0.4, 0.9);
      s.obstacles.push_back(testing::BoxObstacle(Id("cube", j), c, c + Vector::Constant(n, side)));
    }
    return s;
  };
}

/// A w × h box with one corner at `corner`, lying in the quadrant on the `normal` side of a
/// path through `corner - offset · normal` with direction ⟂ normal: both of the box's edges at
/// that corner point away from the path, so near the corner only the corner comes close.
/// Clipped to the 5 × 5 arena; nothing when the clipped box is a sliver.
std::optional<Obstacle> CornerBox(std::string id, const Eigen::Vector2d& corner,
                                  const Eigen::Vector2d& normal, double w, double h,
                                  SplitMix64& rng) {
  // An axis-aligned path leaves one sign free: either way the box edge runs beside the path.
  const auto sign = [&rng](double c) {
    if (std::abs(c) > 1e-9) return c > 0.0 ? 1.0 : -1.0;
    return rng.Unit() < 0.5 ? -1.0 : 1.0;
  };
  const Eigen::Vector2d far = corner + Eigen::Vector2d(sign(normal.x()) * w, sign(normal.y()) * h);
  Vector lower = corner.cwiseMin(far).cwiseMax(Eigen::Vector2d::Zero());
  Vector upper = corner.cwiseMax(far).cwiseMin(Eigen::Vector2d::Constant(5.0));
  if (!((upper - lower).array() > 0.05).all()) return std::nullopt;
  return testing::BoxObstacle(std::move(id), std::move(lower), std::move(upper));
}

/// The unit normal of a path at sample k (the velocity turned by ±90°, sign drawn).
Eigen::Vector2d Normal(const Trajectory& path, std::size_t k, SplitMix64& rng) {
  Eigen::Vector2d d = Position(path.xdot[k]);
  if (!(d.norm() > 0.0)) d = {1.0, 0.0};
  d.normalize();
  const Eigen::Vector2d n(-d.y(), d.x());
  return rng.Unit() < 0.5 ? n : Eigen::Vector2d(-n);
}

/// A box whose corner lies on, or within 1e-3 of, the path the closed loop takes with no
/// obstacle: the configuration of paper-fig's start T3, whose free path x + y = 5 runs exactly
/// through wall-2's corner (3, 2). A quarter of the draws put the corner on the path (to the
/// engine's integration accuracy), the rest up to 1e-3 to either side of it.
Scenario CornerGraze(SplitMix64& rng) {
  Scenario s = Base(rng);
  const Trajectory path = Synthesize(s).runs[0].trajectory;
  const std::vector<double> length = ArcLength(path);
  for (int attempt = 0; attempt < 16; ++attempt) {
    const std::size_t k = SampleAt(path, length, rng.Uniform(0.25, 0.7));
    const Eigen::Vector2d n = Normal(path, k, rng);
    const double offset = rng.Unit() < 0.25 ? 0.0 : rng.Uniform(-1e-3, 1e-3);
    const double w = rng.Uniform(0.3, 1.2);
    const double h = rng.Uniform(0.3, 1.2);
    auto box = CornerBox("graze", Position(path.x[k]) + offset * n, n, w, h, rng);
    if (box) {
      s.obstacles.push_back(std::move(*box));
      return s;
    }
  }
  return s;  // no room for a box: an empty arena, still a valid draw
}

bool Overlap(const Box& a, const Box& b) {
  return !((a.upper.array() < b.lower.array()).any() || (b.upper.array() < a.lower.array()).any());
}

/// A task1-like arena solved with k = 0.001, plus a small box with a corner 1e-3 to 2e-2 from
/// the solution's trajectory at its fastest sample, which lies on a steep circumvent edge
/// (MATH.md: with k = 0.001 the bound rises within ≈ 4.5 k r, and the state follows at speeds
/// near 1,000). A graze there is the case dense sampling misses.
Scenario SteepEdge(SplitMix64& rng) {
  const Generator task1_like = BlocksOnThePath(1);
  for (int attempt = 0;; ++attempt) {
    Scenario s = task1_like(rng);
    s.params.circumvent.smoothness = 0.001;
    if (!Validate(s).empty() || StartProblem(s, 0)) continue;
    const RunResult run = Synthesize(s).runs[0];
    if (run.status != RunStatus::kSuccess || run.circumvents.empty()) {
      if (attempt < 64) continue;
      return s;  // the family's generator must end; a plain task1-like arena is still valid
    }
    const Trajectory& path = run.trajectory;
    std::size_t fastest = 0;
    for (std::size_t k = 0; k < path.size(); ++k) {
      if (Position(path.xdot[k]).norm() > Position(path.xdot[fastest]).norm()) fastest = k;
    }
    const Eigen::Vector2d n = Normal(path, fastest, rng);
    const double offset = rng.Uniform(1e-3, 2e-2);
    const double w = rng.Uniform(0.1, 0.3);
    const double h = rng.Uniform(0.1, 0.3);
    auto box = CornerBox("edge", Position(path.x[fastest]) + offset * n, n, w, h, rng);
    if (!box || Overlap(box->shape->BoundingBox(), s.obstacles[0].shape->BoundingBox())) {
      if (attempt < 64) continue;
      return s;
    }
    s.obstacles.push_back(std::move(*box));
    return s;
  }
}

}  // namespace

Scenario PropertyArena(SplitMix64& rng, int index) {
  const auto u = [](SplitMix64& r) { return r.Unit(); };
  Scenario s;
  s.name = std::string("random-").append(std::to_string(index));
  s.state_space = {Vec({0.0, 0.0}), Vec({5.0, 5.0})};
  const double tx = 0.5 + 3.8 * u(rng), ty = 0.5 + 3.8 * u(rng);
  s.target.box = {Vec({tx, ty}), Vec({tx + 0.5, ty + 0.5})};
  const int count = 1 + static_cast<int>(u(rng) * 4);
  for (int j = 0; j < count; ++j) {
    const std::string id = std::string("o").append(std::to_string(j));
    if (u(rng) < 0.5) {
      const double x = 0.3 + 4.0 * u(rng), y = 0.3 + 4.0 * u(rng);
      const double w = 0.2 + 0.8 * u(rng), h = 0.2 + 0.8 * u(rng);
      s.obstacles.push_back(testing::BoxObstacle(id, Vec({x, y}), Vec({std::min(x + w, 5.0),
                                                                       std::min(y + h, 5.0)})));
    } else {
      s.obstacles.push_back(
          testing::BallObstacle(id, Vec({0.5 + 4.0 * u(rng), 0.5 + 4.0 * u(rng)}),
                                0.15 + 0.4 * u(rng)));
    }
  }
  s.starts = {Vec({0.2 + 4.6 * u(rng), 0.2 + 4.6 * u(rng), 0.0})};
  s.params.algorithm.seed = static_cast<std::uint64_t>(index);
  s.params.algorithm.max_iterations = 20;
  s.params.algorithm.restarts = 2;
  return s;
}

namespace {

/// The maze families' common arena: 10 × 10, start (0.5, 0.5), target [8.6, 9.6]².
Scenario MazeBase() {
  Scenario s = testing::EmptyArena(Vec({8.6, 8.6}), Vec({9.6, 9.6}), Vec({0.5, 0.5, 0.0}));
  s.state_space = {Vec({0, 0}), Vec({10, 10})};
  s.params.algorithm.strategy = Strategy::kSearch;
  return s;
}

constexpr double kWall = 0.2;

void AddWall(Scenario& s, double x0, double y0, double x1, double y1) {
  s.obstacles.push_back(testing::BoxObstacle(Id("wall-", static_cast<int>(s.obstacles.size()) + 1),
                                             Vec({x0, y0}), Vec({x1, y1})));
}

Scenario MazeCorridors(SplitMix64& rng) {
  Scenario s = MazeBase();
  const int count = static_cast<int>(rng.Uniform(4, 8));
  const double step = 9.0 / (count + 1);
  for (int j = 0; j < count; ++j) {
    const double x = 0.8 + step * (j + 1) + rng.Uniform(-0.2, 0.2);
    const double gap = rng.Uniform(0.8, 2.0);
    if (j % 2 == 0) {
      AddWall(s, x, 0.0, x + kWall, 10.0 - gap);
    } else {
      AddWall(s, x, gap, x + kWall, 10.0);
    }
  }
  const int stubs = static_cast<int>(rng.Uniform(0, 7));
  for (int j = 0; j < stubs; ++j) {
    const double x = rng.Uniform(1.5, 8.0);
    const double y = rng.Uniform(1.5, 8.0);
    AddWall(s, x, y, x + rng.Uniform(0.5, 1.0), y + kWall);
  }
  return s;
}

Scenario MazeRooms(SplitMix64& rng) {
  Scenario s = MazeBase();
  const double side = 10.0 / 3.0;
  // Walls along x = side·i (vertical) and y = side·i (horizontal), one segment per room edge.
  for (int i = 1; i <= 2; ++i) {
    for (int cell = 0; cell < 3; ++cell) {
      for (bool vertical : {true, false}) {
        const double at = side * i - 0.5 * kWall;
        const double from = side * cell;
        const double to = side * (cell + 1);
        const bool closed = rng.Unit() < 0.2;
        const double door = rng.Uniform(0.6, 1.2);
        const double where = rng.Uniform(from + 0.3, to - 0.3 - door);
        const auto segment = [&](double a, double b) {
          if (b - a < 1e-9) return;
          if (vertical) {
            AddWall(s, at, a, at + kWall, b);
          } else {
            AddWall(s, a, at, b, at + kWall);
          }
        };
        if (closed) {
          segment(from, to);
        } else {
          segment(from, where);
          segment(where + door, to);
        }
      }
    }
  }
  return s;
}

Scenario MazeRandom(SplitMix64& rng) {
  Scenario s = MazeBase();
  while (s.obstacles.size() < 15) {
    const double length = rng.Uniform(1.5, 5.0);
    const bool vertical = rng.Unit() < 0.5;
    const double x = rng.Uniform(0.0, 10.0 - (vertical ? kWall : length));
    const double y = rng.Uniform(0.0, 10.0 - (vertical ? length : kWall));
    const double x1 = x + (vertical ? kWall : length), y1 = y + (vertical ? length : kWall);
    // Off the start's and the target's squares.
    const auto meets = [&](double ax, double ay, double bx, double by) {
      return x < bx && ax < x1 && y < by && ay < y1;
    };
    if (meets(0.0, 0.0, 1.2, 1.2) || meets(8.3, 8.3, 10.0, 10.0)) continue;
    AddWall(s, x, y, x1, y1);
  }
  return s;
}

/// A square spiral of walls around the arena's middle, its target in the dead end at its
/// centre: the way in winds ring by ring from the spiral's open outer end.
Scenario MazeSpiral(SplitMix64& rng) {
  Scenario s = MazeBase();
  const double pitch = rng.Uniform(1.4, 1.7);  // from one wall's line to the next
  const int segments = static_cast<int>(rng.Uniform(6, 9));
  const double cx = rng.Uniform(4.8, 5.2), cy = rng.Uniform(4.8, 5.2);
  // One of the eight turns and mirrors of the square, so the way in starts on any side.
  const bool swap = rng.Unit() < 0.5;
  const double sx = rng.Unit() < 0.5 ? -1.0 : 1.0, sy = rng.Unit() < 0.5 ? -1.0 : 1.0;
  const auto place = [&](double u, double v) {
    return Vec({cx + sx * pitch * (swap ? v : u), cy + sy * pitch * (swap ? u : v)});
  };
  // The wall line turns left after segments of 1, 1, 2, 2, 3, 3, … pitches.
  double u = 0.0, v = 0.0;
  const double du[4] = {1, 0, -1, 0}, dv[4] = {0, 1, 0, -1};
  for (int j = 0; j < segments; ++j) {
    const double length = j / 2 + 1;
    const double nu = u + du[j % 4] * length, nv = v + dv[j % 4] * length;
    const Vector a = place(u, v), b = place(nu, nv);
    AddWall(s, std::min(a[0], b[0]) - 0.5 * kWall, std::min(a[1], b[1]) - 0.5 * kWall,
            std::max(a[0], b[0]) + 0.5 * kWall, std::max(a[1], b[1]) + 0.5 * kWall);
    u = nu;
    v = nv;
  }
  // The dead end between the first wall and the third, a pitch wide and high.
  const Vector centre = place(0.5, 0.5);
  s.target.box = {centre.array() - 0.5, centre.array() + 0.5};
  return s;
}

}  // namespace

const std::vector<Family>& MazeFamilies() {
  static const std::vector<Family> families = {
      {"maze-corridors", MazeCorridors},
      {"maze-rooms", MazeRooms},
      {"maze-random", MazeRandom},
      {"maze-spiral", MazeSpiral},
  };
  return families;
}

const std::vector<Family>& Families() {
  static const std::vector<Family> families = {
      {"boxes", Boxes},
      {"discs", Discs},
      {"walls", Walls},
      {"corridors", Corridors},
      {"cubes-3d", Cubes(3)},
      {"cubes-4d", Cubes(4)},
      {"task1-like", BlocksOnThePath(1)},
      {"task3-like", BlocksOnThePath(2)},
      {"corner-graze", CornerGraze},
      {"steep-edge", SteepEdge},
  };
  return families;
}

const Family& FamilyNamed(const std::string& name) {
  for (const Family& family : Families()) {
    if (family.name == name) return family;
  }
  throw std::invalid_argument("unknown arena family \"" + name + "\"");
}

Scenario DrawValid(const Family& family, SplitMix64& rng) {
  while (true) {
    Scenario s = family.generate(rng);
    if (Validate(s).empty() && !StartProblem(s, 0)) {
      s.name = family.name;
      return s;
    }
  }
}

}  // namespace funnelras::arenas
