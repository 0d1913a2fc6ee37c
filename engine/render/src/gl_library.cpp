#include "gl_library.h"

#include <dlfcn.h>

namespace funnelras::render::internal {

std::optional<GlLibrary> GlLibrary::Open(const char* soname, std::string* why) {
  void* handle = dlopen(soname, RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* error = dlerror();
    *why = std::string("cannot load ") + soname + ": " + (error != nullptr ? error : "?");
    return std::nullopt;
  }
  return GlLibrary(handle, soname);
}

void* GlLibrary::Address(const char* name, std::string* why) const {
  void* address = dlsym(handle_, name);
  if (address == nullptr) *why = soname_ + " has no " + name;
  return address;
}

}  // namespace funnelras::render::internal
