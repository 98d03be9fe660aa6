// The fatal-signal report: a real SIGBUS (a mapped file truncated under the process) in a forked
// child is reported on stderr with the signal, the address and the file that holds it, and the
// child still dies of SIGBUS; describe_address names the mapping of a code and a file address.
#include "fatal_signal.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/mman.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <string>

#include "saegt_test/temp_dir.hpp"

namespace saegt::transport {
namespace {

std::string describe(const void* p) {
  char out[512];
  describe_address(reinterpret_cast<std::uintptr_t>(p), out, sizeof out);
  return out;
}

TEST(FatalSignal, DescribeAddressNamesTheMapping) {
  test::TempDir dir("fatal");
  const std::string file = (dir.path() / "mapped").string();
  const int fd = ::open(file.c_str(), O_RDWR | O_CREAT | O_TRUNC, 0600);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::ftruncate(fd, 8192), 0);
  void* m = ::mmap(nullptr, 8192, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
  ASSERT_NE(m, MAP_FAILED);
  EXPECT_EQ(describe(static_cast<char*>(m) + 4100), file + " +0x1004");
  ::munmap(m, 8192);
  ::close(fd);
  // This function's code is in the test executable.
  const std::string code = describe(reinterpret_cast<const void*>(&describe));
  EXPECT_NE(code.find("transport_test"), std::string::npos) << code;
  EXPECT_EQ(describe(reinterpret_cast<const void*>(16)), "unmapped memory");
  char tiny[8];
  describe_address(16, tiny, sizeof tiny);  // cut to the buffer, still terminated
  EXPECT_EQ(std::string(tiny), "unmappe");
}

TEST(FatalSignal, ARealSigbusIsReportedWithItsFileAndStillKills) {
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
  GTEST_SKIP() << "not installed in sanitizer builds";
#endif
  test::TempDir dir("fatal");
  const std::string file = (dir.path() / "segment").string();
  int err[2];
  ASSERT_EQ(::pipe(err), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::dup2(err[1], STDERR_FILENO);
    install_fatal_signal_report("fatal-test");
    const int fd = ::open(file.c_str(), O_RDWR | O_CREAT | O_TRUNC, 0600);
    if (fd < 0 || ::ftruncate(fd, 4096) != 0) ::_exit(10);
    auto* p = static_cast<volatile char*>(
        ::mmap(nullptr, 4096, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0));
    if (p == MAP_FAILED) ::_exit(11);
    p[0] = 1;
    if (::ftruncate(fd, 0) != 0) ::_exit(12);  // the mapping now reaches past the file's end
    p[64] = 2;                                 // SIGBUS
    ::_exit(13);
  }
  ::close(err[1]);
  std::string text;
  char buf[4096];
  for (ssize_t n; (n = ::read(err[0], buf, sizeof buf)) > 0;) text.append(buf, n);
  ::close(err[0]);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status)) << "exit " << WEXITSTATUS(status) << "\n" << text;
  EXPECT_EQ(WTERMSIG(status), SIGBUS);
  const std::string first = text.substr(0, text.find('\n'));
  EXPECT_EQ(first.rfind("fatal-test: fatal signal SIGBUS (7, si_code 2", 0), 0u) << text;
  EXPECT_NE(first.find(" in " + file + " +0x40;"), std::string::npos) << text;
  EXPECT_NE(text.find("backtrace follows\n"), std::string::npos);
  EXPECT_GT(text.size(), first.size() + 20) << "no backtrace lines:\n" << text;
}

}  // namespace
}  // namespace saegt::transport
