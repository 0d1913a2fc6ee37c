#include "example_store.h"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <sstream>
#include <system_error>
#include <vector>

#include "funnelras/codec.h"
#include "funnelras/error.h"

namespace funnelras::http {
namespace {

namespace fs = std::filesystem;

bool IsExampleName(const std::string& name) {
  if (name.empty() || name.size() > 128) return false;
  return std::all_of(name.begin(), name.end(),
                     [](unsigned char c) { return std::isalnum(c) != 0 || c == '-' || c == '_'; });
}

// Whether `file`, links resolved, lies inside the directory `dir` (canonical): a link in the
// examples folder to a file elsewhere is not an example.
bool Inside(const fs::path& dir, const fs::path& file) {
  std::error_code ec;
  const fs::path real = fs::canonical(file, ec);
  if (ec) return false;
  const auto [end, _] = std::mismatch(dir.begin(), dir.end(), real.begin(), real.end());
  return end == dir.end();
}

std::optional<std::string> ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

nlohmann::json ExampleStore::List() const {
  std::vector<fs::path> files;
  std::error_code ec;
  const fs::path dir = dir_.empty() ? fs::path() : fs::canonical(dir_, ec);
  if (!dir.empty() && fs::is_directory(dir, ec)) {
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
      const fs::path& file = entry.path();
      if (entry.is_regular_file(ec) && file.extension() == ".json" &&
          IsExampleName(file.stem().string()) && Inside(dir, file)) {
        files.push_back(file);
      }
    }
  }
  std::sort(files.begin(), files.end());
  nlohmann::json list = nlohmann::json::array();
  for (const auto& file : files) {
    std::string description;
    if (const auto text = ReadFile(file)) {
      try {
        const nlohmann::json doc = codec::ParseJson(*text);
        if (doc.is_object() && doc.contains("description") && doc["description"].is_string()) {
          description = doc["description"].get<std::string>();
        }
      } catch (const ScenarioError&) {
      }
    }
    list.push_back({{"name", file.stem().string()},
                    {"description", description},
                    {"file", file.filename().string()}});
  }
  return list;
}

std::optional<std::string> ExampleStore::Find(const std::string& name) const {
  if (!IsExampleName(name) || dir_.empty()) return std::nullopt;
  std::error_code ec;
  const fs::path dir = fs::canonical(dir_, ec);
  const fs::path file = dir / (name + ".json");
  if (ec || !Inside(dir, file)) return std::nullopt;
  return ReadFile(file);
}

}  // namespace funnelras::http
