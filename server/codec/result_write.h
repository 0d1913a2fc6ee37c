#pragma once
// The pieces of a result's text (private to the codec): WriteResultJson puts them together
// as one document, ResultStream (result_stream.cpp) as one line a piece.

#include <cstddef>
#include <span>
#include <string>

#include "funnelras/codec.h"
#include "json_writer.h"
#include "result_parts.h"

namespace funnelras::codec::internal {

/// One run's object, members in sorted order (as dump writes ResultToJson's tree).
/// @throws std::logic_error for a non-finite number.
void WriteRun(JsonWriter& w, const RunResult& run, const ResultJsonOptions& options,
              const Publishing& publishing, const Published& published);
/// The members before "runs": format, name.
void WriteHeadMembers(JsonWriter& w, const std::string& name);
/// The members after "runs": stopped, thinned (when the plan's cap bound), timing, warnings.
void WriteTailMembers(JsonWriter& w, const SynthesisResult& result, const ResultPlan& plan);
/// About what the runs' text takes, so it grows once: a sample's numbers ~14 bytes each.
std::size_t ExpectedBytes(std::span<const RunResult> runs, const ResultPlan& plan);

}  // namespace funnelras::codec::internal
