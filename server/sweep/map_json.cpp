#include "funnelras/map_json.h"

#include "funnelras/codec.h"
#include "funnelras/sweep_file.h"

namespace funnelras::sweep {
namespace {

constexpr RunStatus kStatuses[] = {RunStatus::kSuccess,  RunStatus::kFailed,
                                   RunStatus::kStopped,  RunStatus::kRejected,
                                   RunStatus::kNoPath,   RunStatus::kNotAttempted};

}  // namespace

MapJson MapHeader(const Problem& problem, const MapGrid& grid, const SweepOptions& options) {
  const Scenario& scenario = problem.scenario();
  MapJson header;
  header["format"] = codec::kMapFormat;
  header["scenario"] = {{"name", scenario.name}, {"digest", ScenarioDigest(scenario)}};
  header["grid"] = {{"components", {grid.components[0], grid.components[1]}},
                    {"n", grid.n},
                    {"lower", {grid.lower[0], grid.lower[1]}},
                    {"upper", {grid.upper[0], grid.upper[1]}}};
  MapJson base = MapJson::array();
  for (const double x : scenario.starts.front()) base.push_back(x);
  header["base_state"] = base;
  header["options"] = {{"cell_budget_ms", options.cell_budget.count()}};
  if (options.shard.count > 1) {
    header["shard"] = {{"index", options.shard.index}, {"count", options.shard.count}};
  }
  return header;
}

MapJson CellToJson(const MapCell& cell) {
  MapJson json;
  json["status"] = ToString(cell.status);
  // A rejected centre, or one the guide cannot connect to the target, says why and has no run.
  if (cell.status == RunStatus::kRejected || cell.status == RunStatus::kNoPath) {
    json["reason"] = cell.reason;
    return json;
  }
  if (cell.status == RunStatus::kNotAttempted) return json;
  json["iterations"] = cell.iterations;
  if (cell.reach_time) json["reach_time"] = *cell.reach_time;
  if (cell.clearance) json["clearance"] = *cell.clearance;
  if (cell.max_input) json["max_input"] = *cell.max_input;
  return json;
}

std::string WriteMapJson(MapJson header, const std::vector<MapJson>& cells) {
  MapJson counts;
  for (const RunStatus status : kStatuses) counts[ToString(status)] = 0;
  for (const MapJson& cell : cells) {
    MapJson& count = counts[cell.at("status").get<std::string>()];
    count = count.get<int>() + 1;
  }
  header["counts"] = counts;
  return WriteSweepFile(header, "cells", cells);
}

}  // namespace funnelras::sweep
