// Codec figures: ParseJson on hostile request bodies of 1 MiB (the server's default --max-body:
// it bounds a body's size, not its shape), each built to stress one part of the parser; and
// the encoding of paper-fig's result, the tree and its dump against the streaming writer.
//   build/bench/codec_bench --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>

#include "funnelras/codec.h"
#include "funnelras/synthesize.h"

namespace funnelras::codec {
namespace {

constexpr std::size_t kBodyBytes = std::size_t{1} << 20;

enum class Body {
  kEmptyObjects,    // {"extra":{"k0":{},"k1":{},…}}
  kEmptyArrays,     // {"extra":{"k0":[],"k1":[],…}}
  kSmallNumbers,    // [0,1,…,999,0,1,…]
  kDeepNesting,     // [{"a":[{"a":[…60 levels…]}]},…]
  kEscapedStrings,  // ["\"\\\n\u00e9…",…], strings of 4 KiB
  kManyKeys,        // {"k0":0,"k1":1,…}
};

// `open`, then `part(k)` for k = 0, 1, … (comma separated) until the body reaches kBodyBytes,
// then `close`. Returns the body; `count` is how many parts it holds.
template <typename Part>
std::string Repeat(const std::string& open, Part part, const std::string& close,
                   std::size_t& count) {
  std::string body = open;
  for (count = 0; body.size() + close.size() < kBodyBytes; ++count) {
    if (count > 0) body += ',';
    body += part(count);
  }
  return body + close;
}

std::string MakeBody(Body kind, std::size_t& count) {
  switch (kind) {
    case Body::kEmptyObjects:
      return Repeat(R"({"extra":{)",
                    [](std::size_t k) { return "\"k" + std::to_string(k) + "\":{}"; }, "}}", count);
    case Body::kEmptyArrays:
      return Repeat(R"({"extra":{)",
                    [](std::size_t k) { return "\"k" + std::to_string(k) + "\":[]"; }, "}}", count);
    case Body::kSmallNumbers:
      return Repeat(
          "[", [](std::size_t k) { return std::to_string(k % 1000); }, "]", count);
    case Body::kDeepNesting: {
      // 30 object-in-array pairs: 61 levels with the outer array, just under the limit of 64.
      std::string deep;
      for (int level = 0; level < 30; ++level) deep += R"({"a":[)";
      deep += "1";
      for (int level = 0; level < 30; ++level) deep += "]}";
      return Repeat(
          "[", [&deep](std::size_t) { return deep; }, "]", count);
    }
    case Body::kEscapedStrings: {
      std::string text = "\"";
      while (text.size() < 4096) text += R"(\"\\\n\t\u00e9\ud83d\ude00)";
      text += '"';
      return Repeat(
          "[", [&text](std::size_t) { return text; }, "]", count);
    }
    case Body::kManyKeys:
      return Repeat(
          "{",
          [](std::size_t k) {
            return "\"k" + std::to_string(k) + "\":" + std::to_string(k % 1000);
          },
          "}", count);
  }
  return "";
}

void BM_ParseHostileBody(benchmark::State& state, Body kind) {
  std::size_t count = 0;
  const std::string body = MakeBody(kind, count);
  for (auto _ : state) {
    nlohmann::json parsed = ParseJson(body);
    benchmark::DoNotOptimize(parsed);
  }
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(body.size()));
  state.counters["parts"] = static_cast<double>(count);
}
BENCHMARK_CAPTURE(BM_ParseHostileBody, empty_objects, Body::kEmptyObjects)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ParseHostileBody, empty_arrays, Body::kEmptyArrays)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ParseHostileBody, small_numbers, Body::kSmallNumbers)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ParseHostileBody, deep_nesting, Body::kDeepNesting)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ParseHostileBody, escaped_strings, Body::kEscapedStrings)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ParseHostileBody, many_keys, Body::kManyKeys)->Unit(benchmark::kMillisecond);

