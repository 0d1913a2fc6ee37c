// Scenario documents (funnel-ras/1) to Scenario values: structure here, ranges and the rules
// between fields in the engine's Validate().

#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "decoder.h"
#include "funnelras/codec.h"
#include "funnelras/geometry.h"
#include "funnelras/model.h"
#include "models.h"
#include "params.h"

namespace funnelras::codec {
namespace {

using internal::Decoder;
using internal::Describe;
using internal::FindKind;
using internal::FormatNumber;
using internal::kMaxDimension;
using nlohmann::json;

// What the sizes of the scenario's arrays are, once the model is known.
struct Sizes {
  int state = -1;        // n, for starts
  int constrained = -1;  // for the arena's boxes, obstacles, η
  std::string state_meaning = "the full model state";
  std::string constrained_meaning = "one per constrained component";
};

std::string JoinNames(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& name : names) {
    if (!out.empty()) out += ", ";
    out += name;
  }
  return out;
}

std::string KindList() {
  std::vector<std::string> kinds;
  for (const auto& info : ModelCatalog()) kinds.push_back(info.kind);
  return JoinNames(kinds);
}

// Decodes "model" into `spec`; returns the sizes the rest of the document must use.
Sizes DecodeModel(Decoder& d, const json& value, ModelSpec* spec) {
  const std::string pointer = "/model";
  Sizes sizes;
  if (!value.is_object()) {
    d.Error(pointer, "expected the model (an object), got " + Describe(value));
    return sizes;
  }
  const json* kind_json = d.Member(value, pointer, "kind", true);
  if (kind_json == nullptr) return sizes;
  auto kind = d.String(*kind_json, "/model/kind");
  if (!kind) return sizes;
  const ModelKindInfo* info = FindKind(*kind);
  if (info == nullptr) {
    d.Error("/model/kind", "unknown model kind \"" + *kind + "\"; expected one of: " + KindList());
    return sizes;
  }
  spec->kind = *kind;
  std::vector<std::string> allowed = {"kind"};
  if (info->has_dimension) allowed.push_back("dimension");
  for (const auto& parameter : info->parameters) allowed.push_back(parameter.name);
  d.Object(value, pointer, allowed, "the model");
  // An unknown field is reported but does not hide the sizes the rest of the document needs.
  const std::size_t before = d.count();

  bool good = true;
  if (info->has_dimension) {
    const json* dimension = d.Member(value, pointer, "dimension", true);
    if (dimension == nullptr) {
      good = false;
    } else if (auto n = d.Count(*dimension, "/model/dimension", 1, kMaxDimension)) {
      spec->dimension = static_cast<int>(*n);
    } else {
      good = false;
    }
  }
  // Every parameter is written into the spec (defaults included) so that a decoded scenario
  // says exactly what it runs with, and encoding it again gives the same document.
  spec->parameters.clear();
  for (const auto& parameter : info->parameters) {
    double number = parameter.default_value;
    d.OptionalNumber(value, pointer, parameter.name.c_str(), &number);
    spec->parameters.emplace_back(parameter.name, number);
  }
  if (!good || d.count() != before) return sizes;

  try {
    const auto model = MakeModel(*spec);
    sizes.state = model->state_size();
    sizes.constrained = model->constrained_size();
    if (static_cast<int>(info->state_names.size()) == sizes.state) {
      std::vector<std::string> constrained_names;
      for (int index : model->constrained()) {
        constrained_names.push_back(info->state_names[static_cast<std::size_t>(index)]);
      }
      sizes.state_meaning = "the full model state: " + JoinNames(info->state_names);
      sizes.constrained_meaning = "one per constrained component: " + JoinNames(constrained_names);
    }
  } catch (const std::invalid_argument& e) {
    d.Error(pointer, e.what());
  }
  return sizes;
}

Box DecodeBox(Decoder& d, const json& value, const std::string& pointer, const Sizes& sizes,
              const std::vector<std::string>& allowed, const char* what, bool* good) {
  Box box;
  if (!d.Object(value, pointer, allowed, what)) {
    *good = false;
    return box;
  }
  int decoded = 0;
  for (const char* key : {"lower", "upper"}) {
    const json* member = d.Member(value, pointer, key, true);
    std::optional<Vector> bound;
    if (member != nullptr) {
      bound = d.NumberArray(*member, JsonPointerAppend(pointer, key), sizes.constrained,
                            sizes.constrained_meaning);
    }
    if (!bound) {
      *good = false;
      continue;
    }
    (std::string(key) == "lower" ? box.lower : box.upper) = *bound;
    ++decoded;
  }
  // Without a usable model no size is expected, but the bounds must still pair up: callers
  // compare them component by component.
  if (decoded == 2 && box.lower.size() != box.upper.size()) {
    d.Error(JsonPointerAppend(pointer, "upper"), "expected " + std::to_string(box.lower.size()) +
                                                     " numbers (as many as lower), got " +
                                                     std::to_string(box.upper.size()));
    *good = false;
  }
  return box;
}

// Decodes obstacle `index`; nullptr shape when it is unusable.
Obstacle DecodeObstacle(Decoder& d, const json& value, std::size_t index, const Sizes& sizes) {
  const std::string pointer = JsonPointerAppend("/obstacles", index);
  Obstacle obstacle;
  obstacle.id = "obstacle-" + std::to_string(index);
  if (!value.is_object()) {
    d.Error(pointer, "expected an obstacle (an object), got " + Describe(value));
    return obstacle;
  }
  if (const json* id = d.Member(value, pointer, "id", false)) {
    if (auto text = d.String(*id, pointer + "/id")) {
      if (text->empty()) {
        d.Error(pointer + "/id", "must not be empty");
      } else {
        obstacle.id = *text;
      }
    }
  }
  const json* shape_json = d.Member(value, pointer, "shape", true);
  if (shape_json == nullptr) return obstacle;
  auto shape = d.String(*shape_json, pointer + "/shape");
  if (!shape) return obstacle;

  const std::size_t before = d.count();

  const bool flat = sizes.constrained >= 0;
  try {
    if (*shape == "box") {
      bool good = true;
      Box box = DecodeBox(d, value, pointer, sizes, {"id", "shape", "lower", "upper"},
                          "a box obstacle", &good);
      if (!good || d.count() != before) return obstacle;
      // The constructor would reject this too; checking here names the component.
      for (Eigen::Index i = 0; i < box.lower.size(); ++i) {
        if (!(box.lower[i] < box.upper[i])) {
          d.Error(JsonPointerAppend(pointer + "/upper", static_cast<std::size_t>(i)),
                  "must be greater than lower/" + std::to_string(i) + " (" +
                      FormatNumber(box.lower[i]) + "), got " + FormatNumber(box.upper[i]));
        }
      }
      if (d.count() != before) return obstacle;
      obstacle.shape = std::make_shared<BoxShape>(box.lower, box.upper);
    } else if (*shape == "ball") {
      d.Object(value, pointer, {"id", "shape", "center", "radius"}, "a ball obstacle");
      std::optional<Vector> center;
      std::optional<double> radius;
      if (const json* member = d.Member(value, pointer, "center", true)) {
        center = d.NumberArray(*member, pointer + "/center", sizes.constrained,
                               sizes.constrained_meaning);
      }
      if (const json* member = d.Member(value, pointer, "radius", true)) {
        radius = d.Number(*member, pointer + "/radius");
        if (radius && !(*radius > 0.0)) {
          d.Error(pointer + "/radius", "must be positive, got " + FormatNumber(*radius));
        }
      }
      if (!center || !radius || d.count() != before) return obstacle;
      obstacle.shape = std::make_shared<BallShape>(*center, *radius);
    } else if (*shape == "polygon") {
      d.Object(value, pointer, {"id", "shape", "vertices"}, "a polygon obstacle");
      if (flat && sizes.constrained != 2) {
        d.Error(pointer + "/shape", "polygon obstacles are 2-D only; this model constrains " +
                                        std::to_string(sizes.constrained) + " components");
      }
      const json* vertices_json = d.Member(value, pointer, "vertices", true);
      if (vertices_json == nullptr) return obstacle;
      const std::string vertices_pointer = pointer + "/vertices";
      if (!vertices_json->is_array()) {
        d.Error(vertices_pointer,
                "expected an array of [x, y] vertices, got " + Describe(*vertices_json));
        return obstacle;
      }
      if (vertices_json->size() < 3) {
        d.Error(vertices_pointer, "a polygon needs at least 3 vertices, got " +
                                      std::to_string(vertices_json->size()));
        return obstacle;
      }
      std::vector<Eigen::Vector2d> vertices;
      for (std::size_t k = 0; k < vertices_json->size(); ++k) {
        auto vertex = d.NumberArray((*vertices_json)[k], JsonPointerAppend(vertices_pointer, k), 2,
                                    "a vertex is [x, y]");
        if (vertex) vertices.emplace_back((*vertex)[0], (*vertex)[1]);
      }
      if (d.count() != before) return obstacle;
      obstacle.shape = std::make_shared<PolygonShape>(std::move(vertices));
    } else {
      d.Error(pointer + "/shape",
              "unknown shape \"" + *shape + "\"; expected one of: box, ball, polygon");
    }
  } catch (const std::invalid_argument& e) {
    // What only the shape's own geometry can tell (a polygon that is not convex, ...).
    d.Error(pointer, e.what());
    obstacle.shape.reset();
  }
  return obstacle;
}

/// Types, sizes, unknown and missing fields: everything but the engine's Validate().
Scenario Decode(const json& j) {
  Decoder d;
  Scenario scenario;
  if (!d.Object(j, "",
                {"format", "name", "description", "model", "state_space", "target", "obstacles",
                 "starts", "params"},
                "a scenario")) {
    throw ScenarioError(d.TakeErrors());
  }
  if (const json* format = d.Member(j, "", "format", false)) {
    if (auto text = d.String(*format, "/format")) {
      if (*text != kScenarioFormat) {
        d.Error("/format",
                "unsupported format \"" + *text + "\"; expected \"" + kScenarioFormat + "\"");
      }
    }
  }
  if (const json* name = d.Member(j, "", "name", false)) {
    if (auto text = d.String(*name, "/name")) scenario.name = *text;
  }
  if (const json* description = d.Member(j, "", "description", false)) {
    if (auto text = d.String(*description, "/description")) scenario.description = *text;
  }

  Sizes sizes;
  if (const json* model = d.Member(j, "", "model", true)) {
    sizes = DecodeModel(d, *model, &scenario.model);
  }

  bool good = true;
  if (const json* state_space = d.Member(j, "", "state_space", true)) {
    scenario.state_space = DecodeBox(d, *state_space, "/state_space", sizes, {"lower", "upper"},
                                     "the state space", &good);
  }
  if (const json* target = d.Member(j, "", "target", true)) {
    scenario.target.box =
        DecodeBox(d, *target, "/target", sizes, {"lower", "upper", "eta"}, "the target", &good);
    if (target->is_object()) {
      if (const json* eta = d.Member(*target, "/target", "eta", false)) {
        scenario.target.eta =
            d.NumberArray(*eta, "/target/eta", sizes.constrained, sizes.constrained_meaning);
      }
    }
  }

  if (const json* obstacles = d.Member(j, "", "obstacles", false)) {
    if (!obstacles->is_array()) {
      d.Error("/obstacles", "expected an array of obstacles, got " + Describe(*obstacles));
    } else {
      std::unordered_map<std::string, std::size_t> first_use;  // id -> obstacle index
      for (std::size_t k = 0; k < obstacles->size(); ++k) {
        Obstacle obstacle = DecodeObstacle(d, (*obstacles)[k], k, sizes);
        const auto [previous, fresh] = first_use.emplace(obstacle.id, k);
        if (!fresh) {
          const std::string pointer = JsonPointerAppend("/obstacles", k);
          // A defaulted id has no field of its own to point at.
          const bool explicit_id = (*obstacles)[k].is_object() && (*obstacles)[k].contains("id");
          d.Error(explicit_id ? pointer + "/id" : pointer,
                  "duplicate obstacle id \"" + obstacle.id + "\" (also used by " +
                      JsonPointerAppend("/obstacles", previous->second) + ")");
        }
        scenario.obstacles.push_back(std::move(obstacle));
      }
    }
  }

  if (const json* starts = d.Member(j, "", "starts", true)) {
    if (!starts->is_array()) {
      d.Error("/starts", "expected an array of start states, got " + Describe(*starts));
    } else if (starts->empty()) {
      d.Error("/starts", "at least one start state is required");
    } else {
      for (std::size_t k = 0; k < starts->size(); ++k) {
        auto start = d.NumberArray((*starts)[k], JsonPointerAppend("/starts", k), sizes.state,
                                   sizes.state_meaning);
        scenario.starts.push_back(start ? *start : Vector());
      }
    }
  }

  if (const json* params = d.Member(j, "", "params", false)) {
    internal::DecodeParams(d, *params, &scenario.params);
  }

  if (!d.ok()) throw ScenarioError(d.TakeErrors());
  return scenario;
}

}  // namespace

Scenario ScenarioFromJson(const nlohmann::json& document) {
  Scenario scenario = Decode(document);
  auto problems = Validate(scenario);
  if (!problems.empty()) throw ScenarioError(std::move(problems));
  return scenario;
}

Problem ProblemFromJson(const nlohmann::json& document) {
  return Problem::Make(Decode(document));
}

}  // namespace funnelras::codec
