// JSON text to a document, with the limits the format puts on it: no duplicate key, no nesting
// deeper than kMaxDepth, every problem named by its pointer.

#include <string>
#include <unordered_set>
#include <vector>

#include "funnelras/codec.h"

namespace funnelras::codec {
namespace {

using nlohmann::json;

// Deeper documents are rejected while parsing: the format itself nests at most five levels,
// and a bound keeps a hostile body from costing memory and time.
constexpr std::size_t kMaxDepth = 64;

// One open object or array while parsing: enough to name the pointer of what comes next.
struct Frame {
  bool is_array = false;
  std::string pointer;
  std::string key;             // last key seen (objects)
  std::size_t next_index = 0;  // next element index (arrays)
  std::unordered_set<std::string> keys;
};

// Thrown out of the parser callback to stop at the first duplicate key or excess depth.
struct ParseProblem {
  FieldError error;
};

}  // namespace

nlohmann::json ParseJson(std::string_view text) {
  std::vector<Frame> stack;
  // The pointer of the value the parser is about to produce.
  auto next_pointer = [&stack]() -> std::string {
    if (stack.empty()) return "";
    Frame& top = stack.back();
    if (top.is_array) return JsonPointerAppend(top.pointer, top.next_index++);
    return JsonPointerAppend(top.pointer, top.key);
  };
  json::parser_callback_t callback = [&](int /*depth*/, json::parse_event_t event,
                                         json& parsed) -> bool {
    switch (event) {
      case json::parse_event_t::object_start:
      case json::parse_event_t::array_start: {
        std::string pointer = next_pointer();
        if (stack.size() >= kMaxDepth) {
          throw ParseProblem{{pointer, "nesting deeper than " + std::to_string(kMaxDepth) +
                                           " levels is not accepted"}};
        }
        Frame frame;
        frame.is_array = event == json::parse_event_t::array_start;
        frame.pointer = std::move(pointer);
        stack.push_back(std::move(frame));
        break;
      }
      case json::parse_event_t::key: {
        Frame& top = stack.back();
        top.key = parsed.get<std::string>();
        if (!top.keys.insert(top.key).second) {
          throw ParseProblem{
              {JsonPointerAppend(top.pointer, top.key), "duplicate key \"" + top.key + "\""}};
        }
        break;
      }
      case json::parse_event_t::value:
        next_pointer();  // advances the array index
        break;
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        stack.pop_back();
        break;
    }
    return true;
  };
  try {
    return json::parse(text.begin(), text.end(), callback, /*allow_exceptions=*/true,
                       /*ignore_comments=*/false);
  } catch (const ParseProblem& problem) {
    throw ScenarioError({problem.error});
  } catch (const json::parse_error& e) {
    std::string message = e.what();
    // Drop nlohmann's "[json.exception.parse_error.101] " tag: it means nothing to a user.
    if (auto close = message.find("] "); close != std::string::npos) {
      message = message.substr(close + 2);
    }
    throw ScenarioError({{"", "invalid JSON at byte " + std::to_string(e.byte) + ": " + message}});
  } catch (const json::exception& e) {
    // A number too large for a double ("1e999"): the parser stops on that value, before the
    // callback sees it, so the open frame names the field it belongs to.
    std::string message = e.what();
    if (auto close = message.find("] "); close != std::string::npos) {
      message = message.substr(close + 2);
    }
    std::string pointer;
    if (!stack.empty()) {
      const Frame& top = stack.back();
      pointer = top.is_array ? JsonPointerAppend(top.pointer, top.next_index)
                             : JsonPointerAppend(top.pointer, top.key);
    }
    throw ScenarioError({{pointer, "invalid JSON: " + message}});
  }
}

}  // namespace funnelras::codec
