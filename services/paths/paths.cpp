#include "paths.hpp"

#include <cstdlib>
#include <filesystem>

#if !defined(SAEGT_BIN_TO_DATA) || !defined(SAEGT_TOOLS_DIR) || !defined(SAEGT_TOOLS_TO_BIN) || \
    !defined(SAEGT_BIN_TO_TOOLS)
#error \
    "SAEGT_BIN_TO_DATA, SAEGT_TOOLS_DIR, SAEGT_TOOLS_TO_BIN and SAEGT_BIN_TO_TOOLS must be defined"
#endif

namespace saegt::paths {

namespace fs = std::filesystem;

std::string executable_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return ".";
  const std::string dir = exe.parent_path().string();
  const std::string tools = std::string("/") + SAEGT_TOOLS_DIR;
  if (dir.size() > tools.size() &&
      dir.compare(dir.size() - tools.size(), tools.size(), tools) == 0) {
    return (exe.parent_path() / SAEGT_TOOLS_TO_BIN).lexically_normal().string();
  }
  return dir;
}

std::string tools_executable() {
  return (fs::path(executable_dir()) / SAEGT_BIN_TO_TOOLS / "saegt").lexically_normal().string();
}

std::string data_dir() {
  if (const char* v = std::getenv("SAEGT_DATA_DIR"); v != nullptr && *v != '\0') return v;
  return (fs::path(executable_dir()) / SAEGT_BIN_TO_DATA).lexically_normal().string();
}

std::string data_file(const std::string& relative) {
  return (fs::path(data_dir()) / relative).string();
}

}  // namespace saegt::paths
