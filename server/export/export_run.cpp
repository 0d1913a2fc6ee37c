// Which run a controller is exported from: of a synthesis, or of a result document.

#include <cctype>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "funnelras/error.h"
#include "funnelras/export.h"
#include "funnelras/leg_scenario.h"

namespace funnelras::exporter {
namespace {

using nlohmann::json;

[[noreturn]] void Refuse(const std::string& pointer, const std::string& message) {
  throw ScenarioError({{pointer, message}});
}

std::string NotExported(int k, RunStatus status, const std::string& reason) {
  std::string text = "run " + std::to_string(k) + " is " + ToString(status) +
                     (reason.empty() ? "" : " (" + reason + ")") +
                     ": only a run that succeeded (verified by the engine) is exported as a "
                     "controller";
  return text;
}

// The run index to take, checked against the number of runs.
int Pick(std::optional<int> k, std::size_t runs, const std::vector<RunStatus>& statuses,
         const std::vector<std::string>& reasons, const std::string& pointer) {
  if (k) {
    if (std::string problem = RunIndexProblem(k, runs); !problem.empty()) Refuse(pointer, problem);
    const auto at = static_cast<std::size_t>(*k);
    if (statuses[at] != RunStatus::kSuccess) Refuse(pointer, NotExported(*k, statuses[at], reasons[at]));
    return *k;
  }
  for (std::size_t j = 0; j < runs; ++j) {
    if (statuses[j] == RunStatus::kSuccess) return static_cast<int>(j);
  }
  std::string why = "no run succeeded, so there is no verified controller to export";
  for (std::size_t j = 0; j < runs; ++j) {
    why += std::string(j == 0 ? ": " : "; ") + "run " + std::to_string(j) + " " +
           ToString(statuses[j]) + (reasons[j].empty() ? "" : " (" + reasons[j] + ")");
  }
  Refuse(pointer, why);
}

// The statuses the result format writes (a stopped run is written failed).
constexpr RunStatus kWritten[] = {RunStatus::kSuccess, RunStatus::kFailed, RunStatus::kRejected,
                                  RunStatus::kNotAttempted, RunStatus::kNoPath};

std::optional<RunStatus> ParseStatus(const std::string& text) {
  for (RunStatus s : kWritten) {
    if (text == ToString(s)) return s;
  }
  return std::nullopt;
}

// A finite number under `key` of `object` (at `object_at`), or false with the problem noted.
bool Number(const json& object, const char* key, const std::string& object_at, FieldErrors& errors,
            double* value) {
  if (!object.contains(key) || !object[key].is_number() ||
      !std::isfinite(object[key].get<double>())) {
    errors.Add(JsonPointerAppend(object_at, key), "expected a finite number");
    return false;
  }
  *value = object[key].get<double>();
  return true;
}

// `size` finite numbers under `key` of `object`, or nothing with the problem noted.
std::optional<Vector> Numbers(const json& object, const char* key, std::size_t size,
                              const std::string& object_at, FieldErrors& errors) {
  const std::string at = JsonPointerAppend(object_at, key);
  if (!object.contains(key) || !object[key].is_array() || object[key].size() != size) {
    errors.Add(at, "expected an array of " + std::to_string(size) + " numbers");
    return std::nullopt;
  }
  Vector out(static_cast<Eigen::Index>(size));
  bool ok = true;
  for (std::size_t i = 0; i < size; ++i) {
    const json& item = object[key][i];
    if (!item.is_number() || !std::isfinite(item.get<double>())) {
      errors.Add(JsonPointerAppend(at, i), "expected a finite number");
      ok = false;
    } else {
      out[static_cast<Eigen::Index>(i)] = item.get<double>();
    }
  }
  return ok ? std::optional<Vector>(std::move(out)) : std::nullopt;
}

// A box {lower, upper} of `size` numbers each under `key` of `object`.
std::optional<Box> ReadBox(const json& object, const char* key, std::size_t size,
                           const std::string& object_at, FieldErrors& errors) {
  const std::string at = JsonPointerAppend(object_at, key);
  if (!object.contains(key) || !object[key].is_object()) {
    errors.Add(at, "expected a box (an object with lower and upper)");
    return std::nullopt;
  }
  auto lower = Numbers(object[key], "lower", size, at, errors);
  auto upper = Numbers(object[key], "upper", size, at, errors);
  if (!lower || !upper) return std::nullopt;
  return Box{std::move(*lower), std::move(*upper)};
}

std::string WrittenStatuses() {
  std::string list;
  for (RunStatus s : kWritten) {
    list += std::string(list.empty() ? "" : ", ") + "\"" + ToString(s) + "\"";
  }
  return list;
}

// The circumvents under "circumvents" of `object`, every digit as the codec writes them,
// checked against the problem (the component in range, positive radius and smoothness).
std::vector<Circumvent> ReadCircumvents(const json& object, const Problem& problem,
                                        const std::string& list_at, FieldErrors& errors) {
  std::vector<Circumvent> out;
  if (!object.contains("circumvents") || !object["circumvents"].is_array()) {
    errors.Add(list_at, "expected the circumvents, an array");
    return out;
  }
  const int nc = problem.model().constrained_size();
  const json& list = object["circumvents"];
  for (std::size_t j = 0; j < list.size(); ++j) {
    const std::string item_at = JsonPointerAppend(list_at, j);
    const json& item = list[j];
    if (!item.is_object()) {
      errors.Add(item_at, "expected a circumvent object");
      continue;
    }
    Circumvent c;
    const auto number = [&](const char* key, double* value) {
      return Number(item, key, item_at, errors, value);
    };
    double dim = 0.0;
    if (number("dim", &dim)) {
      if (dim != std::floor(dim) || dim < 0 || dim >= nc) {
        errors.Add(JsonPointerAppend(item_at, "dim"),
                   "expected a constrained component, a whole number in [0, " +
                       std::to_string(nc - 1) + "]");
      }
      c.dim = static_cast<int>(dim);
    }
    const std::string side_at = JsonPointerAppend(item_at, "side");
    if (item.contains("side") && item["side"] == "lower") {
      c.side = Side::kLower;
    } else if (item.contains("side") && item["side"] == "upper") {
      c.side = Side::kUpper;
    } else {
      errors.Add(side_at, "expected \"lower\" or \"upper\"");
    }
    number("t_enter", &c.t_enter);
    number("t_exit", &c.t_exit);
    number("center", &c.center);
    if (number("radius", &c.radius) && !(c.radius > 0.0)) {
      errors.Add(JsonPointerAppend(item_at, "radius"), "expected a positive radius");
    }
    number("height", &c.height);
    number("base", &c.base);
    if (number("smoothness", &c.smoothness) && !(c.smoothness > 0.0)) {
      errors.Add(JsonPointerAppend(item_at, "smoothness"), "expected a positive smoothness");
    }
    if (item.contains("obstacle") && item["obstacle"].is_string()) {
      c.obstacle_id = item["obstacle"].get<std::string>();
    }
    if (item.contains("obstacle_index") && item["obstacle_index"].is_number_integer()) {
      c.obstacle = item["obstacle_index"].get<int>();
    }
    out.push_back(std::move(c));
  }
  return out;
}

// Where a problem the leg's own problem (LegScenario) finds lies in the leg's fields.
std::string LegField(const std::string& leg_at, const std::string& pointer) {
  for (const auto& [from, to] : {std::pair<std::string, std::string>{"/state_space", "state_space"},
                                 {"/target", "target"},
                                 {"/params/funnel/rho_inf", "rho_inf"},
                                 {"/starts/0", "start"}}) {
    if (pointer.rfind(from, 0) == 0) return JsonPointerAppend(leg_at, to) + pointer.substr(from.size());
  }
  return leg_at;
}

// A guided run's legs as the codec writes them (docs/GUIDED.md): each one's X, target, ρ∞,
// start state and circumvents every digit, so each leg's funnel is rebuilt exactly as the
// synthesis built it; the legs must form a chain in time (leg 0 from t = 0, each from the
// switching time of the one before) and each one's problem must be valid.
std::vector<ExportLeg> ReadLegs(const json& legs, const Problem& problem, const std::string& at,
                                FieldErrors& errors) {
  std::vector<ExportLeg> out;
  if (!legs.is_array() || legs.empty()) {
    errors.Add(at, "expected the run's legs, a non-empty array");
    return out;
  }
  const auto nc = static_cast<std::size_t>(problem.model().constrained_size());
  const auto n = static_cast<std::size_t>(problem.model().state_size());
  // The switching time of the leg before, when it was read (0 before the first leg).
  double previous = 0.0;
  bool known = true;
  for (std::size_t k = 0; k < legs.size() && !errors.full(); ++k) {
    const std::string leg_at = JsonPointerAppend(at, k);
    const json& item = legs[k];
    if (!item.is_object()) {
      errors.Add(leg_at, "expected a leg (an object)");
      known = false;
      continue;
    }
    const std::size_t before = errors.count();
    ExportLeg leg;
    const auto space = ReadBox(item, "state_space", nc, leg_at, errors);
    const auto target = ReadBox(item, "target", nc, leg_at, errors);
    // Results written before the legs held their start state cannot rebuild a leg's problem.
    if (!item.contains("start")) {
      errors.Add(JsonPointerAppend(leg_at, "start"),
                 "expected the leg's start state (" + std::to_string(n) +
                     " numbers): a result written before legs held it must be synthesized again");
    }
    const auto start = item.contains("start") ? Numbers(item, "start", n, leg_at, errors)
                                              : std::nullopt;
    if (Number(item, "rho_inf", leg_at, errors, &leg.rho_inf) && !(leg.rho_inf > 0.0)) {
      errors.Add(JsonPointerAppend(leg_at, "rho_inf"), "expected a positive number");
    }
    const bool begin = Number(item, "t_begin", leg_at, errors, &leg.t_begin);
    const bool end = Number(item, "t_switch", leg_at, errors, &leg.t_switch);
    if (begin && known && leg.t_begin != previous) {
      errors.Add(JsonPointerAppend(leg_at, "t_begin"),
                 k == 0 ? "expected 0: the first leg starts the run"
                        : "expected the t_switch of leg " + std::to_string(k - 1) +
                              ": each leg takes over where the one before it switched");
    }
    if (begin && end && !(leg.t_switch >= leg.t_begin)) {
      errors.Add(JsonPointerAppend(leg_at, "t_switch"), "expected a time not before t_begin");
    }
    previous = leg.t_switch;
    known = end;
    leg.circumvents = ReadCircumvents(item, problem, JsonPointerAppend(leg_at, "circumvents"), errors);
    if (errors.count() != before) continue;
    leg.state_space = *space;
    leg.target = *target;
    leg.start = *start;
    try {
      const Problem own = Problem::Make(
          LegScenario(problem.scenario(), leg.state_space, leg.target, leg.rho_inf, leg.start));
      if (const auto& rejected = own.start_problem(0)) {
        errors.Add(JsonPointerAppend(leg_at, "start"), rejected->message);
      }
    } catch (const ScenarioError& e) {
      for (const FieldError& error : e.errors()) {
        errors.Add(LegField(leg_at, error.pointer), "the leg's problem: " + error.message);
      }
    }
    out.push_back(std::move(leg));
  }
  if (!errors.empty()) return out;
  const Box& last = out.back().target;
  if (!problem.scenario().target.box.ContainsBox(last)) {
    errors.Add(JsonPointerAppend(JsonPointerAppend(at, legs.size() - 1), "target"),
               "expected a box inside the scenario's target: the last leg reaches and stays in it");
  }
  return out;
}

}  // namespace

std::string RunIndexProblem(std::optional<int> k, std::size_t runs) {
  if (!k || (*k >= 0 && static_cast<std::size_t>(*k) < runs)) return {};
  return "there is no run " + std::to_string(*k) + ": there are " + std::to_string(runs) +
         " run(s), one per start, numbered from 0";
}

ExportRun ChooseRun(const SynthesisResult& result, std::optional<int> k,
                    const std::string& pointer) {
  std::vector<RunStatus> statuses;
  std::vector<std::string> reasons;
  for (const RunResult& run : result.runs) {
    statuses.push_back(run.status);
    reasons.push_back(run.reason);
  }
  const int index = Pick(k, result.runs.size(), statuses, reasons, pointer);
  const RunResult& run = result.runs[static_cast<std::size_t>(index)];
  ExportRun out{index, run.status, run.reason, run.circumvents, {}};
  for (const Leg& leg : run.legs) {
    out.legs.push_back({leg.state_space, leg.target, leg.rho_inf, leg.circumvents, leg.t_begin,
                        leg.t_switch, run.trajectory.x.at(leg.first_sample)});
  }
  return out;
}

ExportRun ChooseRun(const json& result, const Problem& problem, std::optional<int> k,
                    const std::string& at, const std::string& run_pointer) {
  FieldErrors errors(50);
  const std::string runs_at = JsonPointerAppend(at, "runs");
  if (!result.is_object() || !result.contains("runs") || !result["runs"].is_array()) {
    Refuse(result.is_object() ? runs_at : at,
           "expected a result document (funnel-ras-result/1) with a \"runs\" array");
  }
  const json& runs = result["runs"];
  if (runs.size() != problem.scenario().starts.size()) {
    Refuse(runs_at, "the result has " + std::to_string(runs.size()) + " run(s) but the scenario " +
                        std::to_string(problem.scenario().starts.size()) +
                        " start(s): it is not this scenario's result");
  }
  std::vector<RunStatus> statuses;
  std::vector<std::string> reasons;
  for (std::size_t j = 0; j < runs.size(); ++j) {
    const std::string here = JsonPointerAppend(runs_at, j);
    const json& run = runs[j];
    const json* status = run.is_object() && run.contains("status") ? &run["status"] : nullptr;
    const auto parsed = status && status->is_string() ? ParseStatus(status->get<std::string>())
                                                      : std::nullopt;
    if (!parsed) {
      errors.Add(JsonPointerAppend(here, "status"),
                 "expected one of " + WrittenStatuses());
      statuses.push_back(RunStatus::kFailed);
    } else {
      statuses.push_back(*parsed);
    }
    reasons.push_back(run.is_object() && run.contains("reason") && run["reason"].is_string()
                          ? run["reason"].get<std::string>()
                          : "");
  }
  errors.ThrowIfAny();
  const int index = Pick(k, runs.size(), statuses, reasons, run_pointer);
  const std::string here = JsonPointerAppend(runs_at, static_cast<std::size_t>(index));
  const json& run = runs[static_cast<std::size_t>(index)];
  ExportRun out{index, statuses[static_cast<std::size_t>(index)],
                reasons[static_cast<std::size_t>(index)], {}, {}};
  if (run.contains("legs")) {
    out.legs = ReadLegs(run["legs"], problem, JsonPointerAppend(here, "legs"), errors);
  } else {
    out.circumvents = ReadCircumvents(run, problem, JsonPointerAppend(here, "circumvents"), errors);
  }
  errors.ThrowIfAny();
  return out;
}

std::string HeaderFileName(const Problem& problem) {
  std::string name;
  for (char c : problem.scenario().name) {
    const auto u = static_cast<unsigned char>(c);
    name += std::isalnum(u) || c == '-' || c == '_' ? c : '_';
    if (name.size() >= 64) break;
  }
  if (name.empty()) name = "controller";
  return name + "-controller.h";
}

}  // namespace funnelras::exporter
