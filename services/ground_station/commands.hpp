#pragma once
/// @file
/// The ground-station commands: each runs to its end and returns the exit status (0 done, 1 no
/// data in time or a refused certificate, 2 bad input).

#include <string>
#include <vector>

#include "transport.hpp"

namespace saegt::gs {

/// The saegt::msg type of a topic named by our convention (`saegt/<agent>/<name>`), from its last
/// segment; empty when the name is not one of ours.
std::string type_of_topic(const std::string& topic);
/// Topics and types seen in discovery within `wait_s` seconds.
int list(const transport::ParticipantOptions& participant, double wait_s);
/// `count` samples of `topic` (0: until SIGINT), one JSON object per line with `as_json`.
int echo(const transport::ParticipantOptions& participant, const std::string& topic, long count,
         bool as_json, double timeout_s);
/// Every topic to `file` as JSON lines for `duration_s` seconds (0: until SIGINT).
int record(const transport::ParticipantOptions& participant, const std::string& file,
           double duration_s);
/// Options of `record --out FILE.mcap`.
struct RecordOptions {
  std::string out;
  std::vector<std::string> topics;  ///< empty: every saegt topic discovered
  double duration_s = 0.0;          ///< 0: until SIGINT/SIGTERM
  std::string scenario_file;        ///< stored in the recording's metadata when given
};
/// Records every saegt topic (raw CDR, lossless readers) into an MCAP file; SIGINT/SIGTERM
/// finish the file. Gaps in header.seq are reported on stderr and in the file's metadata.
int record_mcap(const transport::ParticipantOptions& participant, const RecordOptions& options);
/// Topics, types, counts, seq ranges, gaps and duration of a recording.
int info(const std::string& file);
/// Options of `play`.
struct PlayOptions {
  std::string file;
  double rate = 1.0;      ///< playback speed; 0: as fast as possible
  int domain = -1;        ///< -1: SAEGT_DDS_DOMAIN
  bool force = false;     ///< play even where a live mission publishes
  double look_s = 1.5;    ///< how long to look for a live mission first
  double match_s = 2.0;   ///< at most this long waiting for a first reader to match
  double linger_s = 1.0;  ///< keep the writers this long after the last sample
};
/// Republishes a recording with its original relative timing (scaled by `rate`).
int play(const transport::ParticipantOptions& participant, const PlayOptions& options);
/// Options of `serve`.
struct ServeOptions {
  std::string address = "127.0.0.1";  ///< loopback by default
  int port = 8765;                    ///< 0: any free port (printed)
  std::string scout = "scout";        ///< whose map and certificate the views show
  double duration_s = 0.0;            ///< 0: until SIGINT/SIGTERM
  std::size_t queue_limit = 4096;     ///< frames queued per client before new ones are dropped
  /// Bytes a connection may buffer before its queue waits (websocketpp's buffer; the kernel's
  /// send buffer is set to half of it, at most 4 MiB).
  std::size_t buffered_limit = 8u << 20;
  double view_period_s = 0.2;        ///< at most one Grid and SceneUpdate per period
  double footprint_radius_m = 0.25;  ///< agent footprints drawn in the scene
};
/// A Foxglove WebSocket protocol v1 server: every saegt topic as raw CDR with its omgidl schema,
/// plus foxglove.Grid and foxglove.SceneUpdate views of the mission.
int serve(const transport::ParticipantOptions& participant, const ServeOptions& options);
/// PNG of the current certificate (verified against itself first) and agents into `dir`.
int render(const transport::ParticipantOptions& participant, const std::string& dir,
           const std::string& scout, double timeout_s, long long max_cells);

}  // namespace saegt::gs
