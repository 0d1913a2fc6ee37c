// Options, their names and their checks: no GL here.

#include <cmath>
#include <iomanip>
#include <sstream>
#include <string>
#include <tuple>

#include "funnelras/render.h"
#include "scene.h"

namespace funnelras::render {

const char* ToString(GlBackend backend) {
  switch (backend) {
    case GlBackend::kAuto: return "auto";
    case GlBackend::kOsMesa: return "osmesa";
    case GlBackend::kEgl: return "egl";
  }
  return "auto";
}

std::optional<GlBackend> ParseGlBackend(std::string_view name) {
  if (name == "auto") return GlBackend::kAuto;
  if (name == "osmesa") return GlBackend::kOsMesa;
  if (name == "egl") return GlBackend::kEgl;
  return std::nullopt;
}

const char* ToString(ViewPreset view) {
  switch (view) {
    case ViewPreset::kIso: return "iso";
    case ViewPreset::kTop: return "top";
    case ViewPreset::kSide: return "side";
  }
  return "iso";
}

std::optional<ViewPreset> ParseViewPreset(std::string_view name) {
  if (name == "iso") return ViewPreset::kIso;
  if (name == "top") return ViewPreset::kTop;
  if (name == "side") return ViewPreset::kSide;
  return std::nullopt;
}

namespace {

std::string Pair(double a, double b) {
  std::ostringstream out;
  out << std::setprecision(17) << "[" << a << ", " << b << "]";
  return out.str();
}

// A map belongs under this snapshot when its grid is the state space over the components drawn.
void CheckMap(const MapLayer& map, const std::array<int, 2>& components, const Box& space,
              std::vector<FieldError>* errors) {
  if (map.components != components) {
    errors->push_back({"/map/grid/components",
                       "the map spans components " + Pair(map.components[0], map.components[1]) +
                           " but the snapshot draws " + Pair(components[0], components[1]) +
                           ": draw it over the map's components, or make a map over these"});
    return;
  }
  if (map.n < 1) {
    errors->push_back({"/map/grid/n", "must be at least 1, got " + std::to_string(map.n)});
    return;
  }
  const std::size_t expected = static_cast<std::size_t>(map.n) * static_cast<std::size_t>(map.n);
  if (map.cells.size() != expected) {
    errors->push_back({"/map/cells", "has " + std::to_string(map.cells.size()) +
                                         " cells; a grid of n = " + std::to_string(map.n) +
                                         " has " + std::to_string(expected)});
  }
  for (std::size_t k = 0; k < 2; ++k) {
    const auto c = static_cast<Eigen::Index>(components[k]);
    const double width = space.upper[c] - space.lower[c];
    const double tolerance = 1e-9 * std::max(1.0, std::fabs(width));
    for (const auto& [ours, theirs, key] :
         {std::tuple{map.lower[k], space.lower[c], "lower"},
          std::tuple{map.upper[k], space.upper[c], "upper"}}) {
      if (!(std::fabs(ours - theirs) <= tolerance)) {
        std::ostringstream message;
        message << std::setprecision(17) << "is " << ours << " but the scenario's state space "
                << (std::string(key) == "lower" ? "starts" : "ends") << " at " << theirs
                << " in component " << components[k] << ": the map is of another arena";
        errors->push_back({std::string("/map/grid/") + key + "/" + std::to_string(k),
                           message.str()});
      }
    }
  }
}

}  // namespace

std::vector<FieldError> CheckOptions(const SnapshotOptions& options, const Scenario& scenario,
                                     const SynthesisResult& result) {
  std::vector<FieldError> errors;
  const std::string size_rule = " must be a whole number of pixels from 1 to " +
                                std::to_string(kMaxImageSize) + ", got ";
  if (options.width < 1 || options.width > kMaxImageSize) {
    errors.push_back({"/width", "width" + size_rule + std::to_string(options.width)});
  }
  if (options.height < 1 || options.height > kMaxImageSize) {
    errors.push_back({"/height", "height" + size_rule + std::to_string(options.height)});
  }
  if (options.azimuth && !std::isfinite(*options.azimuth)) {
    errors.push_back({"/azimuth", "azimuth must be a finite number of degrees"});
  }
  if (options.elevation &&
      (!std::isfinite(*options.elevation) || std::fabs(*options.elevation) > 90.0)) {
    errors.push_back({"/elevation", "elevation must be a number of degrees from -90 to 90"});
  }
  if (options.run && (*options.run < 0 || static_cast<std::size_t>(*options.run) >= result.runs.size())) {
    errors.push_back({"/run", "run " + std::to_string(*options.run) + " does not exist: the result has " +
                                  std::to_string(result.runs.size()) + " run(s), numbered from 0"});
  }
  const int dimension = scenario.state_space.dimension();
  if (dimension < 2) {
    errors.push_back({"/components", "the arena has " + std::to_string(dimension) +
                                         " constrained component(s); a snapshot draws two"});
  } else {
    for (std::size_t k = 0; k < 2; ++k) {
      const int c = options.components[k];
      if (c < 0 || c >= dimension) {
        errors.push_back({"/components/" + std::to_string(k),
                          "component " + std::to_string(c) + " does not exist: the arena has " +
                              std::to_string(dimension) + " constrained components, numbered from 0"});
      }
    }
    if (options.components[0] == options.components[1]) {
      errors.push_back({"/components/1", "the two components drawn must differ"});
    }
    if (options.map) CheckMap(*options.map, options.components, scenario.state_space, &errors);
  }
  return errors;
}

std::array<std::uint8_t, 4> Image::Pixel(int x, int y) const {
  const std::size_t at = (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
                          static_cast<std::size_t>(x)) * 4;
  return {rgba[at], rgba[at + 1], rgba[at + 2], rgba[at + 3]};
}

std::array<double, 2> ImagePosition(const Problem& problem, const SynthesisResult& result,
                                    const SnapshotOptions& options, double xi, double xj,
                                    double t) {
  const auto errors = CheckOptions(options, problem.scenario(), result);
  if (!errors.empty()) throw ScenarioError(errors);
  internal::Frame frame;
  internal::Camera camera;
  internal::Layout(problem, result, options, &frame, &camera);
  const Eigen::Vector2d p = internal::ToPixel(camera, frame.World(xi, xj, t));
  return {p.x(), p.y()};
}

}  // namespace funnelras::render
