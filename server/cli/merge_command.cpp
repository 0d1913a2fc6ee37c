#include "merge_command.h"

#include <map>
#include <ostream>
#include <stdexcept>

#include "exit_codes.h"
#include "input.h"
#include "map_json.h"
#include "output.h"
#include "shard.h"

namespace funnelras::cli {
namespace {

struct ShardFile {
  std::string path;
  MapJson header;  // without "shard", "counts" and "cells"
  int index = 0;
  int count = 1;
  std::vector<MapJson> cells;
};

// A merge that cannot be made, with the message saying which file and field.
struct MergeError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

ShardFile ReadShard(const std::string& path) {
  std::string error;
  const std::optional<std::string> text = ReadAll(path, &error);
  if (!text) throw MergeError(error);
  ShardFile shard;
  shard.path = path;
  const std::string source = SourceName(path);
  try {
    shard.header = MapJson::parse(*text);
  } catch (const MapJson::parse_error& e) {
    throw MergeError(source + ": not JSON: " + e.what());
  }
  MapJson& header = shard.header;
  if (!header.is_object() || header.value("format", "") != std::string(codec::kMapFormat)) {
    throw MergeError(source + ": /format: needs \"" + codec::kMapFormat + "\"");
  }
  if (!header.contains("cells") || !header["cells"].is_array()) {
    throw MergeError(source + ": /cells: needs an array");
  }
  for (MapJson& cell : header["cells"]) {
    if (!cell.is_object() || !cell.contains("status") || !cell["status"].is_string()) {
      throw MergeError(source + ": /cells: each cell needs a \"status\"");
    }
    shard.cells.push_back(std::move(cell));
  }
  if (header.contains("shard")) {
    const MapJson& s = header["shard"];
    if (!s.is_object() || !s.contains("index") || !s.contains("count") ||
        !s["index"].is_number_integer() || !s["count"].is_number_integer() ||
        s["count"].get<int>() < 1 || s["index"].get<int>() < 0 ||
        s["index"].get<int>() >= s["count"].get<int>()) {
      throw MergeError(source + ": /shard: needs {\"index\": K, \"count\": N} with 0 <= K < N");
    }
    shard.index = s["index"].get<int>();
    shard.count = s["count"].get<int>();
  }
  for (const char* key : {"shard", "counts", "cells"}) header.erase(key);
  return shard;
}

std::size_t GridCells(const ShardFile& shard) {
  const MapJson n = shard.header.value("grid", MapJson::object()).value("n", MapJson());
  if (!n.is_number_integer() || n.get<int>() < 1) {
    throw MergeError(SourceName(shard.path) + ": /grid/n: needs a whole number of at least 1");
  }
  return static_cast<std::size_t>(n.get<int>()) * static_cast<std::size_t>(n.get<int>());
}

// The cells of the whole map, each from the shard that owns it, after checking that the shards
// make one map.
std::vector<MapJson> Join(const std::vector<ShardFile>& shards) {
  const ShardFile& first = shards.front();
  std::map<int, const ShardFile*> by_index;
  for (const ShardFile& shard : shards) {
    const std::string source = SourceName(shard.path);
    for (const char* key : {"scenario", "grid", "base_state", "options"}) {
      if (shard.header.value(key, MapJson()) != first.header.value(key, MapJson())) {
        throw MergeError(source + ": /" + key + " differs from " + SourceName(first.path) +
                         "'s: not a shard of the same map");
      }
    }
    if (shard.count != first.count) {
      throw MergeError(source + ": /shard/count: " + std::to_string(shard.count) + ", but " +
                       SourceName(first.path) + " is one of " + std::to_string(first.count));
    }
    const auto [at, added] = by_index.emplace(shard.index, &shard);
    if (!added) {
      throw MergeError(source + ": shard " + ShardName(shard.index, shard.count) +
                       " is also in " + SourceName(at->second->path) + " (overlapping shards)");
    }
  }
  std::string missing;
  for (int k = 0; k < first.count; ++k) {
    if (!by_index.contains(k)) missing += (missing.empty() ? "" : ", ") + ShardName(k, first.count);
  }
  if (!missing.empty()) throw MergeError("missing shards: " + missing);

  const std::size_t total = GridCells(first);
  const std::size_t count = static_cast<std::size_t>(first.count);
  for (const ShardFile& shard : shards) {
    const std::size_t index = static_cast<std::size_t>(shard.index);
    const std::size_t owned = total / count + (index < total % count ? 1 : 0);
    if (shard.cells.size() != owned) {
      throw MergeError(SourceName(shard.path) + ": /cells: shard " +
                       ShardName(shard.index, shard.count) + " holds " + std::to_string(owned) +
                       " cells, got " + std::to_string(shard.cells.size()));
    }
  }
  std::vector<MapJson> cells;
  cells.reserve(total);
  for (std::size_t c = 0; c < total; ++c) {
    cells.push_back(by_index.at(static_cast<int>(c % count))->cells[c / count]);
  }
  return cells;
}

}  // namespace

CLI::App& AddMergeCommand(CLI::App& app, MergeArgs* args) {
  CLI::App& command =
      *app.add_subcommand("merge", "Join the shards of a map (map --shard K/N) into one map.");
  command.add_option("SHARD", args->shard_paths, "the shard files, in any order")
      ->type_name("MAP.json")
      ->required();
  command.add_option("-o,--output", args->output_path, "write the map here")
      ->type_name("MAP.json");
  command.footer(
      "The merged map is byte-equal to the one an unsharded run writes. Shards of different\n"
      "scenarios, grids or options, a shard given twice and a missing shard are errors.\n"
      "Exit status: 0 written, 2 the files do not make one map.\n");
  return command;
}

int RunMerge(const MergeArgs& args, std::ostream& out, std::ostream& err) {
  try {
    std::vector<ShardFile> shards;
    for (const std::string& path : args.shard_paths) shards.push_back(ReadShard(path));
    const std::vector<MapJson> cells = Join(shards);
    if (!WriteOutput(args.output_path, WriteMapJson(shards.front().header, cells), out, err)) {
      return kExitUsage;
    }
    return kExitOk;
  } catch (const MergeError& e) {
    err << "funnelras merge: " << e.what() << "\n";
    return kExitUsage;
  }
}

}  // namespace funnelras::cli
