#include "robustness_route.h"

#include <charconv>
#include <exception>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "funnelras/error.h"
#include "funnelras/robustness_json.h"
#include "funnelras/robustness_study.h"
#include "funnelras/synthesize.h"
#include "job_routes.h"
#include "problem_details.h"
#include "request_limits.h"

// After the engine's headers: httplib.h pulls in <resolv.h>, whose `_res` macro would
// rewrite a parameter name inside Eigen's headers.
#include <httplib.h>

namespace funnelras::http {
namespace {

using Json = nlohmann::json;

struct Replay {
  std::size_t start = 0;
  std::uint64_t seed = 0;
};

// What the body asks for beside the scenario and the result.
struct RobustnessRequest {
  sweep::StudyOptions study;
  std::optional<Replay> replay;
};

// A 64-bit seed: a whole JSON number, or its decimal digits as a string (a JavaScript number
// holds only 53 bits, and the format writes seeds as strings).
std::optional<std::uint64_t> SeedOf(const Json& value) {
  if (value.is_number_unsigned()) return value.get<std::uint64_t>();
  if (!value.is_string()) return std::nullopt;
  const std::string& text = value.get_ref<const std::string&>();
  std::uint64_t seed = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), seed);
  if (text.empty() || error != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return seed;
}

void DecodePerturbations(const Json& value, const std::string& at, FieldErrors& errors,
                         Perturbations* out) {
  if (!value.is_object()) {
    errors.Add(at, "expected an object of disturbance, noise, noise_hold, gain_error, start_error");
    return;
  }
  using Field = double Perturbations::*;
  const std::pair<const char*, Field> fields[] = {{"disturbance", &Perturbations::disturbance},
                                                  {"noise", &Perturbations::noise},
                                                  {"noise_hold", &Perturbations::noise_hold},
                                                  {"gain_error", &Perturbations::gain_error},
                                                  {"start_error", &Perturbations::start_error}};
  for (const auto& [key, v] : value.items()) {
    const std::string field = JsonPointerAppend(at, key);
    Field target = nullptr;
    for (const auto& [name, member] : fields) {
      if (key == name) target = member;
    }
    if (target == nullptr) {
      errors.Add(field, "unknown perturbation (expected disturbance, noise, noise_hold, "
                        "gain_error, start_error)");
    } else if (!v.is_number()) {
      errors.Add(field, "expected a number");
    } else {
      out->*target = v.get<double>();
    }
  }
  // The engine's own check, one field at a time, so each bad one is named.
  for (const auto& [name, member] : fields) {
    Perturbations one;
    one.*member = out->*member;
    if (const std::string why = PerturbationProblem(one); !why.empty()) {
      errors.Add(JsonPointerAppend(at, name), why.substr(why.find(':') + 2));
    }
  }
}

void DecodeReplay(const Json& value, const std::string& at, FieldErrors& errors, Replay* out) {
  if (!value.is_object() || !value.contains("seed")) {
    errors.Add(at, "expected {\"start\": i, \"seed\": \"S\"}: a run of a study, by its seed");
    return;
  }
  for (const auto& [key, v] : value.items()) {
    const std::string field = JsonPointerAppend(at, key);
    if (key == "start") {
      const auto start = WholeIn(v, 0, 1 << 20);
      if (start) {
        out->start = static_cast<std::size_t>(*start);
      } else {
        errors.Add(field, "expected a start index from 0");
      }
    } else if (key == "seed") {
      const auto seed = SeedOf(v);
      if (seed) {
        out->seed = *seed;
      } else {
        errors.Add(field, "expected a run's seed: a whole number, or its decimal digits");
      }
    } else {
      errors.Add(field, "unknown field (expected start, seed)");
    }
  }
}

// @throws ScenarioError naming each bad field.
RobustnessRequest DecodeRobustnessRequest(const Json& body) {
  FieldErrors errors;
  RobustnessRequest request;
  sweep::StudyOptions& study = request.study;
  if (!body.contains("runs") && !body.contains("replay")) {
    errors.Add("/runs", "required: N perturbed runs per start (or replay one run by its seed)");
  }
  if (body.contains("runs") && body.contains("replay")) {
    errors.Add("/replay", "a replay runs one run: leave out runs");
  }
  for (const auto& [key, value] : body.items()) {
    const std::string at = JsonPointerAppend("", key);
    if (key == "scenario" || key == "result") continue;
    if (key == "runs") {
      const auto runs = WholeIn(value, 1, kMaxRobustnessRuns);
      if (runs) {
        study.runs = *runs;
      } else {
        errors.Add(at, "expected a whole number from 1 to " + std::to_string(kMaxRobustnessRuns));
      }
    } else if (key == "seed") {
      const auto seed = SeedOf(value);
      if (seed) {
        study.seed = *seed;
      } else {
        errors.Add(at, "expected a whole number from 0, or its decimal digits");
      }
    } else if (key == "perturbations") {
      DecodePerturbations(value, at, errors, &study.perturbations);
    } else if (key == "to_horizon") {
      if (value.is_boolean()) {
        study.simulation.stop_when_certified = !value.get<bool>();
      } else {
        errors.Add(at, "expected true or false");
      }
    } else if (key == "replay") {
      request.replay.emplace();
      DecodeReplay(value, at, errors, &*request.replay);
    } else {
      errors.Add(at, "unknown field (expected scenario, result, runs, seed, perturbations, "
                     "to_horizon, replay)");
    }
  }
  errors.ThrowIfAny();
  return request;
}

}  // namespace

