#pragma once
// What the CLI and the HTTP route share to take a snapshot: decoding the part of a result
// document the renderer draws, the snapshot options object, and a POST /api/v1/snapshot body.
// Every problem names its JSON pointer, as the codec does.

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "funnelras/problem.h"
#include "funnelras/render.h"
#include "funnelras/scenario.h"
#include "funnelras/synthesize.h"

namespace funnelras::snapshot {

/// Decodes, from a result document (funnel-ras-result/1), what a snapshot draws: the codec's
/// ResultFromJson (status, reason, trajectory and funnel, sizes checked against the problem's
/// scenario), and then that every sample can be drawn (within 1000 state-space widths of the
/// arena). `pointer` prefixes every error's pointer ("/result" in a request body).
/// @throws ScenarioError with every problem found (at most 50).
SynthesisResult ResultFromJson(const nlohmann::json& json, const Problem& problem,
                               const std::string& pointer = "");

/// Decodes {"width", "height", "view", "azimuth", "elevation", "run", "components"}, every
/// field optional (render::SnapshotOptions' defaults); unknown fields are errors. Range checks
/// against a scenario are CheckOptions'. @throws ScenarioError, pointers under `pointer`.
render::SnapshotOptions OptionsFromJson(const nlohmann::json& json, const std::string& pointer);

/// A where-it-works map file (funnel-ras-map/1, `funnelras map`) as a snapshot draws it.
struct MapFile {
  render::MapLayer layer;      // the grid and each cell's status
  std::string scenario_name;   // "scenario.name", "" when absent
  std::string scenario_digest; // "scenario.digest", "" when absent
};

/// Decodes a map file: its grid and each cell's status (the numbers a cell carries are not
/// read). A shard is refused (its cells are a stride of the grid: merge the shards first).
/// Whether the map fits a scenario is CheckOptions' (pointers under "/map").
/// @throws ScenarioError with every problem found (at most 50), pointers into the file.
MapFile MapFromJson(const nlohmann::json& document);

struct Request {
  std::optional<Problem> problem;  // the scenario, checked once; set when DecodeRequest returns
  std::optional<SynthesisResult> result;  // absent: synthesize first
  render::SnapshotOptions options;
};

/// Decodes a POST /api/v1/snapshot body: either a scenario (with an optional "options"
/// member beside its fields) or {"scenario": …, "result": …, "options": …} with result and
/// options optional. Options are checked against the scenario and, when given, the result
/// (CheckOptions); a bound hit (width 5000) is an error at "/options/width".
/// @throws ScenarioError with pointers into the body.
Request DecodeRequest(const nlohmann::json& body);

/// Checks `options` against the scenario and result, with pointers under `pointer`.
/// @throws ScenarioError.
void CheckOptionsOrThrow(const render::SnapshotOptions& options, const Scenario& scenario,
                         const SynthesisResult& result, const std::string& pointer);

}  // namespace funnelras::snapshot
