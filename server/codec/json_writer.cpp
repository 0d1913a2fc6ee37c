#include "json_writer.h"

#include <cassert>
#include <charconv>
#include <cmath>
#include <cstring>
#include <system_error>
#include <utility>

namespace funnelras::codec::internal {
namespace {

// nlohmann's to_chars lays a double's shortest digits d₁…d_k × 10^(n−k) out as printf's %g
// would, with its own bounds: plain digits while the point n is within (−4, 15], an exponent
// of at least two digits otherwise, and ".0" after a whole number.
constexpr int kMinExponent = -4;
constexpr int kMaxExponent = 15;

// Pieces of at most 16 bytes, copied 16 bytes at a time (one move each; a call to std::memcpy
// apiece cost more than the copying): the caller's output has room for 40 bytes and its
// digits are followed by 16 readable bytes.
constexpr int kPiece = 16;
constexpr char kZeros[kPiece + 1] = "0000000000000000";

char* Copy(char* out, const char* from, int count) {
  if (count > kPiece) {
    std::memcpy(out, from, static_cast<std::size_t>(count));
    return out + count;
  }
  std::memcpy(out, from, kPiece);
  return out + count;
}

char* LayOut(char* out, const char* digits, int k, int n) {
  if (k <= n && n <= kMaxExponent) {
    out = Copy(Copy(out, digits, k), kZeros, n - k);
    *out++ = '.';
    *out++ = '0';
    return out;
  }
  if (0 < n && n <= kMaxExponent) {
    out = Copy(out, digits, n);
    *out++ = '.';
    return Copy(out, digits + n, k - n);
  }
  if (kMinExponent < n && n <= 0) {
    *out++ = '0';
    *out++ = '.';
    return Copy(Copy(out, kZeros, -n), digits, k);
  }
  *out++ = digits[0];
  if (k > 1) {
    *out++ = '.';
    out = Copy(out, digits + 1, k - 1);
  }
  *out++ = 'e';
  int e = n - 1;
  *out++ = e < 0 ? '-' : '+';
  if (e < 0) e = -e;
  if (e < 10) *out++ = '0';
  return std::to_chars(out, out + 4, e).ptr;
}

// Whether dump writes these bytes unchanged between the quotes: printable ASCII but the quote
// and the backslash. (Anything else takes dump's own escaping.)
bool Plain(std::string_view text) {
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte < 0x20 || byte >= 0x80 || c == '"' || c == '\\') return false;
  }
  return true;
}

}  // namespace

JsonWriter::JsonWriter(int indent, std::size_t expected_bytes)
    : chunk_(new char[kChunk]), indent_(indent) {
  out_.reserve(expected_bytes);
}

void JsonWriter::Put(std::string_view text) {
  if (text.size() > kChunk / 2) {
    Flush();
    out_ += text;
    return;
  }
  std::memcpy(Room(text.size()), text.data(), text.size());
  used_ += text.size();
}

void JsonWriter::Flush() {
  out_.append(chunk_.get(), used_);
  used_ = 0;
}

std::string JsonWriter::TextSince(std::size_t position) {
  Flush();
  return out_.substr(position);
}

void JsonWriter::Raw(std::string_view text) {
  Separate();
  Put(text);
}

std::string JsonWriter::Take() {
  assert(levels_.empty() && !after_key_);
  Flush();
  return std::move(out_);
}

void JsonWriter::NewLine(std::size_t depth) {
  std::size_t spaces = depth * static_cast<std::size_t>(indent_);
  // The break and its indentation in one fixed-size copy (a variable-length one cost more),
  // only the bytes wanted counted: every sample of an indented result starts a line.
  static constexpr char kLine[] =
      "\n                                                                ";  // 64 spaces
  if (spaces < sizeof kLine - 1) {
    std::memcpy(Room(sizeof kLine), kLine, sizeof kLine);
    used_ += 1 + spaces;
    return;
  }
  Put('\n');
  static constexpr std::string_view kSpaces = "                                ";
  for (; spaces > kSpaces.size(); spaces -= kSpaces.size()) Put(kSpaces);
  Put(kSpaces.substr(0, spaces));
}

void JsonWriter::Separate() {
  if (after_key_) {
    after_key_ = false;
    return;
  }
  if (levels_.empty()) return;
  Level& level = levels_.back();
  if (!level.empty) Put(',');
  level.empty = false;
  if (indent_ >= 0) NewLine(levels_.size());
}

void JsonWriter::BeginObject() {
  Separate();
  Put('{');
  levels_.emplace_back();
}

void JsonWriter::BeginArray() {
  Separate();
  Put('[');
  levels_.emplace_back();
}

