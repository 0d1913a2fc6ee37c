#pragma once
// JSON text written as it is produced, with no tree in between (private to the codec): what
// writes the big arrays of a result (thousands of samples) without a node per number. Its text
// is nlohmann::json::dump's for the same values and indent, provided the keys of each object
// come in sorted order as dump writes them (checked by assert), but for the digits of a number
// where dump's Grisu2 writes more of them than the shortest form needs (0.7719221000000001 for
// 0.7719221): the same double either way.

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

namespace funnelras::codec::internal {

/// Writes one JSON value. Call Key before each member of an object, then that member's value;
/// an array's elements are values in turn; Take() the text at the end. `indent` is dump's: < 0
/// compact, else newlines and that many spaces a level.
class JsonWriter {
 public:
  /// `expected_bytes` reserves the text's room up front.
  explicit JsonWriter(int indent, std::size_t expected_bytes = 0);

  void BeginObject();
  void EndObject();
  void BeginArray();
  void EndArray();
  void Key(std::string_view key);

  /// The shortest text that reads back as `value` (std::to_chars), laid out as dump lays out a
  /// double (1.0, 0.001, 1e-05, 1.5e+16). @pre `value` is finite.
  void Number(double value);
  /// mantissa × 10^−power as Number writes the double nearest to it. @pre that decimal is the
  /// double's shortest form (at most 15 significant digits do), mantissa ≠ 0.
  void Decimal(std::int64_t mantissa, int power);
  void Integer(std::int64_t value);
  void Bool(bool value);
  void Null();
  /// dump's escapes; bytes that are not UTF-8 become U+FFFD, as dump with
  /// error_handler_t::replace does.
  void String(std::string_view value);
  /// A small tree, as dump writes it at this depth.
  void Value(const nlohmann::json& value);

  /// Where the text has got to, and what it holds from there: a value's text, which Raw writes
  /// again elsewhere at the same depth.
  std::size_t Position() const { return out_.size() + used_; }
  std::string TextSince(std::size_t position);
  /// A value's text as TextSince gave it.
  void Raw(std::string_view text);

  /// The text written. @pre every object and array was ended.
  std::string Take();

 private:
  // Numbers go to a fixed chunk by pointer, flushed to the text when it fills: appending each
  // to a std::string cost a call and a copy apiece.
  static constexpr std::size_t kChunk = std::size_t{1} << 16;
  char* Room(std::size_t bytes) {
    if (kChunk - used_ < bytes) Flush();
    return chunk_.get() + used_;
  }
  void Put(char c) {
    *Room(1) = c;
    ++used_;
  }
  void Put(std::string_view text);
  void Flush();

  // Before any value: the comma and line break that separate it from the one before.
  void Separate();
  void NewLine(std::size_t depth);
  void Close(char bracket);
  void Quoted(std::string_view value);

  struct Level {
    bool empty = true;
#ifndef NDEBUG
    std::string last_key;  // keys must come sorted, as dump writes them
#endif
  };
  std::string out_;
  std::unique_ptr<char[]> chunk_;
  std::size_t used_ = 0;
  const int indent_;
  std::vector<Level> levels_;
  bool after_key_ = false;
};

}  // namespace funnelras::codec::internal
