#pragma once
// The pen that draws the scene into triangle lists: world faces, and strokes, markers, crosses,
// rectangles and text laid out in pixels and written in clip coordinates for one camera.

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

#include "camera.h"
#include "color.h"
#include "font.h"

namespace funnelras::render::internal {

/// One vertex of every pass: lit passes read position.xyz as a world point and light it with
/// the normal; screen passes read position as clip coordinates and ignore the normal.
struct Vertex {
  float position[4];
  float normal[3];
  float color[4];
};

// Text and line sizes grow with the image so a 4096-pixel snapshot reads like a small one.
struct Sizes {
  int em = 18;             // text size, pixels per em (a capital is 0.73 em)
  double line = 3.0;       // trajectory width, px
  double thin = 1.2;       // grid, frame, tube edges, px
  double axis = 1.6;       // axis lines, px
  double tick = 7.0;       // tick length, px
  double margin = 56.0;    // room for tick labels and axis names, px
};

Sizes SizesFor(int width, int height);

// The depth offset, in NDC, that keeps lines drawn on a surface in front of it.
inline constexpr double kBias = 0.0015;

/// Screen points are (column, row from the top, NDC depth); every method appends to `out`.
class Pen {
 public:
  /// @pre `camera` and `font` outlive the pen.
  Pen(const Camera& camera, const Sizes& sizes, const Font& font)
      : camera_(camera), sizes_(sizes), font_(font) {}

  const Camera& camera() const { return camera_; }
  const Sizes& sizes() const { return sizes_; }

  Eigen::Vector3d Screen(const Eigen::Vector3d& world) const { return ToScreen(camera_, world); }
  std::vector<Eigen::Vector3d> ScreenPolyline(const std::vector<Eigen::Vector3d>& world) const;

  Vertex ClipVertex(double px, double py, double z, Color c) const;
  static Vertex WorldVertex(const Eigen::Vector3d& p, const Eigen::Vector3d& n, Color c);

  static void Triangle(std::vector<Vertex>* out, const Vertex& a, const Vertex& b,
                       const Vertex& c);
  /// A world quad a b c d (in order round its edge) with one normal.
  static void Quad(std::vector<Vertex>* out, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                   const Eigen::Vector3d& c, const Eigen::Vector3d& d, const Eigen::Vector3d& n,
                   Color color);

  /// A thick polyline of screen points, `width` pixels wide, drawn `depth_bias` nearer.
  void Ribbon(std::vector<Vertex>* out, const std::vector<Eigen::Vector3d>& input, double width,
              Color c, double depth_bias) const;
  /// Splits a screen polyline into dashes of `on` pixels separated by `off` pixels.
  static std::vector<std::vector<Eigen::Vector3d>> Dashes(const std::vector<Eigen::Vector3d>& p,
                                                          double on, double off);

  /// A filled marker at a world point, with a rim: circle, diamond, square, triangle by shape.
  void Marker(std::vector<Vertex>* out, const Eigen::Vector3d& world, std::size_t shape,
              double radius, Color fill, Color rim, double depth_bias) const;
  /// The same shapes flat at a pixel position, rimmed in ink.
  void FlatMarker(std::vector<Vertex>* out, double x, double y, std::size_t shape, double radius,
                  Color fill) const;
  /// A white disc rimmed in `rim` at a pixel position (a switching ring, as Marker draws it).
  void FlatRing(std::vector<Vertex>* out, double x, double y, double radius, Color rim) const;
  /// A cross of two strokes at a pixel position, haloed in white.
  void Cross(std::vector<Vertex>* out, double x, double y, double size, double width,
             Color c) const;
  /// A flat pixel rectangle.
  void Rect(std::vector<Vertex>* out, double x0, double y0, double x1, double y1, Color c) const;

  /// Text with the top of its capitals at row y and its pen starting at column x (pixels);
  /// descenders and subscripts hang below TextHeight().
  void Text(std::vector<TextBitmap>* out, double x, double y, const RichText& text,
            Color c) const;
  double TextWidth(const RichText& text) const;
  /// The height of a capital or a digit, px.
  double TextHeight() const;

 private:
  void ScreenMarker(std::vector<Vertex>* out, const Eigen::Vector3d& screen, std::size_t shape,
                    double radius, Color fill, Color rim, double depth_bias) const;

  const Camera& camera_;
  Sizes sizes_;
  const Font& font_;
};

}  // namespace funnelras::render::internal
