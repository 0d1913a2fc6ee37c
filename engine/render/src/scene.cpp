#include "scene.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <numbers>
#include <string>
#include <utility>

#include "font.h"
#include "funnelras/geometry.h"
#include "funnelras/model.h"

namespace funnelras::render::internal {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;
using Eigen::Vector4d;

struct Color {
  float r, g, b, a;
};

Color WithAlpha(Color c, float a) { return {c.r, c.g, c.b, a}; }
Color Mix(Color c, Color d, float k) {
  return {c.r + (d.r - c.r) * k, c.g + (d.g - c.g) * k, c.b + (d.b - c.b) * k,
          c.a + (d.a - c.a) * k};
}

// The paper's Fig. 2 names T1 blue, T2 green, T3 magenta; further runs continue the cycle.
constexpr Color kRunColors[] = {
    {0.12F, 0.30F, 0.85F, 1.0F}, {0.10F, 0.62F, 0.20F, 1.0F}, {0.80F, 0.15F, 0.75F, 1.0F},
    {0.95F, 0.50F, 0.05F, 1.0F}, {0.05F, 0.65F, 0.70F, 1.0F}, {0.55F, 0.35F, 0.15F, 1.0F},
    {0.45F, 0.20F, 0.80F, 1.0F}, {0.40F, 0.40F, 0.40F, 1.0F}};
constexpr Color kObstacle = {0.50F, 0.53F, 0.60F, 1.0F};
constexpr Color kObstacleEdge = {0.22F, 0.24F, 0.28F, 1.0F};
constexpr Color kTarget = {0.98F, 0.72F, 0.15F, 0.38F};
constexpr Color kTargetEdge = {0.80F, 0.52F, 0.02F, 0.9F};
constexpr Color kFloor = {0.93F, 0.94F, 0.96F, 1.0F};
constexpr Color kGrid = {0.80F, 0.82F, 0.86F, 1.0F};
constexpr Color kFrame = {0.70F, 0.72F, 0.76F, 1.0F};
constexpr Color kInk = {0.10F, 0.10F, 0.12F, 1.0F};
constexpr Color kFailed = {0.88F, 0.08F, 0.08F, 1.0F};
constexpr Color kWhite = {1.0F, 1.0F, 1.0F, 1.0F};
constexpr float kTubeAlpha = 0.16F;

Color RunColor(std::size_t index) {
  return kRunColors[index % (sizeof kRunColors / sizeof kRunColors[0])];
}

double Radians(double degrees) { return degrees * std::numbers::pi / 180.0; }

// 1, 2 or 5 times a power of ten, near range / count.
double NiceStep(double range, int count) {
  if (!(range > 0.0) || !std::isfinite(range)) return 1.0;
  const double raw = range / count;
  const double power = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / power;
  const double nice = f < 1.5 ? 1.0 : (f < 3.5 ? 2.0 : (f < 7.5 ? 5.0 : 10.0));
  return nice * power;
}

std::string TickLabel(double value, double step) {
  char buffer[32];
  int decimals = 0;
  while (decimals < 6 && std::fabs(step * std::pow(10.0, decimals) -
                                   std::round(step * std::pow(10.0, decimals))) > 1e-6) {
    ++decimals;
  }
  if (std::fabs(value) < step * 1e-6) value = 0.0;  // no "-0"
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  return buffer;
}

std::vector<std::size_t> DrawnRuns(const SynthesisResult& result, const SnapshotOptions& options) {
  std::vector<std::size_t> runs;
  if (options.run) {
    runs.push_back(static_cast<std::size_t>(*options.run));
  } else {
    for (std::size_t k = 0; k < result.runs.size(); ++k) runs.push_back(k);
  }
  return runs;
}

std::vector<std::string> ComponentNames(const ControlAffineModel& model, int constrained) {
  const std::vector<int>& indices = model.constrained();
  std::vector<std::string> names;
  for (int k = 0; k < constrained; ++k) {
    const int index = k < static_cast<int>(indices.size()) ? indices[static_cast<std::size_t>(k)] : k;
    std::string name = "x";  // appended, not "x" + …: GCC 12 warns falsely (-Wrestrict) on that
    name += std::to_string(index + 1);
    names.push_back(std::move(name));
  }
  return names;
}

// Text and line sizes grow with the image so a 4096-pixel snapshot reads like a small one.
struct Sizes {
  int glyph = 2;           // screen pixels per font pixel
  double line = 3.0;       // trajectory width, px
  double thin = 1.2;       // grid, frame, tube edges, px
  double axis = 1.6;       // axis lines, px
  double tick = 7.0;       // tick length, px
  double margin = 56.0;    // room for tick labels and axis names, px
  double legend_width = 0; // px, 0 without a legend
};

Sizes SizesFor(int width, int height) {
  Sizes m;
  const int size = std::min(width, height);
  m.glyph = std::max(1, static_cast<int>(std::lround(size / 384.0)));
  const double k = std::max(0.5, size / 768.0);
  m.line = std::max(1.5, 3.0 * k);
  m.thin = std::max(1.0, 1.2 * k);
  m.axis = std::max(1.0, 1.6 * k);
  m.tick = std::max(3.0, 7.0 * k);
  m.margin = 4.0 * kGlyphRows * m.glyph;
  return m;
}

struct LegendEntry {
  enum Kind { kRun, kSwatch, kTitle } kind;
  std::string text;
  Color color;
  std::size_t run = 0;
  bool failed = false;
};

std::vector<LegendEntry> LegendEntries(const Scenario& scenario, const SynthesisResult& result,
                                       const std::vector<std::size_t>& runs, bool has_target) {
  std::vector<LegendEntry> entries;
  if (!scenario.name.empty()) {
    std::string title = scenario.name.substr(0, 24);
    // Capitals throughout: the font's lowercase x and t are for the axis names.
    for (char& c : title) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    entries.push_back({LegendEntry::kTitle, title, kInk});
  }
  for (std::size_t k : runs) {
    const RunResult& run = result.runs[k];
    std::string text = "RUN " + std::to_string(k) + " ";
    switch (run.status) {
      case RunStatus::kSuccess: text += "SUCCESS"; break;
      case RunStatus::kFailed:
      case RunStatus::kStopped: text += "FAILED"; break;
      case RunStatus::kRejected: text += "REJECTED"; break;
    }
    entries.push_back({LegendEntry::kRun, text, RunColor(k), k, run.status != RunStatus::kSuccess});
  }
  entries.push_back({LegendEntry::kSwatch, "FUNNEL", WithAlpha(RunColor(runs.empty() ? 0 : runs[0]), 0.35F)});
  if (has_target) entries.push_back({LegendEntry::kSwatch, "TARGET", kTarget});
  if (!scenario.obstacles.empty()) entries.push_back({LegendEntry::kSwatch, "OBSTACLE", kObstacle});
  return entries;
}

constexpr double kSwatchColumns = 16.0;  // font pixels of the sample line or box before text

double LegendWidth(const std::vector<LegendEntry>& entries, int glyph) {
  int columns = 0;
  for (const auto& entry : entries) {
    const double extra = entry.kind == LegendEntry::kTitle ? 0.0 : kSwatchColumns + 3.0;
    columns = std::max(columns, static_cast<int>(extra) + TextColumns(entry.text));
  }
  return (columns + 8.0) * glyph;
}

// Everything the builders share.
class Builder {
 public:
  Builder(const Problem& problem, const SynthesisResult& result, const SnapshotOptions& options)
      : scenario_(problem.scenario()), model_(problem.model()), result_(result), options_(options) {
    Layout(problem, result, options, &frame_, &geometry_.camera);
    metrics_ = SizesFor(options.width, options.height);
    runs_ = DrawnRuns(result, options);
    names_ = ComponentNames(model_, scenario_.state_space.dimension());
  }

