#pragma once
/// @file
/// The simulator's view of one remote lockstep agent: active, lost, finished, finished and lost
/// (a finished scout still serves the certificate the rover drives on), with the rules for
/// noticing a loss and a return. DDS-free and clock-injected (times in seconds of any monotonic
/// clock): the transport only reports its writer's liveliness (how many of the agent's writers
/// are alive, and how many liveliness losses there were in total).
///
/// Rules (each observe() is O(1)):
/// - Lost: once the agent was seen alive, no writer is alive or a new liveliness loss was
///   counted, while no answer for the awaited tick is there (an answer already there wins).
/// - Back (active): an answer for the tick it was lost at arrives (a restarted agent answers it
///   after replaying the history).
/// - Back (finished): a writer is alive, no further loss was counted, and the answer for the
///   tick it was lost at arrived.
/// - Timed out: lost for longer than `timeout_s`.

#include <cstdint>

namespace saegt::mission {

/// A remote writer's liveliness as the transport reports it.
struct WriterLiveliness {
  int alive = 0;                  ///< writers currently alive
  long long not_alive_total = 0;  ///< liveliness losses counted so far
};

class AgentLink {
 public:
  enum class State { kActive, kLost, kFinished, kFinishedLost };
  enum class Change { kNone, kLost, kBack };

  /// @param timeout_s how long a lost agent may stay away, > 0.
  explicit AgentLink(double timeout_s) : timeout_s_(timeout_s) {}

  /// Feeds the writer status at `now_s`; `answered`: the answer for the awaited tick is there.
  Change observe(const WriterLiveliness& w, bool answered, double now_s);
  /// The agent's mission is over (it answered `done`).
  void finish() { state_ = state_ == State::kLost ? State::kFinishedLost : State::kFinished; }

  State state() const { return state_; }
  bool lost() const { return state_ == State::kLost || state_ == State::kFinishedLost; }
  bool finished() const { return state_ == State::kFinished || state_ == State::kFinishedLost; }
  /// Whether it has been lost for longer than the timeout.
  bool timed_out(double now_s) const { return lost() && now_s - lost_at_s_ > timeout_s_; }
  double timeout_s() const { return timeout_s_; }

 private:
  double timeout_s_;
  State state_ = State::kActive;
  bool seen_ = false;
  long long losses_seen_ = 0;
  double lost_at_s_ = 0.0;
};

/// A receiver's own view of a remote writer's liveliness (the rover watching the scout's
/// certificate writer): reports the edges, a return only after it was once seen. O(1).
class LivelinessWatch {
 public:
  enum class Change { kNone, kFirstSeen, kLost, kBack };
  Change observe(bool alive) {
    Change c = Change::kNone;
    if (alive && !alive_) c = seen_ ? Change::kBack : Change::kFirstSeen;
    if (!alive && alive_) c = Change::kLost;
    seen_ = seen_ || alive;
    alive_ = alive;
    return c;
  }
  bool alive() const { return alive_; }
  bool seen() const { return seen_; }

 private:
  bool alive_ = false, seen_ = false;
};

}  // namespace saegt::mission
