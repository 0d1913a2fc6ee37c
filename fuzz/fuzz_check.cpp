#include "fuzz_check.h"

#include <cmath>

#include "funnelras/error.h"

namespace funnelras::fuzz {
namespace {

// The last `count` reference tokens of `pointer` ("/runs/0/metrics/reach_time" has four).
std::string Tail(const std::string& pointer, int count) {
  std::size_t at = pointer.size();
  for (int k = 0; k < count; ++k) {
    if (at == 0) return pointer;
    at = pointer.rfind('/', at - 1);
    if (at == std::string::npos) return pointer;
  }
  return pointer.substr(at);
}

bool IsIndex(const std::string& token) {
  if (token.empty()) return false;
  for (char c : token) {
    if (c < '0' || c > '9') return false;
  }
  return true;
}

// "/runs/<k>/<rest>", with k an index: <rest>, or nothing when `pointer` is not under a run.
std::string UnderRun(const std::string& pointer) {
  const std::string prefix = "/runs/";
  if (pointer.rfind(prefix, 0) != 0) return "";
  const std::size_t slash = pointer.find('/', prefix.size());
  if (slash == std::string::npos) return "";
  if (!IsIndex(pointer.substr(prefix.size(), slash - prefix.size()))) return "";
  return pointer.substr(slash);
}

}  // namespace

bool NullAllowed(const std::string& pointer) {
  const std::string rest = UnderRun(pointer);
  if (rest == "/reason" || rest == "/metrics/reach_time" || rest == "/metrics/min_clearance" ||
      rest == "/metrics/clearance_tolerance") {
    return true;
  }
  // "/log/<j>/hit" and "/log/<j>/choice".
  if (rest.rfind("/log/", 0) == 0) {
    const std::string last = Tail(rest, 1);
    const std::string index = rest.substr(5, rest.size() - 5 - last.size());
    return IsIndex(index) && (last == "/hit" || last == "/choice");
  }
  return false;
}

void CheckResultNumbers(const nlohmann::json& value, const std::string& pointer) {
  switch (value.type()) {
    case nlohmann::json::value_t::null:
      if (!NullAllowed(pointer)) Fail("null at " + pointer + " where the format expects a value");
      break;
    case nlohmann::json::value_t::number_float:
      if (!std::isfinite(value.get<double>())) Fail("non-finite number at " + pointer);
      break;
    case nlohmann::json::value_t::array:
      for (std::size_t k = 0; k < value.size(); ++k) {
        CheckResultNumbers(value[k], JsonPointerAppend(pointer, k));
      }
      break;
    case nlohmann::json::value_t::object:
      for (const auto& item : value.items()) {
        CheckResultNumbers(item.value(), JsonPointerAppend(pointer, item.key()));
      }
      break;
    default:
      break;
  }
}

}  // namespace funnelras::fuzz
