// WriteResultJson against ResultToJson: the streaming writer must write the document the tree
// encoder builds, for every example, for failed, stopped and rejected runs, under the response
// cap, and for strings and numbers at the edges of what dump writes.

#include <gtest/gtest.h>

#include <atomic>
#include <cctype>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>

#include "funnelras/codec.h"
#include "funnelras/synthesize.h"

namespace funnelras::codec {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

json ReadExample(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return ParseJson(text.str());
}

// The first difference of two texts that must agree but where a number's digits may differ:
// the writer writes each double's shortest form (std::to_chars), where nlohmann's Grisu2 now
// and then writes 17 digits (0.7719221000000001 for 0.7719221). Numbers must then read back as
// the same double, be no longer, and agree on being a float (3.0) or an integer (3); every
// other byte must be the same. Empty when they agree.
std::string Difference(const std::string& text, const std::string& dumped) {
  std::size_t a = 0, b = 0;
  bool in_string = false;
  const auto number_end = [](const std::string& s, std::size_t at) {
    while (at < s.size() && std::strchr("0123456789+-.eE", s[at]) != nullptr) ++at;
    return at;
  };
  while (a < text.size() && b < dumped.size()) {
    const char c = text[a];
    if (!in_string && (c == '-' || std::isdigit(static_cast<unsigned char>(c)))) {
      const std::string x = text.substr(a, number_end(text, a) - a);
      const std::string y = dumped.substr(b, number_end(dumped, b) - b);
      const auto is_float = [](const std::string& n) {
        return n.find_first_of(".eE") != std::string::npos;
      };
      if (x != y && (is_float(x) != is_float(y) || !is_float(x) ||
                     std::strtod(x.c_str(), nullptr) != std::strtod(y.c_str(), nullptr) ||
                     x.size() > y.size())) {
        return "number " + x + " where dump writes " + y + " (byte " + std::to_string(a) + ")";
      }
      a += x.size();
      b += y.size();
      continue;
    }
    if (c != dumped[b]) {
      const std::size_t from = a < 80 ? 0 : a - 80;
      return "byte " + std::to_string(a) + ":\nwriter: " + text.substr(from, 160) +
             "\ndump:   " + dumped.substr(b - (a - from), 160);
    }
    if (in_string && c == '\\') {
      if (a + 1 < text.size() && b + 1 < dumped.size() && text[a + 1] != dumped[b + 1]) {
        return "an escape at byte " + std::to_string(a);
      }
      a += 2;
      b += 2;
      continue;
    }
    if (c == '"') in_string = !in_string;
    ++a;
    ++b;
  }
  if (a != text.size() || b != dumped.size()) return "the lengths differ";
  return "";
}

// What the command line and the server wrote before the writer: ResultToJson's tree dumped
// (strings that are not UTF-8 replaced). The writer's text, compact and indented, must parse to
// the same document, and be that text but for the digits of some numbers (Difference).
void ExpectSameDocument(const Scenario& scenario, const SynthesisResult& result,
                        const ResultJsonOptions& options, const std::string& what) {
  const json tree = ResultToJson(scenario, result, options);
  for (int indent : {-1, 2}) {
    SCOPED_TRACE(what + ", indent " + std::to_string(indent));
    const std::string text = WriteResultJson(scenario, result, options, indent);
    const std::string dumped = tree.dump(indent, ' ', false, json::error_handler_t::replace);
    const json parsed = json::parse(text);
    const json expected = json::parse(dumped);
    EXPECT_TRUE(parsed == expected) << json::diff(expected, parsed).dump(2).substr(0, 4000);
    const std::string difference = Difference(text, dumped);
    EXPECT_EQ(difference, "");
  }
}

// Every example that decodes, synthesized as `funnelras synthesize` does, with the server's
// response cap and without; the rejected one (task1-paper-mu) has no result to write.
TEST(WriteResultJson, WritesWhatResultToJsonBuildsForEveryExample) {
  int written = 0;
  for (const auto& entry : fs::directory_iterator(FUNNELRAS_EXAMPLES_DIR)) {
    if (entry.path().extension() != ".json") continue;
    const std::string name = entry.path().stem().string();
    std::optional<Problem> problem;
    try {
      problem.emplace(ProblemFromJson(ReadExample(entry.path())));
    } catch (const ScenarioError&) {
      continue;
    }
    // A budget, so that a hard example added later stays short; a stopped run is written all
    // the same.
    const SynthesisResult result =
        Synthesize(*problem, {}, StopCondition::After(std::chrono::milliseconds(3000)));
    ExpectSameDocument(problem->scenario(), result, {}, name);
    ResultJsonOptions capped;
    capped.max_numbers = 5000;
    capped.max_numbers_source = "--max-response-numbers";
    ExpectSameDocument(problem->scenario(), result, capped, name + ", capped");
    ++written;
  }
  EXPECT_GE(written, 4);
}

Problem Task1Problem(const std::function<void(json&)>& edit = {}) {
  json scenario = ReadExample(fs::path(FUNNELRAS_EXAMPLES_DIR) / "task1.json");
  if (edit) edit(scenario);
  return ProblemFromJson(scenario);
}

TEST(WriteResultJson, WritesFailedStoppedAndRejectedRuns) {
  // Task 1 with seed 0 and no restarts fails (README, "Examples").
  const Problem failing = Task1Problem([](json& s) {
    s["params"]["algorithm"]["seed"] = 0;
    s["params"]["algorithm"]["restarts"] = 0;
  });
  const SynthesisResult failed = Synthesize(failing);
  ASSERT_EQ(failed.runs.at(0).status, RunStatus::kFailed) << failed.runs[0].reason;
  ExpectSameDocument(failing.scenario(), failed, {}, "failed");

  // Stopped before it began, and part of the way (the search's partial result).
  const std::atomic<bool> cancelled{true};
  const Problem task1 = Task1Problem();
  const SynthesisResult stopped = Synthesize(task1, {}, StopCondition(std::nullopt, &cancelled));
  ASSERT_TRUE(stopped.stopped);
  ExpectSameDocument(task1.scenario(), stopped, {}, "stopped at once");
  const Problem search = Task1Problem([](json& s) { s["params"]["algorithm"]["strategy"] = "search"; });
  const SynthesisResult partial =
      Synthesize(search, {}, StopCondition::After(std::chrono::milliseconds(3)));
  ExpectSameDocument(search.scenario(), partial, {}, "stopped after 3 ms");

  // A rejected start (outside the state space) beside one that runs, and the input limit's
  // report, with every iteration's trajectory in the log.
  const Problem mixed = Task1Problem([](json& s) {
    s["starts"].push_back({9.0, 1.0, 0.0});
    s["params"]["controller"]["input_limit"] = 20.0;
    s["params"]["algorithm"]["strategy"] = "projection";
  });
  SynthesisOptions keep;
  keep.keep_iteration_trajectories = true;
  const SynthesisResult both = Synthesize(mixed, keep);
  ASSERT_EQ(both.runs.at(1).status, RunStatus::kRejected);
  ASSERT_TRUE(both.runs[0].input_limit.has_value());
  ResultJsonOptions with_log;
  with_log.include_iteration_trajectories = true;
  with_log.max_samples = 3;
  ExpectSameDocument(mixed.scenario(), both, with_log, "rejected, input limit, log");
}

// Numbers at each of dump's layouts (and its bounds), and strings that need escaping or are not
// UTF-8, in the fields the writer writes itself.
TEST(WriteResultJson, WritesNumbersAndStringsAsDumpDoes) {
  const Problem task1 = Task1Problem();
  SynthesisResult result = Synthesize(task1);
  ASSERT_FALSE(result.runs.at(0).trajectory.empty());
  const double numbers[] = {0.0,
                            -0.0,
                            1.0,
                            -3.0,
                            0.1 + 0.2,
                            1e-4,
                            1.5e-4,
                            1e-5,
                            -2.5e-7,
                            123456789012345.0,
                            1e15,
                            1.5e15,
                            1e16,
                            1.25e16,
                            1e100,
                            std::numeric_limits<double>::max(),
                            std::numeric_limits<double>::min(),
                            std::numeric_limits<double>::denorm_min()};
  RunResult& run = result.runs[0];
  run.start = Vector::Zero(static_cast<Eigen::Index>(std::size(numbers)));
  for (std::size_t k = 0; k < std::size(numbers); ++k) {
    run.start[static_cast<Eigen::Index>(k)] = numbers[k];
  }
  // Samples are rounded to 7 digits, which leaves these as they are.
  run.trajectory.x[1][0] = 1e-300;
  run.trajectory.x[1][1] = -0.0;
  run.trajectory.u[1][0] = 2.5e22;
  result.total_ms = 1e-9;
  run.reason =
      "a \"quote\", a back\\slash, a\nnew line, \t\x01\x1f, é, ∑, 😀 and bytes \xff\xfe\xc3";
  run.pointer = "/starts/0~1x";
  result.warnings = {"plain", "with \"quotes\"", std::string("nul \0 inside", 12), "\xe2\x82"};
  ExpectSameDocument(task1.scenario(), result, {}, "edge values");
}

TEST(WriteResultJson, RefusesWhatResultToJsonRefuses) {
  const Problem task1 = Task1Problem();
  SynthesisResult result = Synthesize(task1);
  // The last sample is always written.
  result.runs.at(0).trajectory.x.back()[0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(WriteResultJson(task1.scenario(), result), std::logic_error);
  result = Synthesize(task1);
  result.runs.at(0).start[0] = std::numeric_limits<double>::infinity();
  EXPECT_THROW(WriteResultJson(task1.scenario(), result), std::logic_error);
  result = Synthesize(task1);
  result.runs.at(0).trajectory.u.pop_back();
  EXPECT_THROW(WriteResultJson(task1.scenario(), result), std::logic_error);
}

}  // namespace
}  // namespace funnelras::codec
