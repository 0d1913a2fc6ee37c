#pragma once
// What the files of the sweeping subcommands (map, robustness) share: the scenario's digest,
// which tells shards of different scenarios apart, and the layout: the header indented, then
// the items (cells, runs) one a line, so a file of thousands of items stays readable and
// diffable. A sweep and the merge of its shards are written by the same function, byte-equal.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "funnelras/scenario.h"

namespace funnelras::sweep {

using SweepJson = nlohmann::ordered_json;

/// "fnv1a64:<16 hex digits>": FNV-1a (64 bits) of the scenario as the codec writes it, whatever
/// the file's spelling.
std::string ScenarioDigest(const Scenario& scenario);

/// `header` indented by 2, then `key` holding `items` one a line. @pre header is an object
/// without `key`.
std::string WriteSweepFile(const SweepJson& header, const std::string& key,
                           const std::vector<SweepJson>& items);

}  // namespace funnelras::sweep
