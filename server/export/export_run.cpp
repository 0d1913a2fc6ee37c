// Which run a controller is exported from: of a synthesis, or of a result document.

#include <cctype>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "funnelras/error.h"
#include "funnelras/export.h"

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

// A result document's legs are not read yet (a synthesis' are: ChooseRun above).
constexpr const char* kGuidedNotExported =
    "the run is a guided one (its legs each have their own funnel): the exporter chains "
    "them from a synthesis, but does not read a result document's legs yet";

std::string WrittenStatuses() {
  std::string list;
  for (RunStatus s : kWritten) {
    list += std::string(list.empty() ? "" : ", ") + "\"" + ToString(s) + "\"";
  }
  return list;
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
  if (run.contains("legs")) Refuse(JsonPointerAppend(here, "legs"), kGuidedNotExported);
  const std::string list_at = JsonPointerAppend(here, "circumvents");
  if (!run.contains("circumvents") || !run["circumvents"].is_array()) {
    Refuse(list_at, "expected the run's circumvents, an array");
  }
  ExportRun out{index, statuses[static_cast<std::size_t>(index)],
                reasons[static_cast<std::size_t>(index)], {}, {}};
  const int nc = problem.model().constrained_size();
  const json& list = run["circumvents"];
  for (std::size_t j = 0; j < list.size(); ++j) {
    const std::string item_at = JsonPointerAppend(list_at, j);
    const json& item = list[j];
    if (!item.is_object()) {
      errors.Add(item_at, "expected a circumvent object");
      continue;
    }
    Circumvent c;
    const auto number = [&](const char* key, double* value) {
      const std::string key_at = JsonPointerAppend(item_at, key);
      if (!item.contains(key) || !item[key].is_number() || !std::isfinite(item[key].get<double>())) {
        errors.Add(key_at, "expected a finite number");
        return false;
      }
      *value = item[key].get<double>();
      return true;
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
    out.circumvents.push_back(std::move(c));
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
