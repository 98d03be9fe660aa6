#include "log.hpp"

#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>
#include <sys/stat.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <mutex>

#include "saegt/core/error.hpp"

namespace saegt::log {

namespace {

constexpr std::array<std::string_view, 6> kNames = {"trace", "debug", "info",
                                                    "warn",  "error", "off"};

spdlog::level::level_enum to_spdlog(Level level) {
  switch (level) {
    case Level::kTrace:
      return spdlog::level::trace;
    case Level::kDebug:
      return spdlog::level::debug;
    case Level::kInfo:
      return spdlog::level::info;
    case Level::kWarn:
      return spdlog::level::warn;
    case Level::kError:
      return spdlog::level::err;
    case Level::kOff:
      break;
  }
  return spdlog::level::off;
}

// The syslog priority journald reads from a line's "<N>" prefix (sd-daemon.h's SD_* values).
int syslog_priority(Level level) {
  switch (level) {
    case Level::kTrace:
    case Level::kDebug:
      return 7;
    case Level::kInfo:
      return 6;
    case Level::kWarn:
      return 4;
    case Level::kError:
    case Level::kOff:
      break;
  }
  return 3;
}

// Whether stderr is the journal stream systemd gave this process: JOURNAL_STREAM is
// "<device>:<inode>" of that stream, and it is inherited, so it must match stderr itself.
bool stderr_is_journal() {
  const char* env = std::getenv("JOURNAL_STREAM");
  if (env == nullptr) return false;
  unsigned long long dev = 0, ino = 0;
  if (std::sscanf(env, "%llu:%llu", &dev, &ino) != 2) return false;
  struct stat st {};
  if (::fstat(2, &st) != 0) return false;
  return static_cast<unsigned long long>(st.st_dev) == dev &&
         static_cast<unsigned long long>(st.st_ino) == ino;
}

struct State {
  std::mutex mutex;
  std::shared_ptr<spdlog::logger> logger;
  bool journal = false;
};

State& state() {
  static State s;
  return s;
}

std::shared_ptr<spdlog::logger> make_logger(const std::string& process, Level level, bool journal) {
  auto sink = std::make_shared<spdlog::sinks::stderr_sink_mt>();
  auto logger = std::make_shared<spdlog::logger>(process, sink);
  // journald stamps every record itself; elsewhere the line carries its UTC time.
  // Under journald the priority prefix must open the line: write() puts it and the rest there.
  logger->set_pattern(journal ? "%v" : "%Y-%m-%dT%H:%M:%S.%eZ %n %v",
                      spdlog::pattern_time_type::utc);
  logger->set_level(to_spdlog(level));
  logger->flush_on(spdlog::level::trace);  // every line reaches the file or journal at once
  return logger;
}

std::shared_ptr<spdlog::logger> current() {
  State& s = state();
  std::lock_guard<std::mutex> lock(s.mutex);
  if (!s.logger) {
    s.journal = stderr_is_journal();
    s.logger = make_logger("saegt", Level::kWarn, s.journal);
  }
  return s.logger;
}

}  // namespace

std::optional<Level> parse_level(std::string_view text) {
  for (std::size_t i = 0; i < kNames.size(); ++i) {
    if (text == kNames[i]) return static_cast<Level>(i);
  }
  return std::nullopt;
}

std::string_view name(Level level) {
  return kNames[static_cast<std::size_t>(level)];
}

Level resolve_level(const std::optional<std::string>& option) {
  const std::string expected = "one of trace, debug, info, warn, error, off";
  if (option) {
    const auto level = parse_level(*option);
    SAEGT_THROW_UNLESS(level.has_value(), "--log-level", "'" + *option + "'", expected);
    return *level;
  }
  const char* env = std::getenv("SAEGT_LOG_LEVEL");
  if (env == nullptr || *env == '\0') return Level::kInfo;
  const auto level = parse_level(env);
  SAEGT_THROW_UNLESS(level.has_value(), "SAEGT_LOG_LEVEL", "'" + std::string(env) + "'", expected);
  return *level;
}

void init(const std::string& process, Level level) {
  State& s = state();
  std::lock_guard<std::mutex> lock(s.mutex);
  s.journal = stderr_is_journal();
  s.logger = make_logger(process, level, s.journal);
}

bool enabled(Level level) {
  return level != Level::kOff && current()->should_log(to_spdlog(level));
}

void write(Level level, std::string_view text) {
  if (level == Level::kOff) return;
  const auto logger = current();
  const auto spd = to_spdlog(level);
  if (!logger->should_log(spd)) return;
  std::string line(text);
  for (char& c : line) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  bool journal = false;
  {
    std::lock_guard<std::mutex> lock(state().mutex);
    journal = state().journal;
  }
  if (journal) {
    logger->log(spd, "<{}>{} {}: {}", syslog_priority(level), logger->name(), name(level), line);
  } else {
    logger->log(spd, "{}: {}", name(level), line);
  }
}

void report_error(std::string_view line) {
  bool journal = false;
  {
    State& s = state();
    std::lock_guard<std::mutex> lock(s.mutex);
    journal = s.logger ? s.journal : stderr_is_journal();
  }
  if (journal) {
    write(Level::kError, line);
    return;
  }
  std::string text(line);
  for (char& c : text) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  text += '\n';
  std::fwrite(text.data(), 1, text.size(), stderr);
  std::fflush(stderr);
}

}  // namespace saegt::log
