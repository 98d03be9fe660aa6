#include "saegt/mission/rover_agent.hpp"

#include <limits>

namespace saegt::mission {

void RoverAgent::offer(std::shared_ptr<const RoverCertificate> certificate) {
  if (certificate && (!certificate_ || certificate->seq > certificate_->seq)) {
    certificate_ = std::move(certificate);
  }
}

RoverCommand RoverAgent::step(const RoverTick& tick, bool locally_alive) {
  RoverInputs in;
  in.pose = tick.pose;
  in.now_s = tick.now_s;
  in.scout_alive = tick.scout_alive && locally_alive;
  in.certificate = certificate_;
  in.others = tick.others;
  in.certificate_final = tick.scout_finished;
  in.confirmed_s = tick.scout_current ? tick.now_s : std::numeric_limits<double>::quiet_NaN();
  const RoverState before = mission_.state();
  const bool was_stale = before == RoverState::kHold && mission_.reason() == "certificate stale";
  const RoverCommand c = mission_.tick(in, dt_);
  transition_.reset();
  if (mission_.state() != before) {
    RoverTransition t;
    t.from = before;
    t.to = mission_.state();
    t.text = std::string(to_string(before)) + " -> " + to_string(t.to) +
             (mission_.reason().empty() ? "" : " (" + mission_.reason() + ")");
    t.became_stale = t.to == RoverState::kHold && mission_.reason() == "certificate stale";
    t.became_fresh = was_stale && !t.became_stale;
    transition_ = std::move(t);
  }
  return c;
}

}  // namespace saegt::mission
