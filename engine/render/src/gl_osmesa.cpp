// The OSMesa backend: Mesa's software rasteriser (llvmpipe) with no window system at all.
// Mesa >= 25.1 no longer ships OSMesa; the build then leaves this backend out (see
// FUNNELRAS_RENDER_HAVE_OSMESA) and the EGL backend takes over.

#include "gl_context.h"

#ifdef FUNNELRAS_RENDER_HAVE_OSMESA

#include <GL/osmesa.h>

#include <optional>
#include <vector>

#include "funnelras/render.h"
#include "gl_library.h"

namespace funnelras::render::internal {
namespace {

// The OSMesa functions used, from the library opened at run time; the header gives the types.
struct OsMesaApi {
  static constexpr const char* kLibrary = kOsMesaLibrary;
  decltype(&::OSMesaCreateContextAttribs) CreateContextAttribs = nullptr;
  decltype(&::OSMesaMakeCurrent) MakeCurrent = nullptr;
  decltype(&::OSMesaGetProcAddress) GetProcAddress = nullptr;
  decltype(&::OSMesaDestroyContext) DestroyContext = nullptr;

  static std::optional<OsMesaApi> Load(const char* soname, std::string* why) {
    const auto library = GlLibrary::Open(soname, why);
    OsMesaApi api;
    if (!library || !library->Find("OSMesaCreateContextAttribs", &api.CreateContextAttribs, why) ||
        !library->Find("OSMesaMakeCurrent", &api.MakeCurrent, why) ||
        !library->Find("OSMesaGetProcAddress", &api.GetProcAddress, why) ||
        !library->Find("OSMesaDestroyContext", &api.DestroyContext, why)) {
      return std::nullopt;
    }
    return api;
  }
};

class OsMesaContext final : public GlContext {
 public:
  OsMesaContext(const OsMesaApi& api, OSMesaContext context)
      : api_(api), context_(context), buffer_(4 * 4) {}
  ~OsMesaContext() override { api_.DestroyContext(context_); }
  OsMesaContext(const OsMesaContext&) = delete;
  OsMesaContext& operator=(const OsMesaContext&) = delete;

  void MakeCurrent() override {
    // Everything is drawn into framebuffer objects; OSMesa still wants a colour buffer to
    // bind, so it gets a 1 × 1 one.
    if (!api_.MakeCurrent(context_, buffer_.data(), GL_UNSIGNED_BYTE, 1, 1)) {
      throw RenderError("OSMesa: OSMesaMakeCurrent failed");
    }
  }
  void Release() override { api_.MakeCurrent(nullptr, nullptr, GL_UNSIGNED_BYTE, 0, 0); }
  GlProc GetProc(const char* name) override {
    return reinterpret_cast<GlProc>(api_.GetProcAddress(name));
  }

 private:
  OsMesaApi api_;
  OSMesaContext context_;
  std::vector<unsigned char> buffer_;
};

}  // namespace

std::unique_ptr<GlContext> CreateOsMesaContext(std::string* why, const char* library) {
  const std::optional<OsMesaApi> api = LoadApi<OsMesaApi>(library, why);
  if (!api) {
    *why = "OSMesa: " + *why;
    return nullptr;
  }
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
  OSMesaContext context = api->CreateContextAttribs(attributes, nullptr);
  if (context == nullptr) {
    *why = "OSMesa: OSMesaCreateContextAttribs gave no OpenGL 3.3 core context";
    return nullptr;
  }
  return std::make_unique<OsMesaContext>(*api, context);
}

}  // namespace funnelras::render::internal

#else

namespace funnelras::render::internal {

std::unique_ptr<GlContext> CreateOsMesaContext(std::string* why, const char* /*library*/) {
  *why = "OSMesa: not in this build (no osmesa found by pkg-config; Mesa >= 25.1 has none)";
  return nullptr;
}

}  // namespace funnelras::render::internal

#endif
