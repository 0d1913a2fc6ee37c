#pragma once
// splitmix64 (Steele, Lea and Flood 2014; Vigna's reference constants): one 64-bit state step
// and its output mix. Seeds derived with it from (seed, index) are unrelated for neighbouring
// indices, so parallel work can seed each item on its own and not depend on the thread count.

#include <cstdint>

namespace funnelras {

/// The output of splitmix64 from state `state`: mix(state + 0x9e3779b97f4a7c15).
constexpr std::uint64_t SplitMix64(std::uint64_t state) {
  std::uint64_t z = state + 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

/// The seed of item `index` of work seeded with `seed`: the (index + 1)-th output of the
/// splitmix64 sequence started at `seed`.
constexpr std::uint64_t SplitMixSeed(std::uint64_t seed, std::uint64_t index) {
  return SplitMix64(seed + 0x9e3779b97f4a7c15ULL * index);
}

}  // namespace funnelras
