#pragma once
// `funnelras merge SHARD.json... [-o FILE.json]`: joins the shards of a map (`funnelras map
// --shard K/N`) or of a robustness study (`funnelras robustness --shard K/N`) into the file the
// unsharded run writes, byte for byte.

#include <CLI/CLI.hpp>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

namespace funnelras::cli {

struct MergeArgs {
  std::vector<std::string> shard_paths;
  std::optional<std::string> output_path;  // standard output when absent
};

CLI::App& AddMergeCommand(CLI::App& app, MergeArgs* args);

/// Checks that the files are the shards 0/N … N−1/N of one map (same format, scenario, grid,
/// base state and options; each shard once, none missing, each with its share of the cells)
/// or of one robustness study (same scenario, controller, study and starts; every run of every
/// tested start once, in the shard that owns it) and writes the whole file. Exit status: 0
/// written, 2 the files do not make one.
int RunMerge(const MergeArgs& args, std::ostream& out, std::ostream& err);

}  // namespace funnelras::cli
