// Operating the services: under systemd (a notify socket of the test's own stands in for
// systemd's) each service reports readiness, kicks the watchdog from its loop and reports that it
// stops; under journald (JOURNAL_STREAM names its stderr) every log line carries its syslog
// priority; every executable refuses a bad log level with one line and exit 2.
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>

#include <map>
#include <set>
#include <tuple>

#include "dds_support.hpp"

namespace saegt::test {
namespace {

// The datagrams sent to an abstract NOTIFY_SOCKET, by sender pid (SO_PASSCRED).
class FakeSystemd {
 public:
  FakeSystemd() {
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
    const int on = 1;
    ::setsockopt(fd_, SOL_SOCKET, SO_PASSCRED, &on, sizeof on);
    const std::string name = "saegt-ops-test-" + std::to_string(::getpid());
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    name.copy(a.sun_path + 1, name.size());
    const auto len = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + 1 + name.size());
    bound_ = ::bind(fd_, reinterpret_cast<sockaddr*>(&a), len) == 0;
    ::setenv("NOTIFY_SOCKET", ("@" + name).c_str(), 1);
  }
  ~FakeSystemd() {
    ::unsetenv("NOTIFY_SOCKET");
    ::unsetenv("WATCHDOG_USEC");
    ::close(fd_);
  }
  bool bound() const { return bound_; }
  // Takes what arrived.
  void drain() {
    while (true) {
      char buf[4096];
      char control[CMSG_SPACE(sizeof(ucred))];
      iovec iov{buf, sizeof buf};
      msghdr m{};
      m.msg_iov = &iov;
      m.msg_iovlen = 1;
      m.msg_control = control;
      m.msg_controllen = sizeof control;
      const ssize_t n = ::recvmsg(fd_, &m, 0);
      if (n < 0) return;
      pid_t pid = -1;
      for (cmsghdr* c = CMSG_FIRSTHDR(&m); c != nullptr; c = CMSG_NXTHDR(&m, c)) {
        if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_CREDENTIALS) {
          ucred cred{};
          std::memcpy(&cred, CMSG_DATA(c), sizeof cred);
          pid = cred.pid;
        }
      }
      got_[pid].emplace_back(buf, static_cast<std::size_t>(n));
    }
  }
  // How many datagrams from `pid` contain `what`.
  int count(pid_t pid, const std::string& what) {
    drain();
    int n = 0;
    for (const std::string& d : got_[pid]) n += d.find(what) != std::string::npos;
    return n;
  }
  std::string all(pid_t pid) {
    drain();
    std::string s;
    for (const std::string& d : got_[pid]) s += "[" + d + "] ";
    return s;
  }

 private:
  int fd_ = -1;
  bool bound_ = false;
  std::map<pid_t, std::vector<std::string>> got_;
};

