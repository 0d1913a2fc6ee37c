#pragma once
// The --shard K/N flag: its parsing, its check and its name in messages (the share itself is
// funnelras/shard.h's).

#include <cstddef>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "funnelras/shard.h"

namespace funnelras::cli {

using sweep::Shard;

/// "K/N" as a shard, or nothing unless 0 <= K < N.
std::optional<Shard> ParseShard(const std::string& text);

/// The --shard flag's check (CLI11 names the flag before the message).
CLI::Validator ShardSpec();

/// "K/N" for messages.
std::string ShardName(int index, int count);

}  // namespace funnelras::cli
