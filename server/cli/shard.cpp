#include "shard.h"

#include "validators.h"

namespace funnelras::cli {

std::optional<Shard> ParseShard(const std::string& text) {
  const auto pair = ParsePair(text, '/');
  if (!pair || pair->second < 1 || pair->first >= pair->second) return std::nullopt;
  return Shard{pair->first, pair->second};
}

CLI::Validator ShardSpec() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        if (!ParseShard(text)) {
          return "takes K/N with 0 <= K < N (K counts from 0), got \"" + text + "\"";
        }
        return "";
      },
      "");
}

std::string ShardName(int index, int count) {
  return std::to_string(index) + "/" + std::to_string(count);
}

}  // namespace funnelras::cli
