#pragma once
/// @file
/// `--log-level LEVEL` / `SAEGT_LOG_LEVEL`, the same for every executable.

#include <CLI/CLI.hpp>
#include <optional>
#include <string>

#include "log.hpp"

namespace saegt::service_cli {

/// The log level choice of one process.
struct LogOption {
  std::optional<std::string> level;  ///< --log-level (else SAEGT_LOG_LEVEL, else info)

  /// Adds --log-level to `app`.
  void add_to(CLI::App& app) {
    app.add_option("--log-level", level,
                   "trace, debug, info, warn, error or off (default: SAEGT_LOG_LEVEL, else "
                   "info); one line per record on stderr");
  }
  /// Starts the process's log under `process`.
  /// @throws core::ConfigError naming --log-level or SAEGT_LOG_LEVEL (exit 2).
  void start(const std::string& process) const { log::init(process, log::resolve_level(level)); }
};

}  // namespace saegt::service_cli
