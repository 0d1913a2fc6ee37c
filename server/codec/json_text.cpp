// JSON text to a document, with the limits the format puts on it: no duplicate key, no nesting
// deeper than kMaxDepth, every problem named by its pointer.

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "funnelras/codec.h"

namespace funnelras::codec {
namespace {

using nlohmann::json;

// Deeper documents are rejected while parsing: the format itself nests at most five levels,
// and a bound keeps a hostile body from costing memory and time.
constexpr std::size_t kMaxDepth = 64;

// nlohmann's message without its "[json.exception.parse_error.101] " tag: it means nothing to
// a user.
std::string Untagged(const json::exception& e) {
  std::string message = e.what();
  if (auto close = message.find("] "); close != std::string::npos) message.erase(0, close + 2);
  return message;
}

// The SAX handler of json::sax_parse: builds the document as nlohmann's own json_sax_dom_parser
// does, and stops at the first duplicate key, excess depth or syntax error, keeping it in
// problem(). (json::parse with a callback could check the same, but its builder scans the
// parent container at every end of an object: quadratic in the number of siblings.) Every
// event costs O(1), a key O(log n) in its object; a pointer is spelled only for a problem.
class DocumentBuilder {
 public:
  json& document() { return document_; }
  const FieldError& problem() const { return problem_; }

  bool null() { return Add(nullptr); }
  bool boolean(bool value) { return Add(value); }
  bool number_integer(json::number_integer_t value) { return Add(value); }
  bool number_unsigned(json::number_unsigned_t value) { return Add(value); }
  bool number_float(json::number_float_t value, const json::string_t& /*text*/) {
    return Add(value);
  }
  // nlohmann documents that the strings it passes may be moved from.
  bool string(json::string_t& value) { return Add(std::move(value)); }
  bool binary(json::binary_t& value) { return Add(std::move(value)); }

  bool start_object(std::size_t /*size*/) { return Open(json::value_t::object); }
  bool start_array(std::size_t /*size*/) { return Open(json::value_t::array); }
  bool end_object() { return Close(); }
  bool end_array() { return Close(); }

  bool key(json::string_t& name) {
    Frame& top = open_.back();
    // try_emplace leaves `name` as it is when the object holds it already.
    auto [at, added] = top.container->get_ref<json::object_t&>().try_emplace(std::move(name));
    top.key = &at->first;
    top.slot = &at->second;
    if (!added) return Refuse(NextPointer(), "duplicate key \"" + name + "\"");
    return true;
  }

  bool parse_error(std::size_t /*byte*/, const std::string& /*token*/, const json::parse_error& e) {
    return Refuse("", "invalid JSON at byte " + std::to_string(e.byte) + ": " + Untagged(e));
  }
  // Any other is a number too large for a double ("1e999", out_of_range.406): the parser reports
  // it instead of the value, so the pointer names the field it belongs to.
  bool parse_error(std::size_t /*byte*/, const std::string& /*token*/, const json::exception& e) {
    return Refuse(NextPointer(), "invalid JSON: " + Untagged(e));
  }

 private:
  // An open object or array.
  struct Frame {
    json* container;
    // Objects: the last key (the map's own copy, whose address a std::map keeps) and its value.
    const std::string* key = nullptr;
    json* slot = nullptr;
  };

  // Puts `value` where the parser is: the document, the next element of the open array, or the
  // value of the open object's last key.
  template <typename Value>
  json* Place(Value&& value) {
    if (open_.empty()) {
      document_ = json(std::forward<Value>(value));
      return &document_;
    }
    Frame& top = open_.back();
    if (top.container->is_array()) return &top.container->emplace_back(std::forward<Value>(value));
    *top.slot = json(std::forward<Value>(value));
    return top.slot;
  }

  template <typename Value>
  bool Add(Value&& value) {
    Place(std::forward<Value>(value));
    return true;
  }

  bool Open(json::value_t kind) {
    if (open_.size() >= kMaxDepth) {
      return Refuse(NextPointer(),
                    "nesting deeper than " + std::to_string(kMaxDepth) + " levels is not accepted");
    }
    open_.push_back({Place(kind)});
    return true;
  }

  bool Close() {
    open_.pop_back();
    return true;
  }

  // The pointer of the value the parser is about to place. Each open container but the
  // innermost holds the next one as its last element or as the value of its last key.
  std::string NextPointer() const {
    std::string pointer;
    for (std::size_t level = 0; level < open_.size(); ++level) {
      const Frame& frame = open_[level];
      if (frame.container->is_array()) {
        const std::size_t size = frame.container->size();
        pointer = JsonPointerAppend(pointer, level + 1 < open_.size() ? size - 1 : size);
      } else {
        pointer = JsonPointerAppend(pointer, *frame.key);
      }
    }
    return pointer;
  }

  bool Refuse(std::string pointer, std::string message) {
    problem_ = {std::move(pointer), std::move(message)};
    return false;  // stops the parser
  }

  json document_;
  std::vector<Frame> open_;
  FieldError problem_;
};

}  // namespace

nlohmann::json ParseJson(std::string_view text) {
  DocumentBuilder builder;
  if (!json::sax_parse(text.begin(), text.end(), &builder, json::input_format_t::json,
                       /*strict=*/true, /*ignore_comments=*/false)) {
    throw ScenarioError({builder.problem()});
  }
  return std::move(builder.document());
}

}  // namespace funnelras::codec
