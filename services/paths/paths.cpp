#include "paths.hpp"

#include <cstdlib>
#include <filesystem>

#ifndef SAEGT_BIN_TO_DATA
#error "SAEGT_BIN_TO_DATA (the data directory relative to the executables) must be defined"
#endif

namespace saegt::paths {

namespace fs = std::filesystem;

std::string executable_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string(".") : exe.parent_path().string();
}

std::string data_dir() {
  if (const char* v = std::getenv("SAEGT_DATA_DIR"); v != nullptr && *v != '\0') return v;
  return (fs::path(executable_dir()) / SAEGT_BIN_TO_DATA).lexically_normal().string();
}

std::string data_file(const std::string& relative) {
  return (fs::path(data_dir()) / relative).string();
}

}  // namespace saegt::paths
