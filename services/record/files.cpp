#include "files.hpp"

#include <unistd.h>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "saegt/core/error.hpp"

namespace saegt::record {

using core::ConfigError;

void make_directory(const std::string& dir, const std::string& key) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir)) {
    throw ConfigError(
        key, "\"" + dir + "\"",
        "a directory that can be created (" + (ec ? ec.message() : "not a directory") + ")");
  }
}

void write_file_atomically(const std::string& path, const std::string& text,
                           const std::string& key) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) {
      throw ConfigError(key, "\"" + path + "\"",
                        "a writable file path (" + std::string(std::strerror(errno)) + ")");
    }
    f << text;
    f.flush();
    if (!f) {
      std::remove(tmp.c_str());
      throw ConfigError(key, "\"" + path + "\"", "a file path with space to write");
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::remove(tmp.c_str());
    throw ConfigError(key, "\"" + path + "\"", "a path that can be replaced (" + why + ")");
  }
}

}  // namespace saegt::record
