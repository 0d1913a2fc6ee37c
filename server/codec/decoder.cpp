#include "decoder.h"

#include <algorithm>
#include <cmath>

namespace funnelras::codec::internal {
namespace {

using nlohmann::json;

std::string AllowedList(const std::vector<std::string>& allowed) {
  if (allowed.empty()) return "; this object takes no fields";
  std::string out = "; expected one of: ";
  for (std::size_t k = 0; k < allowed.size(); ++k) {
    if (k > 0) out += ", ";
    out += allowed[k];
  }
  return out;
}

}  // namespace

std::string Describe(const json& value) {
  std::string shown;
  if (value.is_string()) {
    std::string text = value.get_ref<const std::string&>();
    if (text.size() > 40) text = text.substr(0, 37) + "...";
    shown = json(text).dump(-1, ' ', false, json::error_handler_t::replace);
  } else if (value.is_number() || value.is_boolean()) {
    shown = value.dump();
  }
  // Appended, not concatenated: GCC 12 warns (-Wrestrict) on `" " + text` here, falsely.
  std::string out = value.type_name();
  if (!shown.empty()) out.append(" ").append(shown);
  return out;
}

std::string FormatNumber(double value) { return json(value).dump(); }

bool Decoder::Object(const json& value, const std::string& pointer,
                     const std::vector<std::string>& allowed, const char* what) {
  if (!value.is_object()) {
    Error(pointer, std::string("expected ") + what + " (an object), got " + Describe(value));
    return false;
  }
  for (const auto& item : value.items()) {
    if (std::find(allowed.begin(), allowed.end(), item.key()) == allowed.end()) {
      Error(JsonPointerAppend(pointer, item.key()),
            "unknown field \"" + item.key() + "\"" + AllowedList(allowed));
    }
  }
  return true;
}

const json* Decoder::Member(const json& object, const std::string& pointer, const std::string& key,
                            bool required) {
  auto it = object.find(key);
  if (it == object.end()) {
    if (required) {
      Error(JsonPointerAppend(pointer, key), "missing required field \"" + key + "\"");
    }
    return nullptr;
  }
  return &*it;
}

std::optional<double> Decoder::Number(const json& value, const std::string& pointer) {
  if (!value.is_number()) {
    Error(pointer, "expected a number, got " + Describe(value));
    return std::nullopt;
  }
  const double number = value.get<double>();
  if (!std::isfinite(number)) {
    // Only reachable for documents built in code: the parser never yields these.
    Error(pointer, "expected a finite number, got " + value.dump());
    return std::nullopt;
  }
  return number;
}

std::optional<std::uint64_t> Decoder::Count(const json& value, const std::string& pointer,
                                            std::uint64_t min, std::uint64_t max) {
  if (!value.is_number()) {
    Error(pointer, "expected an integer, got " + Describe(value));
    return std::nullopt;
  }
  // Bring the three JSON number kinds to one: negative, too large, or a uint64.
  bool negative = false;
  bool huge = false;
  std::uint64_t whole = 0;
  if (value.is_number_unsigned()) {
    whole = value.get<std::uint64_t>();
  } else if (value.is_number_integer()) {
    const auto number = value.get<std::int64_t>();
    negative = number < 0;
    if (!negative) whole = static_cast<std::uint64_t>(number);
  } else {
    const double number = value.get<double>();
    if (!std::isfinite(number) || number != std::floor(number)) {
      Error(pointer, "expected an integer, got " + value.dump());
      return std::nullopt;
    }
    // 2^64 is exact in a double; a float at or above it fits in no count.
    constexpr double kTwoTo64 = 18446744073709551616.0;
    negative = number < 0.0;
    huge = number >= kTwoTo64;
    if (!negative && !huge) whole = static_cast<std::uint64_t>(number);
  }
  if (negative || whole < min) {
    Error(pointer, (min == 0 ? std::string("must not be negative")
                             : "must be at least " + std::to_string(min)) +
                       ", got " + value.dump());
    return std::nullopt;
  }
  if (huge || whole > max) {
    Error(pointer, "must be at most " + std::to_string(max) + ", got " + value.dump());
    return std::nullopt;
  }
  return whole;
}

std::optional<std::string> Decoder::String(const json& value, const std::string& pointer) {
  if (!value.is_string()) {
    Error(pointer, "expected a string, got " + Describe(value));
    return std::nullopt;
  }
  return value.get<std::string>();
}

std::optional<Vector> Decoder::NumberArray(const json& value, const std::string& pointer,
                                           int expected, const std::string& size_meaning) {
  if (!value.is_array()) {
    Error(pointer, "expected an array of numbers, got " + Describe(value));
    return std::nullopt;
  }
  if (expected >= 0 && value.size() != static_cast<std::size_t>(expected)) {
    Error(pointer, "expected " + std::to_string(expected) + " numbers (" + size_meaning +
                       "), got " + std::to_string(value.size()));
    return std::nullopt;
  }
  Vector out(static_cast<Eigen::Index>(value.size()));
  bool good = true;
  for (std::size_t k = 0; k < value.size(); ++k) {
    auto number = Number(value[k], JsonPointerAppend(pointer, k));
    if (number) {
      out[static_cast<Eigen::Index>(k)] = *number;
    } else {
      good = false;
    }
  }
  if (!good) return std::nullopt;
  return out;
}

void Decoder::OptionalNumber(const json& object, const std::string& pointer, const char* key,
                             double* target) {
  const json* member = Member(object, pointer, key, false);
  if (member == nullptr) return;
  if (auto number = Number(*member, JsonPointerAppend(pointer, key))) *target = *number;
}

}  // namespace funnelras::codec::internal
