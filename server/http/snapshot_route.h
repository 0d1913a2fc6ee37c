#pragma once
// POST /api/v1/snapshot: a scenario (or scenario + result) drawn to image/png by the server's
// one off-screen renderer; 501 in a build without the renderer.

#include <atomic>
#include <memory>
#include <mutex>
#include <string>

#include "funnelras/http_server.h"
#ifdef FUNNELRAS_HAVE_RENDER
#include "funnelras/render.h"
#endif

#include "httplib_fwd.h"

namespace funnelras::http {

class SnapshotRoute {
 public:
  /// `limits` and `stopping` (raised by Stop()) must outlive the route.
  SnapshotRoute(const ServerLimits& limits, const std::atomic<bool>& stopping);

  /// Answers one request; safe from every worker at once (the renderer serialises drawing).
  void Answer(const httplib::Request& req, httplib::Response& res) const;

 private:
#ifdef FUNNELRAS_HAVE_RENDER
  const ServerLimits& limits_;
  const std::atomic<bool>& stopping_;
  // The server's one renderer, created on first use; nullptr (and why) when no GL context.
  render::Renderer* SharedRenderer(std::string* why) const;
  mutable std::mutex renderer_mutex_;
  mutable std::unique_ptr<render::Renderer> renderer_;
  mutable std::string renderer_error_;
#endif
};

}  // namespace funnelras::http
