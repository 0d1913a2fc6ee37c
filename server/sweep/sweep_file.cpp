#include "funnelras/sweep_file.h"

#include <cstdint>
#include <cstdio>

#include "funnelras/codec.h"

namespace funnelras::sweep {

std::string ScenarioDigest(const Scenario& scenario) {
  std::uint64_t hash = 0xcbf29ce484222325ULL;
  for (const char c : codec::ScenarioToJson(scenario).dump()) {
    hash ^= static_cast<unsigned char>(c);
    hash *= 0x100000001b3ULL;
  }
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(hash));
  return std::string("fnv1a64:") + text;
}

std::string WriteSweepFile(const SweepJson& header, const std::string& key,
                           const std::vector<SweepJson>& items) {
  // The header indented, then the items one a line in place of its closing brace.
  std::string text = header.dump(2, ' ', false, nlohmann::json::error_handler_t::replace);
  text.resize(text.size() - 2);  // "\n}"
  text += ",\n  \"";
  text += key;
  text += "\": [";
  for (std::size_t k = 0; k < items.size(); ++k) {
    text += k == 0 ? "\n    " : ",\n    ";
    text += items[k].dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  }
  text += items.empty() ? "]\n}\n" : "\n  ]\n}\n";
  return text;
}

}  // namespace funnelras::sweep
