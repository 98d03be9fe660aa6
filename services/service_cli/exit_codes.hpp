#pragma once
/// @file
/// The exit statuses of every SAEGT executable (docs/cli.md has the same table).
///
/// | status  | meaning                                                                  |
/// |---------|--------------------------------------------------------------------------|
/// | 0       | done: the mission passed, the command did what was asked                 |
/// | 1       | the mission ran and failed its pass criteria (or a command found a fault |
/// |         | it was asked to look for: a missing certificate, an incomplete file)     |
/// | 2       | bad input: command line, configuration, scenario, credentials, files     |
/// | 3       | internal error: an unexpected exception; the process stopped safely      |
/// | 4       | a peer was lost: an agent lost the simulator and stopped safely          |
/// | 128 + N | stopped by signal N (130 after SIGINT, 143 after SIGTERM), cleanly       |

namespace saegt::service_cli::exit_code {

inline constexpr int kOk = 0;
inline constexpr int kFailed = 1;
inline constexpr int kBadInput = 2;
inline constexpr int kInternal = 3;
inline constexpr int kPeerLost = 4;
/// 128 + N after signal N.
inline constexpr int after_signal(int signal) {
  return 128 + signal;
}

}  // namespace saegt::service_cli::exit_code
