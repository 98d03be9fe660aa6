#pragma once
/// @file
/// The harness's DDS endpoints (saegt-sim): proxies that reach the scout and rover processes
/// over the lockstep protocol. Each tick they publish the agent's tick (AgentState, and the
/// scout's readings), wait for the VelocityCommand with the same seq, and, for the scout, for
/// the certificate it names, which they trust only once mission::CertificateAcceptor accepted
/// it. The scout's liveliness (lost, rejoin, finished) is mission::AgentLink's; while the scout
/// is lost they publish its history, so that a restarted scout replays it and rejoins.
/// Every malformed or out-of-window sample is rejected, counted and reported as an event.

#include <chrono>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "harness.hpp"
#include "intake.hpp"
#include "notify.hpp"
#include "saegt/mission/agent_link.hpp"
#include "service.hpp"
#include "transport.hpp"

namespace saegt::sim_host {

/// What both proxies share: the participant, the events, the rejection counter, the options.
struct Link {
  const scenario::Scenario& scenario;
  std::string mission_id;
  transport::Participant& participant;
  transport::EventPublisher& events;
  std::uint64_t rejected = 0;
  double agent_timeout_s = 30.0;
  bool realtime = false;
  /// Observers (recorders, gateways) were awaited: each agent's first state is acknowledged by
  /// every matched reader before the mission goes on (10 s at most). A matched secure reader
  /// may not read the first samples yet (its keys are still on the way); a KEEP_LAST writer
  /// would drop them before a resend, and the recording would start after tick 0.
  bool ack_first_state = false;
  const sim::World* world = nullptr;  ///< the harness's world (ground truth on the state topic)
  notify::Watchdog watchdog{};        ///< kicked by every wait for the agents
  std::uint64_t now_ns() const { return world ? world->now() : 0; }
  void reject(msg::EventCode code, const std::string& text);
  /// Takes `who`'s commands: valid ones of this mission inside the lockstep window of `tick`
  /// into `commands`, the others rejected and counted.
  void take_commands(transport::Reader<msg::VelocityCommand>& reader, std::uint64_t tick,
                     const std::string& who,
                     std::map<std::uint64_t, msg::VelocityCommand>& commands);
  /// Whether a lockstep sample `seq` may be buffered while `tick` is served (else counted).
  bool in_window(std::uint64_t seq, std::uint64_t tick, const std::string& what);
};

class DdsScout : public harness::ScoutEndpoint {
 public:
  /// `index`: the scout's world agent index (its fleet index).
  DdsScout(Link& link, const std::string& agent, std::size_t index = 0);

  /// Publishes the tick (unless the scout is lost); step() then waits for its command.
  void post(const mission::ScoutTick& tick) override;
  harness::ScoutReply step(const mission::ScoutTick& tick) override;
  harness::ScoutReply idle(double now_s) override;
  record::ScoutSummary summary() override;
  void draw(render::MapPicture& picture, core::Vec2 scout_position) const override;
  std::vector<geometry::PolygonWithHoles> final_polygons(core::Vec2 position) const override;
  /// From the scout's last status (which may be a step behind the certificate).
  Progress progress() const override {
    Progress p;
    if (status_) {
      p.iteration = status_->iteration();
      p.step_ms = status_->step_compute_ms_last();
      p.certified_area_m2 = status_->certified_area_m2();
    }
    if (frontier_) p.frontier_cells = static_cast<long>(frontier_->cells().size());
    return p;
  }

  /// Readers matched on this agent's state topic (the agent itself, recorders, gateways).
  int state_readers() const { return state_out_.matched(); }
  /// The scout's iteration as its last status said (0 before one).
  std::uint32_t iteration() const { return status_ ? status_->iteration() : 0; }

 private:
  using Clock = std::chrono::steady_clock;
  void drain();
  double wall_s() const;
  template <typename Pred>
  bool wait_for(Pred&& pred, double timeout_s);
  void publish_tick(const mission::ScoutTick& tick);
  void publish_history();
  harness::ScoutReply answer(std::uint64_t tick);
  harness::ScoutReply realtime_answer();
  harness::ScoutReply reply(const msg::VelocityCommand& command);
  harness::ScoutReply end(const std::string& why);

  Link& l_;
  std::string agent_;
  std::size_t index_;
  core::GridParams grid_;
  transport::Writer<msg::AgentState> state_out_;
  bool first_state_acked_ = false;  ///< Link::ack_first_state done
  transport::Writer<msg::Measurement> meas_out_;
  transport::Writer<msg::ScoutHistory> history_out_;
  transport::Reader<msg::VelocityCommand> cmd_in_;
  transport::CertificateFeed region_in_;
  transport::Reader<msg::MissionStatus> status_in_;
  transport::Reader<msg::Frontier> frontier_in_;
  transport::Reader<msg::Subgoal> subgoal_in_;
  transport::WaitSet waitset_;
  transport::CertificateIntake intake_;
  mission::AgentLink link_;
  std::shared_ptr<const mission::AcceptedCertificate> certificate_;
  std::map<std::uint64_t, msg::VelocityCommand> commands_;
  std::optional<msg::MissionStatus> status_;
  std::optional<msg::Frontier> frontier_;
  std::optional<msg::Subgoal> subgoal_;
  mission::ScoutHistory history_;
  std::optional<std::uint64_t> published_;  // the last tick published
  std::uint64_t tick_ = 0, certificate_seq_ = 0;
  core::Vec2 last_velocity_;
  Clock::time_point started_ = Clock::now(), next_tick_at_ = Clock::now();
};

class DdsRover : public harness::RoverEndpoint {
 public:
  /// `index`: the rover's world agent index (scout_count() + its fleet index).
  DdsRover(Link& link, const std::string& agent, std::size_t index = 1);

  /// Publishes the tick; step() then waits for its command.
  void post(const mission::RoverTick& tick) override;
  harness::RoverReply step(const mission::RoverTick& tick) override;
  harness::RoverReport report() override;
  /// Readers matched on this agent's state topic.
  int state_readers() const { return state_out_.matched(); }
  std::vector<core::Vec2> plan() const override;

 private:
  void drain();

  Link& l_;
  std::string agent_;
  std::size_t index_;
  transport::Writer<msg::AgentState> state_out_;
  bool first_state_acked_ = false;  ///< Link::ack_first_state done
  transport::Reader<msg::VelocityCommand> cmd_in_;
  transport::Reader<msg::MissionStatus> status_in_;
  transport::Reader<msg::RoverPlan> plan_in_;
  transport::WaitSet waitset_;
  std::map<std::uint64_t, msg::VelocityCommand> commands_;
  std::optional<msg::MissionStatus> status_;
  std::optional<msg::RoverPlan> plan_;
  std::uint64_t tick_ = 0;
  std::optional<std::uint64_t> posted_;  // the last tick published
  bool done_ = false;
};

}  // namespace saegt::sim_host
