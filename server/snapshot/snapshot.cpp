#include "funnelras/snapshot.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <memory>
#include <utility>
#include <vector>

#include "funnelras/codec.h"
#include "funnelras/error.h"
#include "funnelras/model.h"

namespace funnelras::snapshot {
namespace {

using nlohmann::json;

// A body with thousands of bad samples or options would otherwise answer with a longer list.
constexpr std::size_t kMaxErrors = 50;

// The arena is drawn to scale, so a sample far outside it has no pixel (a state at -1.8e308
// maps to an infinite one, found by fuzzing). Samples of the constrained components and funnel
// bounds must lie within kDrawableWidths widths of the state space, times within
// kDrawableWidths horizons of the start (t = 1.8e308 once overflowed the tube's height).
constexpr double kDrawableWidths = 1000.0;

void CheckDrawable(const RunResult& run, const Box& space, const std::vector<int>& constrained,
                   double horizon, const std::string& pointer, FieldErrors* errors) {
  const auto check = [&](double v, Eigen::Index c, const std::string& at) {
    const double width = space.upper[c] - space.lower[c];
    if (v < space.lower[c] - kDrawableWidths * width ||
        v > space.upper[c] + kDrawableWidths * width) {
      errors->Add(at, "lies more than 1000 state-space widths outside the state space (got " +
                          json(v).dump() + "): it cannot be drawn");
      return false;
    }
    return true;
  };
  const Trajectory& tr = run.trajectory;
  // Time is drawn to scale too: up the tube, which is as tall as the longest run.
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    if (tr.t[k] > kDrawableWidths * horizon) {
      errors->Add(pointer + JsonPointer({"trajectory", "t", std::to_string(k)}),
                  "lies more than 1000 horizons past the start (got " + json(tr.t[k]).dump() +
                      " s, the horizon is " + json(horizon).dump() + " s): it cannot be drawn");
      return;
    }
  }
  for (std::size_t k = 0; k < tr.x.size(); ++k) {
    for (std::size_t c = 0; c < constrained.size(); ++c) {
      const auto ci = static_cast<Eigen::Index>(c);
      const std::string at =
          pointer + JsonPointer({"trajectory", "x", std::to_string(k), std::to_string(constrained[c])});
      if (!check(tr.x[k][constrained[c]], ci, at)) return;
    }
  }
  for (const auto& [bounds, key] : {std::pair{&tr.lower, "lower"}, std::pair{&tr.upper, "upper"}}) {
    for (std::size_t k = 0; k < bounds->size(); ++k) {
      for (Eigen::Index c = 0; c < (*bounds)[k].size(); ++c) {
        const std::string at =
            pointer + JsonPointer({"funnel", key, std::to_string(k), std::to_string(c)});
        if (!check((*bounds)[k][c], c, at)) return;
      }
    }
  }
}

template <typename T>
std::optional<T> Whole(const json& value, const std::string& pointer, FieldErrors* errors) {
  // 3.0 counts as 3 (as the codec's counts do), 2.5 does not.
  if (value.is_number()) {
    const double d = value.get<double>();
    if (std::isfinite(d) && d == std::floor(d) && std::fabs(d) < 1e9) {
      return static_cast<T>(d);
    }
  }
  errors->Add(pointer, "expected a whole number below 10^9 in size, got " +
                           std::string(value.type_name()) +
                           (value.is_number() ? " " + value.dump() : ""));
  return std::nullopt;
}

// A number, finite. Returns nothing (and says so) otherwise.
std::optional<double> Finite(const json& value, const std::string& pointer, FieldErrors* errors) {
  if (value.is_number() && std::isfinite(value.get<double>())) return value.get<double>();
  errors->Add(pointer, "expected a finite number, got " + std::string(value.type_name()));
  return std::nullopt;
}

// Cells per side a map may have: the renderer draws two triangles a cell.
constexpr long kMaxMapSide = 1000;

void GridFromJson(const json& grid, render::MapLayer* layer, FieldErrors* errors) {
  if (!grid.is_object()) {
    errors->Add("/grid", "expected the grid {components, n, lower, upper}");
    return;
  }
  const json& components = grid.contains("components") ? grid["components"] : json();
  if (!components.is_array() || components.size() != 2) {
    errors->Add("/grid/components", "expected two component indices, e.g. [0, 1]");
  } else {
    for (std::size_t k = 0; k < 2; ++k) {
      if (auto v = Whole<long>(components[k], "/grid/components/" + std::to_string(k), errors)) {
        layer->components[k] = static_cast<int>(*v);
      }
    }
  }
  if (!grid.contains("n")) {
    errors->Add("/grid/n", "is missing: the cells per side");
  } else if (auto n = Whole<long>(grid["n"], "/grid/n", errors)) {
    if (*n < 1 || *n > kMaxMapSide) {
      errors->Add("/grid/n", "must be from 1 to " + std::to_string(kMaxMapSide) + ", got " +
                                 std::to_string(*n));
    } else {
      layer->n = static_cast<int>(*n);
    }
  }
  for (const auto& [key, bounds] : {std::pair{"lower", &layer->lower}, std::pair{"upper", &layer->upper}}) {
    const std::string at = std::string("/grid/") + key;
    const json& value = grid.contains(key) ? grid[key] : json();
    if (!value.is_array() || value.size() != 2) {
      errors->Add(at, "expected the state space's two bounds in the grid's components");
      continue;
    }
    for (std::size_t k = 0; k < 2; ++k) {
      if (auto v = Finite(value[k], at + "/" + std::to_string(k), errors)) (*bounds)[k] = *v;
    }
  }
}

}  // namespace

