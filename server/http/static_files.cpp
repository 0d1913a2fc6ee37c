#include "static_files.h"

#include <openssl/evp.h>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <system_error>
#include <utility>

#include <httplib.h>

namespace funnelras::http {
namespace {

namespace fs = std::filesystem;

// base64(SHA-256(text)), as a CSP hash source wants it.
std::string Sha256Base64(const std::string& text) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  EVP_Digest(text.data(), text.size(), digest, &length, EVP_sha256(), nullptr);
  unsigned char encoded[4 * ((EVP_MAX_MD_SIZE + 2) / 3) + 1];
  const int size = EVP_EncodeBlock(encoded, digest, static_cast<int>(length));
  return std::string(reinterpret_cast<const char*>(encoded), static_cast<std::size_t>(size));
}

// The hash sources of the inline scripts of index.html (its import map): a browser runs an
// inline script under a CSP only when the policy names its hash.
std::string InlineScriptHashes(const fs::path& index) {
  std::ifstream in(index, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  const std::string html = text.str();
  std::string sources;
  const std::string open = "<script type=\"importmap\">", close = "</script>";
  for (auto at = html.find(open); at != std::string::npos; at = html.find(open, at)) {
    const auto begin = at + open.size();
    const auto end = html.find(close, begin);
    if (end == std::string::npos) break;
    sources += " 'sha256-" + Sha256Base64(html.substr(begin, end - begin)) + "'";
    at = end;
  }
  return sources;
}

}  // namespace

StaticFiles::StaticFiles(const fs::path& web_dir) {
  std::error_code ec;
  if (!web_dir.empty() && fs::is_directory(web_dir, ec)) root_ = fs::canonical(web_dir, ec);
  // Styles may be inline: the plotting library sets them on its own elements. data: and
  // blob: URLs are the page's own exports (a canvas read back for a PNG download).
  policy_ = "default-src 'self'; script-src 'self'" +
            (root_.empty() ? std::string() : InlineScriptHashes(root_ / "index.html")) +
            "; style-src 'self' 'unsafe-inline'; img-src 'self' data: blob:; "
            "connect-src 'self' data: blob:; object-src 'none'; base-uri 'none'; form-action 'none'; "
            "frame-ancestors 'none'";
}

void StaticFiles::Mount(httplib::Server& server) const {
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
  if (!root_.empty()) {
    // cpp-httplib rejects paths with ".." after decoding; Escapes() catches links.
    server.set_mount_point("/", root_.string(), {{"Cache-Control", "no-cache"}});
  }
}

bool StaticFiles::Escapes(const std::string& path) const {
  if (root_.empty() || path.empty() || path.front() != '/') return false;
  fs::path file = root_ / path.substr(1);
  if (!path.empty() && path.back() == '/') file /= "index.html";
  std::error_code ec;
  const fs::path real = fs::weakly_canonical(file, ec);
  if (ec) return false;  // nothing there: cpp-httplib answers 404
  const auto [end, _] = std::mismatch(root_.begin(), root_.end(), real.begin(), real.end());
  return end != root_.end();
}

}  // namespace funnelras::http
