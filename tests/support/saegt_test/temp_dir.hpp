#pragma once
// Temporary directories: unique per process and name, removed when the handle goes away (unless
// SAEGT_KEEP_TEST_DIRS is set, to look at what a failing test wrote).
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace saegt::test {

class TempDir {
 public:
  /// Creates (empty) <tmp>/saegt_<name>_<pid>.
  explicit TempDir(const std::string& name)
      : path_(std::filesystem::temp_directory_path() /
              ("saegt_" + name + "_" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    if (std::getenv("SAEGT_KEEP_TEST_DIRS") == nullptr) std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& child) const { return path_ / child; }
  std::string str() const { return path_.string(); }

 private:
  std::filesystem::path path_;
};

}  // namespace saegt::test