MapFile MapFromJson(const nlohmann::json& document) {
  FieldErrors errors(kMaxErrors);
  MapFile map;
  if (!document.is_object()) {
    errors.Add("", std::string("expected a map (") + codec::kMapFormat + "), got " +
                       document.type_name());
    errors.ThrowIfAny();
  }
  const json& format = document.contains("format") ? document["format"] : json();
  if (format != codec::kMapFormat) {
    errors.Add("/format", std::string("expected \"") + codec::kMapFormat + "\" (a map made by " +
                              "funnelras map), got " + format.dump().substr(0, 60));
    errors.ThrowIfAny();
  }
  if (document.contains("shard")) {
    errors.Add("/shard", "this file is one shard of a map, a stride of its cells: join the "
                         "shards with funnelras merge first");
  }
  if (document.contains("scenario")) {
    const json& scenario = document["scenario"];
    for (const auto& [key, into] : {std::pair{"name", &map.scenario_name},
                                    std::pair{"digest", &map.scenario_digest}}) {
      if (!scenario.is_object() || !scenario.contains(key)) continue;
      if (scenario[key].is_string()) {
        *into = scenario[key].get<std::string>();
      } else {
        errors.Add(std::string("/scenario/") + key, "expected a string");
      }
    }
  }
  GridFromJson(document.contains("grid") ? document["grid"] : json(), &map.layer, &errors);
  const json& cells = document.contains("cells") ? document["cells"] : json();
  if (!cells.is_array()) {
    errors.Add("/cells", "expected the cells, an array");
  } else {
    constexpr RunStatus kStatuses[] = {RunStatus::kSuccess, RunStatus::kFailed,
                                       RunStatus::kStopped, RunStatus::kRejected,
                                       RunStatus::kNoPath,  RunStatus::kNotAttempted};
    map.layer.cells.reserve(cells.size());
    for (std::size_t k = 0; k < cells.size() && !errors.full(); ++k) {
      const json& cell = cells[k];
      const std::string at = "/cells/" + std::to_string(k) + "/status";
      const json& status = cell.is_object() && cell.contains("status") ? cell["status"] : json();
      const auto found = std::find_if(std::begin(kStatuses), std::end(kStatuses), [&](RunStatus s) {
        return status.is_string() && status.get_ref<const std::string&>() == ToString(s);
      });
      if (found == std::end(kStatuses)) {
        errors.Add(at, "expected \"success\", \"failed\", \"stopped\", \"rejected\", "
                       "\"no_path\" or \"not_attempted\", got " + status.dump().substr(0, 40));
        continue;
      }
      map.layer.cells.push_back(*found);
    }
  }
  errors.ThrowIfAny();
  return map;
}

SynthesisResult ResultFromJson(const nlohmann::json& document, const Problem& problem,
                               const std::string& pointer) {
  const Scenario& scenario = problem.scenario();
  SynthesisResult result = codec::ResultFromJson(document, scenario, pointer);
  FieldErrors errors(kMaxErrors);
  for (std::size_t k = 0; k < result.runs.size(); ++k) {
    CheckDrawable(result.runs[k], scenario.state_space, problem.model().constrained(),
                  scenario.params.algorithm.horizon, JsonPointerAppend(JsonPointerAppend(pointer, "runs"), k), &errors);
  }
  errors.ThrowIfAny();
  return result;
}