void JsonWriter::Close(char bracket) {
  assert(!levels_.empty() && !after_key_);
  const bool empty = levels_.back().empty;
  levels_.pop_back();
  if (!empty && indent_ >= 0) NewLine(levels_.size());
  Put(bracket);
}

void JsonWriter::EndObject() { Close('}'); }
void JsonWriter::EndArray() { Close(']'); }

void JsonWriter::Key(std::string_view key) {
  Separate();
#ifndef NDEBUG
  Level& level = levels_.back();
  assert(level.last_key.empty() || level.last_key < key);
  level.last_key = key;
#endif
  Quoted(key);
  Put(indent_ >= 0 ? ": " : ":");
  after_key_ = true;
}

void JsonWriter::Number(double value) {
  Separate();
  assert(std::isfinite(value));
  if (value == 0.0) {
    Put(std::signbit(value) ? "-0.0" : "0.0");
    return;
  }
  char* const buffer = Room(40);
  char* out = buffer;
  if (value < 0.0) {
    *out++ = '-';
    value = -value;
  }
  // The shortest digits and the exponent, as d.ddde±XX.
  char scientific[32];
  const char* end = std::to_chars(scientific, scientific + sizeof scientific, value,
                                  std::chars_format::scientific)
                        .ptr;
  const char* e = static_cast<const char*>(
      std::memchr(scientific, 'e', static_cast<std::size_t>(end - scientific)));
  char digits[20 + kPiece] = {};  // zeroed: LayOut reads past the digits
  int k = 0;
  for (const char* p = scientific; p < e; ++p) {
    if (*p != '.') digits[k++] = *p;
  }
  int exponent = 0;
  std::from_chars(e + (e[1] == '+' ? 2 : 1), end, exponent);
  out = LayOut(out, digits, k, exponent + 1);
  used_ += static_cast<std::size_t>(out - buffer);
}

void JsonWriter::Decimal(std::int64_t mantissa, int power) {
  Separate();
  assert(mantissa != 0);
  char* const buffer = Room(40);
  char* out = buffer;
  if (mantissa < 0) {
    *out++ = '-';
    mantissa = -mantissa;
  }
  // The digits without the trailing zeros, two at a time from the right: std::to_chars first
  // counts them, and its zeros were stripped after.
  auto digits = static_cast<std::uint64_t>(mantissa);
  int zeros = 0;
  for (; digits % 10 == 0; digits /= 10) ++zeros;
  static constexpr char kPairs[] =
      "00010203040506070809101112131415161718192021222324252627282930313233343536373839"
      "40414243444546474849505152535455565758596061626364656667686970717273747576777879"
      "8081828384858687888990919293949596979899";
  char text[24 + kPiece] = {};   // zeroed: LayOut reads past the digits
  char* const last = text + 24;  // the digits end here, kPiece readable bytes after them
  char* first = last;
  for (; digits >= 100; digits /= 100) {
    first -= 2;
    std::memcpy(first, kPairs + 2 * (digits % 100), 2);
  }
  if (digits >= 10) {
    first -= 2;
    std::memcpy(first, kPairs + 2 * digits, 2);
  } else {
    *--first = static_cast<char>('0' + digits);
  }
  const int k = static_cast<int>(last - first);
  out = LayOut(out, first, k, k + zeros - power);
  used_ += static_cast<std::size_t>(out - buffer);
}

void JsonWriter::Integer(std::int64_t value) {
  Separate();
  char* const buffer = Room(24);
  used_ += static_cast<std::size_t>(std::to_chars(buffer, buffer + 24, value).ptr - buffer);
}

void JsonWriter::Bool(bool value) {
  Separate();
  Put(value ? "true" : "false");
}

void JsonWriter::Null() {
  Separate();
  Put("null");
}

void JsonWriter::String(std::string_view value) {
  Separate();
  Quoted(value);
}

void JsonWriter::Quoted(std::string_view value) {
  if (Plain(value)) {
    Put('"');
    Put(value);
    Put('"');
    return;
  }
  Put(nlohmann::json(value).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
}

void JsonWriter::Value(const nlohmann::json& value) {
  Separate();
  const std::string text =
      value.dump(indent_, ' ', false, nlohmann::json::error_handler_t::replace);
  if (indent_ < 0 || levels_.empty()) {
    Put(text);
    return;
  }
  // dump indents from depth 0; every line break in its text is between elements (strings
  // write theirs as \n), so each takes this depth's indent as well.
  std::string_view rest = text;
  for (auto at = rest.find('\n'); at != std::string_view::npos; at = rest.find('\n')) {
    Put(rest.substr(0, at));
    NewLine(levels_.size());
    rest.remove_prefix(at + 1);
  }
  Put(rest);
}

}  // namespace funnelras::codec::internal
