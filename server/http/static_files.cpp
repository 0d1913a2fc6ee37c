#include "static_files.h"

#include <system_error>
#include <utility>

#include <httplib.h>

namespace funnelras::http {

void ServeStaticFiles(httplib::Server& server, const std::filesystem::path& web_dir) {
  // Browsers insist on exact types for ES modules; charset because the UI writes ρ, ψ, κ.
  const std::pair<const char*, const char*> kTypes[] = {
      {"html", "text/html; charset=utf-8"},
      {"htm", "text/html; charset=utf-8"},
      {"js", "text/javascript; charset=utf-8"},
      {"mjs", "text/javascript; charset=utf-8"},
      {"css", "text/css; charset=utf-8"},
      {"json", "application/json"},
      {"map", "application/json"},
      {"png", "image/png"},
      {"svg", "image/svg+xml"},
      {"ico", "image/x-icon"},
      {"wasm", "application/wasm"},
      {"txt", "text/plain; charset=utf-8"},
      {"woff2", "font/woff2"},
  };
  for (const auto& [extension, type] : kTypes) {
    server.set_file_extension_and_mimetype_mapping(extension, type);
  }
  std::error_code ec;
  if (!web_dir.empty() && std::filesystem::is_directory(web_dir, ec)) {
    // cpp-httplib rejects paths with ".." after decoding, so nothing outside web_dir is served.
    server.set_mount_point("/", web_dir.string(), {{"Cache-Control", "no-cache"}});
  }
}

}  // namespace funnelras::http
