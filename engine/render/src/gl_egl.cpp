// The EGL backend: Mesa's surfaceless platform (EGL_MESA_platform_surfaceless) needs no
// display, window or GPU; with no GPU Mesa picks llvmpipe. The context is configless and
// bound without a surface (EGL_KHR_surfaceless_context); drawing goes to framebuffer objects.

#include "gl_context.h"

#ifdef FUNNELRAS_RENDER_HAVE_EGL

#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <cstdio>
#include <cstring>
#include <optional>
#include <string>

#include "funnelras/render.h"
#include "gl_library.h"

namespace funnelras::render::internal {
namespace {

std::string EglErrorText(EGLint error) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "EGL error 0x%04X", static_cast<unsigned>(error));
  return buffer;
}

bool HasExtension(const char* list, const char* name) {
  if (list == nullptr) return false;
  const std::size_t length = std::strlen(name);
  for (const char* p = std::strstr(list, name); p != nullptr; p = std::strstr(p + 1, name)) {
    const bool starts = p == list || p[-1] == ' ';
    const bool ends = p[length] == ' ' || p[length] == '\0';
    if (starts && ends) return true;
  }
  return false;
}

// The EGL functions used, from the library opened at run time; the header gives the types.
struct EglApi {
  static constexpr const char* kLibrary = kEglLibrary;
  decltype(&::eglGetProcAddress) GetProcAddress = nullptr;
  decltype(&::eglQueryString) QueryString = nullptr;
  decltype(&::eglInitialize) Initialize = nullptr;
  decltype(&::eglBindAPI) BindAPI = nullptr;
  decltype(&::eglCreateContext) CreateContext = nullptr;
  decltype(&::eglMakeCurrent) MakeCurrent = nullptr;
  decltype(&::eglDestroyContext) DestroyContext = nullptr;
  decltype(&::eglGetError) GetError = nullptr;

  static std::optional<EglApi> Load(const char* soname, std::string* why) {
    const auto library = GlLibrary::Open(soname, why);
    EglApi api;
    if (!library || !library->Find("eglGetProcAddress", &api.GetProcAddress, why) ||
        !library->Find("eglQueryString", &api.QueryString, why) ||
        !library->Find("eglInitialize", &api.Initialize, why) ||
        !library->Find("eglBindAPI", &api.BindAPI, why) ||
        !library->Find("eglCreateContext", &api.CreateContext, why) ||
        !library->Find("eglMakeCurrent", &api.MakeCurrent, why) ||
        !library->Find("eglDestroyContext", &api.DestroyContext, why) ||
        !library->Find("eglGetError", &api.GetError, why)) {
      return std::nullopt;
    }
    return api;
  }
};

class EglContext final : public GlContext {
 public:
  EglContext(const EglApi& api, EGLDisplay display, EGLContext context)
      : api_(api), display_(display), context_(context) {}
  ~EglContext() override {
    api_.MakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    api_.DestroyContext(display_, context_);
    // The display is shared by every EGL user of the process; terminating it here would pull
    // it from under another renderer, so it stays initialised.
  }
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;

  void MakeCurrent() override {
    if (!api_.MakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_)) {
      throw RenderError("EGL: eglMakeCurrent failed: " + EglErrorText(api_.GetError()));
    }
  }
  void Release() override {
    api_.MakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  }
  GlProc GetProc(const char* name) override {
    // EGL_KHR_get_all_proc_addresses: core functions too.
    return reinterpret_cast<GlProc>(api_.GetProcAddress(name));
  }

 private:
  EglApi api_;
  EGLDisplay display_;
  EGLContext context_;
};

}  // namespace

std::unique_ptr<GlContext> CreateEglContext(std::string* why, const char* library) {
  const std::optional<EglApi> api = LoadApi<EglApi>(library, why);
  if (!api) {
    *why = "EGL: " + *why;
    return nullptr;
  }
  const char* client = api->QueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (!HasExtension(client, "EGL_MESA_platform_surfaceless")) {
    *why = "EGL: the EGL library offers no EGL_MESA_platform_surfaceless (is Mesa's EGL, "
           "libegl-mesa0, installed?)";
    return nullptr;
  }
  auto get_platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
      api->GetProcAddress("eglGetPlatformDisplayEXT"));
  if (get_platform_display == nullptr) {
    *why = "EGL: eglGetPlatformDisplayEXT is missing";
    return nullptr;
  }
  EGLDisplay display = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY,
                                            nullptr);
  EGLint major = 0, minor = 0;
  if (display == EGL_NO_DISPLAY || !api->Initialize(display, &major, &minor)) {
    *why = "EGL: cannot initialise the surfaceless display: " + EglErrorText(api->GetError()) +
           " (is libgl1-mesa-dri, Mesa's software driver, installed?)";
    return nullptr;
  }
  const char* extensions = api->QueryString(display, EGL_EXTENSIONS);
  if (!HasExtension(extensions, "EGL_KHR_surfaceless_context") ||
      !HasExtension(extensions, "EGL_KHR_no_config_context")) {
    *why = "EGL: the display lacks EGL_KHR_surfaceless_context or EGL_KHR_no_config_context";
    return nullptr;
  }
  if (!api->BindAPI(EGL_OPENGL_API)) {
    *why = "EGL: desktop OpenGL is not available: " + EglErrorText(api->GetError());
    return nullptr;
  }
  const EGLint attributes[] = {EGL_CONTEXT_MAJOR_VERSION, 3,
                               EGL_CONTEXT_MINOR_VERSION, 3,
                               EGL_CONTEXT_OPENGL_PROFILE_MASK,
                               EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                               EGL_NONE};
  EGLContext context = api->CreateContext(display, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, attributes);
  if (context == EGL_NO_CONTEXT) {
    *why = "EGL: no OpenGL 3.3 core context: " + EglErrorText(api->GetError());
    return nullptr;
  }
  return std::make_unique<EglContext>(*api, display, context);
}

}  // namespace funnelras::render::internal

#else

namespace funnelras::render::internal {

std::unique_ptr<GlContext> CreateEglContext(std::string* why, const char* /*library*/) {
  *why = "EGL: not in this build (no egl found by pkg-config)";
  return nullptr;
}

}  // namespace funnelras::render::internal

#endif