TEST(Dds, ServicesNotifySystemdAndLogToTheJournal) {
  const std::string dir = work_dir("ops");
  FakeSystemd systemd;
  ASSERT_TRUE(systemd.bound());
  ::setenv("WATCHDOG_USEC", "400000", 1);  // WatchdogSec=0.4: a kick at least every 0.2 s
  // The scout's stderr is "the journal": JOURNAL_STREAM names its log file's device and inode.
  const std::string scout_log = dir + "/scout.log";
  std::ofstream(scout_log).close();
  struct stat st {};
  ASSERT_EQ(::stat(scout_log.c_str(), &st), 0);
  ::setenv("JOURNAL_STREAM", (std::to_string(st.st_dev) + ":" + std::to_string(st.st_ino)).c_str(),
           1);
  const std::string scenario = source("config/scenarios/default.yaml");
  Process scout(bin("saegt-scout"), {"--scenario", scenario, "--insecure"}, scout_log);
  ::unsetenv("JOURNAL_STREAM");  // the simulator logs as on a terminal
  Process sim(bin("saegt-sim"), {"--scenario", scenario, "--insecure", "--out", dir + "/out"},
              dir + "/sim.log");
  // Read the socket while they run, as systemd does: a datagram socket holds only a few
  // (net.unix.max_dgram_qlen, 10 by default) before a sender blocks.
  ASSERT_TRUE(eventually(
      [&] {
        systemd.drain();
        return !sim.running() && !scout.running();
      },
      std::chrono::milliseconds(120000)))
      << sim.log() << scout.log();
  ASSERT_EQ(sim.wait(std::chrono::milliseconds(0)).value_or(-1), 0) << sim.log();
  ASSERT_EQ(scout.wait(std::chrono::milliseconds(0)).value_or(-1), 0) << scout.log();

  for (Process* p : {&sim, &scout}) {
    EXPECT_EQ(systemd.count(p->pid(), "READY=1"), 1) << systemd.all(p->pid());
    EXPECT_EQ(systemd.count(p->pid(), "STOPPING=1"), 1) << systemd.all(p->pid());
    // The mission takes seconds: its loop kicked the watchdog more than once.
    EXPECT_GE(systemd.count(p->pid(), "WATCHDOG=1"), 2) << systemd.all(p->pid());
  }
  EXPECT_EQ(systemd.count(sim.pid(), "STATUS=simulating mission default/seed="), 1)
      << systemd.all(sim.pid());
  // Negative control: the notify socket saw nobody else.
  EXPECT_EQ(systemd.count(::getpid(), "="), 0);

  // Journal lines: "<6>saegt-scout info: ..." (priority first, no timestamp: journald adds it).
  std::istringstream lines(scout.log());
  std::string line;
  int n = 0;
  while (std::getline(lines, line)) {
    ++n;
    EXPECT_EQ(line.rfind("<", 0), 0u) << line;
  }
  EXPECT_GE(n, 2);
  EXPECT_NE(scout.log().find("<6>saegt-scout info: event started #1 (scout, sim 0 ms)"),
            std::string::npos)
      << scout.log();
  // Terminal lines: "YYYY-MM-DDTHH:MM:SS.mmmZ saegt-sim info: event mission_end #1 ...".
  const std::string sim_log = sim.log();
  const auto at = sim_log.find(" saegt-sim info: event mission_end #1");
  ASSERT_NE(at, std::string::npos) << sim_log;
  ASSERT_GE(at, 24u);
  EXPECT_EQ(sim_log[at - 1], 'Z') << sim_log;
  EXPECT_EQ(sim_log[at - 14], 'T') << sim_log;
}

TEST(Dds, EveryExecutableRefusesABadLogLevel) {
  const std::string scenario = source("config/scenarios/default.yaml");
  const std::vector<std::pair<std::string, std::vector<std::string>>> commands = {
      {"saegt", {"mission", "--scenario", scenario, "--out", "/tmp/saegt_ops_never"}},
      {"saegt-sim", {"--scenario", scenario, "--insecure"}},
      {"saegt-scout", {"--scenario", scenario, "--insecure"}},
      {"saegt-rover", {"--scenario", scenario, "--insecure"}},
      {"saegt-gs", {"list", "--insecure"}}};
  for (const auto& [exe, args] : commands) {
    std::vector<std::string> a = args;
    a.insert(a.end(), {"--log-level", "loud"});
    const CommandResult r = run_command(bin(exe), a, std::chrono::milliseconds(20000));
    EXPECT_EQ(r.status, 2) << exe << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << exe << ": " << r.err;
    EXPECT_NE(r.err.find("--log-level: got 'loud', expected one of trace, debug, info, warn, "
                         "error, off"),
              std::string::npos)
        << exe << ": " << r.err;
    ::setenv("SAEGT_LOG_LEVEL", "verbose", 1);
    const CommandResult e = run_command(bin(exe), args, std::chrono::milliseconds(20000));
    ::unsetenv("SAEGT_LOG_LEVEL");
    EXPECT_EQ(e.status, 2) << exe << ": " << e.err;
    EXPECT_NE(e.err.find("SAEGT_LOG_LEVEL: got 'verbose'"), std::string::npos)
        << exe << ": " << e.err;
  }
  EXPECT_FALSE(fs::exists("/tmp/saegt_ops_never"));
}

}  // namespace
}  // namespace saegt::test

