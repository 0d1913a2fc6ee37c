// A SCOTS-style winning domain on the cells of a where-it-works map, to set the map against
// what a symbolic controller wins on the same arena and the same grid. Usage:
//   build/bench/winning_domain SCENARIO.json MAP.json [SPEED] [TAU]
// The abstraction (as SCOTS builds one, written here apart from the engine's synthesis): the
// map's n × n cells over x1, x2; the robot as the single integrator ẋ = u that the paper's
// omnidirectional model is once its invertible g is inverted, with |u_i| <= SPEED (default 1)
// from a 5 × 5 grid of inputs held for TAU seconds (default 0.2). A cell's successors under u
// are the cells its box, shifted by u·TAU, overlaps; the move is safe when the box swept along
// the way stays in the arena the synthesizer works in (Problem::arena(): obstacles grown by the
// robot's radius plus the clearance, the state space shrunk by the radius). The winning domain
// is the least fixed point W = T ∪ {c : some safe u has every successor in W}, T the cells
// inside the target (which u = 0 keeps there: stay). A cell wins when every state in it does;
// the map's cell succeeds when Algorithm 1 succeeds from its centre.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "funnelras/codec.h"
#include "funnelras/problem.h"

namespace {

using funnelras::Problem;
using funnelras::Vector;

std::string Read(const char* path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(std::string("cannot read ") + path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

struct Grid {
  int n = 0;
  double lower[2] = {0, 0}, size[2] = {0, 0};  // the lower corner, a cell's sides
  double Centre(int k, int i) const { return lower[k] + (i + 0.5) * size[k]; }
};

// The smallest signed distance from `p` to the arena's obstacles (large without any).
double Distance(const Problem& problem, double x, double y) {
  Vector p(2);
  p << x, y;
  double d = 1e300;
  for (const auto& o : problem.arena().obstacles) d = std::min(d, o.shape->SignedDistance(p));
  return d;
}

// Whether the cell's box moved by (dx, dy) sweeps only free space inside the state space: the
// box's half-diagonal plus half the sampling step clear of every obstacle at points of the
// centre's segment no farther apart than a quarter of the smaller side.
bool SafeMove(const Problem& problem, const Grid& g, int col, int row, double dx, double dy) {
  const double hx = g.size[0] / 2, hy = g.size[1] / 2;
  const double x0 = g.Centre(0, col), y0 = g.Centre(1, row);
  const auto& space = problem.arena().state_space;
  for (const double t : {0.0, 1.0}) {  // the space is a box: the end boxes bound the sweep
    if (x0 + t * dx - hx < space.lower[0] || x0 + t * dx + hx > space.upper[0] ||
        y0 + t * dy - hy < space.lower[1] || y0 + t * dy + hy > space.upper[1]) {
      return false;
    }
  }
  const double step = std::min(g.size[0], g.size[1]) / 4;
  const int samples = 1 + static_cast<int>(std::ceil(std::hypot(dx, dy) / step));
  const double margin = std::hypot(hx, hy) + step / 2;
  for (int k = 0; k <= samples; ++k) {
    const double t = static_cast<double>(k) / samples;
    if (Distance(problem, x0 + t * dx, y0 + t * dy) <= margin) return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: winning_domain SCENARIO.json MAP.json [SPEED] [TAU]\n";
    return 2;
  }
  const double speed = argc > 3 ? std::stod(argv[3]) : 1.0;
  const double tau = argc > 4 ? std::stod(argv[4]) : 0.2;
  const Problem problem = funnelras::codec::ProblemFromJson(funnelras::codec::ParseJson(Read(argv[1])));
  const nlohmann::json map = funnelras::codec::ParseJson(Read(argv[2]));
  if (map["grid"]["components"] != nlohmann::json::array({0, 1})) {
    std::cerr << "winning_domain: the map must span components [0, 1]\n";
    return 2;
  }
  Grid g;
  g.n = map["grid"]["n"];
  for (std::size_t k = 0; k < 2; ++k) {
    g.lower[k] = map["grid"]["lower"][k];
    g.size[k] = (map["grid"]["upper"][k].get<double>() - g.lower[k]) / g.n;
  }
  const int n = g.n;
  const auto& target = problem.scenario().target.box;
  std::vector<char> win(static_cast<std::size_t>(n * n), 0);
  for (int row = 0; row < n; ++row) {
    for (int col = 0; col < n; ++col) {
      const bool inside = g.Centre(0, col) - g.size[0] / 2 >= target.lower[0] &&
                          g.Centre(0, col) + g.size[0] / 2 <= target.upper[0] &&
                          g.Centre(1, row) - g.size[1] / 2 >= target.lower[1] &&
                          g.Centre(1, row) + g.size[1] / 2 <= target.upper[1];
      win[static_cast<std::size_t>(row * n + col)] =
          inside && SafeMove(problem, g, col, row, 0, 0) ? 1 : 0;
    }
  }
  // Per cell and input, the successors' range of columns and rows (empty when the move is unsafe).
  struct Move { int c0, c1, r0, r1; };
  std::vector<double> levels;
  for (int k = -2; k <= 2; ++k) levels.push_back(speed * k / 2);
  std::vector<std::vector<Move>> moves(static_cast<std::size_t>(n * n));
  for (int row = 0; row < n; ++row) {
    for (int col = 0; col < n; ++col) {
      for (const double ux : levels) {
        for (const double uy : levels) {
          if (ux == 0 && uy == 0) continue;
          const double dx = ux * tau, dy = uy * tau;
          if (!SafeMove(problem, g, col, row, dx, dy)) continue;
          const double x = g.Centre(0, col) + dx, y = g.Centre(1, row) + dy;
          const auto cell = [&](double v, int k) {
            return static_cast<int>(std::floor((v - g.lower[k]) / g.size[k]));
          };
          const double e = 1e-9;
          Move m{cell(x - g.size[0] / 2 + e, 0), cell(x + g.size[0] / 2 - e, 0),
                 cell(y - g.size[1] / 2 + e, 1), cell(y + g.size[1] / 2 - e, 1)};
          if (m.c0 < 0 || m.r0 < 0 || m.c1 >= n || m.r1 >= n) continue;
          moves[static_cast<std::size_t>(row * n + col)].push_back(m);
        }
      }
    }
  }
  for (bool grew = true; grew;) {
    grew = false;
    for (int c = 0; c < n * n; ++c) {
      if (win[static_cast<std::size_t>(c)]) continue;
      for (const Move& m : moves[static_cast<std::size_t>(c)]) {
        bool all = true;
        for (int r = m.r0; r <= m.r1 && all; ++r) {
          for (int q = m.c0; q <= m.c1 && all; ++q) all = win[static_cast<std::size_t>(r * n + q)] != 0;
        }
        if (all) {
          win[static_cast<std::size_t>(c)] = 1;
          grew = true;
          break;
        }
      }
    }
  }
  int free_cells = 0, map_ok = 0, abs_ok = 0, both = 0, map_only = 0, abs_only = 0;
  int map_only_touching = 0, abs_only_stopped = 0;  // why they differ
  const auto& cells = map["cells"];
  for (int c = 0; c < n * n; ++c) {
    const std::string status = cells[static_cast<std::size_t>(c)]["status"];
    if (status == "rejected") continue;
    ++free_cells;
    const bool a = status == "success", b = win[static_cast<std::size_t>(c)] != 0;
    map_ok += a;
    abs_ok += b;
    both += a && b;
    map_only += a && !b;
    abs_only += b && !a;
    if (a && !b && !SafeMove(problem, g, c % n, c / n, 0, 0)) ++map_only_touching;
    if (b && !a && status == "stopped") ++abs_only_stopped;
  }
  const auto share = [free_cells](int k) { return 100.0 * k / std::max(1, free_cells); };
  std::printf("grid %d x %d, |u_i| <= %g, tau %g s; %d cells whose centre is a usable start\n", n,
              n, speed, tau, free_cells);
  std::printf("map (Algorithm 1 from the centre) succeeds: %d (%.1f%%)\n", map_ok, share(map_ok));
  std::printf("abstraction's winning domain:              %d (%.1f%%)\n", abs_ok, share(abs_ok));
  std::printf("both %d, map only %d, winning domain only %d\n", both, map_only, abs_only);
  std::printf("map only with the cell's box not clear (its centre is): %d of %d\n",
              map_only_touching, map_only);
  std::printf("winning domain only where the map's cell was stopped by its budget: %d of %d\n",
              abs_only_stopped, abs_only);
  return 0;
}
