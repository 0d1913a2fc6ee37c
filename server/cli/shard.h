#pragma once
// Which share of a sweep one machine computes (--shard K/N): items c with c mod N == K, K from
// 0. A stride rather than blocks, so each shard gets its share of the hard items.

#include <cstddef>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

namespace funnelras::cli {

struct Shard {
  int index = 0;
  int count = 1;
  bool Owns(std::size_t item) const {
    return item % static_cast<std::size_t>(count) == static_cast<std::size_t>(index);
  }
  /// How many of `total` items this shard owns.
  std::size_t Share(std::size_t total) const {
    const auto n = static_cast<std::size_t>(count);
    return total / n + (static_cast<std::size_t>(index) < total % n ? 1 : 0);
  }
};

/// "K/N" as a shard, or nothing unless 0 <= K < N.
std::optional<Shard> ParseShard(const std::string& text);

/// The --shard flag's check (CLI11 names the flag before the message).
CLI::Validator ShardSpec();

/// "K/N" for messages.
std::string ShardName(int index, int count);

}  // namespace funnelras::cli
