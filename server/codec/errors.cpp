#include "funnelras/codec.h"

namespace funnelras::codec {

nlohmann::json ErrorsToJson(const std::vector<FieldError>& errors) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& error : errors) {
    nlohmann::json entry = {{"pointer", error.pointer}, {"message", error.message}};
    if (error.fix) entry["fix"] = *error.fix;
    out.push_back(std::move(entry));
  }
  return out;
}

}  // namespace funnelras::codec
