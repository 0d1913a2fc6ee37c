#include "funnelras/map_json.h"

#include <cstdint>
#include <cstdio>

#include "funnelras/codec.h"

namespace funnelras::sweep {
namespace {

// FNV-1a, 64 bits, of the scenario as the codec writes it: two shards of one map name the same
// scenario, whatever the files' spelling.
std::string Digest(const Scenario& scenario) {
  std::uint64_t hash = 0xcbf29ce484222325ULL;
  for (const char c : codec::ScenarioToJson(scenario).dump()) {
    hash ^= static_cast<unsigned char>(c);
    hash *= 0x100000001b3ULL;
  }
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(hash));
  return std::string("fnv1a64:") + text;
}

constexpr RunStatus kStatuses[] = {RunStatus::kSuccess, RunStatus::kFailed, RunStatus::kStopped,
                                   RunStatus::kRejected, RunStatus::kNotAttempted};

}  // namespace

MapJson MapHeader(const Problem& problem, const MapGrid& grid, const SweepOptions& options) {
  const Scenario& scenario = problem.scenario();
  MapJson header;
  header["format"] = codec::kMapFormat;
  header["scenario"] = {{"name", scenario.name}, {"digest", Digest(scenario)}};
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
  if (cell.status == RunStatus::kRejected) json["reason"] = cell.reason;
  if (cell.status == RunStatus::kRejected || cell.status == RunStatus::kNotAttempted) return json;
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
  // The header indented, then the cells one a line in place of its closing brace.
  std::string text = header.dump(2, ' ', false, nlohmann::json::error_handler_t::replace);
  text.resize(text.size() - 2);  // "\n}"
  text += ",\n  \"cells\": [";
  for (std::size_t k = 0; k < cells.size(); ++k) {
    text += k == 0 ? "\n    " : ",\n    ";
    text += cells[k].dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  }
  text += cells.empty() ? "]\n}\n" : "\n  ]\n}\n";
  return text;
}

}  // namespace funnelras::sweep
