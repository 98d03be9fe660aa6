#include "shared_memory.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <regex>
#include <system_error>
#include <vector>

namespace saegt::transport {

namespace fs = std::filesystem;

namespace {

// Whether a live process holds `lock` (flock, as Fast DDS's RobustExclusiveLock does); a file
// that cannot be opened counts as held.
bool held(const fs::path& lock) {
  const int fd = ::open(lock.c_str(), O_RDWR | O_APPEND | O_CLOEXEC);
  if (fd < 0) return true;
  const bool free = ::flock(fd, LOCK_EX | LOCK_NB) == 0;
  ::close(fd);  // (closing releases our lock)
  return !free;
}

bool older_than(const fs::path& file, std::chrono::milliseconds age) {
  struct stat st {};
  if (::stat(file.c_str(), &st) != 0) return false;
  struct timespec now {};
  ::clock_gettime(CLOCK_REALTIME, &now);
  const auto ns = [](const timespec& t) {
    return static_cast<long long>(t.tv_sec) * 1000000000LL + t.tv_nsec;
  };
  return ns(now) - ns(st.st_mtim) >= static_cast<long long>(age.count()) * 1000000LL;
}

}  // namespace

ShmReclaim reclaim_shared_memory(std::chrono::milliseconds min_age, const std::string& dir) {
  static const std::regex segment_lock("fastrtps_[0-9a-f]{16}_el");
  static const std::regex port_lock("fastrtps_port[0-9]{1,5}_el");
  ShmReclaim r;
  std::error_code ec;
  std::vector<fs::path> locks;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (std::regex_match(name, segment_lock) || std::regex_match(name, port_lock)) {
      locks.push_back(it->path());
    }
  }
  for (const fs::path& lock : locks) {
    if (!older_than(lock, min_age)) continue;
    if (held(lock)) {
      ++r.in_use;
      continue;
    }
    const std::string base = lock.string().substr(0, lock.string().size() - 3);
    fs::remove(base, ec);
    if (lock.filename().string().rfind("fastrtps_port", 0) == 0) {
      fs::remove(lock.parent_path() / ("sem." + fs::path(base).filename().string() + "_mutex"), ec);
    }
    fs::remove(lock, ec);
    ++r.zombies;
  }
  return r;
}

}  // namespace saegt::transport
