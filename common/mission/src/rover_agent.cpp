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
  in.certificate_final = tick.scout_finished;
  in.confirmed_s = tick.scout_current ? tick.now_s : std::numeric_limits<double>::quiet_NaN();
  return mission_.tick(in, dt_);
}

}  // namespace saegt::mission