render::SnapshotOptions OptionsFromJson(const nlohmann::json& document,
                                        const std::string& pointer) {
  FieldErrors errors(kMaxErrors);
  render::SnapshotOptions options;
  if (!document.is_object()) {
    errors.Add(pointer, "expected the snapshot options (an object)");
    errors.ThrowIfAny();
  }
  for (const auto& item : document.items()) {
    const std::string& key = item.key();
    const json& value = item.value();
    const std::string here = JsonPointerAppend(pointer, key);
    if (key == "width" || key == "height") {
      if (auto v = Whole<long>(value, here, &errors)) {
        // Whole() bounds |v| below 10⁹, so it fits; CheckOptions names the 4096 bound.
        (key == "width" ? options.width : options.height) = static_cast<int>(*v);
      }
    } else if (key == "view") {
      std::optional<render::ViewPreset> view;
      if (value.is_string()) view = render::ParseViewPreset(value.get_ref<const std::string&>());
      if (view) {
        options.view = *view;
      } else {
        errors.Add(here, "expected \"iso\", \"top\" or \"side\"");
      }
    } else if (key == "azimuth" || key == "elevation") {
      if (value.is_number()) {
        (key == "azimuth" ? options.azimuth : options.elevation) = value.get<double>();
      } else {
        errors.Add(here, "expected a number of degrees");
      }
    } else if (key == "run") {
      if (value.is_null()) continue;  // every run
      if (auto v = Whole<long>(value, here, &errors)) {
        options.run = static_cast<int>(*v);
      }
    } else if (key == "components") {
      if (!value.is_array() || value.size() != 2) {
        errors.Add(here, "expected two component indices, e.g. [0, 1]");
        continue;
      }
      for (std::size_t k = 0; k < 2; ++k) {
        if (auto v = Whole<long>(value[k], JsonPointerAppend(here, k), &errors)) {
          options.components[k] = static_cast<int>(*v);
        }
      }
    } else {
      errors.Add(here, "unknown field \"" + key.substr(0, 40) +
                           "\" (expected width, height, view, azimuth, elevation, run, "
                           "components)");
    }
  }
  errors.ThrowIfAny();
  return options;
}

void CheckOptionsOrThrow(const render::SnapshotOptions& options, const Scenario& scenario,
                         const SynthesisResult& result, const std::string& pointer) {
  auto errors = render::CheckOptions(options, scenario, result);
  if (errors.empty()) return;
  for (auto& error : errors) error.pointer = pointer + error.pointer;
  throw ScenarioError(std::move(errors));
}

Request DecodeRequest(const nlohmann::json& body) {
  if (!body.is_object()) {
    throw ScenarioError(std::vector<FieldError>{
        {"", "expected a scenario, or {\"scenario\": …, \"result\": …}"}});
  }
  Request request;
  std::vector<FieldError> errors;
  auto collect = [&errors](const ScenarioError& e) {
    errors.insert(errors.end(), e.errors().begin(), e.errors().end());
  };
  // The two forms: {"scenario": …} wraps, anything else is a scenario itself.
  const bool wrapped = body.contains("scenario");
  std::string scenario_at = "";
  json scenario_json;
  if (wrapped) {
    for (const auto& item : body.items()) {
      if (item.key() != "scenario" && item.key() != "result" && item.key() != "options") {
        errors.push_back({JsonPointerAppend("", item.key()),
                          "unknown field \"" + item.key().substr(0, 40) +
                              "\" (expected scenario, result, options)"});
      }
    }
    scenario_at = "/scenario";
    scenario_json = body["scenario"];
  } else {
    scenario_json = body;
    scenario_json.erase("options");
  }
  bool have_scenario = false;
  try {
    request.problem.emplace(codec::ProblemFromJson(scenario_json));
    have_scenario = true;
  } catch (const ScenarioError& e) {
    for (const auto& error : e.errors()) errors.push_back({scenario_at + error.pointer, error.message});
  }
  if (body.contains("options")) {
    try {
      request.options = OptionsFromJson(body["options"], "/options");
    } catch (const ScenarioError& e) {
      collect(e);
    }
  }
  if (have_scenario && wrapped && body.contains("result") && !body["result"].is_null()) {
    try {
      request.result = ResultFromJson(body["result"], *request.problem, "/result");
    } catch (const ScenarioError& e) {
      collect(e);
    }
  }
  if (!errors.empty()) throw ScenarioError(std::move(errors));
  // Options against the arena; without a result the run index is checked against the starts
  // (one run per start).
  SynthesisResult runs_only;
  if (request.result) {
    CheckOptionsOrThrow(request.options, request.problem->scenario(), *request.result, "/options");
  } else {
    runs_only.runs.resize(request.problem->scenario().starts.size());
    CheckOptionsOrThrow(request.options, request.problem->scenario(), runs_only, "/options");
  }
  return request;
}

}  // namespace funnelras::snapshot
