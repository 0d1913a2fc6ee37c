// Renderer figures: a 1024 × 768 iso snapshot of paper-fig on each GL backend (scene, draw,
// resolve, read back), and the same with the PNG encoding. The context is made once, as the
// server does; the synthesis is outside the timing.
//   build/bench/render_bench --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <memory>
#include <string>

#include "funnelras/render.h"
#include "funnelras/synthesize.h"
#include "test_util.h"

namespace funnelras {
namespace {

using render::GlBackend;

const Scenario& PaperFig() {
  static const Scenario scenario = testing::PaperFig();
  return scenario;
}

const SynthesisResult& PaperFigResult() {
  static const SynthesisResult result = Synthesize(PaperFig());
  return result;
}

void Snapshot(benchmark::State& state, GlBackend backend, bool encode) {
  std::unique_ptr<render::Renderer> renderer;
  try {
    renderer = std::make_unique<render::Renderer>(backend);
  } catch (const render::RenderError& e) {
    state.SkipWithError(e.what());
    return;
  }
  render::SnapshotOptions options;
  options.width = 1024;
  options.height = 768;
  options.view = render::ViewPreset::kIso;
  const Problem problem = Problem::Make(PaperFig());
  const SynthesisResult& result = PaperFigResult();
  std::size_t bytes = 0;
  for (auto _ : state) {
    const render::Image image = renderer->Render(problem, result, options);
    if (encode) bytes = render::EncodePng(image).size();
    benchmark::DoNotOptimize(image.rgba.data());
  }
  state.counters["samples"] = renderer->SamplesFor(options.width, options.height);
  if (encode) state.counters["png_bytes"] = static_cast<double>(bytes);
}

void BM_SnapshotOsMesa(benchmark::State& state) { Snapshot(state, GlBackend::kOsMesa, false); }
void BM_SnapshotEgl(benchmark::State& state) { Snapshot(state, GlBackend::kEgl, false); }
void BM_SnapshotPngOsMesa(benchmark::State& state) { Snapshot(state, GlBackend::kOsMesa, true); }
void BM_SnapshotPngEgl(benchmark::State& state) { Snapshot(state, GlBackend::kEgl, true); }
BENCHMARK(BM_SnapshotOsMesa)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SnapshotEgl)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SnapshotPngOsMesa)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SnapshotPngEgl)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace funnelras

BENCHMARK_MAIN();