void RobustnessRoute::Answer(const httplib::Request& req, httplib::Response& res) const {
  const std::optional<Json> body = ReadJobBody(req, res, "/api/v1/robustness", limits_);
  if (!body) return;
  RobustnessRequest request;
  try {
    request = DecodeRobustnessRequest(*body);
  } catch (const ScenarioError& e) {
    SendProblem(res, {422, "invalid-options", "", e.what(), e.errors()});
    return;
  }
  const std::shared_ptr<const Problem> problem = JobProblem(*body, limits_, res);
  if (!problem) return;
  const std::size_t count = problem->scenario().starts.size();
  if (request.replay && request.replay->start >= count) {
    SendProblem(res, {422, "invalid-options", "", "no such start",
                      {{"/replay/start", "the scenario has " + std::to_string(count) +
                                             " start(s), numbered from 0"}}});
    return;
  }
  // The controllers of a given result are read now, so a bad one is a 422 naming its field.
  std::shared_ptr<const std::vector<sweep::StudyStart>> given;
  if (body->contains("result")) {
    try {
      given = std::make_shared<const std::vector<sweep::StudyStart>>(
          sweep::StartsFromResult(*problem, body->at("result")));
    } catch (const ScenarioError& e) {
      SendProblem(res, {422, "invalid-result", "", e.what(), Prefixed("/result", e.errors())});
      return;
    }
  }
  const long long owned =
      static_cast<long long>(request.study.runs) * static_cast<long long>(count);
  if (owned > kMaxStudyRuns) {
    SendProblem(res, {422, "limit-exceeded", "", "the study is too large",
                      {{"/runs", std::to_string(request.study.runs) + " runs for each of " +
                                     std::to_string(count) + " starts is over " +
                                     std::to_string(kMaxStudyRuns) + " runs in one study"}}});
    return;
  }
  auto shared = std::make_shared<const RobustnessRequest>(std::move(request));
  const std::chrono::milliseconds budget = limits_.budget;
  const std::size_t total = shared->replay ? 1 : static_cast<std::size_t>(owned);
  const std::optional<std::string> id = jobs_.Submit(
      "robustness", total, [problem, given, shared, budget](JobControl& control) {
        sweep::StudyOptions options = shared->study;
        options.threads = 1;  // the job holds one CPU slot
        options.cancel = &control.cancel;
        options.on_progress = control.progress;
        // Without a result, the controllers are synthesized once, as a synthesis request would.
        const std::vector<sweep::StudyStart> starts =
            given ? *given
                  : sweep::StartsFromSynthesis(
                        *problem,
                        Synthesize(*problem, {},
                                   StopCondition(StopCondition::Clock::now() + budget,
                                                 &control.cancel)));
        const std::string source = given ? "result" : "synthesized";
        if (!shared->replay) return sweep::RunAndWriteStudy(*problem, starts, options, source);
        const sweep::StudyStart& start = starts[shared->replay->start];
        if (!start.tested) {
          throw std::runtime_error("start " + std::to_string(shared->replay->start) +
                                   " cannot be replayed: " + start.reason);
        }
        std::string replay = sweep::ReplayAndWrite(*problem, start, shared->replay->start,
                                                   shared->replay->seed, options, source);
        control.progress(1, 1);
        return replay;
      });
  SendSubmitted(jobs_, id, res);
}

}  // namespace funnelras::http
