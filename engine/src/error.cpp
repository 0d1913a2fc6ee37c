#include "funnelras/error.h"

#include <sstream>

namespace funnelras {
namespace {

std::string Summarize(const std::vector<FieldError>& errors) {
  if (errors.empty()) return "invalid scenario";
  std::ostringstream out;
  out << errors.front().pointer << ": " << errors.front().message;
  if (errors.size() > 1) out << " (and " << errors.size() - 1 << " more)";
  return out.str();
}

std::string Escape(const std::string& part) {
  std::string escaped;
  for (char c : part) {
    if (c == '~') {
      escaped += "~0";
    } else if (c == '/') {
      escaped += "~1";
    } else {
      escaped += c;
    }
  }
  return escaped;
}

}  // namespace

ScenarioError::ScenarioError(std::vector<FieldError> errors)
    : std::invalid_argument(Summarize(errors)), errors_(std::move(errors)) {}

void FieldErrors::Add(std::string pointer, std::string message, std::optional<double> fix) {
  ++count_;
  if (!full()) errors_.push_back({std::move(pointer), std::move(message), fix});
}

std::vector<FieldError> FieldErrors::Take() {
  if (count_ > errors_.size()) {
    errors_.push_back(
        {"", "too many problems; only the first " + std::to_string(limit_) + " are listed"});
  }
  std::vector<FieldError> out = std::move(errors_);
  errors_.clear();
  count_ = 0;
  return out;
}

void FieldErrors::ThrowIfAny() {
  if (!empty()) throw ScenarioError(Take());
}

std::string JsonPointer(std::initializer_list<std::string> parts) {
  std::string pointer;
  for (const auto& part : parts) pointer = JsonPointerAppend(pointer, part);
  return pointer;
}

std::string JsonPointerAppend(const std::string& base, const std::string& part) {
  return base + "/" + Escape(part);
}

std::string JsonPointerAppend(const std::string& base, std::size_t index) {
  return base + "/" + std::to_string(index);
}

}  // namespace funnelras
