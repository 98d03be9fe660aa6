// reclaim_shared_memory on a directory laid out as Fast DDS lays out /dev/shm: a segment or port
// whose lock file nobody holds is removed with its files; one held (flock, as a live process
// holds it), one too young and every other file stay.
#include "shared_memory.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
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

TEST(SharedMemory, ReclaimsOnlySegmentsAndPortsNobodyHolds) {
  test::TempDir dir("shm");
  const fs::path d = dir.path();
  for (const char* f :
       {"fastrtps_0123456789abcdef", "fastrtps_0123456789abcdef_el", "fastrtps_fedcba9876543210",
        "fastrtps_fedcba9876543210_el", "fastrtps_port7413", "fastrtps_port7413_el",
        "sem.fastrtps_port7413_mutex", "fastrtps_port7415", "fastrtps_port7415_el",
        "sem.fastrtps_port7415_mutex", "unrelated_el", "fastrtps_short_el", "other"}) {
    touch(d / f);
  }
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
}

TEST(SharedMemory, AMissingDirectoryIsNothingToReclaim) {
  const ShmReclaim r = reclaim_shared_memory(milliseconds(0), "/nonexistent/saegt/shm");
  EXPECT_EQ(r.zombies, 0);
  EXPECT_EQ(r.in_use, 0);
}

}  // namespace
}  // namespace saegt::transport
