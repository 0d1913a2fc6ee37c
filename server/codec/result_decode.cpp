// Result documents (funnel-ras-result/1) back to what a result's runs draw: status, reason,
// trajectory and funnel, each checked against the scenario's sizes.

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "funnelras/codec.h"
#include "funnelras/model.h"

namespace funnelras::codec {
namespace {

using nlohmann::json;

constexpr const char* kStatuses =
    "expected \"success\", \"failed\", \"rejected\", \"not_attempted\" or \"no_path\"";

// A result document with thousands of bad samples would otherwise answer with a longer list.
constexpr std::size_t kMaxErrors = 50;

std::string At(const std::string& base, const std::string& key) {
  return JsonPointerAppend(base, key);
}
std::string At(const std::string& base, std::size_t index) {
  return JsonPointerAppend(base, index);
}

// A row of finite numbers of the given size, or nothing (with the problem recorded).
std::optional<Vector> NumberRow(const json& value, std::size_t size, const std::string& pointer,
                                const char* what, FieldErrors* errors) {
  if (!value.is_array() || value.size() != size) {
    errors->Add(pointer, std::string("expected ") + what + ": an array of " + std::to_string(size) +
                             " numbers");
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
                         const std::string& pointer, const char* what, FieldErrors* errors) {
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

std::vector<double> Times(const json& object, const std::string& pointer, FieldErrors* errors) {
  std::vector<double> times;
  const std::string here = At(pointer, "t");
  if (!object.contains("t") || !object["t"].is_array()) {
    errors->Add(here, "expected an array of times");
    return times;
  }
  // A run starts at t = 0, so no time comes before it (a time of -1e308 once put a sample
  // of a drawn run at an infinite height in the snapshot's tube, found by fuzzing).
  double previous = 0.0;
  for (std::size_t k = 0; k < object["t"].size(); ++k) {
    const json& item = object["t"][k];
    if (!item.is_number() || !std::isfinite(item.get<double>()) || item.get<double>() < previous) {
      errors->Add(At(here, k), k == 0 ? "expected a finite time of 0 s or later"
                                      : "expected a finite time, not before the one before it");
      if (errors->full()) break;
      continue;
    }
    previous = item.get<double>();
    times.push_back(previous);
  }
  return times;
}

// A box {lower, upper} of `size` numbers each, or nothing (with the problem recorded).
std::optional<Box> BoxFromJson(const json& value, std::size_t size, const std::string& pointer,
                               FieldErrors* errors) {
  if (!value.is_object() || !value.contains("lower") || !value.contains("upper")) {
    errors->Add(pointer, "expected a box (an object with lower and upper)");
    return std::nullopt;
  }
  auto lower = NumberRow(value["lower"], size, At(pointer, "lower"), "a lower corner", errors);
  auto upper = NumberRow(value["upper"], size, At(pointer, "upper"), "an upper corner", errors);
  if (!lower || !upper) return std::nullopt;
  return Box{std::move(*lower), std::move(*upper)};
}

// A finite number under `key`, or nothing (with the problem recorded).
std::optional<double> NumberAt(const json& object, const char* key, const std::string& pointer,
                               FieldErrors* errors) {
  if (!object.contains(key) || !object[key].is_number() ||
      !std::isfinite(object[key].get<double>())) {
    errors->Add(At(pointer, key), "expected a finite number");
    return std::nullopt;
  }
  return object[key].get<double>();
}

// A guided run's legs (absent from other runs and from results written before legs existed).
// Each leg's samples are found from its times in the (perhaps thinned) trajectory; the
// circumvents are not read back, as the run's own are not.
std::vector<Leg> LegsFromJson(const json& value, std::size_t constrained,
                              const std::vector<double>& t, const std::string& pointer,
                              FieldErrors* errors) {
  std::vector<Leg> legs;
  if (!value.is_array()) {
    errors->Add(pointer, "expected the legs (an array)");
    return legs;
  }
  for (std::size_t k = 0; k < value.size() && !errors->full(); ++k) {
    const std::string here = At(pointer, k);
    const json& item = value[k];
    if (!item.is_object()) {
      errors->Add(here, "expected a leg (an object)");
      continue;
    }
    const std::size_t before = errors->count();
    const auto space = BoxFromJson(item.contains("state_space") ? item["state_space"] : json(),
                                   constrained, At(here, "state_space"), errors);
    const auto target = BoxFromJson(item.contains("target") ? item["target"] : json(),
                                    constrained, At(here, "target"), errors);
    const auto rho_inf = NumberAt(item, "rho_inf", here, errors);
    const auto begin = NumberAt(item, "t_begin", here, errors);
    const auto end = NumberAt(item, "t_switch", here, errors);
    if (errors->count() != before) continue;
    if (*end < *begin) {
      errors->Add(At(here, "t_switch"), "expected a time not before t_begin");
      continue;
    }
    Leg leg;
    leg.state_space = *space;
    leg.target = *target;
    leg.rho_inf = *rho_inf;
    leg.t_begin = *begin;
    leg.t_switch = *end;
    // The leg's first sample is the last one at its start (a switching state is written twice,
    // the earlier leg's first), its last the first one at its switching time. Sample times are
    // written to kTimeDigits digits and the legs' times in full: "at" is within that rounding.
    const auto slack = [](double time) { return 1e-8 * std::max(1.0, std::fabs(time)); };
    const auto first = std::upper_bound(t.begin(), t.end(), *begin + slack(*begin));
    leg.first_sample = first == t.begin() ? 0 : static_cast<std::size_t>(first - t.begin()) - 1;
    const auto last = std::lower_bound(t.begin(), t.end(), *end - slack(*end));
    leg.last_sample = last == t.end() ? (t.empty() ? 0 : t.size() - 1)
                                      : static_cast<std::size_t>(last - t.begin());
    legs.push_back(std::move(leg));
  }
  return legs;
}

RunResult RunFromJson(const json& value, std::size_t state_size, std::size_t constrained,
                      const std::string& pointer, FieldErrors* errors) {
  RunResult run;
  if (!value.is_object()) {
    errors->Add(pointer, "expected a run (an object)");
    return run;
  }
  const std::string status_at = At(pointer, "status");
  if (!value.contains("status") || !value["status"].is_string()) {
    errors->Add(status_at, kStatuses);
  } else {
    const auto& status = value["status"].get_ref<const std::string&>();
    if (status == "success") {
      run.status = RunStatus::kSuccess;
    } else if (status == "failed") {
      run.status = RunStatus::kFailed;
    } else if (status == "rejected") {
      run.status = RunStatus::kRejected;
    } else if (status == "not_attempted") {
      run.status = RunStatus::kNotAttempted;
    } else if (status == "no_path") {
      run.status = RunStatus::kNoPath;
    } else {
      errors->Add(status_at, std::string(kStatuses) + ", got \"" + status.substr(0, 40) + "\"");
    }
  }
  if (value.contains("reason") && value["reason"].is_string()) {
    run.reason = value["reason"].get<std::string>();
  }
  // A rejected run, one never attempted, or one the guide found no path for has nothing to
  // draw; its trajectory may be empty or absent.
  if (!value.contains("trajectory") &&
      (run.status == RunStatus::kRejected || run.status == RunStatus::kNotAttempted ||
       run.status == RunStatus::kNoPath)) {
    return run;
  }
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
  if (value.contains("legs")) {
    run.legs = LegsFromJson(value["legs"], constrained, run.trajectory.t, At(pointer, "legs"), errors);
  }
  return run;
}

}  // namespace

SynthesisResult ResultFromJson(const nlohmann::json& document, const Scenario& scenario,
                               const std::string& pointer) {
  FieldErrors errors(kMaxErrors);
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
      (!document["format"].is_string() ||
       document["format"].get_ref<const std::string&>() != kResultFormat)) {
    errors.Add(At(pointer, "format"), std::string("expected \"") + kResultFormat + "\"");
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
  return result;
}

}  // namespace funnelras::codec
