// Synthesis results to result text (funnel-ras-result/1) written straight from the result: the
// samples, which are nearly all of a result, go to the text with no nlohmann node per number;
// the small parts (circumvents, metrics, the log) are the trees ResultToJson makes of them.

#include <string>
#include <vector>

#include "result_write.h"

#include "encode.h"
#include "funnelras/codec.h"
#include "json_writer.h"
#include "result_parts.h"

namespace funnelras::codec {
namespace internal {
namespace {

// Rounded(value, digits), as the tree holds it, written from its decimal digits when they are
// its shortest form (nearly always), which spares finding them again.
void WriteRounded(JsonWriter& w, double value, int digits) {
  const internal::RoundedDecimal rounded = internal::RoundToDigits(value, digits);
  if (rounded.exact()) {
    w.Decimal(rounded.mantissa, rounded.power);
  } else {
    w.Number(rounded.value());
  }
}

void WriteTimes(JsonWriter& w, const std::vector<double>& t, const std::vector<std::size_t>& keep) {
  w.BeginArray();
  for (std::size_t k : keep) WriteRounded(w, Finite(t[k], "time"), internal::kTimeDigits);
  w.EndArray();
}

void WriteSamples(JsonWriter& w, const std::vector<Vector>& samples,
                  const std::vector<std::size_t>& keep, const char* what) {
  w.BeginArray();
  for (std::size_t k : keep) {
    w.BeginArray();
    const Vector& row = samples[k];
    for (Eigen::Index i = 0; i < row.size(); ++i) {
      WriteRounded(w, Finite(row[i], what), internal::kSampleDigits);
    }
    w.EndArray();
  }
  w.EndArray();
}

}  // namespace

// Members in sorted order, as nlohmann::json::dump writes the tree ResultToJson makes.
void WriteRun(JsonWriter& w, const RunResult& run, const ResultJsonOptions& options,
              const internal::Publishing& publishing, const internal::Published& published) {
  const Trajectory& trajectory = run.trajectory;
  const auto& keep = published.keep;
  w.BeginObject();
  w.Key("attempts");
  w.Integer(run.attempts);
  w.Key("circumvents");
  w.Value(internal::EncodeCircumvents(run.circumvents));
  w.Key("end");
  w.String(ToString(run.end));
  w.Key("funnel");
  w.BeginObject();
  w.Key("lower");
  WriteSamples(w, trajectory.lower, keep, "funnel bound");
  w.Key("t");
  // trajectory.t is the same array at the same depth: its text is written once.
  const std::size_t times_begin = w.Position();
  WriteTimes(w, trajectory.t, keep);
  const std::string times = w.TextSince(times_begin);
  w.Key("upper");
  WriteSamples(w, trajectory.upper, keep, "funnel bound");
  w.EndObject();
  if (run.input_limit) {
    w.Key("input_limit");
    w.Value(internal::EncodeInputLimit(*run.input_limit));
  }
  w.Key("iterations");
  w.Integer(run.iterations);
  if (!run.legs.empty()) {
    w.Key("legs");
    w.Value(internal::EncodeLegs(run.legs, run.trajectory));
  }
  w.Key("log");
  w.Value(internal::EncodeLog(run.log, options, publishing));
  w.Key("metrics");
  w.Value(internal::EncodeMetrics(run.metrics));
  if (!run.pointer.empty()) {
    w.Key("pointer");
    w.String(run.pointer);
  }
  w.Key("reason");
  if (run.reason.empty()) {
    w.Null();
  } else {
    w.String(run.reason);
  }
  w.Key("start");
  w.BeginArray();
  for (Eigen::Index i = 0; i < run.start.size(); ++i) w.Number(Finite(run.start[i], "start"));
  w.EndArray();
  w.Key("status");
  w.String(internal::StatusName(run));
  w.Key("stopped");
  w.Bool(internal::WasStopped(run));
  w.Key("trajectory");
  w.BeginObject();
  w.Key("t");
  w.Raw(times);
  if (published.deviation) {
    w.Key("tolerance");
    w.Number(Finite(*published.deviation, "trajectory tolerance"));
  }
  w.Key("u");
  WriteSamples(w, trajectory.u, keep, "input");
  w.Key("x");
  WriteSamples(w, trajectory.x, keep, "state");
  w.EndObject();
  w.EndObject();
}

void WriteHeadMembers(JsonWriter& w, const std::string& name) {
  w.Key("format");
  w.String(kResultFormat);
  w.Key("name");
  w.String(name);
}

void WriteTailMembers(JsonWriter& w, const SynthesisResult& result, const ResultPlan& plan) {
  w.Key("stopped");
  w.Bool(result.stopped);
  if (plan.thinned) {
    w.Key("thinned");
    w.Value(*plan.thinned);
  }
  w.Key("timing");
  w.BeginObject();
  w.Key("total_ms");
  w.Number(Finite(result.total_ms, "total_ms"));
  w.EndObject();
  w.Key("warnings");
  w.BeginArray();
  for (const auto& warning : result.warnings) w.String(warning);
  if (plan.thinned_warning) w.String(*plan.thinned_warning);
  w.EndArray();
}

std::size_t ExpectedBytes(std::span<const RunResult> runs, const ResultPlan& plan) {
  std::size_t bytes = 4096;
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const Trajectory& tr = runs[k].trajectory;
    if (tr.empty()) continue;
    const auto per_sample = static_cast<std::size_t>(2 + tr.x[0].size() + tr.u[0].size() +
                                                     tr.lower[0].size() + tr.upper[0].size());
    bytes += plan.runs[k].keep.size() * per_sample * 14 + 4096 * (1 + runs[k].log.size());
  }
  return bytes;
}

}  // namespace internal

std::string WriteResultJson(const Scenario& scenario, const SynthesisResult& result,
                            const ResultJsonOptions& options, int indent) {
  using internal::JsonWriter;
  const internal::ResultPlan plan = internal::PlanResult(scenario, result, options);
  JsonWriter w(indent, internal::ExpectedBytes(result.runs, plan));
  w.BeginObject();
  internal::WriteHeadMembers(w, scenario.name);
  w.Key("runs");
  w.BeginArray();
  for (std::size_t k = 0; k < result.runs.size(); ++k) {
    internal::WriteRun(w, result.runs[k], options, plan.publishing, plan.runs[k]);
  }
  w.EndArray();
  internal::WriteTailMembers(w, result, plan);
  w.EndObject();
  return w.Take();
}

}  // namespace funnelras::codec
