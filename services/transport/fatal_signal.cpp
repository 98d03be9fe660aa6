#include "fatal_signal.hpp"

#include <execinfo.h>
#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cstring>
#include <initializer_list>

namespace saegt::transport {

namespace {

const char* g_program = "saegt";

// Appends NUL-terminated `s` to the fixed buffer [at, end).
struct Line {
  char* at;
  char* end;
  void put(const char* s) {
    while (*s && at + 1 < end) *at++ = *s++;
    *at = '\0';
  }
  void put_hex(std::uintptr_t v) {
    char digits[2 + 2 * sizeof v + 1];
    char* p = digits + sizeof digits - 1;
    *p = '\0';
    do {
      *--p = "0123456789abcdef"[v & 15];
      v >>= 4;
    } while (v != 0);
    *--p = 'x';
    *--p = '0';
    put(p);
  }
  void put_dec(long long v) {
    char digits[24];
    char* p = digits + sizeof digits - 1;
    *p = '\0';
    const bool negative = v < 0;
    unsigned long long u = negative ? 0ULL - static_cast<unsigned long long>(v) : v;
    do {
      *--p = static_cast<char>('0' + u % 10);
      u /= 10;
    } while (u != 0);
    if (negative) *--p = '-';
    put(p);
  }
};

std::uintptr_t parse_hex(const char*& s) {
  std::uintptr_t v = 0;
  for (;; ++s) {
    const char c = *s;
    if (c >= '0' && c <= '9') {
      v = v * 16 + static_cast<std::uintptr_t>(c - '0');
    } else if (c >= 'a' && c <= 'f') {
      v = v * 16 + static_cast<std::uintptr_t>(c - 'a' + 10);
    } else {
      return v;
    }
  }
}

// One line of /proc/self/maps: "start-end perms offset dev inode   path".
bool describe_line(const char* line, std::uintptr_t address, char* out, std::size_t size) {
  const char* s = line;
  const std::uintptr_t start = parse_hex(s);
  if (*s != '-') return false;
  ++s;
  const std::uintptr_t end = parse_hex(s);
  if (address < start || address >= end) return false;
  for (int field = 0; field < 4; ++field) {  // perms, offset, dev, inode
    while (*s == ' ') ++s;
    while (*s && *s != ' ') ++s;
  }
  while (*s == ' ') ++s;
  Line l{out, out + size};
  l.put(*s ? s : "[anonymous]");
  l.put(" +");
  l.put_hex(address - start);
  return true;
}

const char* signal_name(int sig) {
  switch (sig) {
    case SIGSEGV:
      return "SIGSEGV";
    case SIGBUS:
      return "SIGBUS";
    case SIGFPE:
      return "SIGFPE";
    case SIGILL:
      return "SIGILL";
    case SIGABRT:
      return "SIGABRT";
    default:
      return "signal";
  }
}

void write_all(const char* s, std::size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(STDERR_FILENO, s, n);
    if (w <= 0) return;
    s += w;
    n -= static_cast<std::size_t>(w);
  }
}

extern "C" void on_fatal_signal(int sig, siginfo_t* info, void*) {
  char text[1024];
  Line l{text, text + sizeof text};
  l.put(g_program);
  l.put(": fatal signal ");
  l.put(signal_name(sig));
  l.put(" (");
  l.put_dec(sig);
  l.put(", si_code ");
  l.put_dec(info ? info->si_code : 0);
  if (info && info->si_code <= 0) {  // sent by a process (kill, raise, abort)
    l.put(", sent by pid ");
    l.put_dec(info->si_pid);
    l.put(")");
  } else if (info && sig != SIGABRT) {
    const auto address = reinterpret_cast<std::uintptr_t>(info->si_addr);
    l.put(") at address ");
    l.put_hex(address);
    l.put(" in ");
    char where[512];
    describe_address(address, where, sizeof where);
    l.put(where);
  } else {
    l.put(")");
  }
  l.put("; backtrace follows\n");
  write_all(text, static_cast<std::size_t>(l.at - text));
  void* frames[64];
  const int n = ::backtrace(frames, 64);
  ::backtrace_symbols_fd(frames, n, STDERR_FILENO);
  // SA_RESETHAND restored the default action: returning re-executes the faulting instruction (or,
  // for a signal that was sent, the raise below ends the process) with the same signal.
  if (!info || info->si_code <= 0 || sig == SIGABRT) ::raise(sig);
}

}  // namespace

void describe_address(std::uintptr_t address, char* out, std::size_t size) {
  if (size == 0) return;
  out[0] = '\0';
  const int fd = ::open("/proc/self/maps", O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    Line{out, out + size}.put("(no /proc/self/maps)");
    return;
  }
  char buf[4096];
  char line[1024];
  std::size_t used = 0;  // characters of the current line in `line`
  bool found = false;
  for (ssize_t n; !found && (n = ::read(fd, buf, sizeof buf)) > 0;) {
    for (ssize_t i = 0; i < n && !found; ++i) {
      if (buf[i] != '\n') {
        if (used + 1 < sizeof line) line[used++] = buf[i];
        continue;
      }
      line[used] = '\0';
      used = 0;
      found = describe_line(line, address, out, size);
    }
  }
  ::close(fd);
  if (!found) Line{out, out + size}.put("unmapped memory");
}

void install_fatal_signal_report(const char* program) {
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
  (void)program;
#else
  static std::atomic<bool> installed{false};
  if (installed.exchange(true)) return;
  g_program = program;
  {  // loads the unwinder now: its first use may allocate
    void* frames[2];
    ::backtrace(frames, 2);
  }
  static char stack[64 * 1024];
  stack_t ss{};
  ss.ss_sp = stack;
  ss.ss_size = sizeof stack;
  ::sigaltstack(&ss, nullptr);
  struct sigaction sa {};
  sa.sa_sigaction = on_fatal_signal;
  sa.sa_flags = SA_SIGINFO | SA_ONSTACK | SA_RESETHAND;
  sigemptyset(&sa.sa_mask);
  for (int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) ::sigaction(sig, &sa, nullptr);
#endif
}

}  // namespace saegt::transport
