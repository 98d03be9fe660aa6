#pragma once
/// @file
/// `--security DIR` / `SAEGT_SECURITY` / `--insecure`, the same for every executable. Secure by
/// default: without credentials and without `--insecure` a process does not start (exit 2).

#include <CLI/CLI.hpp>
#include <cstdlib>
#include <optional>
#include <string>

#include "credentials.hpp"
#include "saegt/core/error.hpp"

namespace saegt::service_cli {

/// The security choice of one process.
struct SecurityOption {
  std::string dir;        ///< --security DIR (else SAEGT_SECURITY)
  bool insecure = false;  ///< --insecure: the plain profile, no authentication

  /// Adds --security and --insecure to `app`.
  void add_to(CLI::App& app) {
    app.add_option("--security", dir,
                   "DDS Security credentials directory (saegt security init; default: "
                   "SAEGT_SECURITY)");
    app.add_flag("--insecure", insecure,
                 "plain DDS without authentication or encryption (third-party tools without "
                 "credentials; never on a real mission)");
  }

  /// The checked credentials of `identity`, or none with --insecure.
  /// @throws core::ConfigError naming the option, the variable or the faulty file (exit 2).
  std::optional<security::Credentials> resolve(const std::string& identity) const {
    std::string d = dir;
    const char* env = std::getenv("SAEGT_SECURITY");
    if (d.empty() && env != nullptr) d = env;
    SAEGT_THROW_UNLESS(!(insecure && !dir.empty()), "--insecure", "given with --security " + dir,
                       "one of --security DIR and --insecure");
    if (insecure) return std::nullopt;
    SAEGT_THROW_UNLESS(!d.empty(), "--security", "nothing (and SAEGT_SECURITY unset)",
                       "a credentials directory made by `saegt security init DIR`, or --insecure "
                       "for plain DDS");
    security::Credentials c = security::credentials_of(d, identity);
    security::verify(c);
    return c;
  }
};

}  // namespace saegt::service_cli
