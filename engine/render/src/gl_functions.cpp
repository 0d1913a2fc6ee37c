#include "gl_functions.h"

#include <string>

#include "funnelras/render.h"

namespace funnelras::render::internal {

void GlFunctions::Load(GlContext& context) {
#define FUNNELRAS_GL_LOAD(type, name)                                                 \
  name = reinterpret_cast<type>(context.GetProc("gl" #name));                         \
  if (name == nullptr) throw RenderError(std::string("GL: the context has no gl" #name));
  FUNNELRAS_GL_FUNCTIONS(FUNNELRAS_GL_LOAD)
#undef FUNNELRAS_GL_LOAD
}

}  // namespace funnelras::render::internal