  SceneGeometry Build() {
    Floor();
    Obstacles();
    Target();
    for (std::size_t k : runs_) {
      Tube(k);
      Path(k);
    }
    Axes();
    Legend();
    return std::move(geometry_);
  }

 private:
  const Camera& camera() const { return geometry_.camera; }

  // Pixel (column, row from top) and NDC depth of a world point.
  Vector3d Screen(const Vector3d& world) const {
    const Vector4d clip = camera().view_projection * world.homogeneous();
    const double x = (clip.x() / clip.w() + 1.0) * 0.5 * camera().width;
    const double y = (1.0 - clip.y() / clip.w()) * 0.5 * camera().height;
    return {x, y, clip.z() / clip.w()};
  }

  Vertex ClipVertex(double px, double py, double z, Color c) const {
    const double x = 2.0 * px / camera().width - 1.0;
    const double y = 1.0 - 2.0 * py / camera().height;
    return {{static_cast<float>(x), static_cast<float>(y), static_cast<float>(z), 1.0F},
            {0.0F, 0.0F, 0.0F},
            {c.r, c.g, c.b, c.a}};
  }

  static Vertex WorldVertex(const Vector3d& p, const Vector3d& n, Color c) {
    return {{static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()), 1.0F},
            {static_cast<float>(n.x()), static_cast<float>(n.y()), static_cast<float>(n.z())},
            {c.r, c.g, c.b, c.a}};
  }

  static void Triangle(std::vector<Vertex>* out, const Vertex& a, const Vertex& b,
                       const Vertex& c) {
    out->push_back(a);
    out->push_back(b);
    out->push_back(c);
  }

  // A world quad a b c d (in order round its edge) with one normal.
  static void Quad(std::vector<Vertex>* out, const Vector3d& a, const Vector3d& b,
                   const Vector3d& c, const Vector3d& d, const Vector3d& n, Color color) {
    Triangle(out, WorldVertex(a, n, color), WorldVertex(b, n, color), WorldVertex(c, n, color));
    Triangle(out, WorldVertex(a, n, color), WorldVertex(c, n, color), WorldVertex(d, n, color));
  }

  // A pixel rectangle in the overlay.
  void Rect(double x0, double y0, double x1, double y1, Color c) {
    auto& out = geometry_.overlay;
    Triangle(&out, ClipVertex(x0, y0, 0, c), ClipVertex(x1, y0, 0, c), ClipVertex(x1, y1, 0, c));
    Triangle(&out, ClipVertex(x0, y0, 0, c), ClipVertex(x1, y1, 0, c), ClipVertex(x0, y1, 0, c));
  }

  // Text with its top-left corner at (x, y) pixels.
  void Text(double x, double y, const std::string& text, Color c) {
    const double g = metrics_.glyph;
    for (std::size_t k = 0; k < text.size(); ++k) {
      const Glyph& glyph = GlyphFor(text[k]);
      const double left = x + static_cast<double>(k) * kGlyphAdvance * g;
      for (int row = 0; row < kGlyphRows; ++row) {
        const unsigned bits = glyph[static_cast<std::size_t>(row)];
        for (int col = 0; col < kGlyphColumns; ++col) {
          if ((bits >> static_cast<unsigned>(kGlyphColumns - 1 - col)) & 1U) {
            Rect(left + col * g, y + row * g, left + (col + 1) * g, y + (row + 1) * g, c);
          }
        }
      }
    }
  }
  double TextWidth(const std::string& text) const { return TextColumns(text) * metrics_.glyph; }
  double TextHeight() const { return kGlyphRows * metrics_.glyph; }

