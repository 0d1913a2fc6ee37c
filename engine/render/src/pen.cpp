#include "pen.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace funnelras::render::internal {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

// The unit outline of a marker: circle, diamond, square, triangle.
std::vector<Vector2d> MarkerOutline(std::size_t shape) {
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

}  // namespace

Sizes SizesFor(int width, int height) {
  Sizes m;
  const int size = std::min(width, height);
  // 18 px at the default 768 rows: capitals 13 px tall; never below 11 px, still legible.
  m.em = std::max(11, static_cast<int>(std::lround(18.0 * size / 768.0)));
  const double k = std::max(0.5, size / 768.0);
  m.line = std::max(1.5, 3.0 * k);
  m.thin = std::max(1.0, 1.2 * k);
  m.axis = std::max(1.0, 1.6 * k);
  m.tick = std::max(3.0, 7.0 * k);
  m.margin = 3.2 * m.em;
  return m;
}

std::vector<Vector3d> Pen::ScreenPolyline(const std::vector<Vector3d>& world) const {
  std::vector<Vector3d> out;
  out.reserve(world.size());
  for (const auto& w : world) out.push_back(Screen(w));
  return out;
}

Vertex Pen::ClipVertex(double px, double py, double z, Color c) const {
  const double x = 2.0 * px / camera_.width - 1.0;
  const double y = 1.0 - 2.0 * py / camera_.height;
  return {{static_cast<float>(x), static_cast<float>(y), static_cast<float>(z), 1.0F},
          {0.0F, 0.0F, 0.0F},
          {c.r, c.g, c.b, c.a}};
}

Vertex Pen::WorldVertex(const Vector3d& p, const Vector3d& n, Color c) {
  return {{static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()), 1.0F},
          {static_cast<float>(n.x()), static_cast<float>(n.y()), static_cast<float>(n.z())},
          {c.r, c.g, c.b, c.a}};
}

void Pen::Triangle(std::vector<Vertex>* out, const Vertex& a, const Vertex& b, const Vertex& c) {
  out->push_back(a);
  out->push_back(b);
  out->push_back(c);
}

void Pen::Quad(std::vector<Vertex>* out, const Vector3d& a, const Vector3d& b, const Vector3d& c,
               const Vector3d& d, const Vector3d& n, Color color) {
  Triangle(out, WorldVertex(a, n, color), WorldVertex(b, n, color), WorldVertex(c, n, color));
  Triangle(out, WorldVertex(a, n, color), WorldVertex(c, n, color), WorldVertex(d, n, color));
}

// Joins are mitred (the miter limited to twice the half width), so the line keeps its width
// round bends.
void Pen::Ribbon(std::vector<Vertex>* out, const std::vector<Vector3d>& input, double width,
                 Color c, double depth_bias) const {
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

std::vector<std::vector<Vector3d>> Pen::Dashes(const std::vector<Vector3d>& p, double on,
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

void Pen::Marker(std::vector<Vertex>* out, const Vector3d& world, std::size_t shape, double radius,
                 Color fill, Color rim, double depth_bias) const {
  ScreenMarker(out, Screen(world), shape, radius, fill, rim, depth_bias);
}

void Pen::FlatMarker(std::vector<Vertex>* out, double x, double y, std::size_t shape, double radius,
                     Color fill) const {
  ScreenMarker(out, Vector3d(x, y, 0), shape, radius, fill, kInk, 0);
}

void Pen::FlatRing(std::vector<Vertex>* out, double x, double y, double radius, Color rim) const {
  ScreenMarker(out, Vector3d(x, y, 0), 0, radius, kWhite, rim, 0);
}

void Pen::ScreenMarker(std::vector<Vertex>* out, const Vector3d& s, std::size_t shape,
                       double radius, Color fill, Color rim, double depth_bias) const {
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

void Pen::Cross(std::vector<Vertex>* out, double x, double y, double size, double width,
                Color c) const {
  const std::vector<Vector3d> a = {{x - size, y - size, 0}, {x + size, y + size, 0}};
  const std::vector<Vector3d> b = {{x - size, y + size, 0}, {x + size, y - size, 0}};
  Ribbon(out, a, width + 2.0, kWhite, 0);
  Ribbon(out, b, width + 2.0, kWhite, 0);
  Ribbon(out, a, width, c, 0);
  Ribbon(out, b, width, c, 0);
}

void Pen::Rect(std::vector<Vertex>* out, double x0, double y0, double x1, double y1,
               Color c) const {
  Triangle(out, ClipVertex(x0, y0, 0, c), ClipVertex(x1, y0, 0, c), ClipVertex(x1, y1, 0, c));
  Triangle(out, ClipVertex(x0, y0, 0, c), ClipVertex(x1, y1, 0, c), ClipVertex(x0, y1, 0, c));
}

void Pen::Text(std::vector<TextBitmap>* out, double x, double y, const RichText& text,
               Color c) const {
  out->push_back(font_.Draw(text, x, y + TextHeight(), sizes_.em, c));
}

double Pen::TextWidth(const RichText& text) const { return font_.Width(text, sizes_.em); }

double Pen::TextHeight() const { return font_.CapHeight(sizes_.em); }

}  // namespace funnelras::render::internal
