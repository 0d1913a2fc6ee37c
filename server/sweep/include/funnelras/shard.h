#pragma once
// Which share of a sweep one machine computes (--shard K/N): items c with c mod N == K, K from
// 0. A stride rather than blocks, so each shard gets its share of the hard items.

#include <cstddef>

namespace funnelras::sweep {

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

}  // namespace funnelras::sweep