  // A thick polyline in screen space: points are (px, py, ndc z). Joins are mitred (the miter
  // limited to twice the half width), so the line keeps its width round bends.
  void Ribbon(std::vector<Vertex>* out, const std::vector<Vector3d>& input, double width,
              Color c, double depth_bias) {
    // Points closer than half a pixel add nothing but noise to the tangents.
    std::vector<Vector3d> p;
    for (const auto& q : input) {
      if (!q.allFinite()) continue;
      if (p.empty() || (q.head<2>() - p.back().head<2>()).norm() > 0.5) p.push_back(q);
    }
    if (p.size() == 1 && input.size() > 1 && (input.back().head<2>() - p[0].head<2>()).norm() > 0) {
      p.push_back(input.back());
    }
    if (p.size() < 2) return;
    const double half = 0.5 * width;
    auto normal = [&](std::size_t a, std::size_t b) -> Vector2d {
      Vector2d d = p[b].head<2>() - p[a].head<2>();
      const double n = d.norm();
      if (n <= 0) return {0, 0};
      return Vector2d(-d.y(), d.x()) / n;
    };
    std::vector<Vector2d> offsets(p.size());
    for (std::size_t k = 0; k < p.size(); ++k) {
      Vector2d n0 = k > 0 ? normal(k - 1, k) : normal(k, k + 1);
      Vector2d n1 = k + 1 < p.size() ? normal(k, k + 1) : n0;
      Vector2d m = n0 + n1;
      if (m.norm() < 1e-9) m = n1;
      m.normalize();
      const double cosine = std::max(0.5, m.dot(n1));
      offsets[k] = m * (half / cosine);
    }
    for (std::size_t k = 0; k + 1 < p.size(); ++k) {
      const Vector3d& a = p[k];
      const Vector3d& b = p[k + 1];
      const Vector2d oa = offsets[k];
      const Vector2d ob = offsets[k + 1];
      const double za = a.z() - depth_bias;
      const double zb = b.z() - depth_bias;
      const Vertex a0 = ClipVertex(a.x() + oa.x(), a.y() + oa.y(), za, c);
      const Vertex a1 = ClipVertex(a.x() - oa.x(), a.y() - oa.y(), za, c);
      const Vertex b0 = ClipVertex(b.x() + ob.x(), b.y() + ob.y(), zb, c);
      const Vertex b1 = ClipVertex(b.x() - ob.x(), b.y() - ob.y(), zb, c);
      Triangle(out, a0, a1, b1);
      Triangle(out, a0, b1, b0);
    }
  }

  std::vector<Vector3d> ScreenPolyline(const std::vector<Vector3d>& world) const {
    std::vector<Vector3d> out;
    out.reserve(world.size());
    for (const auto& w : world) out.push_back(Screen(w));
    return out;
  }

  // Splits a screen polyline into dashes of `on` pixels separated by `off` pixels.
  static std::vector<std::vector<Vector3d>> Dashes(const std::vector<Vector3d>& p, double on,
                                                   double off) {
    std::vector<std::vector<Vector3d>> dashes;
    if (p.size() < 2) return dashes;
    bool drawing = true;
    double left = on;  // pixels left in the current dash or gap
    std::vector<Vector3d> current = {p[0]};
    for (std::size_t k = 0; k + 1 < p.size(); ++k) {
      Vector3d a = p[k];
      const Vector3d b = p[k + 1];
      double length = (b.head<2>() - a.head<2>()).norm();
      while (length > left) {
        const Vector3d cut = a + (b - a) * (left / length);
        if (drawing) {
          current.push_back(cut);
          dashes.push_back(std::move(current));
          current.clear();
        } else {
          current = {cut};
        }
        drawing = !drawing;
        length -= left;
        a = cut;
        left = drawing ? on : off;
      }
      left -= length;
      if (drawing) current.push_back(b);
    }
    if (drawing && current.size() >= 2) dashes.push_back(std::move(current));
    return dashes;
  }

  // The unit outline of a run's marker: circle, diamond, square, triangle.
  static std::vector<Vector2d> MarkerOutline(std::size_t shape) {
    std::vector<Vector2d> outline;
    switch (shape % 4) {
      case 0:
        for (int k = 0; k < 20; ++k) {
          const double a = 2.0 * std::numbers::pi * k / 20.0;
          outline.emplace_back(std::cos(a), std::sin(a));
        }
        break;
      case 1: outline = {{0, -1.25}, {1.25, 0}, {0, 1.25}, {-1.25, 0}}; break;
      case 2: outline = {{-0.9, -0.9}, {0.9, -0.9}, {0.9, 0.9}, {-0.9, 0.9}}; break;
      default: outline = {{0, -1.2}, {1.1, 0.8}, {-1.1, 0.8}}; break;
    }
    return outline;
  }

  // A filled screen-space marker at a world point, with a dark rim: circle, diamond, square,
  // triangle by run.
  void Marker(std::vector<Vertex>* out, const Vector3d& world, std::size_t shape, double radius,
              Color fill, Color rim, double depth_bias) {
    const Vector3d s = Screen(world);
    const std::vector<Vector2d> outline = MarkerOutline(shape);
    auto fan = [&](double r, Color c, double z) {
      for (std::size_t k = 0; k < outline.size(); ++k) {
        const Vector2d& a = outline[k];
        const Vector2d& b = outline[(k + 1) % outline.size()];
        Triangle(out, ClipVertex(s.x(), s.y(), z, c),
                 ClipVertex(s.x() + r * a.x(), s.y() + r * a.y(), z, c),
                 ClipVertex(s.x() + r * b.x(), s.y() + r * b.y(), z, c));
      }
    };
    fan(radius + std::max(1.0, 0.35 * radius), rim, s.z() - depth_bias);
    fan(radius, fill, s.z() - 2.0 * depth_bias);
  }

