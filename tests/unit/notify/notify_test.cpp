// sd_notify as systemd sees it: a datagram socket of the test's own stands in for systemd's.
#include "notify.hpp"

#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstdlib>
#include <optional>
#include <string>
#include <thread>

namespace saegt::notify {
namespace {

// A NOTIFY_SOCKET in the abstract namespace (nothing on disk), unset again at the end.
class FakeSystemd {
 public:
  FakeSystemd() {
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
    name_ = "saegt-notify-test-" + std::to_string(::getpid());
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    name_.copy(a.sun_path + 1, name_.size());
    const socklen_t len =
        static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + 1 + name_.size());
    if (::bind(fd_, reinterpret_cast<sockaddr*>(&a), len) != 0) std::abort();
    ::setenv("NOTIFY_SOCKET", ("@" + name_).c_str(), 1);
  }
  ~FakeSystemd() {
    ::unsetenv("NOTIFY_SOCKET");
    ::unsetenv("WATCHDOG_USEC");
    ::unsetenv("WATCHDOG_PID");
    ::close(fd_);
  }
  // The next datagram, if one is there.
  std::optional<std::string> take() {
    char buf[4096];
    const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
    if (n < 0) return std::nullopt;
    return std::string(buf, static_cast<std::size_t>(n));
  }

 private:
  int fd_ = -1;
  std::string name_;
};

TEST(Notify, ReadyStatusAndStoppingReachSystemd) {
  FakeSystemd systemd;
  ready("serving mission x");
  EXPECT_EQ(systemd.take().value_or("<none>"), "READY=1\nSTATUS=serving mission x");
  status("tick 5");
  EXPECT_EQ(systemd.take().value_or("<none>"), "STATUS=tick 5");
  stopping("mission ended");
  EXPECT_EQ(systemd.take().value_or("<none>"), "STOPPING=1\nSTATUS=mission ended");
  EXPECT_FALSE(systemd.take().has_value());
}

TEST(Notify, TheWatchdogKicksAtMostTwicePerPeriod) {
  FakeSystemd systemd;
  ::setenv("WATCHDOG_USEC", "200000", 1);
  ::setenv("WATCHDOG_PID", std::to_string(::getpid()).c_str(), 1);
  Watchdog w;
  ASSERT_TRUE(w.enabled());
  EXPECT_EQ(w.period(), std::chrono::milliseconds(200));
  w.kick();
  EXPECT_EQ(systemd.take().value_or("<none>"), "WATCHDOG=1");
  w.kick();  // within half a period of the last: nothing sent
  EXPECT_FALSE(systemd.take().has_value());
  // Polls the clock, not a sleep for a fixed time: half a period later a kick is sent again.
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - t0 < std::chrono::milliseconds(101)) {
    std::this_thread::yield();
  }
  w.kick();
  EXPECT_EQ(systemd.take().value_or("<none>"), "WATCHDOG=1");
}

TEST(Notify, NothingHappensOutsideSystemd) {
  ::unsetenv("NOTIFY_SOCKET");
  ::unsetenv("WATCHDOG_USEC");
  Watchdog w;
  EXPECT_FALSE(w.enabled());
  w.kick();
  ready("no systemd");  // no socket: does nothing, does not fail
}

TEST(Notify, AWatchdogMeantForAnotherProcessIsOff) {
  FakeSystemd systemd;
  ::setenv("WATCHDOG_USEC", "200000", 1);
  ::setenv("WATCHDOG_PID", std::to_string(::getpid() + 1).c_str(), 1);
  EXPECT_FALSE(Watchdog().enabled());
}

}  // namespace
}  // namespace saegt::notify
