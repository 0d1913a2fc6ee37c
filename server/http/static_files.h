#pragma once
// The browser front-end: the files of one directory served at "/".

#include <filesystem>

#include "httplib_fwd.h"

namespace funnelras::http {

/// Mounts `web_dir` at "/" on `server`, with the exact content types ES modules need and
/// Cache-Control: no-cache. Nothing when `web_dir` is empty or not a directory.
void ServeStaticFiles(httplib::Server& server, const std::filesystem::path& web_dir);

}  // namespace funnelras::http
