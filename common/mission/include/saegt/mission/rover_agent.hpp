#pragma once
/// @file
/// The rover as one lockstep agent: what it is told each tick (RoverTick) and the agent
/// (RoverAgent: RoverMission plus the certificate it was last offered). DDS-free and clock-free:
/// every time is the simulator's, so staleness is judged on one clock (sim time). The in-process
/// mission and the saegt-rover process run this same class.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "saegt/mission/rover_mission.hpp"

namespace saegt::mission {

/// What the simulator tells the rover at lockstep tick `tick`.
struct RoverTick {
  std::uint64_t tick = 0;
  core::Pose2 pose;                   ///< where the rover stands
  double now_s = 0.0;                 ///< sim time, s
  std::uint64_t certificate_seq = 0;  ///< the scout's certificate in force for this tick (0: none)
  bool scout_alive = true;            ///< the simulator hears the scout (false: HOLD)
  bool scout_current = false;         ///< the scout answered this tick: its certificate is current
  bool scout_finished = false;        ///< the scout is done: its certificate is final
  std::vector<core::AgentDisc> others = {};  ///< the other agents at the start of the period
};

/// A change of the rover's state in one period (for the receiver's events).
struct RoverTransition {
  RoverState from = RoverState::kWait, to = RoverState::kWait;
  std::string text;           ///< "WAIT -> DRIVE", with the new reason in parentheses
  bool became_stale = false;  ///< it entered HOLD because the certificate went stale
  bool became_fresh = false;  ///< it left a stale HOLD
};

/// RoverMission as a lockstep agent.
class RoverAgent {
 public:
  /// @throws core::ConfigError for invalid parameters (as RoverMission).
  RoverAgent(const RoverParams& params, double dt) : mission_(params), dt_(dt) {}

  /// Offers a certificate (already accepted); the newest by seq is kept.
  void offer(std::shared_ptr<const RoverCertificate> certificate);
  /// Whether the certificate `tick` names has been offered (always, for certificate_seq 0).
  bool ready(const RoverTick& tick) const {
    return tick.certificate_seq == 0 || (certificate_ && certificate_->seq >= tick.certificate_seq);
  }
  /// One control period: RoverMission::tick with the offered certificate, confirmed now when
  /// the scout is current, final once the scout is done. `scout_alive` is ANDed with
  /// `locally_alive` (a receiver's own view of the scout). Cost: RoverMission::tick.
  RoverCommand step(const RoverTick& tick, bool locally_alive = true);

  const RoverMission& mission() const { return mission_; }
  const std::shared_ptr<const RoverCertificate>& certificate() const { return certificate_; }
  /// The state change of the last step, if there was one.
  const std::optional<RoverTransition>& transition() const { return transition_; }

 private:
  RoverMission mission_;
  double dt_;
  std::shared_ptr<const RoverCertificate> certificate_;
  std::optional<RoverTransition> transition_;
};

}  // namespace saegt::mission
