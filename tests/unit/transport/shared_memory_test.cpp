// reclaim_shared_memory on a directory laid out as Fast DDS lays out /dev/shm: a segment or port
// whose lock file nobody holds is removed with its files; one held (flock, as a live process
// holds it), one too young, a port whose creation mutex is taken, one whose segment was written
// since its lock, and every other file stay.
#include "shared_memory.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <semaphore.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "saegt_test/temp_dir.hpp"

namespace saegt::transport {
namespace {

namespace fs = std::filesystem;
using std::chrono::milliseconds;

void touch(const fs::path& p) {
  std::ofstream(p) << "x";
}

// A port's creation mutex as boost's named_mutex leaves it in /dev/shm: a process-shared POSIX
// semaphore, count 1 (free) or 0 (taken), filling the file.
void semaphore(const fs::path& p, unsigned count) {
  sem_t s;
  ASSERT_EQ(::sem_init(&s, 1, count), 0);
  std::ofstream(p, std::ios::binary).write(reinterpret_cast<const char*>(&s), sizeof s);
}

// Sets `p`'s modification time `age` ago.
void age(const fs::path& p, std::chrono::seconds age) {
  struct timespec t[2]{};
  ::clock_gettime(CLOCK_REALTIME, &t[0]);
  t[0].tv_sec -= age.count();
  t[1] = t[0];
  ASSERT_EQ(::utimensat(AT_FDCWD, p.c_str(), t, 0), 0);
}

TEST(SharedMemory, ReclaimsOnlySegmentsAndPortsNobodyHolds) {
  test::TempDir dir("shm");
  const fs::path d = dir.path();
  for (const char* f : {"fastrtps_0123456789abcdef", "fastrtps_0123456789abcdef_el",
                        "fastrtps_fedcba9876543210", "fastrtps_fedcba9876543210_el",
                        "fastrtps_port7413", "fastrtps_port7413_el", "fastrtps_port7415",
                        "fastrtps_port7415_el", "unrelated_el", "fastrtps_short_el", "other"}) {
    touch(d / f);
  }
  semaphore(d / "sem.fastrtps_port7413_mutex", 1);
  semaphore(d / "sem.fastrtps_port7415_mutex", 1);
  // A live process holds the second segment and the second port.
  const int seg = ::open((d / "fastrtps_fedcba9876543210_el").c_str(), O_RDWR);
  const int port = ::open((d / "fastrtps_port7415_el").c_str(), O_RDWR);
  ASSERT_EQ(::flock(seg, LOCK_EX | LOCK_NB), 0);
  ASSERT_EQ(::flock(port, LOCK_EX | LOCK_NB), 0);

  // Too young for a reclaim that waits an hour: nothing goes.
  const ShmReclaim young = reclaim_shared_memory(std::chrono::hours(1), d.string());
  EXPECT_EQ(young.zombies, 0);
  EXPECT_TRUE(fs::exists(d / "fastrtps_0123456789abcdef"));

  const ShmReclaim r = reclaim_shared_memory(milliseconds(0), d.string());
  EXPECT_EQ(r.zombies, 2);
  EXPECT_EQ(r.in_use, 2);
  for (const char* gone :
       {"fastrtps_0123456789abcdef", "fastrtps_0123456789abcdef_el", "fastrtps_port7413",
        "fastrtps_port7413_el", "sem.fastrtps_port7413_mutex"}) {
    EXPECT_FALSE(fs::exists(d / gone)) << gone;
  }
  for (const char* kept :
       {"fastrtps_fedcba9876543210", "fastrtps_fedcba9876543210_el", "fastrtps_port7415",
        "fastrtps_port7415_el", "sem.fastrtps_port7415_mutex", "unrelated_el", "fastrtps_short_el",
        "other"}) {
    EXPECT_TRUE(fs::exists(d / kept)) << kept;
  }
  ::close(seg);
  ::close(port);
  // Released: now they go too.
  EXPECT_EQ(reclaim_shared_memory(milliseconds(0), d.string()).zombies, 2);
  EXPECT_FALSE(fs::exists(d / "fastrtps_port7415"));
  EXPECT_FALSE(fs::exists(d / "sem.fastrtps_port7415_mutex"));
}

// A port is left alone while a process opens or creates it (Fast DDS holds the port's named
// mutex then), and when its segment is newer than its lock file by the minimum age (someone's new
// port); removed once neither holds. The control is the last reclaim.
TEST(SharedMemory, LeavesAPortBeingCreatedOrRecreated) {
  test::TempDir dir("shm");
  const fs::path d = dir.path();
  for (const char* f :
       {"fastrtps_port7417", "fastrtps_port7417_el", "fastrtps_port7419", "fastrtps_port7419_el"}) {
    touch(d / f);
  }
  semaphore(d / "sem.fastrtps_port7417_mutex", 0);  // taken
  semaphore(d / "sem.fastrtps_port7419_mutex", 1);
  age(d / "fastrtps_port7417", std::chrono::hours(2));
  age(d / "fastrtps_port7417_el", std::chrono::hours(2));
  age(d / "fastrtps_port7419_el", std::chrono::hours(2));  // its segment: written just now
  const ShmReclaim r = reclaim_shared_memory(std::chrono::hours(1), d.string());
  EXPECT_EQ(r.zombies, 0);
  EXPECT_EQ(r.in_use, 1);  // 7417's mutex (7419 is skipped before its lock is looked at)
  for (const char* kept :
       {"fastrtps_port7417", "fastrtps_port7417_el", "sem.fastrtps_port7417_mutex",
        "fastrtps_port7419", "fastrtps_port7419_el", "sem.fastrtps_port7419_mutex"}) {
    EXPECT_TRUE(fs::exists(d / kept)) << kept;
  }
  // The mutex given back (and the segment as old as its lock): both go.
  semaphore(d / "sem.fastrtps_port7417_mutex", 1);
  age(d / "fastrtps_port7419", std::chrono::hours(2));
  const ShmReclaim after = reclaim_shared_memory(std::chrono::hours(1), d.string());
  EXPECT_EQ(after.zombies, 2);
  EXPECT_TRUE(fs::is_empty(d));
}

TEST(SharedMemory, AMissingDirectoryIsNothingToReclaim) {
  const ShmReclaim r = reclaim_shared_memory(milliseconds(0), "/nonexistent/saegt/shm");
  EXPECT_EQ(r.zombies, 0);
  EXPECT_EQ(r.in_use, 0);
}

}  // namespace
}  // namespace saegt::transport
