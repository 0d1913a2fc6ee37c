#pragma once
// The codec's reader of JSON documents: typed reads of members, each problem collected with
// its pointer (private to the codec).

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "funnelras/error.h"
#include "funnelras/geometry.h"

namespace funnelras::codec::internal {

// A body with thousands of bad entries would otherwise produce a response larger than itself.
inline constexpr std::size_t kMaxErrors = 200;

/// A short rendering of a JSON value for messages ("got string \"NaN\"").
std::string Describe(const nlohmann::json& value);
std::string FormatNumber(double value);

/// Walks a document, collecting every structural problem with its pointer (at most
/// kMaxErrors, then one note).
class Decoder {
 public:
  void Error(std::string pointer, std::string message) {
    errors_.Add(std::move(pointer), std::move(message));
  }
  bool ok() const { return errors_.empty(); }
  /// Problems found so far; comparing two counts tells whether a part decoded cleanly.
  std::size_t count() const { return errors_.count(); }
  std::vector<FieldError> TakeErrors() { return errors_.Take(); }

  /// True when `value` is an object; every key not in `allowed` is an error.
  bool Object(const nlohmann::json& value, const std::string& pointer,
              const std::vector<std::string>& allowed, const char* what);
  /// The member `key` of an object, or nullptr; a missing required one is an error.
  const nlohmann::json* Member(const nlohmann::json& object, const std::string& pointer,
                               const std::string& key, bool required);
  std::optional<double> Number(const nlohmann::json& value, const std::string& pointer);
  /// A whole number in [min, max]. JSON has one number type, so 3.0 counts as 3.
  std::optional<std::uint64_t> Count(const nlohmann::json& value, const std::string& pointer,
                                     std::uint64_t min, std::uint64_t max);
  std::optional<std::string> String(const nlohmann::json& value, const std::string& pointer);
  /// An array of numbers; `expected` < 0 means the size is not known (the model failed).
  std::optional<Vector> NumberArray(const nlohmann::json& value, const std::string& pointer,
                                    int expected, const std::string& size_meaning);
  /// Reads an optional number member into `*target` (left at its default when absent).
  void OptionalNumber(const nlohmann::json& object, const std::string& pointer, const char* key,
                      double* target);

 private:
  FieldErrors errors_{kMaxErrors};
};

}  // namespace funnelras::codec::internal
