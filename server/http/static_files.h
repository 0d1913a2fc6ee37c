#pragma once
// The browser front-end: the files of one directory served at "/".

#include <filesystem>
#include <string>

#include "httplib_fwd.h"

namespace funnelras::http {

class StaticFiles {
 public:
  /// `web_dir` empty or not a directory: no front-end.
  explicit StaticFiles(const std::filesystem::path& web_dir);

  /// Mounts the directory at "/" on `server`, with the exact content types ES modules need
  /// and Cache-Control: no-cache. Nothing without a front-end.
  void Mount(httplib::Server& server) const;

  /// Whether GET `path` would serve a file whose real path (links resolved) lies outside the
  /// directory: cpp-httplib refuses ".." but follows links, so web/x → /etc/passwd was served.
  bool Escapes(const std::string& path) const;

  /// The Content-Security-Policy of the page: its own scripts (and its inline import map, by
  /// hash), no framing, no plugins, requests to this server only.
  const std::string& policy() const { return policy_; }

 private:
  std::filesystem::path root_;  // canonical; empty: no front-end
  std::string policy_;
};

}  // namespace funnelras::http