namespace saegt::test {
namespace {

// What bash completion offers after `line` (bash-completion's loader, our completion file).
std::set<std::string> completions(const std::string& file, const std::string& line) {
  const std::string script =
      "source /usr/share/bash-completion/bash_completion; source " + file + "; line='" + line +
      "'; read -ra COMP_WORDS <<< \"$line\"; COMP_WORDS+=('--');"
      " COMP_CWORD=$(( ${#COMP_WORDS[@]} - 1 )); COMP_LINE=\"$line --\"; COMP_POINT=${#COMP_LINE};"
      " f=$(complete -p ${COMP_WORDS[0]} | sed 's/.*-F \\([^ ]*\\) .*/\\1/'); $f;"
      " printf '%s\\n' \"${COMPREPLY[@]}\"";
  const CommandResult r = run_command("/bin/bash", {"-c", script});
  std::set<std::string> out;
  std::istringstream in(r.out);
  for (std::string w; in >> w;) out.insert(w);
  return out;
}

// The long options `exe args... --help` lists.
std::set<std::string> help_options(const std::string& exe, std::vector<std::string> args) {
  args.push_back("--help");
  const CommandResult r = run_command(bin(exe), args);
  std::set<std::string> out;
  std::istringstream in(r.out);
  for (std::string line; std::getline(in, line);) {
    // Option lines start with two spaces and a dash: "  -o,--output TEXT ...", "  --seed UINT".
    if (line.rfind("  -", 0) != 0) continue;
    std::istringstream words(line);
    std::string first;
    words >> first;
    std::istringstream names(first);
    for (std::string n; std::getline(names, n, ',');) {
      if (n.rfind("--", 0) == 0 && n != "--help" && n != "--version") out.insert(n);
    }
  }
  return out;
}

// The completion offers every long option each command's --help lists (so a new option without
// completion fails here); negative control: an option that no command has is not offered.
TEST(Completion, OffersEveryOptionTheHelpLists) {
  if (!fs::exists("/usr/share/bash-completion/bash_completion")) {
    GTEST_FAIL() << "bash-completion is not installed (deploy/install-deps.sh)";
  }
  const std::string saegt = source("deploy/completion/saegt");
  const std::string gs = source("deploy/completion/saegt-gs");
  const std::vector<std::tuple<std::string, std::string, std::vector<std::string>>> cases = {
      {saegt, "saegt", {"mission"}},
      {saegt, "saegt", {"launch"}},
      {saegt, "saegt", {"replay"}},
      {saegt, "saegt", {"render"}},
      {saegt, "saegt", {"security", "init"}},
      {saegt, "saegt", {"security", "issue"}},
      {saegt, "saegt", {"security", "check"}},
      {saegt, "saegt", {"bench", "safety"}},
      {gs, "saegt-gs", {"list"}},
      {gs, "saegt-gs", {"echo"}},
      {gs, "saegt-gs", {"record"}},
      {gs, "saegt-gs", {"play"}},
      {gs, "saegt-gs", {"serve"}},
      {gs, "saegt-gs", {"render"}}};
  for (const auto& [file, exe, args] : cases) {
    std::string line = exe;
    for (const auto& a : args) line += " " + a;
    const std::set<std::string> offered = completions(file, line);
    const std::set<std::string> listed = help_options(exe, args);
    EXPECT_GE(listed.size(), 1u) << line;
    for (const std::string& o : listed) {
      // --log-level belongs to the top level; the completion offers it there.
      if (o == "--log-level") continue;
      EXPECT_TRUE(offered.count(o)) << line << ": " << o << " is not completed";
    }
    EXPECT_FALSE(offered.count("--no-such-option")) << line;
  }
  EXPECT_TRUE(completions(saegt, "saegt").count("--log-level"));
  EXPECT_TRUE(completions(gs, "saegt-gs").count("--log-level"));
}

}  // namespace
}  // namespace saegt::test
