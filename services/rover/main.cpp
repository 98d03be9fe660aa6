// saegt-rover: the rover over DDS. It subscribes to the scout's certificates and the mission
// goal, decodes every certificate (codec.hpp) and trusts it only when
// mission::CertificateAcceptor accepts it (polygons inside the discs, decided exactly, among
// other rules); a refused one is an event and a counter and changes nothing. It watches the
// scout's liveliness (lease 1 s), reporting losing and regaining it. It never crashes on a bad
// message; an internal error stops it safely (event, ERROR status, zero command, exit 1).
// With a `rover:` section in the scenario it drives: lockstep with saegt-sim, every tick it takes
// its AgentState, runs common/mission's RoverMission (plan with OMPL inside the certificate,
// follow, HOLD while the scout is lost or its certificate stale) and answers with a
// VelocityCommand of the same seq; it publishes its plan and status. Without one it holds.
#include <CLI/CLI.hpp>
#include <chrono>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>

#include "codec.hpp"
#include "parse.hpp"
#include "record.hpp"
#include "saegt/core/error.hpp"
#include "saegt/mission/certificate_acceptance.hpp"
#include "saegt/mission/rover_mission.hpp"
#include "scenario.hpp"
#include "service.hpp"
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
  double stale_after_s = 5.0;
  double status_period_s = 0.25;
  bool exit_with_sim = true;
  std::optional<std::uint64_t> fault_at_tick;  // fault injection for tests
};

class RoverNode {
 public:
  RoverNode(const scenario::Scenario& s, const Options& o)
      : o_(o),
        mission_id_(record::mission_id(s)),
        grid_params_(s.grid),
        dt_init_(s.control_dt),
        grid_(s.grid),
        acceptor_(mission::AcceptanceParams{
            record::mission_id(s), s.grid, s.scout.explorer.safety.h,
            s.scout.explorer.safety.lipschitz, s.scout.explorer.safety.beta}),
        participant_(transport::ParticipantOptions::named("saegt-rover")),
        region_in_(participant_, topics::safe_region(o.scout), Role::kCertificate),
        goal_in_(participant_, topics::kGoal, Role::kCertificate),
        sim_status_in_(participant_, topics::status("sim"), Role::kStream),
        status_out_(participant_, topics::status(o.agent), Role::kStream),
        plan_out_(participant_, topics::plan(o.agent), Role::kStream),
        events_(participant_, o.agent, mission_id_) {
    waitset_.attach(region_in_);
    waitset_.attach(goal_in_);
    waitset_.attach(sim_status_in_);
    if (s.rover) {
      rover_.emplace(*s.rover);
      state_in_ = std::make_unique<transport::Reader<msg::AgentState>>(
          participant_, topics::state(o.agent), Role::kStream);
      scout_status_in_ = std::make_unique<transport::Reader<msg::MissionStatus>>(
          participant_, topics::status(o.scout), Role::kStream);
      cmd_out_ = std::make_unique<transport::Writer<msg::VelocityCommand>>(
          participant_, topics::cmd_vel(o.agent), Role::kStream);
      waitset_.attach(*state_in_);
      waitset_.attach(*scout_status_in_);
    }
  }

