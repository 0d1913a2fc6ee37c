// libFuzzer target: bytes → the body decoder of POST /api/v1/snapshot (ParseJson, then
// snapshot::DecodeRequest: the scenario, the result document through ResultFromJson, the
// options and their check) → the result encoder and back. Checks that decoding throws nothing
// but ScenarioError, that a decoded result has the sizes it promises, that encoding it and
// decoding that again reaches a fixed point, and that the camera maps a drawn sample to a
// finite pixel position.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <limits>
#include <string>
#include <string_view>

#include "funnelras/codec.h"
#include "funnelras/error.h"
#include "funnelras/problem.h"
#include "funnelras/render.h"
#include "fuzz_check.h"
#include "funnelras/snapshot.h"

namespace funnelras::fuzz {
namespace {

void CheckSizes(const Problem& problem, const SynthesisResult& result) {
  const auto n = static_cast<Eigen::Index>(problem.model().state_size());
  const Eigen::Index nc = problem.scenario().state_space.dimension();
  for (const RunResult& run : result.runs) {
    const Trajectory& tr = run.trajectory;
    if (tr.x.size() != tr.size()) Fail("decoded run: x and t differ in length");
    if (!tr.empty() && (tr.lower.size() != tr.size() || tr.upper.size() != tr.size())) {
      Fail("decoded run: funnel bounds and t differ in length");
    }
    for (const Vector& x : tr.x) {
      if (x.size() != n) Fail("decoded run: a state of the wrong size");
    }
    for (const auto* bounds : {&tr.lower, &tr.upper}) {
      for (const Vector& b : *bounds) {
        if (b.size() != nc) Fail("decoded run: a funnel bound of the wrong size");
      }
    }
  }
}

// The decoder reads what a snapshot draws; the encoder also wants inputs: zeros.
SynthesisResult WithInputs(const Problem& problem, SynthesisResult result) {
  const auto m = static_cast<Eigen::Index>(problem.model().input_size());
  for (RunResult& run : result.runs) {
    run.trajectory.u.assign(run.trajectory.size(), Vector::Zero(m));
  }
  return result;
}

nlohmann::json Encode(const Problem& problem, const SynthesisResult& result) {
  codec::ResultJsonOptions options;
  options.max_samples = std::numeric_limits<std::size_t>::max();  // no thinning
  try {
    return codec::ResultToJson(problem.scenario(), WithInputs(problem, result), options);
  } catch (const std::logic_error& e) {
    Fail(std::string("ResultToJson refused a decoded result: ") + e.what());
  }
}

}  // namespace
}  // namespace funnelras::fuzz

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace funnelras;
  using fuzz::Fail;
  const std::string_view text(reinterpret_cast<const char*>(data), size);

  snapshot::Request request;
  try {
    request = snapshot::DecodeRequest(codec::ParseJson(text));
  } catch (const ScenarioError& e) {
    if (e.errors().empty()) Fail("ScenarioError without errors");
    return 0;
  }
  if (!request.result) return 0;
  const Problem& problem = *request.problem;
  const SynthesisResult& decoded = *request.result;
  fuzz::CheckSizes(problem, decoded);

  // Encoding rounds the samples for display, so the first encoding is the fixed point: decoding
  // it and encoding again must give the same document.
  const nlohmann::json first = fuzz::Encode(problem, decoded);
  fuzz::CheckResultNumbers(first);
  SynthesisResult again;
  try {
    again = snapshot::ResultFromJson(codec::ParseJson(first.dump()), problem);
  } catch (const ScenarioError& e) {
    Fail("ResultFromJson rejects what ResultToJson wrote: " + e.errors().front().pointer + ": " +
         e.errors().front().message);
  }
  if (fuzz::Encode(problem, again) != first) Fail("the result does not round-trip");

  // The options were checked against this result, and the decoder refuses samples more than
  // 1000 widths outside the state space (a state at -1.8e308 once mapped to an infinite
  // pixel) and times before 0 (t = -1e308 once put a sample at an infinite height): every
  // sample of a drawn run has a finite pixel position.
  const auto& constrained = problem.model().constrained();
  const int i = constrained[static_cast<std::size_t>(request.options.components[0])];
  const int j = constrained[static_cast<std::size_t>(request.options.components[1])];
  for (std::size_t r = 0; r < decoded.runs.size(); ++r) {
    // The frame fits the runs drawn: another run's samples have no place in this picture.
    if (request.options.run && static_cast<std::size_t>(*request.options.run) != r) continue;
    const RunResult& run = decoded.runs[r];
    if (run.trajectory.empty()) continue;
    for (std::size_t k : {std::size_t{0}, run.trajectory.size() - 1}) {
      const Vector& x = run.trajectory.x[k];
      const auto position = render::ImagePosition(problem, decoded, request.options, x[i], x[j],
                                                  run.trajectory.t[k]);
      if (!std::isfinite(position[0]) || !std::isfinite(position[1])) {
        Fail("ImagePosition is not finite for a sample of the result");
      }
    }
  }
  return 0;
}
