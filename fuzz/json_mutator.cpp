// A structure-aware mutator for libFuzzer (linked into the fuzz targets only; the replay
// program has no LLVMFuzzerMutate). Byte-level mutations of a JSON document almost always break
// its syntax or the decoder's checks, so inputs that reach synthesis or the result decoder would
// be rare; most of the time this one parses the input and changes a number to an extreme or a
// nearby value, an array's length or an enum string, and writes the document back.

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <iterator>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

extern "C" std::size_t LLVMFuzzerMutate(std::uint8_t* data, std::size_t size,
                                        std::size_t max_size);

namespace {

using nlohmann::json;
using Rng = std::minstd_rand;

std::size_t Below(Rng& rng, std::size_t n) { return n == 0 ? 0 : rng() % n; }

// Every value of the document, the root included, in document order.
void Collect(json& value, std::vector<json*>* out) {
  out->push_back(&value);
  if (value.is_array() || value.is_object()) {
    for (auto& child : value) Collect(child, out);
  }
}

double MutateNumber(double x, Rng& rng) {
  static constexpr std::array<double, 18> kSpecial = {
      0.0, -0.0, 1.0, -1.0, 0.5, 2.0, 1e-9, 1e-300, 4.9e-324, -4.9e-324, 1e9, 1e300, -1e300,
      std::numeric_limits<double>::max(), std::numeric_limits<double>::lowest(),
      9007199254740993.0, 9223372036854775808.0, 18446744073709551616.0};
  switch (Below(rng, 6)) {
    case 0:
      return kSpecial[Below(rng, kSpecial.size())];
    case 1: {  // a power of ten larger or smaller
      const int k = static_cast<int>(Below(rng, 25)) - 12;
      return x * std::pow(10.0, k);
    }
    case 2: {  // a relative nudge
      std::uniform_real_distribution<double> nudge(-0.1, 0.1);
      return x * (1.0 + nudge(rng));
    }
    case 3: {  // an absolute nudge
      std::uniform_real_distribution<double> nudge(-1.0, 1.0);
      return x + nudge(rng);
    }
    case 4:
      return -x;
    default:
      return std::nextafter(x, Below(rng, 2) == 0 ? -std::numeric_limits<double>::infinity()
                                                 : std::numeric_limits<double>::infinity());
  }
}

const std::array<const char*, 17> kStrings = {
    "box", "ball", "polygon", "paper", "projection", "search", "omnidirectional",
    "single_integrator", "omnidirectional_current", "funnel-ras/1", "funnel-ras-result/1",
    "success", "failed", "rejected", "not_attempted", "iso", "top"};

void MutateOnce(json& document, Rng& rng) {
  std::vector<json*> values;
  Collect(document, &values);
  json& value = *values[Below(rng, values.size())];
  if (value.is_number_integer() && Below(rng, 2) == 0) {
    const std::int64_t n = value.is_number_unsigned()
                               ? static_cast<std::int64_t>(value.get<std::uint64_t>() >> 1)
                               : value.get<std::int64_t>();
    // Wrapping arithmetic (unsigned, then modular conversion in C++20): n may be the maximum.
    const auto u = static_cast<std::uint64_t>(n);
    const std::array<std::int64_t, 6> next = {
        static_cast<std::int64_t>(u + 1), static_cast<std::int64_t>(u - 1),
        static_cast<std::int64_t>(u * 2), 0, -1, std::numeric_limits<std::int64_t>::max()};
    value = next[Below(rng, next.size())];
  } else if (value.is_number()) {
    value = MutateNumber(value.get<double>(), rng);
  } else if (value.is_string()) {
    value = kStrings[Below(rng, kStrings.size())];
  } else if (value.is_array() && !value.empty()) {
    const std::size_t k = Below(rng, value.size());
    switch (Below(rng, 3)) {
      case 0:
        value.insert(value.begin() + static_cast<std::ptrdiff_t>(k), value[k]);
        break;
      case 1:
        value.erase(k);
        break;
      default:
        std::swap(value[k], value[Below(rng, value.size())]);
        break;
    }
  } else if (value.is_object() && !value.empty() && Below(rng, 4) == 0) {
    auto it = value.begin();
    std::advance(it, static_cast<std::ptrdiff_t>(Below(rng, value.size())));
    value.erase(it);
  } else if (value.is_boolean()) {
    value = !value.get<bool>();
  }
}

}  // namespace

extern "C" std::size_t LLVMFuzzerCustomMutator(std::uint8_t* data, std::size_t size,
                                               std::size_t max_size, unsigned int seed) {
  Rng rng(seed);
  // One time in four, and whenever the input is not JSON, libFuzzer's own byte mutations: they
  // find what the parser and the decoder's checks do with broken documents.
  if (Below(rng, 4) != 0) {
    json document = json::parse(data, data + size, nullptr, /*allow_exceptions=*/false);
    if (!document.is_discarded()) {
      const std::size_t rounds = 1 + Below(rng, 3);
      for (std::size_t k = 0; k < rounds; ++k) MutateOnce(document, rng);
      const std::string text = document.dump();
      if (text.size() <= max_size) {
        std::memcpy(data, text.data(), text.size());
        return text.size();
      }
    }
  }
  return LLVMFuzzerMutate(data, size, max_size);
}
