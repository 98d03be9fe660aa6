// saegt-rover: the rover (mission::RoverAgent, the same class `saegt mission` runs) over DDS.
// It subscribes to the scout's certificates and the mission goal, decodes every certificate
// (codec.hpp) and trusts it only when mission::CertificateAcceptor accepts it; a refused one is
// an event and a counter and changes nothing. It watches the scout's liveliness (lease 1 s).
// With a `rover:` section in the scenario it drives in lockstep with saegt-sim: every tick it
// takes its AgentState, waits until it has accepted the certificate the tick names, runs one
// RoverAgent period (plan with OMPL inside the certificate, follow, HOLD while the scout is lost
// or its certificate stale, judged in sim time) and answers with a VelocityCommand of the same
// seq; it publishes its plan and status. Without one it holds. It never crashes on a bad
// message; an internal error stops it safely (event, ERROR status, zero command, exit 1).
#include <CLI/CLI.hpp>
#include <chrono>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>

#include "codec.hpp"
#include "intake.hpp"
#include "parse.hpp"
#include "protocol.hpp"
#include "record.hpp"
#include "saegt/core/error.hpp"
#include "saegt/mission/rover_agent.hpp"
#include "scenario.hpp"
#include "service.hpp"
#include "setup.hpp"
#include "topics.hpp"
#include "transport.hpp"

namespace {

using namespace saegt;
using transport::Role;
namespace topics = transport::topics;
using Clock = std::chrono::steady_clock;

struct Options {
  std::string scenario_file, agent = "rover", scout = "scout";
  std::optional<std::uint64_t> seed;
  double status_period_s = 0.25;
  bool exit_with_sim = true;
  std::optional<std::uint64_t> fault_at_tick;  // fault injection for tests
};

class RoverNode {
 public:
  RoverNode(const scenario::Scenario& s, const Options& o)
      : o_(o),
        mission_id_(scenario::mission_id(s)),
        grid_(s.grid),
        intake_(scenario::acceptance_params(s)),
        participant_(transport::ParticipantOptions::named("saegt-rover")),
        region_in_(participant_, topics::safe_region(o.scout), Role::kCertificate),
        sim_status_in_(participant_, topics::status("sim"), Role::kStream),
        status_out_(participant_, topics::status(o.agent), Role::kStream),
        plan_out_(participant_, topics::plan(o.agent), Role::kStream),
        events_(participant_, o.agent, mission_id_) {
    waitset_.attach(region_in_);
    waitset_.attach(sim_status_in_);
    if (s.rover) {
      rover_.emplace(*s.rover, s.control_dt);
      state_in_ = std::make_unique<transport::Reader<msg::AgentState>>(
          participant_, topics::state(o.agent), Role::kStream);
      cmd_out_ = std::make_unique<transport::Writer<msg::VelocityCommand>>(
          participant_, topics::cmd_vel(o.agent), Role::kStream);
      waitset_.attach(*state_in_);
    }
  }

  int run() {
    events_.publish(msg::SEVERITY_INFO, msg::EVENT_STARTED,
                    "rover holding; waiting for certificates");
    auto next_status = Clock::now();
    while (!transport::stop_requested()) {
      try {
        waitset_.wait(std::chrono::milliseconds(20));
        take_certificates();
        if (sim_done() && o_.exit_with_sim) break;
        watch_scout();
        if (rover_) drive();
        if (Clock::now() >= next_status) {
          publish_status();
          next_status = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                           std::chrono::duration<double>(o_.status_period_s));
        }
      } catch (const std::exception& e) {
        // Stop safely, as the scout does: an event, an error status and a final zero command.
        events_.publish(msg::SEVERITY_ERROR, msg::EVENT_INTERNAL_ERROR, e.what(), sim_time_ns_);
        std::cerr << "saegt-rover: internal error: " << e.what() << "\n";
        error_ = true;
        publish_status();
        if (cmd_out_) {
          cmd_out_->write(transport::encode_rover_command(o_.agent, mission_id_, pending_.next(),
                                                          transport::to_seconds(sim_time_ns_), {},
                                                          true, 0));
          // The last word must arrive before the process is gone.
          cmd_out_->wait_for_acknowledgments(std::chrono::milliseconds(1000));
        }
        status_out_.wait_for_acknowledgments(std::chrono::milliseconds(1000));
        return 1;
      }
    }
    publish_status();
    return 0;
  }

 private:
  void reject(msg::EventCode code, const std::string& why) {
    ++rejected_;
    events_.publish(msg::SEVERITY_WARN, code, why, sim_time_ns_);
  }

