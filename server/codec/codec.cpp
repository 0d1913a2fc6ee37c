#include "funnelras/codec.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <utility>
#include <vector>

#include "funnelras/funnel.h"
#include "funnelras/geometry.h"
#include "funnelras/model.h"
#include "funnelras/thinning.h"

namespace funnelras::codec {
namespace {

using nlohmann::json;

// Deeper documents are rejected while parsing: the format itself nests at most five levels,
// and a bound keeps a hostile body from costing memory and time.
constexpr std::size_t kMaxDepth = 64;
// A body with thousands of bad entries would otherwise produce a response larger than itself.
constexpr std::size_t kMaxErrors = 200;
// MakeSingleIntegrator accepts 1 <= n <= 64 (model.h); checked here so the error names the field.
constexpr std::uint64_t kMaxDimension = 64;
constexpr std::uint64_t kMaxInt = static_cast<std::uint64_t>(std::numeric_limits<int>::max());

// A short rendering of a JSON value for messages ("got string \"NaN\"").
std::string Describe(const json& value) {
  std::string out = value.type_name();
  if (value.is_string()) {
    std::string text = value.get_ref<const std::string&>();
    if (text.size() > 40) text = text.substr(0, 37) + "...";
    out += " " + json(text).dump(-1, ' ', false, json::error_handler_t::replace);
  } else if (value.is_number() || value.is_boolean()) {
    out += " " + value.dump();
  }
  return out;
}

std::string FormatNumber(double value) { return json(value).dump(); }

// Walks a scenario document, collecting every structural problem with its pointer.
class Decoder {
 public:
  void Error(std::string pointer, std::string message) {
    ++count_;
    if (errors_.size() < kMaxErrors) {
      errors_.push_back({std::move(pointer), std::move(message)});
    } else {
      truncated_ = true;
    }
  }

  bool ok() const { return count_ == 0; }
  // Problems found so far; comparing two counts tells whether a part decoded cleanly.
  std::size_t count() const { return count_; }

  std::vector<FieldError> TakeErrors() {
    if (truncated_) {
      errors_.push_back(
          {"", "too many problems; only the first " + std::to_string(kMaxErrors) + " are listed"});
    }
    return std::move(errors_);
  }

  // True when `value` is an object; every key not in `allowed` is an error.
  bool Object(const json& value, const std::string& pointer,
              const std::vector<std::string>& allowed, const char* what) {
    if (!value.is_object()) {
      Error(pointer, std::string("expected ") + what + " (an object), got " + Describe(value));
      return false;
    }
    for (const auto& item : value.items()) {
      if (std::find(allowed.begin(), allowed.end(), item.key()) == allowed.end()) {
        Error(JsonPointerAppend(pointer, item.key()),
              "unknown field \"" + item.key() + "\"" + AllowedList(allowed));
      }
    }
    return true;
  }

  // The member `key` of an object, or nullptr; a missing required one is an error.
  const json* Member(const json& object, const std::string& pointer, const std::string& key,
                     bool required) {
    auto it = object.find(key);
    if (it == object.end()) {
      if (required) {
        Error(JsonPointerAppend(pointer, key), "missing required field \"" + key + "\"");
      }
      return nullptr;
    }
    return &*it;
  }

  std::optional<double> Number(const json& value, const std::string& pointer) {
    if (!value.is_number()) {
      Error(pointer, "expected a number, got " + Describe(value));
      return std::nullopt;
    }
    const double number = value.get<double>();
    if (!std::isfinite(number)) {
      // Only reachable for documents built in code: the parser never yields these.
      Error(pointer, "expected a finite number, got " + value.dump());
      return std::nullopt;
    }
    return number;
  }

