#include "merge_command.h"

#include <map>
#include <ostream>
#include <stdexcept>

#include "exit_codes.h"
#include "input.h"
#include "funnelras/codec.h"
#include "funnelras/map_json.h"
#include "funnelras/robustness_json.h"
#include "output.h"
#include "shard.h"

namespace funnelras::cli {

using sweep::kRobustnessFormat;
using sweep::SweepJson;
using sweep::WriteMapJson;
using sweep::WriteRobustnessJson;

namespace {

// The formats merge joins, and the array each holds its items in.
struct Format {
  const char* name;
  const char* items;
  /// The header keys that must agree between the shards of one file.
  std::vector<const char*> same;
};

const Format kFormats[] = {
    {codec::kMapFormat, "cells", {"scenario", "grid", "base_state", "options"}},
    {kRobustnessFormat, "runs", {"scenario", "controller", "study", "starts"}},
};

struct ShardFile {
  std::string path;
  const Format* format = nullptr;
  SweepJson header;  // without "shard", "counts" and the items
  int index = 0;
  int count = 1;
  std::vector<SweepJson> items;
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
    shard.header = SweepJson::parse(*text);
  } catch (const SweepJson::parse_error& e) {
    throw MergeError(source + ": not JSON: " + e.what());
  }
  SweepJson& header = shard.header;
  const std::string format = header.is_object() ? header.value("format", "") : "";
  for (const Format& known : kFormats) {
    if (format == known.name) shard.format = &known;
  }
  if (shard.format == nullptr) {
    throw MergeError(source + ": /format: needs \"" + codec::kMapFormat + "\" or \"" +
                     kRobustnessFormat + "\"");
  }
  const std::string items = shard.format->items;
  if (!header.contains(items) || !header[items].is_array()) {
    throw MergeError(source + ": /" + items + ": needs an array");
  }
  for (SweepJson& item : header[items]) {
    if (!item.is_object() || !item.contains("status") || !item["status"].is_string()) {
      throw MergeError(source + ": /" + items + ": each needs a \"status\"");
    }
    shard.items.push_back(std::move(item));
  }
  if (header.contains("shard")) {
    const SweepJson& s = header["shard"];
    if (!s.is_object() || !s.contains("index") || !s.contains("count") ||
        !s["index"].is_number_integer() || !s["count"].is_number_integer() ||
        s["count"].get<int>() < 1 || s["index"].get<int>() < 0 ||
        s["index"].get<int>() >= s["count"].get<int>()) {
      throw MergeError(source + ": /shard: needs {\"index\": K, \"count\": N} with 0 <= K < N");
    }
    shard.index = s["index"].get<int>();
    shard.count = s["count"].get<int>();
  }
  for (const std::string key : {"shard", "counts", items.c_str()}) header.erase(key);
  // A shard's summaries are of its own runs; the merge makes them again from all the runs.
  if (header.contains("starts") && header["starts"].is_array()) {
    for (SweepJson& start : header["starts"]) {
      if (start.is_object()) start.erase("summary");
    }
  }
  return shard;
}

// The shards by index, after checking that they make one file: one format, the same header,
// one count, each shard once, none missing.
std::map<int, const ShardFile*> Check(const std::vector<ShardFile>& shards) {
  const ShardFile& first = shards.front();
  std::map<int, const ShardFile*> by_index;
  for (const ShardFile& shard : shards) {
    const std::string source = SourceName(shard.path);
    if (shard.format != first.format) {
      throw MergeError(source + ": /format: " + shard.format->name + ", but " +
                       SourceName(first.path) + " is " + first.format->name);
    }
    for (const char* key : first.format->same) {
      if (shard.header.value(key, SweepJson()) != first.header.value(key, SweepJson())) {
        throw MergeError(source + ": /" + key + " differs from " + SourceName(first.path) +
                         "'s: not a shard of the same " +
                         (first.format == &kFormats[0] ? "map" : "study"));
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
  return by_index;
}

void CheckShare(const ShardFile& shard, std::size_t owned) {
  if (shard.items.size() != owned) {
    throw MergeError(SourceName(shard.path) + ": /" + shard.format->items + ": shard " +
                     ShardName(shard.index, shard.count) + " holds " + std::to_string(owned) +
                     ", got " + std::to_string(shard.items.size()));
  }
}

// A whole number at `key` of `json` of at least `min`, or the error naming `where`.
std::size_t Whole(const SweepJson& json, const char* key, int min, const std::string& where) {
  const SweepJson value = json.is_object() ? json.value(key, SweepJson()) : SweepJson();
  if (!value.is_number_integer() || value.get<long long>() < min) {
    throw MergeError(where + ": needs a whole number of at least " + std::to_string(min));
  }
  return static_cast<std::size_t>(value.get<long long>());
}

// The map: every cell from the shard that owns it.
std::string JoinMap(const std::vector<ShardFile>& shards) {
  const std::map<int, const ShardFile*> by_index = Check(shards);
  const ShardFile& first = shards.front();
  const std::size_t n = Whole(first.header.value("grid", SweepJson::object()), "n", 1,
                              SourceName(first.path) + ": /grid/n");
  const std::size_t total = n * n;
  for (const ShardFile& shard : shards) CheckShare(shard, Shard{shard.index, shard.count}.Share(total));
  const auto count = static_cast<std::size_t>(first.count);
  std::vector<SweepJson> cells;
  cells.reserve(total);
  for (std::size_t c = 0; c < total; ++c) {
    cells.push_back(by_index.at(static_cast<int>(c % count))->items[c / count]);
  }
  return WriteMapJson(first.header, cells);
}

// The study: every run of every tested start from the shard that owns it, in (start, run)
// order, each where its own "start" and "run" say.
std::string JoinRobustness(const std::vector<ShardFile>& shards) {
  Check(shards);
  const ShardFile& first = shards.front();
  const std::string source = SourceName(first.path);
  const std::size_t runs =
      Whole(first.header.value("study", SweepJson::object()), "runs", 1, source + ": /study/runs");
  const SweepJson starts = first.header.value("starts", SweepJson());
  if (!starts.is_array()) throw MergeError(source + ": /starts: needs an array");
  std::vector<SweepJson> entries;
  std::vector<std::size_t> tested;
  for (const SweepJson& entry : starts) {
    if (!entry.is_object()) throw MergeError(source + ": /starts: needs objects");
    if (!entry.contains("skipped")) tested.push_back(entries.size());
    entries.push_back(entry);
  }
  std::map<std::pair<std::size_t, std::size_t>, const SweepJson*> found;  // (start, run)
  for (const ShardFile& shard : shards) {
    const Shard owner{shard.index, shard.count};
    for (std::size_t k = 0; k < shard.items.size(); ++k) {
      const std::string where = SourceName(shard.path) + ": /runs/" + std::to_string(k);
      const SweepJson& run = shard.items[k];
      const std::size_t s = Whole(run, "start", 0, where + "/start");
      const std::size_t r = Whole(run, "run", 0, where + "/run");
      if (s >= entries.size() || entries[s].contains("skipped") || r >= runs) {
        throw MergeError(where + ": not a run of this study");
      }
      if (!owner.Owns(s * runs + r)) {
        throw MergeError(where + ": run " + std::to_string(r) + " of start " + std::to_string(s) +
                         " is not shard " + ShardName(shard.index, shard.count) + "'s");
      }
      if (!found.emplace(std::pair{s, r}, &run).second) {
        throw MergeError(where + ": run " + std::to_string(r) + " of start " + std::to_string(s) +
                         " is there twice");
      }
    }
  }
  std::vector<SweepJson> all;
  all.reserve(found.size());
  for (const std::size_t s : tested) {
    for (std::size_t r = 0; r < runs; ++r) {
      const auto it = found.find({s, r});
      if (it == found.end()) {
        throw MergeError("missing run " + std::to_string(r) + " of start " + std::to_string(s) +
                         " (shard " + ShardName(static_cast<int>((s * runs + r) % static_cast<std::size_t>(first.count)), first.count) +
                         " cut short?)");
      }
      all.push_back(*it->second);
    }
  }
  return WriteRobustnessJson(first.header, entries, all);
}
}  // namespace

CLI::App& AddMergeCommand(CLI::App& app, MergeArgs* args) {
  CLI::App& command =
      *app.add_subcommand("merge", "Join the shards of a map or a robustness study (--shard K/N) into one file.");
  command.add_option("SHARD", args->shard_paths, "the shard files, in any order")
      ->type_name("FILE.json")
      ->required();
  command.add_option("-o,--output", args->output_path, "write the merged file here")
      ->type_name("FILE.json");
  command.footer(
      "The merged file is byte-equal to the one an unsharded run writes. Shards of different\n"
      "formats, scenarios, grids, studies or options, a shard given twice and a missing shard\n"
      "are errors.\n"
      "Exit status: 0 written, 2 the files do not make one file.\n");
  return command;
}

int RunMerge(const MergeArgs& args, std::ostream& out, std::ostream& err) {
  try {
    std::vector<ShardFile> shards;
    for (const std::string& path : args.shard_paths) shards.push_back(ReadShard(path));
    const std::string text = shards.front().format == &kFormats[0] ? JoinMap(shards)
                                                                   : JoinRobustness(shards);
    return WriteOutput(args.output_path, text, out, err) ? kExitOk : kExitUsage;
  } catch (const MergeError& e) {
    err << "funnelras merge: " << e.what() << "\n";
    return kExitUsage;
  }
}

}  // namespace funnelras::cli
