// libFuzzer target: bytes → the scenario decoder the CLI and the HTTP server use (ParseJson
// with its duplicate-key and depth checks, ScenarioFromJson with unknown fields and Validate)
// → a bounded synthesis → the result encoder. Checks that the decoder throws nothing but
// ScenarioError, that a decoded scenario validates and round-trips through ScenarioToJson, that
// synthesis of a valid scenario throws nothing, and that the encoded result has a finite number
// wherever the format expects one.

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>
#include <string_view>

#include "funnelras/codec.h"
#include "funnelras/error.h"
#include "funnelras/scenario.h"
#include "funnelras/stop.h"
#include "funnelras/synthesize.h"
#include "fuzz_check.h"

namespace funnelras::fuzz {
namespace {

// The HTTP server's default limits (ServerLimits), so the fuzzer explores what a request may
// carry, then smaller caps on the work itself so one input stays well under libFuzzer's timeout.
constexpr std::size_t kMaxObstacles = 256;
constexpr std::size_t kMaxStarts = 16;
constexpr double kMaxHorizon = 120.0;
constexpr int kMaxIterations = 200;
constexpr int kMaxRestarts = 50;

constexpr std::size_t kFuzzStarts = 3;
constexpr double kFuzzHorizon = 4.0;  // s
constexpr int kFuzzIterations = 3;
constexpr int kFuzzRestarts = 1;
constexpr std::chrono::milliseconds kBudget{200};

std::string Describe(const ScenarioError& e) {
  return e.errors().empty() ? std::string("(no errors)") : e.errors().front().pointer + ": " +
                                                               e.errors().front().message;
}

void CheckErrors(const ScenarioError& e) {
  if (e.errors().empty()) Fail("ScenarioError without errors");
  for (const auto& error : e.errors()) {
    if (!error.pointer.empty() && error.pointer.front() != '/') {
      Fail("error pointer \"" + error.pointer + "\" is not an RFC 6901 pointer");
    }
    if (error.message.empty()) Fail("error at \"" + error.pointer + "\" has no message");
  }
}

bool WithinServerLimits(const Scenario& scenario) {
  const AlgorithmParams& algorithm = scenario.params.algorithm;
  return scenario.obstacles.size() <= kMaxObstacles && scenario.starts.size() <= kMaxStarts &&
         algorithm.horizon <= kMaxHorizon && algorithm.max_iterations <= kMaxIterations &&
         algorithm.restarts <= kMaxRestarts;
}

void CheckMetrics(const Scenario& scenario, const nlohmann::json& result) {
  for (std::size_t k = 0; k < result["runs"].size(); ++k) {
    const nlohmann::json& run = result["runs"][k];
    const std::string at = std::string("/runs/").append(std::to_string(k));
    for (const char* key : {"max_abs_input", "control_effort", "min_funnel_margin"}) {
      if (!run["metrics"][key].is_number()) Fail(at + "/metrics/" + key + " is not a number");
    }
    // Null only where there is nothing to be clear of (or no trajectory to measure, or a path
    // that cannot be bounded, which the tolerance's null says).
    if (!scenario.obstacles.empty() && !run["trajectory"]["t"].empty() &&
        run["metrics"]["clearance_tolerance"].is_number() &&
        !run["metrics"]["min_clearance"].is_number()) {
      Fail(at + "/metrics/min_clearance is not a number though the arena has obstacles");
    }
  }
}

}  // namespace
}  // namespace funnelras::fuzz

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace funnelras;
  using fuzz::Fail;
  const std::string_view text(reinterpret_cast<const char*>(data), size);

  Scenario scenario;
  try {
    scenario = codec::ScenarioFromJson(codec::ParseJson(text));
  } catch (const ScenarioError& e) {
    fuzz::CheckErrors(e);
    return 0;
  }
  // Anything else escaping the decoder (std::invalid_argument, json::exception) is a finding:
  // the contract is ScenarioError with pointers.

  if (const auto problems = Validate(scenario); !problems.empty()) {
    Fail("ScenarioFromJson returned a scenario Validate rejects: " + problems.front().pointer +
         ": " + problems.front().message);
  }
  // Encoding writes every default out; decoding that must give a valid scenario again.
  const nlohmann::json encoded = codec::ScenarioToJson(scenario);
  try {
    const Scenario again = codec::ScenarioFromJson(codec::ParseJson(encoded.dump()));
    if (codec::ScenarioToJson(again) != encoded) Fail("ScenarioToJson does not round-trip");
  } catch (const ScenarioError& e) {
    Fail("ScenarioToJson wrote a document ScenarioFromJson rejects: " + fuzz::Describe(e));
  }

  if (!fuzz::WithinServerLimits(scenario)) return 0;
  AlgorithmParams& algorithm = scenario.params.algorithm;
  algorithm.horizon = std::min(algorithm.horizon, fuzz::kFuzzHorizon);
  algorithm.max_iterations = std::min(algorithm.max_iterations, fuzz::kFuzzIterations);
  algorithm.restarts = std::min(algorithm.restarts, fuzz::kFuzzRestarts);
  if (scenario.starts.size() > fuzz::kFuzzStarts) scenario.starts.resize(fuzz::kFuzzStarts);

  SynthesisResult result;
  try {
    result = Synthesize(scenario, SynthesisOptions{}, StopCondition::After(fuzz::kBudget));
  } catch (const ScenarioError& e) {
    Fail("Synthesize rejected a scenario the decoder accepted: " + fuzz::Describe(e));
  }
  nlohmann::json out;
  try {
    out = codec::ResultToJson(scenario, result);
  } catch (const std::logic_error& e) {
    Fail(std::string("ResultToJson refused the result: ") + e.what());
  }
  fuzz::CheckResultNumbers(out);
  // The text a client reads, which the server and the command line write with WriteResultJson:
  // NaN would have become null there, and it must be ResultToJson's document.
  const nlohmann::json read = nlohmann::json::parse(codec::WriteResultJson(scenario, result));
  if (read != nlohmann::json::parse(out.dump())) {
    Fail("WriteResultJson disagrees with ResultToJson");
  }
  fuzz::CheckResultNumbers(read);
  fuzz::CheckMetrics(scenario, out);
  return 0;
}
