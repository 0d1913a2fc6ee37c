#pragma once
// The map format `funnel-ras-map/1` (codec::kMapFormat; README.md, "Where it works: maps"; its
// schema is the OpenAPI document's Map): a header (scenario, grid, options, the shard a file
// holds) and the cells, one a line, in the shard's cell order.
// A map and the merge of its shards are written by the same function, so they are byte-equal.

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "funnelras/codec.h"
#include "funnelras/problem.h"
#include "funnelras/map_sweep.h"
#include "funnelras/sweep_file.h"

namespace funnelras::sweep {

using MapJson = SweepJson;

/// The header of a map of `problem` over `grid`: format, scenario (name and a digest of its
/// JSON), grid, base state (the first start) and the options that shape the cells; "shard"
/// when the file holds one shard of several.
MapJson MapHeader(const Problem& problem, const MapGrid& grid, const SweepOptions& options);

/// A cell as the format writes it: its status, and what the run measured.
MapJson CellToJson(const MapCell& cell);

/// The document: `header`, then "counts" (cells per status, from the cells), then "cells",
/// one a line. @pre header holds neither "counts" nor "cells".
std::string WriteMapJson(MapJson header, const std::vector<MapJson>& cells);

}  // namespace funnelras::sweep
