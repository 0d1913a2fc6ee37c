#include "funnelras/snapshot.h"

#include <algorithm>
#include <cmath>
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

// A result document with thousands of bad samples would otherwise answer with a longer list.
constexpr std::size_t kMaxErrors = 50;

class Errors {
 public:
  void Add(std::string pointer, std::string message) {
    ++count_;
    if (errors_.size() < kMaxErrors) errors_.push_back({std::move(pointer), std::move(message)});
  }
  std::size_t count() const { return count_; }
  bool full() const { return errors_.size() >= kMaxErrors; }
  void ThrowIfAny() {
    if (count_ == 0) return;
    if (count_ > errors_.size()) {
      errors_.push_back({"", "too many problems; only the first " + std::to_string(kMaxErrors) +
                                 " are listed"});
    }
    throw ScenarioError(std::move(errors_));
  }

 private:
  std::vector<FieldError> errors_;
  std::size_t count_ = 0;
};

std::string At(const std::string& base, const std::string& key) {
  return JsonPointerAppend(base, key);
}
std::string At(const std::string& base, std::size_t index) {
  return JsonPointerAppend(base, index);
}

// A row of finite numbers of the given size, or nothing (with the problem recorded).
std::optional<Vector> NumberRow(const json& value, std::size_t size, const std::string& pointer,
                                const char* what, Errors* errors) {
  if (!value.is_array() || value.size() != size) {
    errors->Add(pointer, std::string("expected ") + what + ": an array of " +
                             std::to_string(size) + " numbers");
    return std::nullopt;
  }
  Vector row(static_cast<Eigen::Index>(size));
  for (std::size_t k = 0; k < size; ++k) {
    const json& item = value[k];
    if (!item.is_number() || !std::isfinite(item.get<double>())) {
      errors->Add(At(pointer, k), "expected a finite number");
      return std::nullopt;
    }
    row[static_cast<Eigen::Index>(k)] = item.get<double>();
  }
  return row;
}

// An array of rows under `key` of `object`, each of `size` numbers, `count` of them.
std::vector<Vector> Rows(const json& object, const char* key, std::size_t size, std::size_t count,
                         const std::string& pointer, const char* what, Errors* errors) {
  std::vector<Vector> rows;
  const std::string here = At(pointer, key);
  if (!object.contains(key) || !object[key].is_array()) {
    errors->Add(here, std::string("expected an array of ") + what);
    return rows;
  }
  const json& array = object[key];
  if (array.size() != count) {
    errors->Add(here, "expected " + std::to_string(count) + " " + what +
                          " (one per time in trajectory/t), got " + std::to_string(array.size()));
    return rows;
  }
  rows.reserve(count);
  for (std::size_t k = 0; k < count && !errors->full(); ++k) {
    auto row = NumberRow(array[k], size, At(here, k), what, errors);
    if (row) rows.push_back(std::move(*row));
  }
  return rows;
}

std::vector<double> Times(const json& object, const std::string& pointer, Errors* errors) {
  std::vector<double> times;
  const std::string here = At(pointer, "t");
  if (!object.contains("t") || !object["t"].is_array()) {
    errors->Add(here, "expected an array of times");
    return times;
  }
  double previous = -std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < object["t"].size(); ++k) {
    const json& item = object["t"][k];
    if (!item.is_number() || !std::isfinite(item.get<double>()) || item.get<double>() < previous) {
      errors->Add(At(here, k), "expected a finite time, not before the one before it");
      if (errors->full()) break;
      continue;
    }
    previous = item.get<double>();
    times.push_back(previous);
  }
  return times;
}

RunResult RunFromJson(const json& value, std::size_t state_size, std::size_t constrained,
                      const std::string& pointer, Errors* errors) {
  RunResult run;
  if (!value.is_object()) {
    errors->Add(pointer, "expected a run (an object)");
    return run;
  }
  const std::string status_at = At(pointer, "status");
  if (!value.contains("status") || !value["status"].is_string()) {
    errors->Add(status_at, "expected \"success\", \"failed\" or \"rejected\"");
  } else {
    const auto& status = value["status"].get_ref<const std::string&>();
    if (status == "success") {
      run.status = RunStatus::kSuccess;
    } else if (status == "failed") {
      run.status = RunStatus::kFailed;
    } else if (status == "rejected") {
      run.status = RunStatus::kRejected;
    } else {
      errors->Add(status_at, "expected \"success\", \"failed\" or \"rejected\", got \"" +
                                 status.substr(0, 40) + "\"");
    }
  }
  if (value.contains("reason") && value["reason"].is_string()) {
    run.reason = value["reason"].get<std::string>();
  }
  // A rejected run has nothing to draw; its trajectory may be empty or absent.
  if (!value.contains("trajectory") && run.status == RunStatus::kRejected) return run;
  const std::string trajectory_at = At(pointer, "trajectory");
  if (!value.contains("trajectory") || !value["trajectory"].is_object()) {
    errors->Add(trajectory_at, "expected the trajectory (an object with t and x)");
    return run;
  }
  const json& trajectory = value["trajectory"];
  const std::size_t before = errors->count();
  run.trajectory.t = Times(trajectory, trajectory_at, errors);
  if (errors->count() != before) return run;
  const std::size_t n = run.trajectory.t.size();
  run.trajectory.x = Rows(trajectory, "x", state_size, n, trajectory_at, "states", errors);
  if (n == 0) return run;
  const std::string funnel_at = At(pointer, "funnel");
  if (!value.contains("funnel") || !value["funnel"].is_object()) {
    errors->Add(funnel_at, "expected the funnel (an object with t, lower and upper)");
    return run;
  }
  const json& funnel = value["funnel"];
  const auto funnel_t = Times(funnel, funnel_at, errors);
  if (funnel_t.size() != n) {
    errors->Add(At(funnel_at, "t"), "expected the trajectory's " + std::to_string(n) + " times");
    return run;
  }
  run.trajectory.lower = Rows(funnel, "lower", constrained, n, funnel_at, "lower bounds", errors);
  run.trajectory.upper = Rows(funnel, "upper", constrained, n, funnel_at, "upper bounds", errors);
  return run;
}

