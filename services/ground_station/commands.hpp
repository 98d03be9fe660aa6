#pragma once
/// @file
/// The ground-station commands: each runs to its end and returns the exit status (0 done, 1 no
/// data in time or a refused certificate, 2 bad input).

#include <string>

#include "transport.hpp"

namespace saegt::gs {

/// Topics and types seen in discovery within `wait_s` seconds.
int list(const transport::ParticipantOptions& participant, double wait_s);
/// `count` samples of `topic` (0: until SIGINT), one JSON object per line with `as_json`.
int echo(const transport::ParticipantOptions& participant, const std::string& topic, long count,
         bool as_json, double timeout_s);
/// Every topic to `file` as JSON lines for `duration_s` seconds (0: until SIGINT).
int record(const transport::ParticipantOptions& participant, const std::string& file,
           double duration_s);
/// PNG of the current certificate (verified against itself first) and agents into `dir`.
int render(const transport::ParticipantOptions& participant, const std::string& dir,
           const std::string& scout, double timeout_s, long long max_cells);

}  // namespace saegt::gs