  // A cross of two strokes at a pixel position, in the overlay.
  void Cross(double x, double y, double size, double width, Color c) {
    const std::vector<Vector3d> a = {{x - size, y - size, 0}, {x + size, y + size, 0}};
    const std::vector<Vector3d> b = {{x - size, y + size, 0}, {x + size, y - size, 0}};
    Ribbon(&geometry_.overlay, a, width + 2.0, kWhite, 0);
    Ribbon(&geometry_.overlay, b, width + 2.0, kWhite, 0);
    Ribbon(&geometry_.overlay, a, width, c, 0);
    Ribbon(&geometry_.overlay, b, width, c, 0);
  }

  Vector3d W(double xi, double xj, double t) const { return frame_.World(xi, xj, t); }
  double LoI() const { return scenario_.state_space.lower[frame_.ci]; }
  double HiI() const { return scenario_.state_space.upper[frame_.ci]; }
  double LoJ() const { return scenario_.state_space.lower[frame_.cj]; }
  double HiJ() const { return scenario_.state_space.upper[frame_.cj]; }

  // The depth offset, in NDC, that keeps lines drawn on a surface in front of it.
  static constexpr double kBias = 0.0015;

  void Floor() {
    const Vector3d up(0, 0, 1);
    const Vector3d none(0, 0, 0);  // a zero normal means unlit
    Quad(&geometry_.lit_opaque, W(LoI(), LoJ(), 0), W(HiI(), LoJ(), 0), W(HiI(), HiJ(), 0),
         W(LoI(), HiJ(), 0), none, kFloor);
    (void)up;
    const double step_i = NiceStep(HiI() - LoI(), 5);
    const double step_j = NiceStep(HiJ() - LoJ(), 5);
    for (double v = std::ceil(LoI() / step_i) * step_i; v <= HiI() + 1e-9; v += step_i) {
      Ribbon(&geometry_.screen_opaque, ScreenPolyline({W(v, LoJ(), 0), W(v, HiJ(), 0)}),
             metrics_.thin, kGrid, kBias);
    }
    for (double v = std::ceil(LoJ() / step_j) * step_j; v <= HiJ() + 1e-9; v += step_j) {
      Ribbon(&geometry_.screen_opaque, ScreenPolyline({W(LoI(), v, 0), W(HiI(), v, 0)}),
             metrics_.thin, kGrid, kBias);
    }
    // The state-space prism X × [0, t_top], as a light wire frame.
    const double t = frame_.t_top;
    Ribbon(&geometry_.screen_opaque,
           ScreenPolyline({W(LoI(), LoJ(), t), W(HiI(), LoJ(), t), W(HiI(), HiJ(), t),
                           W(LoI(), HiJ(), t), W(LoI(), LoJ(), t)}),
           metrics_.thin, kFrame, kBias);
    for (auto [a, b] : {std::pair{LoI(), LoJ()}, std::pair{HiI(), LoJ()}, std::pair{HiI(), HiJ()},
                        std::pair{LoI(), HiJ()}}) {
      Ribbon(&geometry_.screen_opaque, ScreenPolyline({W(a, b, 0), W(a, b, t)}), metrics_.thin,
             kFrame, kBias);
    }
  }

  // A prism over a convex footprint (counter-clockwise, in scenario coordinates) from t = 0 to
  // the top of the axis. `smooth` gives the sides vertex normals (cylinders).
  void Prism(const std::vector<Vector2d>& footprint, bool smooth, Color fill, Color edge,
             bool translucent) {
    auto* faces = translucent ? &geometry_.lit_translucent : &geometry_.lit_opaque;
    auto* lines = translucent ? &geometry_.screen_translucent : &geometry_.screen_opaque;
    const double t0 = 0.0;
    const double t1 = frame_.t_top;
    const std::size_t n = footprint.size();
    Vector2d centroid = Vector2d::Zero();
    for (const auto& p : footprint) centroid += p;
    centroid /= static_cast<double>(n);
    auto outward = [&](const Vector2d& p) {
      Vector3d d(p.x() - centroid.x(), p.y() - centroid.y(), 0);
      return d.normalized();
    };
    for (std::size_t k = 0; k < n; ++k) {
      const Vector2d& a = footprint[k];
      const Vector2d& b = footprint[(k + 1) % n];
      const Vector3d a0 = W(a.x(), a.y(), t0), b0 = W(b.x(), b.y(), t0);
      const Vector3d a1 = W(a.x(), a.y(), t1), b1 = W(b.x(), b.y(), t1);
      if (smooth) {
        const Vector3d na = outward(a), nb = outward(b);
        Triangle(faces, WorldVertex(a0, na, fill), WorldVertex(b0, nb, fill),
                 WorldVertex(b1, nb, fill));
        Triangle(faces, WorldVertex(a0, na, fill), WorldVertex(b1, nb, fill),
                 WorldVertex(a1, na, fill));
      } else {
        const Vector3d side = (b0 - a0).cross(a1 - a0).normalized();
        Quad(faces, a0, b0, b1, a1, side, fill);
      }
    }
    for (double t : {t0, t1}) {
      const Vector3d c = W(centroid.x(), centroid.y(), t);
      for (std::size_t k = 0; k < n; ++k) {
        const Vector2d& a = footprint[k];
        const Vector2d& b = footprint[(k + 1) % n];
        Triangle(faces, WorldVertex(c, Vector3d::UnitZ(), fill),
                 WorldVertex(W(a.x(), a.y(), t), Vector3d::UnitZ(), fill),
                 WorldVertex(W(b.x(), b.y(), t), Vector3d::UnitZ(), fill));
      }
      std::vector<Vector3d> loop;
      for (const auto& p : footprint) loop.push_back(W(p.x(), p.y(), t));
      loop.push_back(loop.front());
      Ribbon(lines, ScreenPolyline(loop), metrics_.thin, edge, kBias);
    }
    if (!smooth) {
      for (const auto& p : footprint) {
        Ribbon(lines, ScreenPolyline({W(p.x(), p.y(), t0), W(p.x(), p.y(), t1)}), metrics_.thin,
               edge, kBias);
      }
    }
  }

