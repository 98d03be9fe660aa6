#pragma once
// Child processes for the tests: started with fork/exec (never a shell), output to a log file,
// stopped by pid (SIGTERM, then SIGKILL) when the handle goes away, so a failing test leaves no
// process behind. run() runs a command to its end and returns its status and stderr.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fcntl.h>
#include <chrono>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace saegt::test {

inline std::string bin(const std::string& name) {
  return std::string(SAEGT_BIN_DIR) + "/" + name;
}
inline std::string source(const std::string& path) {
  return std::string(SAEGT_SOURCE_DIR) + "/" + path;
}

/// Polls `condition` every 10 ms until it holds (true) or `timeout` passes (false): a wait on a
/// condition that has no event to wait on (a child's exit, a writer's matching).
template <typename Condition>
bool eventually(Condition&& condition, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!condition()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

class Process {
 public:
  /// Starts `exe args...`, stdout and stderr to `log` (stderr to `err_log` when given).
  Process(const std::string& exe, const std::vector<std::string>& args, const std::string& log,
          const std::string& err_log = "")
      : log_(log) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int efd =
        err_log.empty() ? fd : ::open(err_log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(fd, 1);
      ::dup2(efd, 2);
      std::vector<char*> argv{const_cast<char*>(exe.c_str())};
      for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      ::execv(exe.c_str(), argv.data());
      ::_exit(127);
    }
    ::close(fd);
    if (efd != fd) ::close(efd);
  }
  ~Process() { stop(); }
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  pid_t pid() const { return pid_; }
  bool running() {
    poll();
    return !exited_;
  }
  /// Waits for the exit; returns the exit code (128 + signal), nullopt on timeout.
  std::optional<int> wait(std::chrono::milliseconds timeout) {
    if (!eventually([&] { return !running(); }, timeout)) return std::nullopt;
    return code_;
  }
  void kill9() {
    if (running()) ::kill(pid_, SIGKILL);
    wait(std::chrono::milliseconds(5000));
  }
  void stop() {
    if (!running()) return;
    ::kill(pid_, SIGTERM);
    ::kill(pid_, SIGCONT);  // a stopped child (a fault test's SIGSTOP) handles SIGTERM only then
    if (!wait(std::chrono::milliseconds(3000))) kill9();
  }
  std::string log() const {
    std::ifstream f(log_);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
  }

 private:
  void poll() {
    if (exited_ || pid_ <= 0) {
      exited_ = true;
      return;
    }
    int st = 0;
    if (::waitpid(pid_, &st, WNOHANG) == pid_) {
      exited_ = true;
      code_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
    }
  }
  std::string log_;
  pid_t pid_ = -1;
  bool exited_ = false;
  int code_ = -1;
};

/// What a finished command printed and returned.
struct CommandResult {
  int status = -1;  ///< exit status (128 + signal; -1: did not finish in time)
  std::string out;  ///< stdout
  std::string err;  ///< stderr
};

/// Runs `exe args...` to its end (at most `timeout`), its output captured through files.
inline CommandResult run_command(const std::string& exe, const std::vector<std::string>& args,
                                 std::chrono::milliseconds timeout = std::chrono::minutes(10)) {
  static int calls = 0;
  const std::string log =
      "/tmp/saegt_cmd_" + std::to_string(::getpid()) + "_" + std::to_string(++calls);
  CommandResult r;
  {
    Process p(exe, args, log + ".out", log + ".err");
    r.status = p.wait(timeout).value_or(-1);
    r.out = p.log();
  }
  std::ifstream e(log + ".err");
  r.err.assign(std::istreambuf_iterator<char>(e), std::istreambuf_iterator<char>());
  ::unlink((log + ".out").c_str());
  ::unlink((log + ".err").c_str());
  return r;
}

/// Splits a command line on spaces (the tests' arguments contain none).
inline std::vector<std::string> split_args(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream ss(line);
  std::string a;
  while (ss >> a) out.push_back(a);
  return out;
}

/// Local addresses (hex "AABBCCDD:PORT" as in /proc/net/udp) of the UDP and TCP sockets of `pid`.
inline std::vector<std::string> socket_addresses(pid_t pid) {
  std::vector<std::string> inodes;
  const std::string fd_dir = "/proc/" + std::to_string(pid) + "/fd";
  for (int fd = 0; fd < 4096; ++fd) {
    char buf[256];
    const std::string p = fd_dir + "/" + std::to_string(fd);
    const ssize_t n = ::readlink(p.c_str(), buf, sizeof(buf) - 1);
    if (n <= 0) continue;
    const std::string target(buf, static_cast<std::size_t>(n));
    if (target.rfind("socket:[", 0) == 0) inodes.push_back(target.substr(8, target.size() - 9));
  }
  std::vector<std::string> out;
  for (const char* table : {"/proc/net/udp", "/proc/net/udp6", "/proc/net/tcp", "/proc/net/tcp6"}) {
    std::ifstream f(table);
    std::string line;
    std::getline(f, line);  // header
    while (std::getline(f, line)) {
      std::istringstream ls(line);
      std::vector<std::string> cols;
      std::string c;
      while (ls >> c) cols.push_back(c);
      if (cols.size() < 10) continue;
      for (const auto& ino : inodes) {
        if (cols[9] == ino) out.push_back(cols[1]);
      }
    }
  }
  return out;
}

}  // namespace saegt::test