  int run() {
    events_.publish("info", "started", "rover holding; waiting for certificates");
    auto next_status = Clock::now();
    while (!transport::stop_requested()) {
      try {
        waitset_.wait(std::chrono::milliseconds(20));
        take_certificates();
        take_goal();
        if (take_sim_done() && o_.exit_with_sim) break;
        watch_scout();
        if (rover_) drive();
        if (Clock::now() >= next_status) {
          publish_status();
          next_status = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                           std::chrono::duration<double>(o_.status_period_s));
        }
      } catch (const std::exception& e) {
        // Stop safely, as the scout does: an event, an error status and a final zero command.
        events_.publish("error", "internal_error", e.what(), sim_time_ns_);
        std::cerr << "saegt-rover: internal error: " << e.what() << "\n";
        error_ = true;
        publish_status();
        if (cmd_out_) {
          msg::VelocityCommand out;
          out.agent_id(o_.agent);
          out.header(transport::make_header(mission_id_, tick_, sim_time_ns_));
          out.done(true);
          cmd_out_->write(out);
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
  void reject(const std::string& why) {
    ++rejected_;
    events_.publish("warn", "certificate_rejected", why, sim_time_ns_);
    std::cerr << "saegt-rover: certificate rejected: " << why << "\n";
  }

  // Every certificate passes mission::CertificateAcceptor (mission id, grid, parameters, order,
  // growth, rings, polygons inside the discs) before anything uses it; a refused one changes
  // nothing.
  void take_certificates() {
    regions_.clear();
    region_in_.take(regions_);
    for (const auto& r : regions_) {
      std::string why;
      auto claim = transport::decode_safe_region(r.data, &grid_params_, why);
      if (!claim) {
        reject(why);
        continue;
      }
      const mission::Verdict v = acceptor_.offer(std::move(*claim), wall_s());
      if (!v) {
        reject(v.rejection->text());
        continue;
      }
      // An immutable snapshot, swapped whole; the planner reads it only between plans.
      latest_ = v.accepted;
      if (rover_) {
        rover_cert_ =
            mission::rover_certificate(*rover_params(), latest_->claim.polygons, latest_->claim.seq,
                                       static_cast<double>(latest_->claim.sim_time_ns) * 1e-9);
      }
      sim_time_ns_ = latest_->claim.sim_time_ns;
      if (stale_reported_) {
        stale_reported_ = false;
        events_.publish(
            "info", "certificate_fresh",
            "certificates arrive again (seq " + std::to_string(latest_->claim.seq) + ")",
            sim_time_ns_);
      }
    }
  }

  double wall_s() const { return std::chrono::duration<double>(Clock::now() - started_).count(); }

  void take_goal() {
    goals_.clear();
    goal_in_.take(goals_);
    for (const auto& g : goals_) {
      const auto& m = g.data;
      if (m.header().mission_id() != mission_id_) continue;
      if (m.has_goal() && (!std::isfinite(m.goal().x()) || !std::isfinite(m.goal().y()) ||
                           !grid_.cell_of({m.goal().x(), m.goal().y()}))) {
        ++rejected_;
        events_.publish("warn", "goal_rejected", "goal: not a finite point inside the grid");
        continue;
      }
      goal_ = m;
    }
  }

  bool take_sim_done() {
    sim_.clear();
    sim_status_in_.take(sim_);
    for (const auto& s : sim_) {
      if (s.data.header().mission_id() == mission_id_ && s.data.state() == "DONE") return true;
    }
    return false;
  }

  void watch_scout() {
    const transport::WriterStatus w = region_in_.writers();
    const bool alive = w.alive > 0;
    if (alive && !scout_alive_) {
      if (scout_seen_) {
        events_.publish("info", "scout_back", "the scout's certificate writer is alive again",
                        sim_time_ns_);
      }
      scout_seen_ = true;
    } else if (!alive && scout_alive_) {
      ++scout_lost_;
      events_.publish("error", "scout_lost",
                      "the scout's certificate writer lost liveliness (lease 1 s); holding",
                      sim_time_ns_);
      std::cerr << "saegt-rover: scout lost; holding\n";
    }
    scout_alive_ = alive;
    if (scout_alive_ && latest_ && !stale_reported_ &&
        *acceptor_.age(wall_s()) > o_.stale_after_s) {
      stale_reported_ = true;
      events_.publish("warn", "certificate_stale",
                      "no new certificate for " + std::to_string(o_.stale_after_s) +
                          " s (latest seq " + std::to_string(latest_->claim.seq) + ")",
                      sim_time_ns_);
    }
  }

  const mission::RoverParams* rover_params() const { return rover_ ? &rover_->params() : nullptr; }

  // Lockstep: one RoverMission period per AgentState tick, in order.
  void drive() {
    states_.clear();
    state_in_->take(states_);
    for (const auto& st : states_) {
      const auto& m = st.data;
      if (m.header().mission_id() != mission_id_ || m.agent_id() != o_.agent) continue;
      if (!std::isfinite(m.x()) || !std::isfinite(m.y()) || !std::isfinite(m.heading())) {
        ++rejected_;
        events_.publish("warn", "input_rejected", "state: non-finite pose", sim_time_ns_);
        continue;
      }
      if (!transport::in_lockstep_window(m.header().seq(), tick_)) {
        if (m.header().seq() >= tick_) {
          ++rejected_;
          events_.publish("warn", "input_rejected",
                          "state: header.seq " + std::to_string(m.header().seq()) +
                              " is more than " + std::to_string(transport::kLockstepWindow) +
                              " ticks ahead of tick " + std::to_string(tick_),
                          sim_time_ns_);
        }
        continue;
      }
      pending_[m.header().seq()] = m;
    }
    scout_statuses_.clear();
    scout_status_in_->take(scout_statuses_);
    for (const auto& st : scout_statuses_) {
      if (st.data.header().mission_id() != mission_id_) continue;
      confirmed_s_ =
          std::max(confirmed_s_, static_cast<double>(st.data.header().sim_time_ns()) * 1e-9);
      if (st.data.state() == "DONE") scout_done_ = true;
    }
    while (true) {
      const auto it = pending_.find(tick_);
      if (it == pending_.end()) break;
      const msg::AgentState st = it->second;
      pending_.erase(pending_.begin(), pending_.upper_bound(tick_));
      if (o_.fault_at_tick && tick_ == *o_.fault_at_tick) {
        throw std::runtime_error("injected fault at tick " + std::to_string(tick_));
      }
      sim_time_ns_ = st.header().sim_time_ns();
      mission::RoverInputs in;
      in.pose = {{st.x(), st.y()}, st.heading()};
      in.now_s = static_cast<double>(sim_time_ns_) * 1e-9;
      in.scout_alive = scout_alive_;  // a lost scout means HOLD, even after it finished
      in.certificate = rover_cert_;
      in.certificate_final = scout_done_;
      if (confirmed_s_ > -1.0) in.confirmed_s = confirmed_s_;
      const auto before = rover_->state();
      const mission::RoverCommand c = rover_->tick(in, dt_init_);
      position_ = in.pose.p;
      msg::VelocityCommand out;
      out.agent_id(o_.agent);
      out.header(transport::make_header(mission_id_, tick_, sim_time_ns_));
      out.vx(c.v);
      out.omega(c.omega);
      out.done(rover_->done());
      out.certificate_seq(rover_->plan_certificate_seq());
      cmd_out_->write(out);
      if (rover_->state() != before || rover_->plans() != plans_seen_ || tick_ % 10 == 0) {
        if (rover_->state() != before) {
          events_.publish("info", "rover_state",
                          std::string(mission::to_string(before)) + " -> " +
                              mission::to_string(rover_->state()) +
                              (rover_->reason().empty() ? "" : " (" + rover_->reason() + ")"),
                          sim_time_ns_);
        }
        plans_seen_ = rover_->plans();
        publish_status();
      }
      ++tick_;
    }
  }

  std::string hold_reason() const {
    if (!scout_seen_) return "waiting for the scout";
    if (!scout_alive_) return "scout lost";
    if (!latest_) return "no certificate yet";
    if (stale_reported_) return "certificate stale";
    return "planning not available yet";
  }

  void publish_status() {
    msg::MissionStatus st;
    st.agent_id(o_.agent);
    st.header(transport::make_header(mission_id_, ++status_seq_, sim_time_ns_));
    if (error_) {
      st.state("ERROR");
      st.outcome("internal error; stopped with a zero command");
    } else if (rover_) {
      st.state(mission::to_string(rover_->state()));
      st.outcome(rover_->reason());
      st.plans(static_cast<std::uint32_t>(rover_->plans()));
      st.replans(static_cast<std::uint32_t>(rover_->replans()));
      st.holds(static_cast<std::uint32_t>(rover_->holds()));
      st.shield_activations(rover_->shielded_periods());
      st.x(position_.x);
      st.y(position_.y);
    } else {
      st.state(latest_ ? "HOLD" : "WAIT");
      st.outcome(hold_reason());
    }
    st.iteration(latest_ ? latest_->claim.iteration : 0);
    st.certified_area_m2(latest_ ? static_cast<double>(latest_->safe_count) * grid_.resolution() *
                                       grid_.resolution()
                                 : 0.0);
    st.distance_to_goal_m(rover_ ? (position_ - rover_->params().goal).norm() : -1.0);
    st.error_code(scout_alive_ ? 0 : 1);
    st.rejected_messages(rejected_);
    status_out_.write(st);

    msg::RoverPlan p;
    p.agent_id(o_.agent);
    p.header(transport::make_header(mission_id_, status_seq_, sim_time_ns_));
    if (rover_) {
      p.status(rover_->plans() == 0 ? "NONE" : planning::to_string(rover_->last_status()));
      p.certificate_seq(rover_->plan_certificate_seq());
      for (const core::Vec2& q : rover_->plan()) {
        msg::Point2 pt;
        pt.x(q.x);
        pt.y(q.y);
        p.path().push_back(pt);
      }
    } else {
      p.status("HOLD");
      p.certificate_seq(latest_ ? latest_->claim.seq : 0);
    }
    plan_out_.write(p);
  }

  Options o_;
  std::string mission_id_;
  core::GridParams grid_params_;
  double dt_init_;
  core::Grid grid_;
  mission::CertificateAcceptor acceptor_;
  transport::Participant participant_;
  transport::Reader<msg::SafeRegion> region_in_;
  transport::Reader<msg::MissionGoal> goal_in_;
  transport::Reader<msg::MissionStatus> sim_status_in_;
  transport::Writer<msg::MissionStatus> status_out_;
  transport::Writer<msg::RoverPlan> plan_out_;
  transport::EventPublisher events_;
  transport::WaitSet waitset_;
  std::vector<transport::Sample<msg::SafeRegion>> regions_;
  std::vector<transport::Sample<msg::MissionGoal>> goals_;
  std::vector<transport::Sample<msg::MissionStatus>> sim_;
  std::shared_ptr<const mission::AcceptedCertificate> latest_;
  std::optional<mission::RoverMission> rover_;
  std::shared_ptr<const mission::RoverCertificate> rover_cert_;
  std::unique_ptr<transport::Reader<msg::AgentState>> state_in_;
  std::unique_ptr<transport::Reader<msg::MissionStatus>> scout_status_in_;
  std::unique_ptr<transport::Writer<msg::VelocityCommand>> cmd_out_;
  std::vector<transport::Sample<msg::AgentState>> states_;
  std::vector<transport::Sample<msg::MissionStatus>> scout_statuses_;
  std::map<std::uint64_t, msg::AgentState> pending_;
  std::uint64_t tick_ = 0;
  double confirmed_s_ = -2.0;
  bool scout_done_ = false;
  int plans_seen_ = 0;
  core::Vec2 position_;
  std::optional<msg::MissionGoal> goal_;
  Clock::time_point started_ = Clock::now();
  bool scout_alive_ = false, scout_seen_ = false, stale_reported_ = false, error_ = false;
  std::uint64_t rejected_ = 0, scout_lost_ = 0, status_seq_ = 0, sim_time_ns_ = 0;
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
  app.add_option("--stale-after", o.stale_after_s,
                 "seconds without a new certificate before it counts as stale")
      ->check(CLI::PositiveNumber);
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