  // A whole number in [min, max]. JSON has one number type, so 3.0 counts as 3.
  std::optional<std::uint64_t> Count(const json& value, const std::string& pointer,
                                     std::uint64_t min, std::uint64_t max) {
    if (!value.is_number()) {
      Error(pointer, "expected an integer, got " + Describe(value));
      return std::nullopt;
    }
    // Bring the three JSON number kinds to one: negative, too large, or a uint64.
    bool negative = false;
    bool huge = false;
    std::uint64_t whole = 0;
    if (value.is_number_unsigned()) {
      whole = value.get<std::uint64_t>();
    } else if (value.is_number_integer()) {
      const auto number = value.get<std::int64_t>();
      negative = number < 0;
      if (!negative) whole = static_cast<std::uint64_t>(number);
    } else {
      const double number = value.get<double>();
      if (!std::isfinite(number) || number != std::floor(number)) {
        Error(pointer, "expected an integer, got " + value.dump());
        return std::nullopt;
      }
      // 2^64 is exact in a double; a float at or above it fits in no count.
      constexpr double kTwoTo64 = 18446744073709551616.0;
      negative = number < 0.0;
      huge = number >= kTwoTo64;
      if (!negative && !huge) whole = static_cast<std::uint64_t>(number);
    }
    if (negative || whole < min) {
      Error(pointer, (min == 0 ? std::string("must not be negative")
                               : "must be at least " + std::to_string(min)) +
                         ", got " + value.dump());
      return std::nullopt;
    }
    if (huge || whole > max) {
      Error(pointer, "must be at most " + std::to_string(max) + ", got " + value.dump());
      return std::nullopt;
    }
    return whole;
  }

  std::optional<std::string> String(const json& value, const std::string& pointer) {
    if (!value.is_string()) {
      Error(pointer, "expected a string, got " + Describe(value));
      return std::nullopt;
    }
    return value.get<std::string>();
  }

  // An array of numbers; `expected` < 0 means the size is not known (the model failed).
  std::optional<Vector> NumberArray(const json& value, const std::string& pointer, int expected,
                                    const std::string& size_meaning) {
    if (!value.is_array()) {
      Error(pointer, "expected an array of numbers, got " + Describe(value));
      return std::nullopt;
    }
    if (expected >= 0 && value.size() != static_cast<std::size_t>(expected)) {
      Error(pointer, "expected " + std::to_string(expected) + " numbers (" + size_meaning +
                         "), got " + std::to_string(value.size()));
      return std::nullopt;
    }
    Vector out(static_cast<Eigen::Index>(value.size()));
    bool good = true;
    for (std::size_t k = 0; k < value.size(); ++k) {
      auto number = Number(value[k], JsonPointerAppend(pointer, k));
      if (number) {
        out[static_cast<Eigen::Index>(k)] = *number;
      } else {
        good = false;
      }
    }
    if (!good) return std::nullopt;
    return out;
  }

  // Reads an optional number member into `*target` (left at its default when absent).
  void OptionalNumber(const json& object, const std::string& pointer, const char* key,
                      double* target) {
    const json* member = Member(object, pointer, key, false);
    if (member == nullptr) return;
    if (auto number = Number(*member, JsonPointerAppend(pointer, key))) *target = *number;
  }

 private:
  static std::string AllowedList(const std::vector<std::string>& allowed) {
    if (allowed.empty()) return "; this object takes no fields";
    std::string out = "; expected one of: ";
    for (std::size_t k = 0; k < allowed.size(); ++k) {
      if (k > 0) out += ", ";
      out += allowed[k];
    }
    return out;
  }

