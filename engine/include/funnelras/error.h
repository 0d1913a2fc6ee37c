#pragma once
// Errors raised for misuse of the engine (bad input), as opposed to outcomes (a status).

#include <stdexcept>
#include <string>
#include <vector>

namespace funnelras {

/// One problem with one field of a scenario. `pointer` is an RFC 6901 JSON pointer into the
/// scenario format v1 (e.g. "/obstacles/2/radius"), so every front door can name the field.
struct FieldError {
  std::string pointer;
  std::string message;
};

/// Thrown when a scenario cannot be used at all. Carries every problem found, not just the first.
class ScenarioError : public std::invalid_argument {
 public:
  explicit ScenarioError(std::vector<FieldError> errors);
  const std::vector<FieldError>& errors() const { return errors_; }

 private:
  std::vector<FieldError> errors_;
};

/// Builds "/a/b/3" from parts, escaping '~' and '/' as RFC 6901 asks.
std::string JsonPointer(std::initializer_list<std::string> parts);
std::string JsonPointerAppend(const std::string& base, const std::string& part);
std::string JsonPointerAppend(const std::string& base, std::size_t index);

}  // namespace funnelras
