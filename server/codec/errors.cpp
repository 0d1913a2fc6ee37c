#include "funnelras/codec.h"

namespace funnelras::codec {

nlohmann::json ErrorsToJson(const std::vector<FieldError>& errors) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& error : errors) {
    out.push_back({{"pointer", error.pointer}, {"message", error.message}});
  }
  return out;
}

}  // namespace funnelras::codec
