#pragma once
/// @file
/// What the two `saegt` executables share: the top-level command line (description, --version,
/// --log-level, the footer), the `replay` command, and the mapping of errors to exit codes.
///
/// `saegt` (front.cpp) is light: it links the SAEGT core and the standard library only, runs
/// `saegt replay` itself, and hands every other command, unchanged, to the full tool set
/// (main.cpp, installed as libexec/saegt/saegt, linking Fast DDS, OMPL, CGAL, Cairo, OpenSSL).
/// Loading those libraries took about a fifth of a replay. Both executables build the command
/// line with these functions, so `saegt replay --help` and its errors are the same from either.

#include <CLI/CLI.hpp>
#include <exception>
#include <string>

#include "exit_codes.hpp"
#include "log.hpp"
#include "log_option.hpp"
#include "saegt/core/error.hpp"

namespace saegt::cli {

/// Sets up the top-level `saegt` app: description, --version, the footer, --log-level.
void configure_app(CLI::App& app, service_cli::LogOption& log_option);

/// The arguments of `saegt replay`.
struct ReplayArgs {
  std::string case_path;
  std::string out_path;
  bool summary = false;
};

/// Adds the `replay` command, filling `args`.
CLI::App* add_replay_command(CLI::App& app, ReplayArgs& args);

/// Runs `saegt replay`: reads and validates the case, replays it, writes the output atomically.
/// @throws core::ConfigError naming the case file (exit 2).
int run_replay_command(const ReplayArgs& args);

/// The command word of a `saegt` command line when only --log-level options come before it,
/// else "" (--help, --version or anything else first: the full tool set answers). O(argc).
std::string command_word(int argc, char** argv);

/// Runs `f` (returning an exit code), mapping core::ConfigError to exit 2 and any other
/// exception to exit 3, each as one line on stderr prefixed with "saegt: ".
template <class F>
int guarded(F&& f) {
  try {
    return f();
  } catch (const core::ConfigError& e) {
    log::report_error(std::string("saegt: ") + e.what());
    return service_cli::exit_code::kBadInput;
  } catch (const std::exception& e) {
    log::report_error(std::string("saegt: internal error: ") + e.what());
    return service_cli::exit_code::kInternal;
  }
}

}  // namespace saegt::cli
