#pragma once
/// @file
/// The services' log: one line per record on stderr, through spdlog (the only translation unit
/// that includes spdlog is log.cpp). A line reads
///
///     2026-12-22T08:01:02.345Z saegt-rover warn: scout lost; holding
///
/// (UTC, milliseconds). Under journald (JOURNAL_STREAM names this process's stderr) every line
/// starts with its syslog priority, `<4>` for warn, which journald strips and keeps as the
/// record's priority, so `journalctl -p warning -u saegt-rover` selects by level. Levels:
/// trace < debug < info < warn < error; `off` logs nothing. Before init() nothing is logged
/// below warn, and the process name is "saegt".
///
/// Thread-safe (spdlog's mutex sink); each call is O(length of the message).

#include <optional>
#include <string>
#include <string_view>

namespace saegt::log {

enum class Level { kTrace, kDebug, kInfo, kWarn, kError, kOff };

/// "trace", "debug", "info", "warn", "error" or "off"; nullopt for anything else.
std::optional<Level> parse_level(std::string_view text);
/// The name parse_level() reads.
std::string_view name(Level level);

/// The level to log at: `option` (the --log-level value) when given, else the environment
/// variable SAEGT_LOG_LEVEL when set and not empty, else info.
/// @throws core::ConfigError naming --log-level or SAEGT_LOG_LEVEL, the value and the levels.
Level resolve_level(const std::optional<std::string>& option);

/// Sets the process's name and level (call once, early; again replaces both).
void init(const std::string& process, Level level);
/// Whether a record at `level` would be written.
bool enabled(Level level);
/// Writes one record (newlines in `text` are written as spaces: one record, one line).
void write(Level level, std::string_view text);

/// Reports a line that ends the process (bad input, an internal error): as it is, on stderr, for a
/// person at a terminal; as an error record under journald.
void report_error(std::string_view line);

inline void trace(std::string_view text) {
  write(Level::kTrace, text);
}
inline void debug(std::string_view text) {
  write(Level::kDebug, text);
}
inline void info(std::string_view text) {
  write(Level::kInfo, text);
}
inline void warn(std::string_view text) {
  write(Level::kWarn, text);
}
inline void error(std::string_view text) {
  write(Level::kError, text);
}

}  // namespace saegt::log
