#pragma once
/// @file
/// Small helpers every service shares: the SIGINT/SIGTERM stop flag, message headers, and an
/// event publisher that counts events by code.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <iostream>
#include <map>
#include <optional>
#include <string>
#include <thread>

#include "notify.hpp"
#include "transport.hpp"

namespace saegt::transport {

/// Installs SIGINT/SIGTERM handlers that set the stop flag (idempotent). SIGPIPE is ignored.
void install_stop_handlers();
/// True once SIGINT or SIGTERM arrived.
bool stop_requested();
/// The number of the first stop signal that arrived (SIGINT or SIGTERM), 0 before one. A process
/// stopped so exits 128 + that number (service_cli/exit_codes.hpp).
int stop_signal();
/// A service's exit status: 128 + N when stop signal N ended a run that would otherwise exit
/// `status` 0 (done) or 1 (failed, for a mission stopped early); else `status`.
inline int exit_status(int status) {
  return stop_signal() != 0 && (status == 0 || status == 1) ? 128 + stop_signal() : status;
}

/// The frame of every position on the wire (the grid's frame).
inline constexpr const char* kFrameId = "map";

/// A header with frame_id "map", stamp_ns = monotonic_ns() and stamp_utc_ns = the wall clock.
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

/// Whether any of a peer process's writers that `readers` read is alive (MANUAL_BY_TOPIC
/// liveliness). Judge a peer by several of its writers, not one: Fast DDS 2.9.1 sometimes never
/// counts a live writer in a reader's liveliness status (seen for about 3 % of missions in
/// bench_faults: the simulator's status writer stayed "not alive" in the rover for the whole
/// run while its state writer, asserted by the same thread, was alive), and a peer judged by
/// that one writer alone would never be found lost. O(number of readers).
template <typename... Readers>
bool any_writer_alive(const Readers&... readers) {
  return ((readers.writers().alive > 0) || ...);
}

/// An agent's latest lockstep answer, written again every `period` while no newer one is
/// written. An answer can be lost for good at the edge of a lease: when the simulator drops a
/// briefly frozen or cut-off agent's participant just as the agent answers, the answer reaches
/// no matched reader, and the simulator waits for it until its agent timeout. Repeating it is
/// harmless: the simulator takes an answer to a tick it already has, or to an older tick, as
/// nothing. O(1) per call.
class AnswerRepeater {
 public:
  explicit AnswerRepeater(std::chrono::milliseconds period = std::chrono::milliseconds(250))
      : period_(period) {}
  /// Writes `answer` and keeps it.
  void write(Writer<msg::VelocityCommand>& writer, const msg::VelocityCommand& answer) {
    writer.write(answer);
    last_ = answer;
    written_at_ = std::chrono::steady_clock::now();
  }
  /// Writes the kept answer again once `period` has passed since it was last written; whether
  /// it did.
  bool repeat(Writer<msg::VelocityCommand>& writer) {
    if (!last_ || std::chrono::steady_clock::now() - written_at_ < period_) return false;
    writer.write(*last_);
    written_at_ = std::chrono::steady_clock::now();
    ++repeats_;
    return true;
  }
  std::uint64_t repeats() const { return repeats_; }

 private:
  std::chrono::milliseconds period_;
  std::optional<msg::VelocityCommand> last_;
  std::chrono::steady_clock::time_point written_at_{};
  std::uint64_t repeats_ = 0;
};

/// Publishes MissionEvents on saegt/<agent>/events and counts them per code.
class EventPublisher {
 public:
  EventPublisher(Participant& participant, std::string agent, std::string mission_id);
  /// Publishes one event. Returns the code's new count.
  std::uint64_t publish(msg::Severity severity, msg::EventCode code, const std::string& text,
                        std::uint64_t sim_time_ns = 0);
  std::uint64_t count(msg::EventCode code) const;

 private:
  Writer<msg::MissionEvent> writer_;
  std::string agent_, mission_id_;
  std::uint64_t seq_ = 0;
  std::map<msg::EventCode, std::uint64_t> counts_;
};

/// What every agent process shares: its participant, its events, the mission id, the sim time of
/// the tick it serves, and the count of inputs it rejected (each reported as a warn event).
class Node {
 public:
  /// @param security the process's checked credentials, or none for the plain profile.
  Node(const std::string& process, const std::string& agent_id, const std::string& mission,
       const std::optional<security::Credentials>& security)
      : participant(options(process, security)),
        events(participant, agent_id, mission),
        agent(agent_id),
        mission_id(mission) {}

  /// Counts and reports a rejected input (one line naming the field).
  void reject(msg::EventCode code, const std::string& why) {
    ++rejected;
    events.publish(msg::SEVERITY_WARN, code, why, sim_time_ns);
  }
  /// Call once per turn of the service's loop: kicks the systemd watchdog (notify::Watchdog) and
  /// reports the remote participants DDS Security refused since the last call, an error event
  /// each (SECURITY_DENIED, logged like every event).
  void poll() {
    watchdog.kick();
    for (const std::string& r : participant.take_security_refusals()) {
      event(msg::SEVERITY_ERROR, msg::EVENT_SECURITY_DENIED, r);
    }
  }
  /// The options of a participant named `process` with these credentials.
  static ParticipantOptions options(const std::string& process,
                                    const std::optional<security::Credentials>& security) {
    ParticipantOptions o = ParticipantOptions::named(process);
    o.security = security;
    return o;
  }
  /// An event stamped with the current sim time.
  void event(msg::Severity severity, msg::EventCode code, const std::string& text) {
    events.publish(severity, code, text, sim_time_ns);
  }
  /// A header of this mission at the current sim time.
  msg::MsgHeader header(std::uint64_t seq) const {
    return make_header(mission_id, seq, sim_time_ns);
  }
  /// A process's last word before it exits: the final command and the status are written and
  /// acknowledged (`ack_wait` at most each), so they arrive before it is gone. After the simulator
  /// was lost, pass a short `ack_wait` (kAckWaitSimLost): the dead simulator's readers stay matched
  /// for the participant lease (20 s) and never acknowledge, so a long wait only delays the exit.
  static void last_word(Writer<msg::VelocityCommand>* commands, const msg::VelocityCommand& command,
                        Writer<msg::MissionStatus>& status,
                        std::chrono::milliseconds ack_wait = std::chrono::milliseconds(1000)) {
    if (commands) {
      commands->write(command);
      commands->wait_for_acknowledgments(ack_wait);
    }
    status.wait_for_acknowledgments(ack_wait);
  }
  /// The acknowledgement wait of last_word once the simulator is lost: live readers on one host
  /// acknowledge within milliseconds; the dead simulator's never do.
  static constexpr std::chrono::milliseconds kAckWaitSimLost{150};
  /// Sleeps `seconds` of wall time, or until SIGINT/SIGTERM, reporting refused participants.
  void linger(double seconds) {
    const auto until = std::chrono::steady_clock::now() +
                       std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                           std::chrono::duration<double>(seconds));
    while (!stop_requested() && std::chrono::steady_clock::now() < until) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      poll();
    }
  }
  /// The next status seq (1, 2, ...).
  std::uint64_t next_status_seq() { return ++status_seq_; }

  Participant participant;
  EventPublisher events;
  notify::Watchdog watchdog;
  const std::string agent, mission_id;
  std::uint64_t sim_time_ns = 0, rejected = 0;

 private:
  std::uint64_t status_seq_ = 0;
};

}  // namespace saegt::transport