  double wall_s() const { return std::chrono::duration<double>(Clock::now() - started_).count(); }

  // Every certificate passes mission::CertificateAcceptor before anything uses it.
  void take_certificates() {
    std::vector<transport::Sample<msg::SafeRegion>> regions;
    region_in_.take(regions);
    for (const auto& r : regions) {
      std::string why;
      auto accepted = intake_.offer(r.data, wall_s(), why);
      if (!accepted) {
        reject(msg::EVENT_CERTIFICATE_REJECTED, why);
        std::cerr << "saegt-rover: certificate rejected: " << why << "\n";
        continue;
      }
      latest_ = std::move(accepted);
      if (rover_ && !rover_->mission().done()) {
        // An immutable snapshot, swapped whole; the planner reads it only between plans.
        rover_->offer(mission::rover_certificate(
            rover_->mission().params(), latest_->claim.polygons, latest_->claim.seq,
            transport::to_seconds(latest_->claim.sim_time_ns)));
      }
    }
  }

  bool sim_done() {
    std::vector<transport::Sample<msg::MissionStatus>> sim;
    sim_status_in_.take(sim);
    for (const auto& s : sim) {
      if (s.data.header().mission_id() == mission_id_ && s.data.state() == msg::MODE_DONE) {
        return true;
      }
    }
    return false;
  }

  void watch_scout() {
    const bool alive = region_in_.writers().alive > 0;
    if (alive && !scout_alive_) {
      if (scout_seen_) {
        events_.publish(msg::SEVERITY_INFO, msg::EVENT_SCOUT_BACK,
                        "the scout's certificate writer is alive again", sim_time_ns_);
      }
      scout_seen_ = true;
    } else if (!alive && scout_alive_) {
      events_.publish(msg::SEVERITY_ERROR, msg::EVENT_SCOUT_LOST,
                      "the scout's certificate writer lost liveliness (lease 1 s); holding",
                      sim_time_ns_);
      std::cerr << "saegt-rover: scout lost; holding\n";
    }
    scout_alive_ = alive;
  }

  // Lockstep: one RoverAgent period per AgentState tick, in order, each once the certificate it
  // names has been accepted.
  void drive() {
    std::vector<transport::Sample<msg::AgentState>> states;
    state_in_->take(states);
    for (const auto& st : states) {
      const auto& m = st.data;
      if (m.header().mission_id() != mission_id_ || m.agent_id() != o_.agent) continue;
      if (!std::isfinite(m.x()) || !std::isfinite(m.y()) || !std::isfinite(m.heading())) {
        reject(msg::EVENT_INPUT_REJECTED, "state: non-finite pose");
      } else if (const auto why = pending_.put(m.header().seq(), m, "state")) {
        reject(msg::EVENT_INPUT_REJECTED, *why);
      }
    }
    while (const msg::AgentState* st = pending_.find(pending_.next())) {
      const mission::RoverTick t = transport::decode_rover_tick(*st);
      if (!rover_->ready(t)) break;  // its certificate is on the way
      const std::uint64_t tick = t.tick;
      pending_.advance(tick + 1);
      if (o_.fault_at_tick && tick == *o_.fault_at_tick) {
        throw std::runtime_error("injected fault at tick " + std::to_string(tick));
      }
      sim_time_ns_ = transport::to_ns(t.now_s);
      const auto before = rover_->mission().state();
      const std::string reason_before = rover_->mission().reason();
      const mission::RoverCommand c = rover_->step(t, scout_alive_);
      position_ = t.pose.p;
      const auto& m = rover_->mission();
      cmd_out_->write(transport::encode_rover_command(o_.agent, mission_id_, tick, t.now_s, c,
                                                      m.done(), m.plan_certificate_seq()));
      if (m.state() != before || m.plans() != plans_seen_ || tick % 10 == 0) {
        if (m.state() != before) report_transition(before, reason_before);
        plans_seen_ = m.plans();
        publish_status();
      }
    }
  }