  static std::vector<Vector2d> BoxFootprint(double lo_i, double lo_j, double hi_i, double hi_j) {
    return {{lo_i, lo_j}, {hi_i, lo_j}, {hi_i, hi_j}, {lo_i, hi_j}};
  }

  void Obstacles() {
    for (const auto& obstacle : scenario_.obstacles) {
      const Shape& shape = *obstacle.shape;
      switch (shape.kind()) {
        case ShapeKind::kBall: {
          // The shadow of an n-ball on any plane of two axes is the disc of its radius.
          const auto& ball = static_cast<const BallShape&>(shape);
          std::vector<Vector2d> circle;
          for (int k = 0; k < 64; ++k) {
            const double a = 2.0 * std::numbers::pi * k / 64.0;
            circle.emplace_back(ball.center()[frame_.ci] + ball.radius() * std::cos(a),
                                ball.center()[frame_.cj] + ball.radius() * std::sin(a));
          }
          Prism(circle, true, kObstacle, kObstacleEdge, false);
          break;
        }
        case ShapeKind::kPolygon: {
          const auto& polygon = static_cast<const PolygonShape&>(shape);
          std::vector<Vector2d> vertices;
          for (const auto& v : polygon.vertices()) {
            vertices.emplace_back(v[frame_.ci], v[frame_.cj]);
          }
          // Drawn with the components swapped the orientation flips; keep it counter-clockwise.
          if (frame_.ci > frame_.cj) std::reverse(vertices.begin(), vertices.end());
          Prism(vertices, false, kObstacle, kObstacleEdge, false);
          break;
        }
        case ShapeKind::kBox:
        default: {
          const auto [lo_i, hi_i] = shape.Projection(frame_.ci);
          const auto [lo_j, hi_j] = shape.Projection(frame_.cj);
          Prism(BoxFootprint(lo_i, lo_j, hi_i, hi_j), false, kObstacle, kObstacleEdge, false);
          break;
        }
      }
    }
  }

  void Target() {
    const Box& box = scenario_.target.box;
    if (box.dimension() <= std::max(frame_.ci, frame_.cj)) return;
    Prism(BoxFootprint(box.lower[frame_.ci], box.lower[frame_.cj], box.upper[frame_.ci],
                       box.upper[frame_.cj]),
          false, kTarget, kTargetEdge, true);
  }

  // Keeps the tube drawable when a circumvent pushes a bound far out of X.
  double ClampI(double v) const {
    const double pad = 0.05 * (HiI() - LoI());
    return std::clamp(v, LoI() - pad, HiI() + pad);
  }
  double ClampJ(double v) const {
    const double pad = 0.05 * (HiJ() - LoJ());
    return std::clamp(v, LoJ() - pad, HiJ() + pad);
  }

  // The funnel γ of one run: the box [γ_L, γ_U] of the two drawn components over time.
  void Tube(std::size_t k) {
    const Trajectory& tr = result_.runs[k].trajectory;
    const std::size_t n = std::min({tr.t.size(), tr.lower.size(), tr.upper.size()});
    if (n < 2) return;
    const auto ci = static_cast<Eigen::Index>(frame_.ci);
    const auto cj = static_cast<Eigen::Index>(frame_.cj);
    auto usable = [&](std::size_t s) {
      return tr.lower[s].size() > std::max(ci, cj) && tr.upper[s].size() > std::max(ci, cj) &&
             std::isfinite(tr.t[s]) && tr.lower[s].allFinite() && tr.upper[s].allFinite();
    };
    // A ring where the tube has moved visibly since the last one (a hundredth of X's half
    // side, a fiftieth of the time axis): the translucent walls are most of the drawing
    // work, and a ring per sample would redraw the flat start of the funnel hundreds of times.
    const double bound_step = 0.01 * frame_.scale;
    const double time_step = frame_.t_top / 50.0;
    std::vector<std::size_t> samples;
    for (std::size_t s = 0; s < n; ++s) {
      if (!usable(s)) continue;
      if (!samples.empty() && s + 1 < n) {
        const std::size_t last = samples.back();
        const double moved = std::max({std::fabs(tr.lower[s][ci] - tr.lower[last][ci]),
                                       std::fabs(tr.upper[s][ci] - tr.upper[last][ci]),
                                       std::fabs(tr.lower[s][cj] - tr.lower[last][cj]),
                                       std::fabs(tr.upper[s][cj] - tr.upper[last][cj])});
        if (moved < bound_step && tr.t[s] - tr.t[last] < time_step) continue;
      }
      samples.push_back(s);
    }
    if (samples.size() < 2) return;

    auto corners = [&](std::size_t s) {
      const double li = ClampI(tr.lower[s][ci]), ui = ClampI(tr.upper[s][ci]);
      const double lj = ClampJ(tr.lower[s][cj]), uj = ClampJ(tr.upper[s][cj]);
      const double t = tr.t[s];
      return std::array<Vector3d, 4>{W(li, lj, t), W(ui, lj, t), W(ui, uj, t), W(li, uj, t)};
    };
    const Color color = RunColor(k);
    const Color fill = WithAlpha(color, kTubeAlpha);
    std::array<std::vector<Vector3d>, 4> edges;
    auto previous = corners(samples[0]);
    for (int c = 0; c < 4; ++c) edges[static_cast<std::size_t>(c)].push_back(previous[static_cast<std::size_t>(c)]);
    for (std::size_t q = 1; q < samples.size(); ++q) {
      const auto current = corners(samples[q]);
      for (std::size_t c = 0; c < 4; ++c) {
        const std::size_t d = (c + 1) % 4;
        Vector3d normal = (previous[d] - previous[c]).cross(current[c] - previous[c]);
        if (normal.norm() > 1e-12) {
          normal.normalize();
        } else {
          normal = Vector3d::UnitZ();
        }
        Quad(&geometry_.lit_translucent, previous[c], previous[d], current[d], current[c], normal,
             fill);
        edges[c].push_back(current[c]);
      }
      previous = current;
    }
    const Color edge = WithAlpha(color, 0.55F);
    for (const auto& e : edges) {
      Ribbon(&geometry_.screen_translucent, ScreenPolyline(e), metrics_.thin, edge, kBias);
    }
    // Cross-sections at the time ticks show how the funnel closes and where it bends.
    std::size_t q = 0;
    for (double t = frame_.t_step; t < tr.t[samples.back()]; t += frame_.t_step) {
      while (q + 1 < samples.size() && tr.t[samples[q + 1]] < t) ++q;
      const auto section = corners(samples[q]);
      Ribbon(&geometry_.screen_translucent,
             ScreenPolyline({section[0], section[1], section[2], section[3], section[0]}),
             metrics_.thin, WithAlpha(color, 0.45F), kBias);
    }
    // The final box, where the tube ends.
    Ribbon(&geometry_.screen_translucent,
           ScreenPolyline({previous[0], previous[1], previous[2], previous[3], previous[0]}),
           metrics_.thin, edge, kBias);
  }

