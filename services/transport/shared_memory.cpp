#include "shared_memory.hpp"

#include <fcntl.h>
#include <semaphore.h>
#include <sys/file.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <optional>
#include <regex>
#include <system_error>
#include <vector>

namespace saegt::transport {

namespace fs = std::filesystem;

namespace {

long long ns_of(const timespec& t) {
  return static_cast<long long>(t.tv_sec) * 1000000000LL + t.tv_nsec;
}

// Whether `st` was last modified at least `age` ago.
bool older_than(const struct stat& st, std::chrono::milliseconds age) {
  struct timespec now {};
  ::clock_gettime(CLOCK_REALTIME, &now);
  return ns_of(now) - ns_of(st.st_mtim) >= static_cast<long long>(age.count()) * 1000000LL;
}

// A lock file taken the way Fast DDS's RobustExclusiveLock takes it (flock, exclusive, without
// waiting), kept until destruction: while we hold it, no Fast DDS process can take it, so none
// can start using the files we are about to remove.
class HeldLock {
 public:
  explicit HeldLock(const fs::path& path) {
    fd_ = ::open(path.c_str(), O_RDWR | O_APPEND | O_CLOEXEC);
    if (fd_ < 0) return;
    struct stat locked {
    }, named{};
    // Taken, and the path still names the file we locked (not one created since).
    if (::flock(fd_, LOCK_EX | LOCK_NB) == 0 && ::fstat(fd_, &locked) == 0 &&
        ::stat(path.c_str(), &named) == 0 && locked.st_ino == named.st_ino &&
        locked.st_dev == named.st_dev) {
      held_ = true;
    }
  }
  ~HeldLock() {
    if (fd_ >= 0) ::close(fd_);  // (closing releases the lock)
  }
  HeldLock(const HeldLock&) = delete;
  HeldLock& operator=(const HeldLock&) = delete;
  bool held() const { return held_; }

 private:
  int fd_ = -1;
  bool held_ = false;
};

// A port's creation mutex, `sem.<port>_mutex`: Fast DDS 2.9.1 (SharedMemGlobal::
// open_port_internal) serialises the opening and creation of a port with it, a boost named_mutex
// that is a POSIX semaphore of count 1 in that file. Taken without waiting (sem_trywait on the
// file's sem_t, mapped as sem_open maps it) and released and closed at destruction.
class HeldPortMutex {
 public:
  explicit HeldPortMutex(const fs::path& path) {
    const int fd = ::open(path.c_str(), O_RDWR | O_CLOEXEC);
    if (fd < 0) {
      absent_ = true;  // no mutex: nothing to serialise with
      return;
    }
    struct stat st {};
    // (A file shorter than a semaphore is no semaphore: mapping it would fault.)
    if (::fstat(fd, &st) == 0 && st.st_size >= static_cast<off_t>(sizeof(sem_t))) {
      void* p = ::mmap(nullptr, sizeof(sem_t), PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
      if (p != MAP_FAILED) {
        sem_ = static_cast<sem_t*>(p);
        if (::sem_trywait(sem_) == 0) taken_ = true;
      }
    }
    ::close(fd);
  }
  ~HeldPortMutex() {
    if (!sem_) return;
    if (taken_) ::sem_post(sem_);  // anyone still waiting on this (now unlinked) one proceeds
    ::munmap(sem_, sizeof(sem_t));
  }
  HeldPortMutex(const HeldPortMutex&) = delete;
  HeldPortMutex& operator=(const HeldPortMutex&) = delete;
  /// Free to remove: taken by us, or there is none.
  bool held() const { return absent_ || taken_; }

 private:
  sem_t* sem_ = nullptr;
  bool absent_ = false;
  bool taken_ = false;
};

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
    struct stat st {};
    if (::stat(lock.c_str(), &st) != 0 || !older_than(st, min_age)) continue;
    const fs::path base = lock.string().substr(0, lock.string().size() - 3);  // without "_el"
    // A segment or port file written since is someone's new one: leave all of it.
    if (::stat(base.c_str(), &st) == 0 && !older_than(st, min_age)) continue;
    const HeldLock held(lock);
    if (!held.held()) {
      ++r.in_use;
      continue;
    }
    const bool port = lock.filename().string().rfind("fastrtps_port", 0) == 0;
    const fs::path mutex = lock.parent_path() / ("sem." + base.filename().string() + "_mutex");
    std::optional<HeldPortMutex> creation;
    if (port) creation.emplace(mutex);
    if (creation && !creation->held()) {
      ++r.in_use;  // a process is opening or creating this port right now
      continue;
    }
    // Removed while both are held: no Fast DDS process can be opening these files meanwhile.
    fs::remove(base, ec);
    fs::remove(lock, ec);
    if (port) fs::remove(mutex, ec);
    ++r.zombies;
  }
  return r;
}

}  // namespace saegt::transport
