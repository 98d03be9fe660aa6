#include "saegt/mission/agent_link.hpp"

namespace saegt::mission {

AgentLink::Change AgentLink::observe(const WriterLiveliness& w, bool answered, double now_s) {
  if (w.alive > 0) seen_ = true;
  const bool gone = seen_ && (w.alive == 0 || w.not_alive_total > losses_seen_);
  switch (state_) {
    case State::kActive:
    case State::kFinished:
      if (gone && !(state_ == State::kActive && answered)) {
        losses_seen_ = w.not_alive_total;
        lost_at_s_ = now_s;
        state_ = state_ == State::kActive ? State::kLost : State::kFinishedLost;
        return Change::kLost;
      }
      return Change::kNone;
    case State::kLost:
      if (answered) {
        state_ = State::kActive;
        return Change::kBack;
      }
      return Change::kNone;
    case State::kFinishedLost:
      if (w.alive > 0 && w.not_alive_total == losses_seen_ && answered) {
        state_ = State::kFinished;
        return Change::kBack;
      }
      return Change::kNone;
  }
  return Change::kNone;
}

}  // namespace saegt::mission
