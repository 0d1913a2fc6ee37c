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

/// The sonames each backend opens on first use (gl_library.h), as a linked program would.
inline constexpr const char* kOsMesaLibrary = "libOSMesa.so.8";
inline constexpr const char* kEglLibrary = "libEGL.so.1";

/// Each returns nullptr and says why in `*why` when the backend cannot start here, its
/// library cannot be loaded included. The default library is opened once per process and kept;
/// another `library` (tests: one that is missing) is opened anew on each call.
std::unique_ptr<GlContext> CreateOsMesaContext(std::string* why,
                                               const char* library = kOsMesaLibrary);
std::unique_ptr<GlContext> CreateEglContext(std::string* why, const char* library = kEglLibrary);

}  // namespace funnelras::render::internal
