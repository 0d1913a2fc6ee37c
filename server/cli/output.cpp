#include "output.h"

#include <cerrno>
#include <fstream>
#include <ostream>
#include <system_error>

namespace funnelras::cli {

bool WriteOutput(const std::optional<std::string>& path, std::string_view body, std::ostream& out,
                 std::ostream& err) {
  if (!path) {
    out << body;
    out.flush();
    return true;
  }
  std::ofstream file(*path, std::ios::binary | std::ios::trunc);
  if (!file) {
    err << "funnelras: cannot write " << *path << ": " << std::generic_category().message(errno)
        << "\n";
    return false;
  }
  file << body;
  file.close();
  if (!file) {
    err << "funnelras: cannot write " << *path << "\n";
    return false;
  }
  return true;
}

}  // namespace funnelras::cli