  std::vector<FieldError> errors_;
  std::size_t count_ = 0;
  bool truncated_ = false;
};

const ModelKindInfo* FindKind(const std::string& kind) {
  for (const auto& info : ModelCatalog()) {
    if (info.kind == kind) return &info;
  }
  return nullptr;
}

std::string KindList() {
  std::string out;
  for (const auto& info : ModelCatalog()) {
    if (!out.empty()) out += ", ";
    out += info.kind;
  }
  return out;
}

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
    d.Error(JsonPointerAppend(pointer, "upper"),
            "expected " + std::to_string(box.lower.size()) + " numbers (as many as lower), got " +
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

void DecodeParams(Decoder& d, const json& value, Params* params) {
  const std::string pointer = "/params";
  if (!d.Object(value, pointer,
                {"verify", "robot", "funnel", "controller", "circumvent", "adaptation",
                 "smooth_max", "algorithm"},
                "the parameters")) {
    return;
  }
  if (const json* verify = d.Member(value, pointer, "verify", false)) {
    const std::string group_pointer = "/params/verify";
    if (d.Object(*verify, group_pointer, {"clearance"}, "the verification parameters")) {
      // Absent means the arena's default, so the optional stays empty.
      if (const json* member = d.Member(*verify, group_pointer, "clearance", false)) {
        params->verify.clearance = d.Number(*member, group_pointer + "/clearance");
      }
    }
  }
  struct NumberField {
    const char* name;
    double* target;
  };
  struct Group {
    const char* name;
    std::vector<NumberField> fields;
  };
  const std::vector<Group> groups = {
      {"robot", {{"radius", &params->robot.radius}}},
      {"funnel",
       {{"rho0", &params->funnel.rho0},
        {"rho_inf", &params->funnel.rho_inf},
        {"decay", &params->funnel.decay}}},
      {"controller",
       {{"gain", &params->controller.gain}, {"input_limit", &params->controller.input_limit}}},
      {"circumvent",
       {{"smoothness", &params->circumvent.smoothness},
        {"margin_height", &params->circumvent.margin_height},
        {"margin_time", &params->circumvent.margin_time}}},
      {"adaptation",
       {{"mu", &params->adaptation.mu},
        {"kappa", &params->adaptation.kappa},
        {"theta0", &params->adaptation.theta0},
        {"sign_sharpness", &params->adaptation.sign_sharpness}}},
      {"smooth_max", {{"nu", &params->smooth_max.nu}}},
  };
  for (const auto& group : groups) {
    const json* member = d.Member(value, pointer, group.name, false);
    if (member == nullptr) continue;
    const std::string group_pointer = JsonPointerAppend(pointer, group.name);
    std::vector<std::string> allowed;
    for (const auto& field : group.fields) allowed.emplace_back(field.name);
    const std::string what = std::string("the ") + group.name + " parameters";
    if (!d.Object(*member, group_pointer, allowed, what.c_str())) continue;
    for (const auto& field : group.fields) {
      d.OptionalNumber(*member, group_pointer, field.name, field.target);
    }
  }

  const json* algorithm = d.Member(value, pointer, "algorithm", false);
  if (algorithm == nullptr) return;
  const std::string group_pointer = "/params/algorithm";
  if (!d.Object(*algorithm, group_pointer,
                {"strategy", "max_iterations", "restarts", "seed", "horizon"},
                "the algorithm parameters")) {
    return;
  }
  AlgorithmParams& out = params->algorithm;
  if (const json* member = d.Member(*algorithm, group_pointer, "strategy", false)) {
    if (auto strategy = d.String(*member, group_pointer + "/strategy")) {
      if (auto parsed = StrategyFromString(*strategy)) {
        out.strategy = *parsed;
      } else {
        d.Error(group_pointer + "/strategy",
                "unknown strategy \"" + *strategy + "\"; expected one of: paper, projection, search");
      }
    }
  }
  if (const json* member = d.Member(*algorithm, group_pointer, "max_iterations", false)) {
    if (auto n = d.Count(*member, group_pointer + "/max_iterations", 1, kMaxInt)) {
      out.max_iterations = static_cast<int>(*n);
    }
  }
  if (const json* member = d.Member(*algorithm, group_pointer, "restarts", false)) {
    if (auto n = d.Count(*member, group_pointer + "/restarts", 0, kMaxInt)) {
      out.restarts = static_cast<int>(*n);
    }
  }
  if (const json* member = d.Member(*algorithm, group_pointer, "seed", false)) {
    if (auto n = d.Count(*member, group_pointer + "/seed", 0,
                         std::numeric_limits<std::uint64_t>::max())) {
      out.seed = *n;
    }
  }
  d.OptionalNumber(*algorithm, group_pointer, "horizon", &out.horizon);
}

// Every double the codec writes passes through here: the format has no NaN or infinity, and a
// non-finite number reaching the encoder is a bug upstream, not something to paper over.
double Finite(double value, const char* what) {
  if (!std::isfinite(value)) {
    throw std::logic_error(std::string("codec: refusing to encode a non-finite ") + what);
  }
  return value;
}

json EncodeVector(const Vector& vector, const char* what) {
  json out = json::array();
  for (Eigen::Index k = 0; k < vector.size(); ++k) out.push_back(Finite(vector[k], what));
  return out;
}

json EncodeShape(const Obstacle& obstacle) {
  json out = {{"id", obstacle.id}};
  if (obstacle.shape == nullptr) {
    throw std::logic_error("codec: obstacle \"" + obstacle.id + "\" has no shape");
  }
  switch (obstacle.shape->kind()) {
    case ShapeKind::kBox: {
      const auto& box = dynamic_cast<const BoxShape&>(*obstacle.shape).box();
      out["shape"] = "box";
      out["lower"] = EncodeVector(box.lower, "obstacle bound");
      out["upper"] = EncodeVector(box.upper, "obstacle bound");
      break;
    }
    case ShapeKind::kBall: {
      const auto& ball = dynamic_cast<const BallShape&>(*obstacle.shape);
      out["shape"] = "ball";
      out["center"] = EncodeVector(ball.center(), "ball center");
      out["radius"] = Finite(ball.radius(), "ball radius");
      break;
    }
    case ShapeKind::kPolygon: {
      const auto& polygon = dynamic_cast<const PolygonShape&>(*obstacle.shape);
      out["shape"] = "polygon";
      json vertices = json::array();
      for (const auto& vertex : polygon.vertices()) {
        vertices.push_back(
            {Finite(vertex.x(), "polygon vertex"), Finite(vertex.y(), "polygon vertex")});
      }
      out["vertices"] = std::move(vertices);
      break;
    }
  }
  return out;
}

double MaxAbs(const Vector& vector) {
  return vector.size() == 0 ? 0.0 : vector.cwiseAbs().maxCoeff();
}

// Samples kept for the input plots when a trajectory is thinned to at most `max_samples`: the
// time range is split into equal buckets; each bucket keeps its first sample and the one with the largest max|u_k|,
// so the input peaks of steep circumvent edges survive; the last sample is always kept.
std::vector<std::size_t> ThinnedIndices(const Trajectory& trajectory, std::size_t max_samples) {
  const std::size_t n = trajectory.size();
  // First, peak and last need three samples at least.
  const std::size_t limit = std::max<std::size_t>(max_samples, 3);
  std::vector<std::size_t> keep;
  if (n <= limit) {
    keep.resize(n);
    for (std::size_t k = 0; k < n; ++k) keep[k] = k;
    return keep;
  }
  // Two samples per bucket plus the last one must fit in max_samples.
  const std::size_t buckets = (limit - 1) / 2;
  const double t0 = trajectory.t.front();
  const double span = trajectory.t.back() - t0;
  const bool have_u = trajectory.u.size() == n;
  std::size_t current = std::numeric_limits<std::size_t>::max();
  std::size_t first = 0;
  std::size_t peak = 0;
  double peak_value = -1.0;
  auto flush = [&]() {
    if (current == std::numeric_limits<std::size_t>::max()) return;
    keep.push_back(first);
    if (peak != first) keep.push_back(peak);
  };
  for (std::size_t k = 0; k < n; ++k) {
    std::size_t bucket = 0;
    if (span > 0.0) {
      const double position = (trajectory.t[k] - t0) / span * static_cast<double>(buckets);
      bucket = position <= 0.0 ? 0 : std::min(buckets - 1, static_cast<std::size_t>(position));
    }
    const double magnitude = have_u ? MaxAbs(trajectory.u[k]) : 0.0;
    if (bucket != current) {
      flush();
      current = bucket;
      first = k;
      peak = k;
      peak_value = magnitude;
    } else if (magnitude > peak_value) {
      peak = k;
      peak_value = magnitude;
    }
  }
  flush();
  if (keep.back() != n - 1) keep.push_back(n - 1);
  return keep;
}

// Trajectory and funnel samples are for display: `digits` significant digits are plenty, and
// the shortest round-trip form of a rounded double is short, which halves the size and the
// time to write a result. The circumvents and metrics keep every digit.
double Rounded(double value, int digits) {
  static const auto kPowers = [] {
    std::array<double, 64> powers{};
    for (int i = 0; i < 64; ++i) powers[static_cast<std::size_t>(i)] = std::pow(10.0, i - 32);
    return powers;
  }();
  if (value == 0.0 || !std::isfinite(value)) return value;
  const int exponent = static_cast<int>(std::floor(std::log10(std::abs(value))));
  const int index = digits - 1 - exponent + 32;
  if (index < 0 || index >= 64) return value;
  const double scale = kPowers[static_cast<std::size_t>(index)];
  return std::round(value * scale) / scale;
}

constexpr int kSampleDigits = 7;
constexpr int kTimeDigits = 9;

json EncodeSamples(const std::vector<Vector>& samples, const std::vector<std::size_t>& keep,
                   const char* what) {
  json out = json::array();
  for (std::size_t k : keep) {
    json row = json::array();
    for (Eigen::Index i = 0; i < samples[k].size(); ++i) {
      row.push_back(Rounded(Finite(samples[k][i], what), kSampleDigits));
    }
    out.push_back(std::move(row));
  }
  return out;
}

json EncodeTimes(const std::vector<double>& t, const std::vector<std::size_t>& keep) {
  json out = json::array();
  for (std::size_t k : keep) out.push_back(Rounded(Finite(t[k], "time"), kTimeDigits));
  return out;
}

void CheckSize(const std::vector<Vector>& samples, std::size_t n, const char* what) {
  if (samples.size() != n) {
    throw std::logic_error("codec: trajectory has " + std::to_string(n) + " times but " +
                           std::to_string(samples.size()) + " " + what);
  }
}

json EncodeCircumvent(const Circumvent& c) {
  return {{"obstacle", c.obstacle_id},
          {"obstacle_index", c.obstacle},
          {"dim", c.dim},
          {"side", ToString(c.side)},
          {"t_enter", Finite(c.t_enter, "circumvent t_enter")},
          {"t_exit", Finite(c.t_exit, "circumvent t_exit")},
          {"center", Finite(c.center, "circumvent center")},
          {"radius", Finite(c.radius, "circumvent radius")},
          {"height", Finite(c.height, "circumvent height")},
          {"base", Finite(c.base, "circumvent base")},
          {"smoothness", Finite(c.smoothness, "circumvent smoothness")}};
}

// What the thinning of one scenario's trajectories needs.
struct Publishing {
  std::vector<int> constrained;  // empty: the model could not be built; buckets only
  double tolerance = 0.0;        // absolute, in state units
};

Publishing PublishingFor(const Scenario& scenario, const ResultJsonOptions& options) {
  Publishing out;
  try {
    out.constrained = MakeModel(scenario.model)->constrained();
  } catch (const std::invalid_argument&) {
    return out;
  }
  const Box& x = scenario.state_space;
  if (x.lower.size() > 0 && x.lower.size() == x.upper.size()) {
    out.tolerance = options.path_tolerance * (x.upper - x.lower).maxCoeff();
  }
  return out;
}

struct Published {
  std::vector<std::size_t> keep;
  std::optional<double> deviation;  // the drawn path's bound, when it is known
};

// The samples to write: the input plots' buckets, and what the error-bounded thinning adds
// to them so the polyline through all of them stays within the tolerance of the path.
Published PublishedSamples(const Trajectory& trajectory, const ResultJsonOptions& options,
                           const Publishing& publishing) {
  Published out;
  out.keep = ThinnedIndices(trajectory, options.max_samples);
  if (publishing.constrained.empty() || trajectory.empty()) return out;
  const int highest =
      *std::max_element(publishing.constrained.begin(), publishing.constrained.end());
  const bool sized =
      trajectory.xdot.size() == trajectory.size() &&
      std::all_of(trajectory.x.begin(), trajectory.x.end(),
                  [highest](const Vector& x) { return x.size() > highest; }) &&
      std::all_of(trajectory.xdot.begin(), trajectory.xdot.end(),
                  [highest](const Vector& x) { return x.size() > highest; });
  if (!sized) return out;
  ThinnedPath path = ThinPath(trajectory, publishing.constrained, publishing.tolerance, out.keep);
  out.keep = std::move(path.keep);
  // Rounding each coordinate to kSampleDigits moves a point by at most this much more.
  double largest = 0.0;
  for (std::size_t k : out.keep) {
    for (int i : publishing.constrained) largest = std::max(largest, std::abs(trajectory.x[k][i]));
  }
  out.deviation = path.deviation + 0.5e-6 * largest *
                                       std::sqrt(static_cast<double>(publishing.constrained.size()));
  return out;
}

json EncodeLogEntry(const IterationRecord& record, const ResultJsonOptions& options,
                    const Publishing& publishing) {
  json out = {{"attempt", record.attempt}, {"iteration", record.iteration}};
  if (record.hit) {
    out["hit"] = {{"obstacle", record.hit->obstacle_id},
                  {"t_enter", Finite(record.hit->t_enter, "hit t_enter")},
                  {"t_exit", Finite(record.hit->t_exit, "hit t_exit")}};
  } else {
    out["hit"] = nullptr;
  }
  if (record.choice) {
    out["choice"] = {{"dim", record.choice->dim},
                     {"side", ToString(record.choice->side)},
                     {"why", record.choice->why}};
  } else {
    out["choice"] = nullptr;
  }
  out["outcome"] = record.outcome;
  if (options.include_iteration_trajectories && record.trajectory) {
    const Trajectory& trajectory = *record.trajectory;
    CheckSize(trajectory.x, trajectory.size(), "states");
    const auto keep = PublishedSamples(trajectory, options, publishing).keep;
    out["trajectory"] = {{"t", EncodeTimes(trajectory.t, keep)},
                         {"x", EncodeSamples(trajectory.x, keep, "state")}};
  }
  return out;
}

json EncodeRun(const RunResult& run, const ResultJsonOptions& options,
               const Publishing& publishing) {
  json out;
  out["start"] = EncodeVector(run.start, "start");
  out["status"] = ToString(run.status == RunStatus::kStopped ? RunStatus::kFailed : run.status);
  out["reason"] = run.reason.empty() ? json(nullptr) : json(run.reason);
  if (!run.pointer.empty()) out["pointer"] = run.pointer;
  out["iterations"] = run.iterations;
  out["attempts"] = run.attempts;
  out["end"] = ToString(run.end);
  out["stopped"] = run.status == RunStatus::kStopped;
  json circumvents = json::array();
  for (const auto& c : run.circumvents) circumvents.push_back(EncodeCircumvent(c));
  out["circumvents"] = std::move(circumvents);

  const Trajectory& trajectory = run.trajectory;
  const std::size_t n = trajectory.size();
  CheckSize(trajectory.x, n, "states");
  CheckSize(trajectory.u, n, "inputs");
  CheckSize(trajectory.lower, n, "lower funnel bounds");
  CheckSize(trajectory.upper, n, "upper funnel bounds");
  const Published published = PublishedSamples(trajectory, options, publishing);
  const auto& keep = published.keep;
  json times = EncodeTimes(trajectory.t, keep);
  out["trajectory"] = {{"t", times},
                       {"x", EncodeSamples(trajectory.x, keep, "state")},
                       {"u", EncodeSamples(trajectory.u, keep, "input")}};
  if (published.deviation) {
    out["trajectory"]["tolerance"] = Finite(*published.deviation, "trajectory tolerance");
  }
  out["funnel"] = {{"t", std::move(times)},
                   {"lower", EncodeSamples(trajectory.lower, keep, "funnel bound")},
                   {"upper", EncodeSamples(trajectory.upper, keep, "funnel bound")}};

  const Metrics& m = run.metrics;
  out["metrics"] = {
      {"reach_time",
       m.reach_time && std::isfinite(*m.reach_time) ? json(*m.reach_time) : json(nullptr)},
      // Absent when the arena has no obstacles: there is nothing to be clear of.
      {"min_clearance",
       m.min_clearance ? json(Finite(*m.min_clearance, "min_clearance")) : json(nullptr)},
      // Null when the path's curve cannot be bounded (its derivatives overflow a double).
      {"clearance_tolerance", std::isfinite(m.clearance_tolerance)
                                  ? json(m.clearance_tolerance)
                                  : json(nullptr)},
      {"max_abs_input", Finite(m.max_abs_input, "max_abs_input")},
      {"control_effort", Finite(m.control_effort, "control_effort")},
      {"min_funnel_margin", Finite(m.min_funnel_margin, "min_funnel_margin")}};

  if (run.input_limit) {
    const InputLimitReport& r = *run.input_limit;
    out["input_limit"] = {{"limit", Finite(r.limit, "input limit")},
                          {"met", r.met},
                          {"peak", Finite(r.peak, "input peak")},
                          {"smoothness", Finite(r.chosen.smoothness, "tuned smoothness")},
                          {"margin_time", Finite(r.chosen.margin_time, "tuned margin_time")},
                          {"tried", r.tried},
                          {"succeeded", r.succeeded}};
  }

  json log = json::array();
  for (const auto& record : run.log) log.push_back(EncodeLogEntry(record, options, publishing));
  out["log"] = std::move(log);
  return out;
}

// One open object or array while parsing: enough to name the pointer of what comes next.
struct Frame {
  bool is_array = false;
  std::string pointer;
  std::string key;             // last key seen (objects)
  std::size_t next_index = 0;  // next element index (arrays)
  std::unordered_set<std::string> keys;
};

// Thrown out of the parser callback to stop at the first duplicate key or excess depth.
struct ParseProblem {
  FieldError error;
};

}  // namespace

nlohmann::json ParseJson(std::string_view text) {
  std::vector<Frame> stack;
  // The pointer of the value the parser is about to produce.
  auto next_pointer = [&stack]() -> std::string {
    if (stack.empty()) return "";
    Frame& top = stack.back();
    if (top.is_array) return JsonPointerAppend(top.pointer, top.next_index++);
    return JsonPointerAppend(top.pointer, top.key);
  };
  json::parser_callback_t callback = [&](int /*depth*/, json::parse_event_t event,
                                         json& parsed) -> bool {
    switch (event) {
      case json::parse_event_t::object_start:
      case json::parse_event_t::array_start: {
        std::string pointer = next_pointer();
        if (stack.size() >= kMaxDepth) {
          throw ParseProblem{{pointer, "nesting deeper than " + std::to_string(kMaxDepth) +
                                           " levels is not accepted"}};
        }
        Frame frame;
        frame.is_array = event == json::parse_event_t::array_start;
        frame.pointer = std::move(pointer);
        stack.push_back(std::move(frame));
        break;
      }
      case json::parse_event_t::key: {
        Frame& top = stack.back();
        top.key = parsed.get<std::string>();
        if (!top.keys.insert(top.key).second) {
          throw ParseProblem{
              {JsonPointerAppend(top.pointer, top.key), "duplicate key \"" + top.key + "\""}};
        }
        break;
      }
      case json::parse_event_t::value:
        next_pointer();  // advances the array index
        break;
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        stack.pop_back();
        break;
    }
    return true;
  };
  try {
    return json::parse(text.begin(), text.end(), callback, /*allow_exceptions=*/true,
                       /*ignore_comments=*/false);
  } catch (const ParseProblem& problem) {
    throw ScenarioError({problem.error});
  } catch (const json::parse_error& e) {
    std::string message = e.what();
    // Drop nlohmann's "[json.exception.parse_error.101] " tag: it means nothing to a user.
    if (auto close = message.find("] "); close != std::string::npos) {
      message = message.substr(close + 2);
    }
    throw ScenarioError({{"", "invalid JSON at byte " + std::to_string(e.byte) + ": " + message}});
  } catch (const json::exception& e) {
    // A number too large for a double ("1e999"): the parser stops on that value, before the
    // callback sees it, so the open frame names the field it belongs to.
    std::string message = e.what();
    if (auto close = message.find("] "); close != std::string::npos) {
      message = message.substr(close + 2);
    }
    std::string pointer;
    if (!stack.empty()) {
      const Frame& top = stack.back();
      pointer = top.is_array ? JsonPointerAppend(top.pointer, top.next_index)
                             : JsonPointerAppend(top.pointer, top.key);
    }
    throw ScenarioError({{pointer, "invalid JSON: " + message}});
  }
}

Scenario ScenarioFromJson(const nlohmann::json& json_value) {
  const json& j = json_value;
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
    DecodeParams(d, *params, &scenario.params);
  }

