#include "models.h"

#include "encode.h"
#include "funnelras/codec.h"

namespace funnelras::codec {

using nlohmann::json;

const ModelKindInfo* internal::FindKind(const std::string& kind) {
  for (const auto& info : ModelCatalog()) {
    if (info.kind == kind) return &info;
  }
  return nullptr;
}

nlohmann::json ModelsToJson() {
  json models = json::array();
  for (const auto& info : ModelCatalog()) {
    json entry = {{"kind", info.kind}, {"description", info.description}};
    if (info.has_dimension) {
      // The size is the user's choice; every component is constrained.
      entry["state_size"] = nullptr;
      entry["constrained"] = nullptr;
      entry["dimension"] = {{"minimum", 1},
                            {"maximum", internal::kMaxDimension},
                            {"description", "state size n; the funnel constrains every component"}};
    } else {
      ModelSpec spec;
      spec.kind = info.kind;
      for (const auto& parameter : info.parameters) {
        spec.parameters.emplace_back(parameter.name, parameter.default_value);
      }
      const auto model = MakeModel(spec);
      entry["state_size"] = model->state_size();
      entry["constrained"] = model->constrained();
    }
    json parameters = json::array();
    for (const auto& parameter : info.parameters) {
      parameters.push_back(
          {{"name", parameter.name},
           {"default", internal::Finite(parameter.default_value, "parameter default")},
           {"description", parameter.description}});
    }
    entry["parameters"] = std::move(parameters);
    entry["state_names"] = info.state_names;
    entry["input_names"] = info.input_names;
    models.push_back(std::move(entry));
  }
  return {{"models", std::move(models)}};
}

}  // namespace funnelras::codec
