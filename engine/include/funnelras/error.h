#pragma once
// Errors raised for misuse of the engine (bad input), as opposed to outcomes (a status).

#include <cstddef>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace funnelras {

/// One problem with one field of a scenario. `pointer` is an RFC 6901 JSON pointer into the
/// scenario format v1 (e.g. "/obstacles/2/radius"), so every front door can name the field.
struct FieldError {
  std::string pointer;
  std::string message;
  /// A value of the field that clears this problem, when one is known (the message says it
  /// too; the studio offers it as one click).
  std::optional<double> fix = std::nullopt;
};

/// Thrown when a scenario cannot be used at all. Carries every problem found, not just the first.
class ScenarioError : public std::invalid_argument {
 public:
  explicit ScenarioError(std::vector<FieldError> errors);
  const std::vector<FieldError>& errors() const { return errors_; }

 private:
  std::vector<FieldError> errors_;
};

/// Collects the problems of a document or value, every front door's and the engine's alike.
/// Past `limit` problems it only counts them, and the list ends with one note at pointer ""
/// saying how many are listed (a body with thousands of bad entries would otherwise get an
/// answer larger than itself).
class FieldErrors {
 public:
  explicit FieldErrors(std::size_t limit = std::numeric_limits<std::size_t>::max())
      : limit_(limit) {}

  void Add(std::string pointer, std::string message, std::optional<double> fix = std::nullopt);
  /// Problems found so far, those past the limit included; comparing two counts tells
  /// whether a part was clean.
  std::size_t count() const { return count_; }
  bool empty() const { return count_ == 0; }
  /// The list holds `limit` problems: looking for more only counts them.
  bool full() const { return errors_.size() >= limit_; }
  /// The problems, with the note when some were left out; the collector is empty after.
  std::vector<FieldError> Take();
  /// @throws ScenarioError with Take() when any problem was found.
  void ThrowIfAny();

 private:
  std::vector<FieldError> errors_;
  std::size_t count_ = 0;
  std::size_t limit_;
};

/// Builds "/a/b/3" from parts, escaping '~' and '/' as RFC 6901 asks.
std::string JsonPointer(std::initializer_list<std::string> parts);
std::string JsonPointerAppend(const std::string& base, const std::string& part);
std::string JsonPointerAppend(const std::string& base, std::size_t index);

}  // namespace funnelras