  void Path(std::size_t k) {
    const RunResult& run = result_.runs[k];
    const auto& tr = run.trajectory;
    const std::size_t n = std::min(tr.t.size(), tr.x.size());
    if (n == 0) return;
    const auto xi = static_cast<Eigen::Index>(StateIndex(frame_.ci));
    const auto xj = static_cast<Eigen::Index>(StateIndex(frame_.cj));
    std::vector<Vector3d> path, shadow;
    for (std::size_t s = 0; s < n; ++s) {
      if (tr.x[s].size() <= std::max(xi, xj)) continue;
      path.push_back(W(tr.x[s][xi], tr.x[s][xj], tr.t[s]));
      shadow.push_back(W(tr.x[s][xi], tr.x[s][xj], 0.0));
    }
    if (path.empty()) return;
    const Color color = RunColor(k);
    const bool failed = run.status != RunStatus::kSuccess;
    // Its shadow on the floor is the path in the plane, as in the paper's 2-D panels.
    Ribbon(&geometry_.screen_opaque, ScreenPolyline(shadow), 0.6 * metrics_.line,
           Mix(color, kWhite, 0.55F), 2.0 * kBias);
    const auto screen = ScreenPolyline(path);
    if (failed) {
      for (const auto& dash : Dashes(screen, 4.0 * metrics_.line, 2.5 * metrics_.line)) {
        Ribbon(&geometry_.screen_opaque, dash, metrics_.line, color, kBias);
      }
    } else {
      Ribbon(&geometry_.screen_opaque, screen, metrics_.line, color, kBias);
    }
    Marker(&geometry_.screen_opaque, path.front(), k, 1.6 * metrics_.line, color, kInk, kBias);
    if (failed) {
      const Vector3d end = Screen(path.back());
      Cross(end.x(), end.y(), 2.2 * metrics_.line, metrics_.line, kFailed);
    }
  }

  // The state component of constrained component c (for reading trajectories).
  int StateIndex(int c) const {
    const std::vector<int>& indices = model_.constrained();
    if (c < static_cast<int>(indices.size())) return indices[static_cast<std::size_t>(c)];
    return c;
  }

  // One axis: its line, ticks and labels on the side away from the scene, and its name.
  // `keep_from` is the point labels keep away from: the floor's centre for the floor's axes,
  // the scene's for the time axis. The origin's label is the first axis's only, so the
  // corner where all three meet reads "0" once.
  void Axis(const Vector3d& from, const Vector3d& to, double lo, double hi, double step,
            const std::string& name, const std::function<Vector3d(double)>& at,
            const Vector3d& keep_from, bool label_origin) {
    const Vector3d a = Screen(from), b = Screen(to);
    Vector2d direction = b.head<2>() - a.head<2>();
    const double length = direction.norm();
    if (length < 24.0) return;  // seen end on (the t axis from the top): nothing to read
    direction /= length;
    Vector2d away(-direction.y(), direction.x());
    const Vector3d mid = Screen(keep_from);
    if (away.dot(0.5 * (a.head<2>() + b.head<2>()) - mid.head<2>()) < 0) away = -away;
    Ribbon(&geometry_.screen_opaque, {a, b}, metrics_.axis, kInk, 2.0 * kBias);
    double label_extent = 0;
    for (double v = std::ceil(lo / step - 1e-9) * step; v <= hi + 1e-9 * step; v += step) {
      const Vector3d s = Screen(at(v));
      const Vector2d tip = s.head<2>() + away * metrics_.tick;
      Ribbon(&geometry_.screen_opaque, {s, Vector3d(tip.x(), tip.y(), s.z())}, metrics_.axis,
             kInk, 2.0 * kBias);
      if (!label_origin && std::fabs(v - lo) < 1e-9 * step) continue;
      const std::string label = TickLabel(v, step);
      const double w = TextWidth(label), h = TextHeight();
      const double extent = 0.5 * (std::fabs(away.x()) * w + std::fabs(away.y()) * h);
      label_extent = std::max(label_extent, 2.0 * extent);
      const Vector2d centre = tip + away * (0.5 * metrics_.tick + extent);
      Text(centre.x() - 0.5 * w, centre.y() - 0.5 * h, label, kInk);
    }
    const double w = TextWidth(name), h = TextHeight();
    const double extent = 0.5 * (std::fabs(away.x()) * w + std::fabs(away.y()) * h);
    const Vector2d centre = 0.5 * (a.head<2>() + b.head<2>()) +
                            away * (1.5 * metrics_.tick + label_extent + 0.8 * h + extent);
    Text(centre.x() - 0.5 * w, centre.y() - 0.5 * h, name, kInk);
  }

