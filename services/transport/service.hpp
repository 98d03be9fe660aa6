#pragma once
/// @file
/// Small helpers every service shares: the SIGINT/SIGTERM stop flag, message headers, and an
/// event publisher that counts events by code.

#include <atomic>
#include <cstdint>
#include <map>
#include <string>

#include "transport.hpp"

namespace saegt::transport {

/// Installs SIGINT/SIGTERM handlers that set the stop flag (idempotent). SIGPIPE is ignored.
void install_stop_handlers();
/// True once SIGINT or SIGTERM arrived.
bool stop_requested();

/// A header with stamp_ns = monotonic_ns().
msg::MsgHeader make_header(const std::string& mission_id, std::uint64_t seq,
                           std::uint64_t sim_time_ns);

/// Lockstep samples (states, measurements, commands) are buffered at most this many ticks ahead
/// of the tick being served; a sample further ahead is rejected and counted, so no participant
/// can grow a receiver's buffer without bound.
inline constexpr std::uint64_t kLockstepWindow = 1024;
/// Whether a sample numbered `seq` may be buffered while tick `tick` is served:
/// tick <= seq < tick + kLockstepWindow (written so that it cannot overflow).
inline bool in_lockstep_window(std::uint64_t seq, std::uint64_t tick) {
  return seq >= tick && seq - tick < kLockstepWindow;
}

/// Publishes MissionEvents on saegt/<agent>/events and counts them per code.
class EventPublisher {
 public:
  EventPublisher(Participant& participant, std::string agent, std::string mission_id);
  /// Publishes one event; `severity` is info, warn or error. Returns the code's new count.
  std::uint64_t publish(const std::string& severity, const std::string& code,
                        const std::string& text, std::uint64_t sim_time_ns = 0);
  std::uint64_t count(const std::string& code) const;

 private:
  Writer<msg::MissionEvent> writer_;
  std::string agent_, mission_id_;
  std::uint64_t seq_ = 0;
  std::map<std::string, std::uint64_t> counts_;
};

}  // namespace saegt::transport
