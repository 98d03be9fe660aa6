#pragma once
/// @file
/// Command-line parsing shared by the service executables: CLI11 with the project's exit codes
/// (help and version exit 0; any parse error prints one line and exits 2).

#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>
#include <optional>
#include <string>

#include "exit_codes.hpp"
#include "log.hpp"
#include "saegt/core/error.hpp"

namespace saegt::service_cli {

/// Parses; returns the exit code to stop with, or nullopt to go on.
inline std::optional<int> parse(CLI::App& app, int argc, char** argv, const std::string& name) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // An unknown command word is named, with the commands there are (CLI11 would only say that
    // a subcommand is required).
    const auto subs = app.get_subcommands([](CLI::App*) { return true; });
    std::string known;
    bool is_known = false;
    for (const CLI::App* sub : subs) {
      known += (known.empty() ? "" : ", ") + sub->get_name();
      is_known = is_known || (argc > 1 && sub->check_name(argv[1]));
    }
    if (!subs.empty() && argc > 1 && argv[1][0] != '-' && !is_known) {
      std::cerr << name << ": command: got '" << argv[1] << "', expected one of " << known
                << " (see " << name << " --help)\n";
      return 2;
    }
    std::cerr << name << ": " << e.what() << " (see " << name << " --help)\n";
    return 2;
  }
  return std::nullopt;
}

/// Runs a service's body: a core::ConfigError (bad input) is reported in one line and returns
/// exit_code::kBadInput, any other exception in one line and returns exit_code::kInternal,
/// otherwise the body's status.
template <typename Body>
int guarded(const std::string& name, Body&& body) {
  try {
    return body();
  } catch (const core::ConfigError& e) {
    log::report_error(name + ": " + e.what());
    return exit_code::kBadInput;
  } catch (const std::exception& e) {
    log::report_error(name + ": internal error: " + e.what());
    return exit_code::kInternal;
  }
}

}  // namespace saegt::service_cli