  void Axes() {
    const double step_i = NiceStep(HiI() - LoI(), 5);
    const double step_j = NiceStep(HiJ() - LoJ(), 5);
    const std::string name_i = names_[static_cast<std::size_t>(frame_.ci)];
    const std::string name_j = names_[static_cast<std::size_t>(frame_.cj)];
    const double mid_i = 0.5 * (LoI() + HiI()), mid_j = 0.5 * (LoJ() + HiJ());
    const Vector3d floor_centre = W(mid_i, mid_j, 0);
    // The floor's axes run along its edges nearest the eye, so nothing stands in front of
    // their labels; the time axis stands at the floor's leftmost corner on screen.
    const Vector3d& eye = camera().eye_direction;
    const double edge_j = eye.y() > 1e-6 ? HiJ() : LoJ();  // where the x_i axis runs
    const double edge_i = eye.x() > 1e-6 ? HiI() : LoI();  // where the x_j axis runs
    Axis(W(LoI(), edge_j, 0), W(HiI(), edge_j, 0), LoI(), HiI(), step_i, name_i,
         [&](double v) { return W(v, edge_j, 0); }, floor_centre, true);
    Axis(W(edge_i, LoJ(), 0), W(edge_i, HiJ(), 0), LoJ(), HiJ(), step_j, name_j,
         [&](double v) { return W(edge_i, v, 0); }, floor_centre, false);
    double corner_i = LoI(), corner_j = LoJ(), leftmost = 1e300;
    for (double ci : {LoI(), HiI()}) {
      for (double cj : {LoJ(), HiJ()}) {
        const double x = Screen(W(ci, cj, 0)).x();
        if (x < leftmost - 1e-6) {
          leftmost = x;
          corner_i = ci;
          corner_j = cj;
        }
      }
    }
    Axis(W(corner_i, corner_j, 0), W(corner_i, corner_j, frame_.t_top), 0.0, frame_.t_top,
         frame_.t_step, "t", [&](double v) { return W(corner_i, corner_j, v); },
         W(mid_i, mid_j, 0.5 * frame_.t_top), false);
  }

  void Legend() {
    if (metrics_.legend_width <= 0) return;
    const auto entries = LegendEntries(scenario_, result_, runs_, true);
    const double g = metrics_.glyph;
    const double x0 = options_.width - metrics_.legend_width + 2.0 * g;
    double y = 0.5 * metrics_.margin;
    const double row = 2.0 * TextHeight();
    const double swatch = kSwatchColumns * g;
    for (const auto& entry : entries) {
      const double text_x = entry.kind == LegendEntry::kTitle ? x0 : x0 + swatch + 3.0 * g;
      const double cy = y + 0.5 * TextHeight();
      switch (entry.kind) {
        case LegendEntry::kTitle:
          break;
        case LegendEntry::kRun: {
          const std::vector<Vector3d> line = {{x0, cy, 0}, {x0 + swatch, cy, 0}};
          if (entry.failed) {
            for (const auto& dash : Dashes(line, 4.0 * metrics_.line, 2.5 * metrics_.line)) {
              Ribbon(&geometry_.overlay, dash, metrics_.line, entry.color, 0);
            }
            Cross(x0 + 0.8 * swatch, cy, 1.4 * metrics_.line, 0.8 * metrics_.line, kFailed);
          } else {
            Ribbon(&geometry_.overlay, line, metrics_.line, entry.color, 0);
          }
          OverlayMarker(x0 + (entry.failed ? 0.3 : 0.5) * swatch, cy, entry.run,
                        1.4 * metrics_.line, entry.color);
          break;
        }
        case LegendEntry::kSwatch:
          Rect(x0, cy - 0.45 * TextHeight(), x0 + swatch, cy + 0.45 * TextHeight(), entry.color);
          break;
      }
      Text(text_x, y, entry.text, kInk);
      y += row;
    }
  }

  void OverlayMarker(double x, double y, std::size_t shape, double radius, Color fill) {
    // The same shapes as Marker, flat in the overlay.
    std::vector<Vertex> scratch;
    const std::vector<Vector2d> outline = MarkerOutline(shape);
    for (auto [r, c] : {std::pair{radius + std::max(1.0, 0.35 * radius), kInk},
                        std::pair{radius, fill}}) {
      for (std::size_t k = 0; k < outline.size(); ++k) {
        const Vector2d& a = outline[k];
        const Vector2d& b = outline[(k + 1) % outline.size()];
        Triangle(&geometry_.overlay, ClipVertex(x, y, 0, c),
                 ClipVertex(x + r * a.x(), y + r * a.y(), 0, c),
                 ClipVertex(x + r * b.x(), y + r * b.y(), 0, c));
      }
    }
  }

  const Scenario& scenario_;
  const ControlAffineModel& model_;
  const SynthesisResult& result_;
  const SnapshotOptions& options_;
  Frame frame_;
  Sizes metrics_;
  std::vector<std::size_t> runs_;
  std::vector<std::string> names_;
  SceneGeometry geometry_;

 public:
  void set_legend_width(double width) { metrics_.legend_width = width; }
};

// Legend column width for these options (0 when the image is too small to hold one).
double LegendWidthFor(const Scenario& scenario, const SynthesisResult& result,
                      const SnapshotOptions& options) {
  const Sizes m = SizesFor(options.width, options.height);
  const double width = LegendWidth(LegendEntries(scenario, result, DrawnRuns(result, options), true),
                                   m.glyph);
  if (width > 0.4 * options.width) return 0.0;
  return width;
}

}  // namespace

Eigen::Vector3d Frame::World(double xi, double xj, double t) const {
  return {(xi - center_i) / scale, (xj - center_j) / scale, kTubeHeight * t / t_top};
}

