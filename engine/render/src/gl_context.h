#pragma once
// Off-screen GL contexts without a display. Each backend is a GL 3.3 core context that is
// drawn through framebuffer objects only; GL entry points come from the backend's own
// GetProcAddress, so the OSMesa and EGL libraries never fight over gl* symbols.

#include <memory>
#include <string>

namespace funnelras::render::internal {

using GlProc = void (*)();

class GlContext {
 public:
  virtual ~GlContext() = default;
  /// Makes the context current on the calling thread. @throws RenderError.
  virtual void MakeCurrent() = 0;
  /// Releases the context from the calling thread.
  virtual void Release() = 0;
  /// The address of a GL function (core or extension), or nullptr.
  virtual GlProc GetProc(const char* name) = 0;
};

/// Each returns nullptr and says why in `*why` when the backend cannot start here.
std::unique_ptr<GlContext> CreateOsMesaContext(std::string* why);
std::unique_ptr<GlContext> CreateEglContext(std::string* why);

}  // namespace funnelras::render::internal
