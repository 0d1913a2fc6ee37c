// A result as NDJSON lines (funnel-ras-result-stream/1), each written from the same pieces as
// WriteResultJson's document (result_write.h), so the lines put together are that document.

#include <algorithm>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>

#include "funnelras/codec.h"
#include "json_writer.h"
#include "result_parts.h"
#include "result_write.h"

namespace funnelras::codec {

using internal::JsonWriter;

namespace {

std::string Line(JsonWriter& w) {
  std::string text = w.Take();
  text.push_back('\n');
  return text;
}

}  // namespace

ResultStream::ResultStream(const Scenario& scenario, std::size_t runs,
                           const ResultJsonOptions& options)
    : name_(scenario.name), runs_(runs), options_(options), per_run_(options) {
  // 0 is no cap; a share never rounds down to none.
  if (options.max_numbers != 0 && runs > 0) {
    per_run_.max_numbers = std::max<std::size_t>(1, options.max_numbers / runs);
  }
  internal::Publishing publishing = internal::PublishingFor(scenario, options);
  constrained_ = std::move(publishing.constrained);
  tolerance_ = publishing.tolerance;
}

std::string ResultStream::Head() const {
  JsonWriter w(-1);
  w.BeginObject();
  w.Key("format");
  w.String(kResultStreamFormat);
  w.Key("result");
  w.BeginObject();
  internal::WriteHeadMembers(w, name_);
  w.EndObject();
  w.Key("runs");
  w.Integer(static_cast<std::int64_t>(runs_));
  w.EndObject();
  return Line(w);
}

std::string ResultStream::Run(std::size_t index, const RunResult& run) {
  if (index != written_ || index >= runs_) {
    throw std::logic_error("codec: run " + std::to_string(index) + " streamed after " +
                           std::to_string(written_) + " of " + std::to_string(runs_));
  }
  const internal::ResultPlan plan =
      internal::PlanRuns({constrained_, tolerance_}, std::span<const RunResult>(&run, 1), per_run_);
  JsonWriter w(-1, internal::ExpectedBytes(std::span<const RunResult>(&run, 1), plan));
  w.BeginObject();
  w.Key("index");
  w.Integer(static_cast<std::int64_t>(index));
  w.Key("run");
  internal::WriteRun(w, run, per_run_, plan.publishing, plan.runs.front());
  w.EndObject();
  ++written_;
  numbers_ += plan.numbers;
  if (plan.capped_samples) capped_samples_ = std::max(capped_samples_, *plan.capped_samples);
  return Line(w);
}

std::string ResultStream::End(const SynthesisResult& result) const {
  if (written_ != runs_ || result.runs.size() != runs_) {
    throw std::logic_error("codec: stream ended after " + std::to_string(written_) + " of " +
                           std::to_string(runs_) + " runs");
  }
  internal::ResultPlan plan;
  if (capped_samples_ != 0) internal::NoteThinned(plan, capped_samples_, numbers_, options_);
  JsonWriter w(-1);
  w.BeginObject();
  w.Key("end");
  w.BeginObject();
  internal::WriteTailMembers(w, result, plan);
  w.EndObject();
  w.EndObject();
  return Line(w);
}

std::string ResultStream::Problem(const nlohmann::json& problem) {
  JsonWriter w(-1);
  w.BeginObject();
  w.Key("problem");
  w.Value(problem);
  w.EndObject();
  return Line(w);
}

}  // namespace funnelras::codec