  if (!d.ok()) throw ScenarioError(d.TakeErrors());
  auto problems = Validate(scenario);
  if (!problems.empty()) throw ScenarioError(std::move(problems));
  return scenario;
}

nlohmann::json ScenarioToJson(const Scenario& scenario) {
  json model = {{"kind", scenario.model.kind}};
  const ModelKindInfo* info = FindKind(scenario.model.kind);
  if (info == nullptr) {
    throw std::logic_error("codec: unknown model kind \"" + scenario.model.kind + "\"");
  }
  if (info->has_dimension) model["dimension"] = scenario.model.dimension;
  for (const auto& parameter : info->parameters) {
    double number = parameter.default_value;
    for (const auto& [name, given] : scenario.model.parameters) {
      if (name == parameter.name) number = given;
    }
    model[parameter.name] = Finite(number, "model parameter");
  }

  json target = {{"lower", EncodeVector(scenario.target.box.lower, "target bound")},
                 {"upper", EncodeVector(scenario.target.box.upper, "target bound")}};
  if (scenario.target.eta) target["eta"] = EncodeVector(*scenario.target.eta, "eta");

  json obstacles = json::array();
  for (const auto& obstacle : scenario.obstacles) obstacles.push_back(EncodeShape(obstacle));
  json starts = json::array();
  for (const auto& start : scenario.starts) starts.push_back(EncodeVector(start, "start"));

  const Params& p = scenario.params;
  json params = {
      {"funnel",
       {{"rho0", Finite(p.funnel.rho0, "rho0")},
        {"rho_inf", Finite(p.funnel.rho_inf, "rho_inf")},
        {"decay", Finite(p.funnel.decay, "decay")}}},
      {"controller", {{"gain", Finite(p.controller.gain, "gain")}}},
      {"circumvent",
       {{"smoothness", Finite(p.circumvent.smoothness, "smoothness")},
        {"margin_height", Finite(p.circumvent.margin_height, "margin_height")},
        {"margin_time", Finite(p.circumvent.margin_time, "margin_time")}}},
      {"adaptation",
       {{"mu", Finite(p.adaptation.mu, "mu")},
        {"kappa", Finite(p.adaptation.kappa, "kappa")},
        {"theta0", Finite(p.adaptation.theta0, "theta0")},
        {"sign_sharpness", Finite(p.adaptation.sign_sharpness, "sign_sharpness")}}},
      {"smooth_max", {{"nu", Finite(p.smooth_max.nu, "nu")}}},
      {"algorithm",
       {{"strategy", ToString(p.algorithm.strategy)},
        {"max_iterations", p.algorithm.max_iterations},
        {"restarts", p.algorithm.restarts},
        {"seed", p.algorithm.seed},
        {"horizon", Finite(p.algorithm.horizon, "horizon")}}},
  };
  // Written only when set, so the paper's examples (point robots, no limit, the default
  // clearance) round-trip unchanged.
  if (p.verify.clearance) {
    params["verify"] = {{"clearance", Finite(*p.verify.clearance, "clearance")}};
  }
  if (p.robot.radius != 0.0) {
    params["robot"] = {{"radius", Finite(p.robot.radius, "robot radius")}};
  }
  if (p.controller.input_limit != 0.0) {
    params["controller"]["input_limit"] = Finite(p.controller.input_limit, "input_limit");
  }

  return {{"format", kScenarioFormat},
          {"name", scenario.name},
          {"description", scenario.description},
          {"model", std::move(model)},
          {"state_space",
           {{"lower", EncodeVector(scenario.state_space.lower, "state space bound")},
            {"upper", EncodeVector(scenario.state_space.upper, "state space bound")}}},
          {"target", std::move(target)},
          {"obstacles", std::move(obstacles)},
          {"starts", std::move(starts)},
          {"params", std::move(params)}};
}

nlohmann::json ResultToJson(const Scenario& scenario, const SynthesisResult& result,
                            const ResultJsonOptions& options) {
  json runs = json::array();
  const Publishing publishing = PublishingFor(scenario, options);
  for (const auto& run : result.runs) runs.push_back(EncodeRun(run, options, publishing));
  json warnings = json::array();
  for (const auto& warning : result.warnings) warnings.push_back(warning);
  return {{"format", kResultFormat},
          {"name", scenario.name},
          {"runs", std::move(runs)},
          {"warnings", std::move(warnings)},
          {"timing", {{"total_ms", Finite(result.total_ms, "total_ms")}}},
          {"stopped", result.stopped}};
}

nlohmann::json ModelsToJson() {
  json models = json::array();
  for (const auto& info : ModelCatalog()) {
    json entry = {{"kind", info.kind}, {"description", info.description}};
    if (info.has_dimension) {
      // The size is the user's choice; every component is constrained.
      entry["state_size"] = nullptr;
      entry["constrained"] = nullptr;
      entry["dimension"] = {{"minimum", 1},
                            {"maximum", kMaxDimension},
                            {"description", "state size n; the funnel constrains every component"}};
    } else {
      ModelSpec spec;
      spec.kind = info.kind;
      for (const auto& parameter : info.parameters) {
        spec.parameters.emplace_back(parameter.name, parameter.default_value);
      }
      const auto model = MakeModel(spec);
      entry["state_size"] = model->state_size();
      entry["constrained"] = model->constrained();
    }
    json parameters = json::array();
    for (const auto& parameter : info.parameters) {
      parameters.push_back({{"name", parameter.name},
                            {"default", Finite(parameter.default_value, "parameter default")},
                            {"description", parameter.description}});
    }
    entry["parameters"] = std::move(parameters);
    entry["state_names"] = info.state_names;
    entry["input_names"] = info.input_names;
    models.push_back(std::move(entry));
  }
  return {{"models", std::move(models)}};
}

nlohmann::json ErrorsToJson(const std::vector<FieldError>& errors) {
  json out = json::array();
  for (const auto& error : errors) {
    out.push_back({{"pointer", error.pointer}, {"message", error.message}});
  }
  return out;
}

}  // namespace funnelras::codec
