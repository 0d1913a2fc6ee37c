#include "serve_program.h"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <string>
#include <system_error>
#include <vector>

#include "exit_codes.h"

namespace funnelras::cli {

int BecomeServeProgram(int argc, const char* const* argv) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  const fs::path program = (ec ? fs::path(argv[0]).parent_path() : self.parent_path()) / kServeProgram;
  const std::string path = program.string();
  std::vector<char*> words;
  words.push_back(const_cast<char*>(path.c_str()));
  for (int i = 1; i < argc; ++i) words.push_back(const_cast<char*>(argv[i]));
  words.push_back(nullptr);
  execv(path.c_str(), words.data());
  const int error = errno;
  std::cerr << "funnelras serve: cannot run the server program " << path << ": "
            << std::strerror(error) << " (it is built and installed beside funnelras)\n";
  return kExitRunFailed;
}

}  // namespace funnelras::cli
