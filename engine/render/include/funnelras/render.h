#pragma once
// Off-screen snapshots of a synthesis result: the funnel tube in (x_i, x_j, t) with the time
// axis vertical (the paper's 3D visualisation), obstacles and the target as prisms along t, one
// thick line per run, axes with ticks and a legend. Drawn with OpenGL 3.3 core into a
// multisample framebuffer object, without a display: OSMesa, or EGL on Mesa's surfaceless
// platform (OSMesa is gone from Mesa >= 25.1). The renderer draws a result; it never runs the
// engine.

#include <array>
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "funnelras/error.h"
#include "funnelras/problem.h"
#include "funnelras/run_result.h"
#include "funnelras/scenario.h"
#include "funnelras/stop.h"

namespace funnelras::render {

/// Which off-screen GL context to use. kAuto tries OSMesa, then EGL.
enum class GlBackend { kAuto, kOsMesa, kEgl };
const char* ToString(GlBackend backend);
/// "auto" | "osmesa" | "egl", or nothing.
std::optional<GlBackend> ParseGlBackend(std::string_view name);

/// Largest width and height of a snapshot, in pixels.
inline constexpr int kMaxImageSize = 4096;

/// A camera preset: the azimuth and elevation a view starts from.
enum class ViewPreset { kIso, kTop, kSide };
const char* ToString(ViewPreset view);
/// "iso" | "top" | "side", or nothing.
std::optional<ViewPreset> ParseViewPreset(std::string_view name);

/// A where-it-works map (funnel-ras-map/1, `funnelras map`) drawn on the floor of the arena,
/// under everything else: a cell per grid square, coloured by its outcome as the studio's layer
/// colours it. Cells whose centre is no usable start (rejected: inside an obstacle grown by the
/// robot's radius, or too near the edge) and cells not attempted are left as the floor, where
/// the obstacles stand.
struct MapLayer {
  /// The constrained components the grid spans: the column runs along the first, the row
  /// along the second. They must be the snapshot's components.
  std::array<int, 2> components = {0, 1};
  int n = 0;                                  // cells per side
  std::array<double, 2> lower = {0.0, 0.0};   // the state space's bounds in those components
  std::array<double, 2> upper = {0.0, 0.0};
  std::vector<RunStatus> cells;               // n², cell c = row · n + column
};

struct SnapshotOptions {
  int width = 1024;   // pixels, 1 … kMaxImageSize
  int height = 768;   // pixels, 1 … kMaxImageSize
  ViewPreset view = ViewPreset::kIso;
  /// Degrees about the t axis, measured from the x_i axis towards x_j; the eye sits in that
  /// direction. Overrides the preset's (iso −60, top −90, side −90).
  std::optional<double> azimuth;
  /// Degrees above the (x_i, x_j) plane, −90 … 90. Overrides the preset's (iso 25, top 90,
  /// side 0).
  std::optional<double> elevation;
  /// The run to draw (index into the result's runs); every run when absent.
  std::optional<int> run;
  /// The two constrained components drawn as the horizontal axes (indices into the model's
  /// constrained components, i ≠ j).
  std::array<int, 2> components = {0, 1};
  /// A map to draw under the arena; its grid must be the state space's over `components`.
  std::optional<MapLayer> map;
};

/// Everything wrong with `options` for this scenario and result, each error's pointer naming
/// the option ("/width", "/components/1", "/run", …; a map's fields under "/map", as in its
/// file: "/map/grid/lower/0", "/map/cells"). Empty when the options are usable.
std::vector<FieldError> CheckOptions(const SnapshotOptions& options, const Scenario& scenario,
                                     const SynthesisResult& result);

/// Where the point (x_i, x_j, t) lands in a snapshot taken with `options`: pixel column and
/// row from the top-left corner (the centre of pixel (c, r) is (c + 0.5, r + 0.5)).
/// @throws ScenarioError with CheckOptions' errors; RenderError when the font cannot be opened
/// (the legend's width depends on it).
std::array<double, 2> ImagePosition(const Problem& problem, const SynthesisResult& result,
                                    const SnapshotOptions& options, double xi, double xj,
                                    double t);

/// An 8-bit RGBA image, rows top first (PNG order).
struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgba;  // width · height · 4

  /// The pixel at column x, row y (row 0 at the top). @pre 0 <= x < width, 0 <= y < height.
  std::array<std::uint8_t, 4> Pixel(int x, int y) const;
};

/// A GL context could not be created, a GL call failed, or the font cannot be opened; the
/// message says which and why.
class RenderError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The font file the snapshots' text is written with: $FUNNELRAS_FONT when set, else the
/// build's default (CMake's FUNNELRAS_DEFAULT_FONT: DejaVu Sans of Debian's fonts-dejavu-core).
std::string FontPath();
/// Opens that font now, as the first snapshot would (it is kept for the process), so a
/// missing font is found before a long synthesis. @throws RenderError naming the path and
/// the package to install.
void CheckFont();

/// Owns one off-screen GL context. Render() may be called from any thread: calls are
/// serialised by a mutex and the context is made current for the call and released after it.
/// Destroy a renderer before exit() begins (not as a static): Mesa tears down its own state
/// in atexit handlers, after which destroying a context may crash.
class Renderer {
 public:
  /// Creates the context. kAuto tries OSMesa, then EGL.
  /// @throws RenderError naming every backend tried and why each failed.
  explicit Renderer(GlBackend backend = GlBackend::kAuto);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// The backend in use (never kAuto).
  GlBackend backend() const;
  /// GL_VERSION and GL_RENDERER of the context, e.g. "4.5 (Core Profile) Mesa 22.3.6, llvmpipe…".
  const std::string& gl_description() const;
  /// Samples per pixel of the multisample framebuffer (lower for very large images).
  int SamplesFor(int width, int height) const;

  /// Draws `result` over the problem's arena (the user's scenario). Runs with an empty
  /// trajectory are listed in the legend but not drawn.
  /// @throws ScenarioError with CheckOptions' errors when the options do not fit;
  /// RenderError when GL fails (e.g. out of memory) or the font cannot be opened.
  Image Render(const Problem& problem, const SynthesisResult& result,
               const SnapshotOptions& options);
  /// Render() under a stop condition, polled before each run's geometry, while waiting for
  /// another thread's render and before drawing (which, once begun, runs to its end):
  /// nothing when it fired first. Throws as Render() does.
  std::optional<Image> Render(const Problem& problem, const SynthesisResult& result,
                              const SnapshotOptions& options, const StopCondition& stop);

  /// About how long Render() takes here for a width × height snapshot: a fixed part and a
  /// time per pixel learnt from this renderer's draws (a slower draw raises it at once, a
  /// faster one lowers it gradually), a cautious guess before the first. The scene and the
  /// machine's load move the truth: a figure to budget with, not a bound.
  std::chrono::milliseconds ExpectedDuration(int width, int height) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// PNG bytes of `image` (8-bit RGBA, libpng). @throws RenderError.
std::vector<std::uint8_t> EncodePng(const Image& image);
/// Writes `image` to `path` as PNG. @throws RenderError naming the path.
void WritePng(const Image& image, const std::string& path);
/// Decodes PNG bytes into 8-bit RGBA (any PNG colour type). @throws RenderError.
Image DecodePng(const std::vector<std::uint8_t>& bytes);

}  // namespace funnelras::render