// examples/paper-fig.json and its result, synthesized once.
struct PaperFigResult {
  Problem problem;
  SynthesisResult result;
};

const PaperFigResult& PaperFig() {
  static const PaperFigResult* fig = [] {
    std::ifstream file(FUNNELRAS_EXAMPLES_DIR "/paper-fig.json");
    std::stringstream text;
    text << file.rdbuf();
    Problem problem = ProblemFromJson(ParseJson(text.str()));
    SynthesisResult result = Synthesize(problem);
    return new PaperFigResult{std::move(problem), std::move(result)};
  }();
  return *fig;
}

// `indent` as the answers use it: -1 for the server's, 2 for `funnelras synthesize -o`.
void BM_EncodePaperFigTree(benchmark::State& state, int indent) {
  const PaperFigResult& fig = PaperFig();
  std::size_t bytes = 0;
  for (auto _ : state) {
    const std::string text =
        ResultToJson(fig.problem.scenario(), fig.result)
            .dump(indent, ' ', false, nlohmann::json::error_handler_t::replace);
    bytes = text.size();
    benchmark::DoNotOptimize(text.data());
  }
  state.counters["bytes"] = static_cast<double>(bytes);
}

void BM_EncodePaperFigWriter(benchmark::State& state, int indent) {
  const PaperFigResult& fig = PaperFig();
  std::size_t bytes = 0;
  for (auto _ : state) {
    const std::string text = WriteResultJson(fig.problem.scenario(), fig.result, {}, indent);
    bytes = text.size();
    benchmark::DoNotOptimize(text.data());
  }
  state.counters["bytes"] = static_cast<double>(bytes);
}
// The answer sampled as the studio asks at 1440x900 (about a sample a pixel of its views, the
// path within half a pixel of the arena: ?max_samples and ?tolerance), whole or as a stream's
// lines.
ResultJsonOptions Sampled(std::size_t max_samples, double tolerance) {
  ResultJsonOptions options;
  options.max_samples = max_samples;
  options.path_tolerance = tolerance / 5.0;  // paper-fig's longest side
  return options;
}
void BM_EncodePaperFigSampled(benchmark::State& state, std::size_t max_samples, double tolerance) {
  const PaperFigResult& fig = PaperFig();
  const ResultJsonOptions options = Sampled(max_samples, tolerance);
  std::size_t bytes = 0;
  for (auto _ : state) {
    const std::string text = WriteResultJson(fig.problem.scenario(), fig.result, options);
    bytes = text.size();
    benchmark::DoNotOptimize(text.data());
  }
  state.counters["bytes"] = static_cast<double>(bytes);
}
void BM_StreamPaperFigSampled(benchmark::State& state, std::size_t max_samples, double tolerance) {
  const PaperFigResult& fig = PaperFig();
  const ResultJsonOptions options = Sampled(max_samples, tolerance);
  std::size_t bytes = 0;
  for (auto _ : state) {
    // Each line on its own, as the server sends and drops it.
    ResultStream stream(fig.problem.scenario(), fig.result.runs.size(), options);
    bytes = stream.Head().size();
    for (std::size_t k = 0; k < fig.result.runs.size(); ++k) {
      const std::string line = stream.Run(k, fig.result.runs[k]);
      bytes += line.size();
      benchmark::DoNotOptimize(line.data());
    }
    bytes += stream.End(fig.result).size();
  }
  state.counters["bytes"] = static_cast<double>(bytes);
}
BENCHMARK_CAPTURE(BM_EncodePaperFigSampled, page, 768, 0.00390625)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_StreamPaperFigSampled, page, 768, 0.00390625)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_StreamPaperFigSampled, defaults, 2000, 0.00125)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_EncodePaperFigTree, compact, -1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_EncodePaperFigWriter, compact, -1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_EncodePaperFigTree, indent2, 2)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_EncodePaperFigWriter, indent2, 2)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace funnelras::codec

BENCHMARK_MAIN();