// The arena is drawn to scale, so a sample far outside it has no pixel (a state at -1.8e308
// maps to an infinite one, found by fuzzing). Samples of the constrained components and funnel
// bounds must lie within kDrawableWidths widths of the state space.
constexpr double kDrawableWidths = 1000.0;

void CheckDrawable(const RunResult& run, const Box& space, const std::vector<int>& constrained,
                   const std::string& pointer, Errors* errors) {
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
  for (std::size_t k = 0; k < tr.x.size(); ++k) {
    for (std::size_t c = 0; c < constrained.size(); ++c) {
      const auto ci = static_cast<Eigen::Index>(c);
      const std::string at =
          At(At(At(At(pointer, "trajectory"), "x"), k), static_cast<std::size_t>(constrained[c]));
      if (!check(tr.x[k][constrained[c]], ci, at)) return;
    }
  }
  for (const auto& [bounds, key] : {std::pair{&tr.lower, "lower"}, std::pair{&tr.upper, "upper"}}) {
    for (std::size_t k = 0; k < bounds->size(); ++k) {
      for (Eigen::Index c = 0; c < (*bounds)[k].size(); ++c) {
        const std::string at = At(At(At(At(pointer, "funnel"), key), k), static_cast<std::size_t>(c));
        if (!check((*bounds)[k][c], c, at)) return;
      }
    }
  }
}

template <typename T>
std::optional<T> Whole(const json& value, const std::string& pointer, Errors* errors) {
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

}  // namespace

SynthesisResult ResultFromJson(const nlohmann::json& document, const Scenario& scenario,
                               const std::string& pointer) {
  Errors errors;
  SynthesisResult result;
  std::size_t state_size = 0;
  try {
    state_size = static_cast<std::size_t>(MakeModel(scenario.model)->state_size());
  } catch (const std::exception& e) {
    throw ScenarioError(std::vector<FieldError>{{"/model", e.what()}});
  }
  const auto constrained = static_cast<std::size_t>(scenario.state_space.dimension());
  if (!document.is_object()) {
    errors.Add(pointer, "expected a result (an object, format funnel-ras-result/1)");
    errors.ThrowIfAny();
  }
  if (document.contains("format") &&
      (!document["format"].is_string() || document["format"].get_ref<const std::string&>() !=
                                          codec::kResultFormat)) {
    errors.Add(At(pointer, "format"),
               std::string("expected \"") + codec::kResultFormat + "\"");
  }
  if (!document.contains("runs") || !document["runs"].is_array()) {
    errors.Add(At(pointer, "runs"), "expected the runs (an array)");
    errors.ThrowIfAny();
  }
  const json& runs = document["runs"];
  for (std::size_t k = 0; k < runs.size() && !errors.full(); ++k) {
    result.runs.push_back(
        RunFromJson(runs[k], state_size, constrained, At(At(pointer, "runs"), k), &errors));
  }
  errors.ThrowIfAny();
  const auto model = MakeModel(scenario.model);
  for (std::size_t k = 0; k < result.runs.size(); ++k) {
    CheckDrawable(result.runs[k], scenario.state_space, model->constrained(),
                  At(At(pointer, "runs"), k), &errors);
  }
  errors.ThrowIfAny();
  return result;
}

render::SnapshotOptions OptionsFromJson(const nlohmann::json& document,
                                        const std::string& pointer) {
  Errors errors;
  render::SnapshotOptions options;
  if (!document.is_object()) {
    errors.Add(pointer, "expected the snapshot options (an object)");
    errors.ThrowIfAny();
  }
  for (const auto& item : document.items()) {
    const std::string& key = item.key();
    const json& value = item.value();
    const std::string here = At(pointer, key);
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
        if (auto v = Whole<long>(value[k], At(here, k), &errors)) {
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
        errors.push_back({At("", item.key()),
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
    request.scenario = codec::ScenarioFromJson(scenario_json);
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
      request.result = ResultFromJson(body["result"], request.scenario, "/result");
    } catch (const ScenarioError& e) {
      collect(e);
    }
  }
  if (!errors.empty()) throw ScenarioError(std::move(errors));
  // Options against the arena; without a result the run index is checked against the starts
  // (one run per start).
  SynthesisResult runs_only;
  if (request.result) {
    CheckOptionsOrThrow(request.options, request.scenario, *request.result, "/options");
  } else {
    runs_only.runs.resize(request.scenario.starts.size());
    CheckOptionsOrThrow(request.options, request.scenario, runs_only, "/options");
  }
  return request;
}

}  // namespace funnelras::snapshot
