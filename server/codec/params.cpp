#include "params.h"

#include <cmath>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include "encode.h"
#include "funnelras/codec.h"
#include "funnelras/param_table.h"

namespace funnelras::codec {
namespace {

using nlohmann::json;

// The smallest count the field takes, by its lower bound.
std::uint64_t SmallestCount(const ParamField& field) {
  const ParamBound& lower = field.lower;
  if (!std::isfinite(lower.value) || lower.value < 0.0) return 0;
  const double smallest = lower.inclusive ? std::ceil(lower.value) : std::floor(lower.value) + 1.0;
  return static_cast<std::uint64_t>(smallest);
}

// The value of `field` in `value`, of the alternative the field's member has.
std::optional<ParamValue> DecodeValue(internal::Decoder& d, const json& value,
                                      const ParamField& field) {
  const std::string pointer = field.pointer();
  return std::visit(
      [&](const auto& default_value) -> std::optional<ParamValue> {
        using T = std::decay_t<decltype(default_value)>;
        if constexpr (std::is_same_v<T, std::string>) {
          auto name = d.String(value, pointer);
          if (!name) return std::nullopt;
          if (auto problem = RangeProblem(field, *name)) {
            std::string choices;
            for (const auto& choice : field.choices) {
              choices += (choices.empty() ? "" : ", ") + std::string(choice);
            }
            d.Error(pointer, "unknown " + std::string(field.name) + " \"" + *name +
                                 "\"; expected one of: " + choices);
            return std::nullopt;
          }
          return *name;
        } else if constexpr (std::is_same_v<T, int> || std::is_same_v<T, std::uint64_t>) {
          constexpr auto kLargest = static_cast<std::uint64_t>(std::numeric_limits<T>::max());
          auto count = d.Count(value, pointer, SmallestCount(field), kLargest);
          if (!count) return std::nullopt;
          return static_cast<T>(*count);
        } else {
          auto number = d.Number(value, pointer);
          if (!number) return std::nullopt;
          return T(*number);
        }
      },
      field.default_value());
}

json EncodeValue(const ParamValue& value, const ParamField& field) {
  const std::string name(field.name);
  return std::visit(
      [&name](const auto& v) -> json {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, double>) {
          return internal::Finite(v, name.c_str());
        } else if constexpr (std::is_same_v<T, std::optional<double>>) {
          return internal::Finite(v.value(), name.c_str());
        } else {
          return v;
        }
      },
      value);
}

std::vector<const ParamField*> FieldsOf(std::string_view group) {
  std::vector<const ParamField*> fields;
  for (const auto& field : ParamTable()) {
    if (field.group == group) fields.push_back(&field);
  }
  return fields;
}

// A range end as JSON Schema writes it ("minimum" or "exclusiveMinimum"), when it is one.
void AddBound(const ParamBound& bound, const char* inclusive, const char* exclusive, json* schema) {
  if (std::isfinite(bound.value)) (*schema)[bound.inclusive ? inclusive : exclusive] = bound.value;
}

// The JSON Schema of one field: its type, range, default and meaning.
json FieldSchema(const ParamField& field) {
  json schema = json::object();
  const ParamValue default_value = field.default_value();
  if (field.choices.empty()) {
    schema["type"] = field.integer() ? "integer" : "number";
    AddBound(field.lower, "minimum", "exclusiveMinimum", &schema);
    AddBound(field.upper, "maximum", "exclusiveMaximum", &schema);
  } else {
    schema["enum"] = json::array();
    for (const auto& choice : field.choices) schema["enum"].push_back(choice);
  }
  if (!std::holds_alternative<std::optional<double>>(default_value)) {
    schema["default"] = EncodeValue(default_value, field);
  }
  std::string description(field.help);
  if (!field.unit.empty()) description += " [" + std::string(field.unit) + "]";
  if (!field.default_note.empty()) description += ". Default: " + std::string(field.default_note);
  schema["description"] = std::move(description);
  return schema;
}

}  // namespace

void internal::DecodeParams(Decoder& d, const json& value, Params* params) {
  const std::string pointer = "/params";
  std::vector<std::string> groups;
  for (const auto& group : ParamGroups()) groups.emplace_back(group.name);
  if (!d.Object(value, pointer, groups, "the parameters")) return;
  for (const auto& group : ParamGroups()) {
    const std::string name(group.name);
    const json* member = d.Member(value, pointer, name, false);
    if (member == nullptr) continue;
    const std::vector<const ParamField*> fields = FieldsOf(group.name);
    std::vector<std::string> allowed;
    for (const ParamField* field : fields) allowed.emplace_back(field->name);
    const std::string what = "the " + name + " parameters";
    const std::string group_pointer = JsonPointerAppend(pointer, name);
    if (!d.Object(*member, group_pointer, allowed, what.c_str())) continue;
    for (const ParamField* field : fields) {
      const json* given = d.Member(*member, group_pointer, std::string(field->name), false);
      if (given == nullptr) continue;
      if (auto decoded = DecodeValue(d, *given, *field)) field->set(*params, *decoded);
    }
  }
}

json internal::EncodeParams(const Params& params) {
  json out = json::object();
  for (const auto& field : ParamTable()) {
    const ParamValue value = field.get(params);
    if (field.omit_default && value == field.default_value()) continue;
    if (const auto* optional = std::get_if<std::optional<double>>(&value); optional && !*optional) {
      continue;
    }
    out[std::string(field.group)][std::string(field.name)] = EncodeValue(value, field);
  }
  return out;
}

nlohmann::json ParamTableToJson() {
  json groups = json::array();
  for (const auto& group : ParamGroups()) {
    json fields = json::array();
    for (const ParamField* field : FieldsOf(group.name)) {
      const ParamValue default_value = field->default_value();
      json entry = {{"name", field->name},
                    {"pointer", field->pointer()},
                    {"label", field->label},
                    {"kind", !field->choices.empty() ? "choice"
                             : field->integer()      ? "integer"
                                                     : "real"},
                    {"unit", field->unit},
                    {"help", field->help},
                    {"rule", RangeRule(*field)},
                    {"schema", FieldSchema(*field)}};
      entry["default"] = std::holds_alternative<std::optional<double>>(default_value)
                             ? json(nullptr)
                             : EncodeValue(default_value, *field);
      if (!field->default_note.empty()) entry["default_note"] = field->default_note;
      if (field->default_per_longest_side > 0.0) {
        entry["default_per_longest_side"] = field->default_per_longest_side;
      }
      if (field->choices.empty()) {
        entry["slider"] = {{"min", field->slider.min},
                           {"max", field->slider.max},
                           {"step", field->slider.step},
                           {"log", field->slider.log}};
      }
      fields.push_back(std::move(entry));
    }
    groups.push_back({{"name", group.name}, {"title", group.title}, {"fields", std::move(fields)}});
  }
  return {{"groups", std::move(groups)}};
}

nlohmann::json ParamsSchema() {
  json properties = json::object();
  for (const auto& group : ParamGroups()) {
    json fields = json::object();
    for (const ParamField* field : FieldsOf(group.name)) {
      fields[std::string(field->name)] = FieldSchema(*field);
    }
    properties[std::string(group.name)] = {{"type", "object"},
                                           {"title", group.title},
                                           {"additionalProperties", false},
                                           {"properties", std::move(fields)}};
  }
  return {{"type", "object"},
          {"additionalProperties", false},
          {"description", "Every field is optional, with the paper's value as default."},
          {"properties", std::move(properties)}};
}

}  // namespace funnelras::codec