void Layout(const Problem& problem, const SynthesisResult& result,
            const SnapshotOptions& options, Frame* frame, Camera* camera) {
  const Scenario& scenario = problem.scenario();
  frame->ci = options.components[0];
  frame->cj = options.components[1];
  const Box& x = scenario.state_space;
  const double lo_i = x.lower[frame->ci], hi_i = x.upper[frame->ci];
  const double lo_j = x.lower[frame->cj], hi_j = x.upper[frame->cj];
  frame->center_i = 0.5 * (lo_i + hi_i);
  frame->center_j = 0.5 * (lo_j + hi_j);
  frame->scale = 0.5 * std::max(hi_i - lo_i, hi_j - lo_j);
  if (!(frame->scale > 0)) frame->scale = 1.0;

  double t_end = 0.0;
  for (std::size_t k : DrawnRuns(result, options)) {
    const auto& t = result.runs[k].trajectory.t;
    if (!t.empty() && std::isfinite(t.back())) t_end = std::max(t_end, t.back());
  }
  if (!(t_end > 0.0)) t_end = scenario.params.algorithm.horizon;
  if (!(t_end > 0.0) || !std::isfinite(t_end)) t_end = 1.0;
  frame->t_step = NiceStep(t_end, 4);
  frame->t_top = std::max(frame->t_step, std::ceil(t_end / frame->t_step - 1e-9) * frame->t_step);

  double azimuth = -60.0, elevation = 25.0;
  switch (options.view) {
    case ViewPreset::kIso: break;
    case ViewPreset::kTop: azimuth = -90.0; elevation = 90.0; break;
    case ViewPreset::kSide: azimuth = -90.0; elevation = 0.0; break;
  }
  // Any finite azimuth is a direction: reduced to one turn first, since the radians of
  // ±1.8e308 degrees overflow to infinity and the camera to NaN.
  if (options.azimuth) azimuth = std::fmod(*options.azimuth, 360.0);
  if (options.elevation) elevation = *options.elevation;
  const double a = Radians(azimuth), e = Radians(elevation);
  const Vector3d eye(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e));
  const Vector3d right(-std::sin(a), std::cos(a), 0.0);
  const Vector3d up = right.cross(-eye);
  camera->eye_direction = eye;
  // Light from the eye, raised: caps read brighter than walls, and straight from above a
  // cap shows its own colour.
  camera->light_direction = (eye + Vector3d(0, 0, 0.8)).normalized();
  camera->width = options.width;
  camera->height = options.height;

  // Fit the scene's box into the image, leaving room for labels and the legend.
  const Vector3d lo = frame->World(lo_i, lo_j, 0.0);
  const Vector3d hi = frame->World(hi_i, hi_j, frame->t_top);
  double a_min = 1e300, a_max = -1e300, b_min = 1e300, b_max = -1e300, c_min = 1e300,
         c_max = -1e300;
  for (int corner = 0; corner < 8; ++corner) {
    const Vector3d p((corner & 1) ? hi.x() : lo.x(), (corner & 2) ? hi.y() : lo.y(),
                     (corner & 4) ? hi.z() : lo.z());
    a_min = std::min(a_min, right.dot(p));
    a_max = std::max(a_max, right.dot(p));
    b_min = std::min(b_min, up.dot(p));
    b_max = std::max(b_max, up.dot(p));
    c_min = std::min(c_min, eye.dot(p));
    c_max = std::max(c_max, eye.dot(p));
  }
  const Sizes m = SizesFor(options.width, options.height);
  const double legend = LegendWidthFor(scenario, result, options);
  const double margin = std::min(m.margin, 0.2 * std::min(options.width, options.height));
  const double area_w = std::max(1.0, options.width - legend - 2.0 * margin);
  const double area_h = std::max(1.0, options.height - 2.0 * margin);
  const double extent_a = std::max(1e-9, a_max - a_min);
  const double extent_b = std::max(1e-9, b_max - b_min);
  const double ppu = std::min(area_w / extent_a, area_h / extent_b);
  const double centre_x = margin + 0.5 * area_w;
  const double centre_y = margin + 0.5 * area_h;
  const double a_mid = 0.5 * (a_min + a_max), b_mid = 0.5 * (b_min + b_max);
  const double c_mid = 0.5 * (c_min + c_max);
  const double c_half = 0.6 * std::max(1e-6, c_max - c_min) + 0.05;

  // pixel_x = centre_x + ppu (right·p − a_mid); pixel_y (down) = centre_y − ppu (up·p − b_mid);
  // ndc from pixels; depth: nearer the eye is smaller.
  Eigen::Matrix4d view = Eigen::Matrix4d::Zero();
  const double sx = 2.0 * ppu / options.width, sy = 2.0 * ppu / options.height;
  const double ox = 2.0 * centre_x / options.width - 1.0;
  const double oy = 1.0 - 2.0 * centre_y / options.height;
  view.row(0) << sx * right.x(), sx * right.y(), sx * right.z(), ox - sx * a_mid;
  view.row(1) << sy * up.x(), sy * up.y(), sy * up.z(), oy - sy * b_mid;
  view.row(2) << -eye.x() / c_half, -eye.y() / c_half, -eye.z() / c_half, c_mid / c_half;
  view.row(3) << 0, 0, 0, 1;
  camera->view_projection = view;
}

Eigen::Vector2d ToPixel(const Camera& camera, const Eigen::Vector3d& world) {
  const Vector4d clip = camera.view_projection * world.homogeneous();
  return {(clip.x() / clip.w() + 1.0) * 0.5 * camera.width,
          (1.0 - clip.y() / clip.w()) * 0.5 * camera.height};
}

SceneGeometry BuildScene(const Problem& problem, const SynthesisResult& result,
                         const SnapshotOptions& options) {
  Builder builder(problem, result, options);
  builder.set_legend_width(LegendWidthFor(problem.scenario(), result, options));
  return builder.Build();
}

}  // namespace funnelras::render::internal
