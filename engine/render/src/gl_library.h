#pragma once
// The context libraries (libOSMesa, libEGL) are opened at run time on first use, not linked:
// linked, they bring libLLVM, libz3 and ICU, whose static constructors ran at every start of
// the command line (78 ms and 58 MiB for `funnelras --help`) even when nothing is drawn.

#include <bit>
#include <cstring>
#include <optional>
#include <string>
#include <utility>

namespace funnelras::render::internal {

/// A shared library opened with dlopen (RTLD_NOW | RTLD_LOCAL, so its symbols do not
/// interpose on anyone else's). Never closed: Mesa's libraries leave atexit handlers and
/// thread-local state behind that do not survive dlclose.
class GlLibrary {
 public:
  /// Opens `soname`; nullopt, with `*why` = "cannot load <soname>: <dlerror()>", if it cannot.
  static std::optional<GlLibrary> Open(const char* soname, std::string* why);

  /// Sets `*entry` to the function `name`; false, with `*why` = "<soname> has no <name>", if
  /// the library lacks it.
  template <typename Function>
  bool Find(const char* name, Function* entry, std::string* why) const {
    *entry = std::bit_cast<Function>(Address(name, why));
    return *entry != nullptr;
  }

 private:
  GlLibrary(void* handle, std::string soname) : handle_(handle), soname_(std::move(soname)) {}
  void* Address(const char* name, std::string* why) const;

  void* handle_;
  std::string soname_;
};

/// A backend's entry points, loaded by `Api::Load(soname, why)` (a std::optional<Api>, nullopt
/// with `*why` when the library or one of its functions is missing). `Api::kLibrary` is loaded
/// once per process, thread-safely, and its outcome (the entry points or why not) kept; any
/// other soname is loaded on each call.
template <typename Api>
std::optional<Api> LoadApi(const char* soname, std::string* why) {
  if (std::strcmp(soname, Api::kLibrary) != 0) return Api::Load(soname, why);
  struct Loaded {
    std::optional<Api> api;
    std::string why;
  };
  static const Loaded loaded = [] {
    Loaded result;
    result.api = Api::Load(Api::kLibrary, &result.why);
    return result;
  }();
  if (!loaded.api) *why = loaded.why;
  return loaded.api;
}

}  // namespace funnelras::render::internal
