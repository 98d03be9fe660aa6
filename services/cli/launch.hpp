#pragma once
/// @file
/// `saegt launch`: the mission as separate processes over DDS on loopback. Starts saegt-scout,
/// saegt-rover and saegt-sim (lockstep) with one domain id and the loopback profile, logs each to
/// DIR/logs/<name>.log, supervises them, and stops them all cleanly when the mission ends or on
/// SIGINT/SIGTERM (SIGTERM, then SIGKILL by pid after a grace period). saegt-sim writes
/// DIR/metrics.json, trace.csv and final.png, as `saegt mission` does.
///
/// Secure by default: before anything starts, launch makes per-run DDS Security credentials in
/// DIR/security/ (or checks the ones given with --security / SAEGT_SECURITY), hands each process
/// its identity, and prints the line that attaches a ground station.

#include <cstdint>
#include <optional>
#include <ostream>
#include <string>

namespace saegt::cli {

/// Options of a launch.
struct LaunchOptions {
  std::string scenario_file;
  std::string out_dir;
  std::optional<std::uint64_t> seed;
  std::optional<int> domain;  ///< default: SAEGT_DDS_DOMAIN, else 0
  std::string profile_file;   ///< default: deploy/dds/loopback.xml (or SAEGT_DDS_PROFILE)
  std::string bin_dir;        ///< where the service executables are; default: next to `saegt`
  double timeout_s = 0.0;     ///< wall-clock limit of the whole mission (0: none)
  /// DDS Security credentials made by `saegt security init` (default: SAEGT_SECURITY, else fresh
  /// per-run credentials in OUT/security/).
  std::string security_dir;
  bool insecure = false;  ///< the plain profile (third-party DDS tools without credentials)
  double rate = 0.0;      ///< lockstep pacing, sim seconds per wall second (0: as fast as it goes)
  bool realtime = false;  ///< the sim steps every control period of wall time instead
  /// Records the mission to this MCAP file with `saegt-gs record` (the ground-station identity),
  /// started and subscribed before the simulator; empty: no recording.
  std::string record_file;
  /// Readers besides each agent that the simulator waits for on the agents' state topics before
  /// its first tick (recorders and gateways started before the mission); -1: 1 with a
  /// recording, else 0.
  int observers = -1;
  std::ostream* progress = nullptr;
  /// The children's --log-level (default: theirs, SAEGT_LOG_LEVEL else info).
  std::optional<std::string> log_level;
};

/// What happened.
struct LaunchResult {
  /// 0 passed, 1 failed or a process died, 2 bad input, 128 + N stopped by signal N.
  int exit_code = 1;
  std::string summary;  ///< one line (from metrics.json) or why it failed
};

/// Runs the launch to its end. The scenario is loaded first: a bad one throws core::ConfigError
/// and nothing is started.
/// @throws core::ConfigError for bad options or scenario; std::runtime_error when a process cannot
///         be started.
LaunchResult run_launch(const LaunchOptions& options);

}  // namespace saegt::cli
