// The OSMesa backend: Mesa's software rasteriser (llvmpipe) with no window system at all.
// Mesa >= 25.1 no longer ships OSMesa; the build then leaves this backend out (see
// FUNNELRAS_RENDER_HAVE_OSMESA) and the EGL backend takes over.

#include "gl_context.h"

#ifdef FUNNELRAS_RENDER_HAVE_OSMESA

#include <GL/osmesa.h>

#include <vector>

#include "funnelras/render.h"

namespace funnelras::render::internal {
namespace {

class OsMesaContext final : public GlContext {
 public:
  explicit OsMesaContext(OSMesaContext context) : context_(context), buffer_(4 * 4) {}
  ~OsMesaContext() override { OSMesaDestroyContext(context_); }
  OsMesaContext(const OsMesaContext&) = delete;
  OsMesaContext& operator=(const OsMesaContext&) = delete;

  void MakeCurrent() override {
    // Everything is drawn into framebuffer objects; OSMesa still wants a colour buffer to
    // bind, so it gets a 1 × 1 one.
    if (!OSMesaMakeCurrent(context_, buffer_.data(), GL_UNSIGNED_BYTE, 1, 1)) {
      throw RenderError("OSMesa: OSMesaMakeCurrent failed");
    }
  }
  void Release() override { OSMesaMakeCurrent(nullptr, nullptr, GL_UNSIGNED_BYTE, 0, 0); }
  GlProc GetProc(const char* name) override {
    return reinterpret_cast<GlProc>(OSMesaGetProcAddress(name));
  }

 private:
  OSMesaContext context_;
  std::vector<unsigned char> buffer_;
};

}  // namespace

std::unique_ptr<GlContext> CreateOsMesaContext(std::string* why) {
  const int attributes[] = {OSMESA_FORMAT,
                            OSMESA_RGBA,
                            OSMESA_DEPTH_BITS,
                            0,
                            OSMESA_STENCIL_BITS,
                            0,
                            OSMESA_PROFILE,
                            OSMESA_CORE_PROFILE,
                            OSMESA_CONTEXT_MAJOR_VERSION,
                            3,
                            OSMESA_CONTEXT_MINOR_VERSION,
                            3,
                            0};
  OSMesaContext context = OSMesaCreateContextAttribs(attributes, nullptr);
  if (context == nullptr) {
    *why = "OSMesa: OSMesaCreateContextAttribs gave no OpenGL 3.3 core context";
    return nullptr;
  }
  return std::make_unique<OsMesaContext>(context);
}

}  // namespace funnelras::render::internal

#else

namespace funnelras::render::internal {

std::unique_ptr<GlContext> CreateOsMesaContext(std::string* why) {
  *why = "OSMesa: not in this build (no osmesa found by pkg-config; Mesa >= 25.1 has none)";
  return nullptr;
}

}  // namespace funnelras::render::internal

#endif
