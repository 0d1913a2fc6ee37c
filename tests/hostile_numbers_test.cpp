// Extreme but valid numbers, through the same path as a request: decode, Algorithm 1 under
// the server's default wall-clock budget, encode. Each must end in a success, a failure with
// its reason, or a run marked stopped, and the answer must hold a number wherever the result
// format expects one (nlohmann_json writes NaN as null, so a null there is a NaN upstream).

#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <string>

#include "funnelras/codec.h"
#include "funnelras/http_server.h"
#include "fuzz_check.h"

namespace funnelras::codec {
namespace {

using nlohmann::json;

json Task1Json() {
  std::ifstream in(std::string(FUNNELRAS_EXAMPLES_DIR) + "/task1.json");
  std::stringstream text;
  text << in.rdbuf();
  return ParseJson(text.str());
}

// Every null in `value` where the result format expects a value, as JSON pointers (the rule
// the fuzz targets check, fuzz::NullAllowed).
void CollectNulls(const json& value, const std::string& pointer, std::vector<std::string>& out) {
  if (value.is_null()) {
    if (!fuzz::NullAllowed(pointer)) out.push_back(pointer);
  } else if (value.is_object()) {
    for (const auto& [key, member] : value.items()) {
      CollectNulls(member, JsonPointerAppend(pointer, key), out);
    }
  } else if (value.is_array()) {
    for (std::size_t i = 0; i < value.size(); ++i) {
      CollectNulls(value[i], JsonPointerAppend(pointer, i), out);
    }
  }
}

struct Answer {
  SynthesisResult result;
  json encoded;
  double seconds = 0.0;
};

// Decodes, synthesizes under the server's default budget and encodes, as one request does.
Answer Request(const json& scenario_json) {
  const Scenario scenario = ScenarioFromJson(scenario_json);
  const auto budget = ServerLimits{}.budget;
  const auto begin = std::chrono::steady_clock::now();
  Answer answer;
  answer.result = Synthesize(scenario, {}, StopCondition::After(budget));
  answer.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  answer.encoded = ResultToJson(scenario, answer.result);  // throws on a non-finite number
  return answer;
}

// A success, a failure that says why, or a run the budget cut short; numbers everywhere.
void ExpectAnAnswer(const Answer& answer, const std::string& what) {
  std::vector<std::string> nulls;
  CollectNulls(answer.encoded, "", nulls);
  EXPECT_TRUE(nulls.empty()) << what << ": null at " << nulls.front();
  ASSERT_FALSE(answer.result.runs.empty()) << what;
  for (const RunResult& run : answer.result.runs) {
    if (run.status == RunStatus::kSuccess) continue;
    EXPECT_FALSE(run.reason.empty()) << what << ": a " << ToString(run.status)
                                     << " run without its reason";
  }
  if (answer.result.stopped) {
    EXPECT_FALSE(answer.result.warnings.empty()) << what;
  }
  // Reported, not asserted: the machines are shared (the ctest timeout catches a hang).
  const RunResult& first = answer.result.runs.front();
  std::printf("[ hostile ] %-30s %-8s %6.2f s%s %s\n", what.c_str(), ToString(first.status),
              answer.seconds, answer.result.stopped ? " (stopped by the budget)" : "",
              first.reason.c_str());
}

// The Task 1 arena scaled by `f` about the origin. With `scale_gains`, every gain that
// carries a length is scaled with it, so it is the same problem: μ by f; k̂ by f², since
// v = k̂ ξ̂ ε̂ with ξ̂ ~ 1/length; θ_o by f², since α' = θ/(ψ+α) − κα; the sign sharpness and ν
// by 1/f. ρ is relative to the arena already.
json ScaledTask1(double f, bool scale_gains) {
  json s = Task1Json();
  const std::function<void(json&)> scale = [&](json& v) {
    if (v.is_number()) {
      v = v.get<double>() * f;
    } else if (v.is_structured()) {
      for (auto& e : v) scale(e);
    }
  };
  scale(s["state_space"]);
  scale(s["target"]);
  scale(s["obstacles"][0]["lower"]);
  scale(s["obstacles"][0]["upper"]);
  for (auto& start : s["starts"]) {
    start[0] = start[0].get<double>() * f;
    start[1] = start[1].get<double>() * f;
  }
  if (scale_gains) {
    json& p = s["params"];
    p["controller"]["gain"] = p["controller"]["gain"].get<double>() * f * f;
    p["adaptation"]["mu"] = p["adaptation"]["mu"].get<double>() * f;
    p["adaptation"]["theta0"] = p["adaptation"]["theta0"].get<double>() * f * f;
    p["adaptation"]["sign_sharpness"] = p["adaptation"]["sign_sharpness"].get<double>() / f;
    p["smooth_max"]["nu"] = p["smooth_max"]["nu"].get<double>() / f;
  }
  return s;
}

TEST(HostileNumbers, SharpSmoothMaxNu1e4) {
  json s = Task1Json();
  s["params"]["smooth_max"]["nu"] = 1e4;
  ExpectAnAnswer(Request(s), "nu = 1e4");
}

TEST(HostileNumbers, NearlyRectangularCircumventK1e9) {
  json s = Task1Json();
  s["params"]["circumvent"]["smoothness"] = 1e-9;
  const Answer answer = Request(s);
  ExpectAnAnswer(answer, "smoothness = 1e-9");
  // A step in β that no closed loop can follow: the failure names the field to change.
  const RunResult& run = answer.result.runs.front();
  if (run.status != RunStatus::kSuccess) {
    EXPECT_NE(run.reason.find("/params/circumvent/smoothness"), std::string::npos) << run.reason;
  }
}

TEST(HostileNumbers, LongHorizon1e4) {
  json s = Task1Json();
  s["params"]["algorithm"]["horizon"] = 1e4;
  const Answer answer = Request(s);
  ExpectAnAnswer(answer, "horizon = 1e4 s");
}

TEST(HostileNumbers, EveryExtremeAtOnce) {
  json s = Task1Json();
  s["params"]["smooth_max"]["nu"] = 1e4;
  s["params"]["circumvent"]["smoothness"] = 1e-9;
  s["params"]["algorithm"]["horizon"] = 1e4;
  ExpectAnAnswer(Request(s), "nu, smoothness, horizon");
}

TEST(HostileNumbers, MicroscopicArenaIsRefusedNamingTheGainThatCannotWork) {
  // 1e-6 wide with the paper's gains: μ = 0.1 is wider than every gap (Erratum 3).
  try {
    Request(ScaledTask1(2e-7, /*scale_gains=*/false));
    FAIL() << "a 1e-6 wide arena with μ = 0.1 was accepted";
  } catch (const ScenarioError& e) {
    ASSERT_FALSE(e.errors().empty());
    EXPECT_EQ(e.errors().front().pointer, "/params/adaptation/mu");
  }
}

// The engine has no length scale of its own: the scaled problem is the same problem, up to
// rounding, from 1e-6 to 1e6 wide.
void ExpectTheSameProblem(double f, const std::string& what) {
  const Answer unit = Request(ScaledTask1(1.0, true));
  const Answer scaled = Request(ScaledTask1(f, true));
  ExpectAnAnswer(scaled, what);
  const RunResult& a = unit.result.runs.front();
  const RunResult& b = scaled.result.runs.front();
  ASSERT_EQ(a.status, RunStatus::kSuccess) << a.reason;
  EXPECT_EQ(b.status, RunStatus::kSuccess) << b.reason;
  ASSERT_FALSE(a.log.empty());
  ASSERT_FALSE(b.log.empty());
  ASSERT_TRUE(a.log.front().hit && b.log.front().hit);
  EXPECT_NEAR(b.log.front().hit->t_enter, a.log.front().hit->t_enter, 1e-6);
  EXPECT_NEAR(b.metrics.max_abs_input / f, a.metrics.max_abs_input,
              1e-4 * a.metrics.max_abs_input);
}

TEST(HostileNumbers, MicroscopicArenaWithScaledGainsIsTheSameProblem) {
  ExpectTheSameProblem(2e-7, "arena 1e-6 wide, gains scaled");
}

TEST(HostileNumbers, EnormousArenaWithThePapersGainsFailsSayingWhy) {
  // k̂ = 1 is far too weak for a 1e6 wide funnel: the loop turns stiff and the run ends on
  // the integrator's step cap, with that reason (or on the budget, marked stopped).
  const Answer answer = Request(ScaledTask1(2e5, /*scale_gains=*/false));
  ExpectAnAnswer(answer, "arena 1e6 wide");
  EXPECT_NE(answer.result.runs.front().status, RunStatus::kSuccess);
}

TEST(HostileNumbers, EnormousArenaWithScaledGainsIsTheSameProblem) {
  ExpectTheSameProblem(2e5, "arena 1e6 wide, gains scaled");
}

TEST(HostileNumbers, AThousandObstacles) {
  json s = Task1Json();
  json obstacles = json::array();
  std::mt19937 random(3);
  std::uniform_real_distribution<double> coordinate(0.0, 5.0);
  for (int j = 0; j < 1000; ++j) {
    const double x = coordinate(random);
    const double y = coordinate(random);
    obstacles.push_back({{"id", std::string("grain-").append(std::to_string(j))},
                         {"shape", "ball"},
                         {"center", {x, y}},
                         {"radius", 0.01}});
  }
  s["obstacles"] = obstacles;
  try {
    ExpectAnAnswer(Request(s), "1000 obstacles");
  } catch (const ScenarioError& e) {
    // A grain may cover η or leave no gap for μ: then it is refused, naming the field.
    ASSERT_FALSE(e.errors().empty());
    EXPECT_FALSE(e.errors().front().pointer.empty());
  }
}

TEST(HostileNumbers, ThirtyConstrainedComponents) {
  constexpr int n = 30;
  json s = Task1Json();
  s["model"] = {{"kind", "single_integrator"}, {"dimension", n}};
  s["state_space"] = {{"lower", std::vector<double>(n, 0.0)},
                      {"upper", std::vector<double>(n, 5.0)}};
  s["target"] = {{"lower", std::vector<double>(n, 4.0)}, {"upper", std::vector<double>(n, 4.5)}};
  s["obstacles"] = {{{"id", "block"},
                     {"shape", "box"},
                     {"lower", std::vector<double>(n, 2.0)},
                     {"upper", std::vector<double>(n, 3.0)}}};
  s["starts"] = {std::vector<double>(n, 1.0)};
  const Answer answer = Request(s);
  ExpectAnAnswer(answer, "30 constrained components");
  EXPECT_EQ(answer.result.runs.front().status, RunStatus::kSuccess)
      << answer.result.runs.front().reason;
}

}  // namespace
}  // namespace funnelras::codec