  // Events for a state change; staleness is RoverMission's (sim time), reported here.
  void report_transition(mission::RoverState before, const std::string& reason_before) {
    const auto& m = rover_->mission();
    events_.publish(msg::SEVERITY_INFO, msg::EVENT_ROVER_STATE,
                    std::string(mission::to_string(before)) + " -> " +
                        mission::to_string(m.state()) +
                        (m.reason().empty() ? "" : " (" + m.reason() + ")"),
                    sim_time_ns_);
    if (m.state() == mission::RoverState::kHold && m.reason() == "certificate stale") {
      events_.publish(msg::SEVERITY_WARN, msg::EVENT_CERTIFICATE_STALE,
                      "no new certificate for " + std::to_string(m.params().stale_after_s) +
                          " s of sim time (latest seq " +
                          std::to_string(latest_ ? latest_->claim.seq : 0) + "); holding",
                      sim_time_ns_);
    } else if (before == mission::RoverState::kHold && reason_before == "certificate stale") {
      events_.publish(msg::SEVERITY_INFO, msg::EVENT_CERTIFICATE_FRESH,
                      "the certificate is current again (seq " +
                          std::to_string(latest_ ? latest_->claim.seq : 0) + ")",
                      sim_time_ns_);
    }
  }

  void publish_status() {
    msg::MissionStatus st;
    msg::RoverPlan p;
    if (rover_) {
      st = transport::encode_rover_status(rover_->mission(), position_);
      p = transport::encode_rover_plan(rover_->mission());
    } else {
      // Without a rover section it only validates and holds.
      st.state(latest_ ? msg::MODE_HOLD : msg::MODE_WAIT);
      st.detail(!scout_seen_    ? "waiting for the scout"
                : !scout_alive_ ? "scout lost"
                : !latest_      ? "no certificate yet"
                                : "no rover section: holding");
      st.distance_to_goal_m(-1.0);
      p.status(msg::PLAN_HOLD);
      p.certificate_seq(latest_ ? latest_->claim.seq : 0);
    }
    if (error_) {
      st.state(msg::MODE_ERROR);
      st.detail("internal error; stopped with a zero command");
    }
    st.agent_id(o_.agent);
    st.header(transport::make_header(mission_id_, ++status_seq_, sim_time_ns_));
    st.iteration(latest_ ? latest_->claim.iteration : 0);
    st.certified_area_m2(latest_ ? static_cast<double>(latest_->safe_count) * grid_.resolution() *
                                       grid_.resolution()
                                 : 0.0);
    st.error_code(scout_alive_ ? 0 : 1);
    st.rejected_messages(rejected_);
    status_out_.write(st);
    p.agent_id(o_.agent);
    p.header(transport::make_header(mission_id_, status_seq_, sim_time_ns_));
    plan_out_.write(p);
  }

  Options o_;
  std::string mission_id_;
  core::Grid grid_;
  transport::CertificateIntake intake_;
  transport::Participant participant_;
  transport::Reader<msg::SafeRegion> region_in_;
  transport::Reader<msg::MissionStatus> sim_status_in_;
  transport::Writer<msg::MissionStatus> status_out_;
  transport::Writer<msg::RoverPlan> plan_out_;
  transport::EventPublisher events_;
  transport::WaitSet waitset_;
  std::shared_ptr<const mission::AcceptedCertificate> latest_;
  std::optional<mission::RoverAgent> rover_;
  std::unique_ptr<transport::Reader<msg::AgentState>> state_in_;
  std::unique_ptr<transport::Writer<msg::VelocityCommand>> cmd_out_;
  transport::LockstepInbox<msg::AgentState> pending_{
      transport::LockstepInbox<msg::AgentState>::Bound::kWindow};
  int plans_seen_ = 0;
  core::Vec2 position_;
  Clock::time_point started_ = Clock::now();
  bool scout_alive_ = false, scout_seen_ = false, error_ = false;
  std::uint64_t rejected_ = 0, status_seq_ = 0, sim_time_ns_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "saegt-rover: the rover over DDS (validates certificates; with a rover: section it plans "
      "with OMPL and drives)"};
  Options o;
  app.add_option("--scenario", o.scenario_file, "scenario YAML")->required();
  app.add_option("--seed", o.seed, "override the scenario's seed");
  app.add_option("--agent", o.agent, "this rover's agent id");
  app.add_option("--scout", o.scout, "the scout whose certificates it follows");
  app.add_option("--fault-at-tick", o.fault_at_tick,
                 "fault injection: throw an internal error at this lockstep tick (tests)")
      ->group("");  // hidden
  bool stay = false;
  app.add_flag("--stay", stay, "keep running after the simulator reports the mission's end");
  if (const auto code = service_cli::parse(app, argc, argv, "saegt-rover")) return *code;
  o.exit_with_sim = !stay;
  transport::install_stop_handlers();
  try {
    const scenario::Scenario s = scenario::load_scenario(o.scenario_file, o.seed);
    RoverNode node(s, o);
    return node.run();
  } catch (const core::ConfigError& e) {
    std::cerr << "saegt-rover: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "saegt-rover: " << e.what() << "\n";
    return 1;
  }
}
