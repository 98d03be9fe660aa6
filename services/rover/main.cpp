// saegt-rover: the rover (mission::RoverAgent, the same class `saegt mission` runs) over DDS.
// It trusts a certificate only once transport::CertificateIntake (decoding, then
// mission::CertificateAcceptor) accepted it; a refused one is an event and a counter and changes
// nothing. It watches the scout's certificate writer (liveliness lease 1 s). With a `rover:`
// section it drives in lockstep with saegt-sim: every AgentState tick, once it has accepted the
// certificate the tick names, it runs one RoverAgent period (OMPL plan inside the certificate,
// follow, HOLD while the scout is lost or its certificate stale in sim time) and answers with a
// VelocityCommand of the same seq; it publishes its plan and status. Without one it holds. An
// internal error stops it safely (event, ERROR status, zero command, exit 3); so does the loss of
// the simulator (event sim_lost, STOPPED status, zero command, exit 4). A rover restarted while a
// mission runs rejoins at the tick the simulator waits for, from the pose it reports.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>

#include "codec.hpp"
#include "exit_codes.hpp"
#include "fatal_signal.hpp"
#include "intake.hpp"
#include "log_option.hpp"
#include "parse.hpp"
#include "protocol.hpp"
#include "saegt/mission/agent_link.hpp"
#include "saegt/mission/rover_agent.hpp"
#include "scenario.hpp"
#include "security_option.hpp"
#include "service.hpp"
#include "setup.hpp"
#include "topics.hpp"
#include "version.hpp"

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

class RoverNode : transport::Node {
 public:
  RoverNode(const scenario::Scenario& s, const Options& o,
            const std::optional<security::Credentials>& security)
      : Node("saegt-rover", o.agent, scenario::mission_id(s), security),
        o_(o),
        grid_(s.grid),
        sim_status_in_(participant, topics::status("sim"), Role::kStream),
        status_out_(participant, topics::status(o.agent), Role::kStream),
        plan_out_(participant, topics::plan(o.agent), Role::kStream) {
    // The certificates of the one scout (--scout), or of every scout of a fleet: they hold the
    // same certificate for a seq (docs/fleets.md); each is verified on its own, the newest used.
    std::vector<std::string> scouts{o.scout};
    if (s.scout_count() > 1) {
      scouts.clear();
      for (std::size_t i = 0; i < s.scout_count(); ++i) scouts.push_back(s.scout_name(i));
    }
    for (const std::string& id : scouts) {
      intakes_.push_back(
          std::make_unique<transport::CertificateIntake>(scenario::acceptance_params(s)));
      feeds_.push_back(std::make_unique<transport::CertificateFeed>(
          participant, id, &intakes_.back()->acceptor().params().grid));
      feeds_.back()->attach(waitset_);
    }
    waitset_.attach(sim_status_in_);
    if (s.rover) {
      rover_.emplace(s.rover_params(s.rover_index(o.agent, "--agent")), s.control_dt);
      control_dt_ = s.control_dt;
      state_in_.emplace(participant, topics::state(o.agent), Role::kStream);
      cmd_out_.emplace(participant, topics::cmd_vel(o.agent), Role::kStream);
      waitset_.attach(*state_in_);
    }
  }

  int run() {
    event(msg::SEVERITY_INFO, msg::EVENT_STARTED, "rover holding; waiting for certificates");
    notify::ready("rover " + agent + " ready for mission " + mission_id);
    auto next_status = Clock::now();
    while (!transport::stop_requested()) {
      try {
        waitset_.wait(std::chrono::milliseconds(20));
        poll();
        take_certificates();
        std::vector<transport::Sample<msg::MissionStatus>> sim;
        sim_status_in_.take(sim);
        const bool sim_done = transport::reports_done(sim, mission_id);
        sim_done_ = sim_done_ || sim_done;
        if (sim_done && o_.exit_with_sim) break;
        if (sim_lost()) return stop_without_sim();
        watch_scout();
        if (rover_) drive();
        if (cmd_out_) answers_.repeat(*cmd_out_);  // while no next tick comes
        if (Clock::now() >= next_status) {
          publish_status();
          next_status = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                           std::chrono::duration<double>(o_.status_period_s));
        }
      } catch (const std::exception& e) {
        // Stop safely, as the scout does: an event, an error status and a final zero command.
        event(msg::SEVERITY_ERROR, msg::EVENT_INTERNAL_ERROR, e.what());
        error_ = true;
        publish_status();
        last_word(cmd_out_ ? &*cmd_out_ : nullptr,
                  transport::encode_rover_command(agent, mission_id, pending_.next(),
                                                  transport::to_seconds(sim_time_ns), {}, true, 0),
                  status_out_);
        return service_cli::exit_code::kInternal;
      }
    }
    notify::stopping(transport::stop_requested() ? "stopping on a signal" : "mission ended");
    publish_status();
    return transport::exit_status(service_cli::exit_code::kOk);
  }

 private:
  void take_certificates() {
    for (std::size_t i = 0; i < feeds_.size(); ++i) take_certificates(i);
  }

  void take_certificates(std::size_t from) {
    std::vector<std::string> refused;
    // A fleet's scouts deliver the same certificate for a seq: once one is accepted, the others'
    // deltas up to it are not rebuilt or verified again (they could not replace it). Their
    // keyframes still are, so each scout's feed keeps its own verified base.
    if (latest_) feeds_[from]->hold(latest_->claim.seq);
    feeds_[from]->take(
        [&](const msg::SafeRegion& r) {
          std::string why;
          const double wall_s = std::chrono::duration<double>(Clock::now() - started_).count();
          auto accepted = intakes_[from]->offer(r, wall_s, why);
          if (!accepted) {
            reject(msg::EVENT_CERTIFICATE_REJECTED, why);
            return false;
          }
          last_accepted_ = Clock::now();
          // A fleet's other scouts deliver the same certificate for a seq: the first one counts.
          if (latest_ && accepted->claim.seq <= latest_->claim.seq) return true;
          latest_ = std::move(accepted);
          if (rover_ && !rover_->mission().done()) {
            // An immutable snapshot, swapped whole; the planner reads it only between plans.
            rover_->offer(mission::rover_certificate(
                rover_->mission().params(), latest_->claim.polygons, latest_->claim.seq,
                transport::to_seconds(latest_->claim.sim_time_ns)));
          }
          return true;
        },
        refused);
    for (const std::string& why : refused) reject(msg::EVENT_CERTIFICATE_REJECTED, why);
  }

  // The simulator is lost when its writers this rover reads (status; state, with a rover), once
  // alive, lose liveliness (lease 1 s) before it reported the mission's end: its process is
  // gone or frozen. Both writers, because Fast DDS may never count one of them alive.
  bool sim_lost() {
    const bool alive = state_in_ ? transport::any_writer_alive(sim_status_in_, *state_in_)
                                 : transport::any_writer_alive(sim_status_in_);
    return sim_.observe(alive) == mission::LivelinessWatch::Change::kLost && !sim_done_;
  }

  // Without the simulator no tick comes: stop safely (an event, a STOPPED status and a final zero
  // command) and exit 4, as the scout does.
  int stop_without_sim() {
    event(msg::SEVERITY_ERROR, msg::EVENT_SIM_LOST,
          "the simulator lost liveliness (lease 1 s) at tick " + std::to_string(pending_.next()) +
              "; stopping with a zero command");
    sim_lost_ = true;
    publish_status();
    last_word(cmd_out_ ? &*cmd_out_ : nullptr,
              transport::encode_rover_command(agent, mission_id, pending_.next(),
                                              transport::to_seconds(sim_time_ns), {}, true, 0),
              status_out_, kAckWaitSimLost);
    return service_cli::exit_code::kPeerLost;
  }

  void watch_scout() {
    using Change = mission::LivelinessWatch::Change;
    // Alive: its writer's liveliness is asserted, or it delivered an accepted certificate within
    // the lease (a write asserts AUTOMATIC liveliness; under DDS Security the liveliness status
    // itself can lag the first data by the handshake of the secure liveliness endpoints).
    const bool recent = last_accepted_ && Clock::now() - *last_accepted_ < std::chrono::seconds(1);
    bool alive = recent;
    for (const auto& f : feeds_) alive = alive || f->writers_alive();
    const Change c = scout_.observe(alive);
    if (c == Change::kBack) {
      event(msg::SEVERITY_INFO, msg::EVENT_SCOUT_BACK,
            "the scout's certificate writer is alive again");
    } else if (c == Change::kLost) {
      event(msg::SEVERITY_ERROR, msg::EVENT_SCOUT_LOST,
            "the scout's certificate writer lost liveliness (lease 1 s); holding");
    }
  }

  // Lockstep: one RoverAgent period per AgentState tick, in order, each once the certificate it
  // names has been accepted.
  void drive() {
    std::vector<transport::Sample<msg::AgentState>> got;
    state_in_->take(got);
    const auto invalid = [&](const msg::AgentState& st) {
      return st.agent_id() != agent ? std::optional<std::string>("state of agent " + st.agent_id())
                                    : transport::invalid_state(st, grid_);
    };
    if (!answered_) rejoin(got, invalid);
    transport::put_into(got, *this, pending_, "state", invalid);
    while (const msg::AgentState* st = pending_.find(pending_.next())) {
      const mission::RoverTick t = transport::decode_rover_tick(*st);
      // The certificate the tick names is on the way; wait for it, unless the scout, once
      // heard, is lost here (a partition: the simulator still hears it, this rover does not).
      // Then the period runs at once, and RoverAgent holds with a zero command: waiting would
      // leave the simulator without an answer.
      const bool cut_off = scout_.seen() && !scout_.alive();
      if (!rover_->ready(t) && !cut_off) break;
      pending_.advance(t.tick + 1);
      if (o_.fault_at_tick && t.tick == *o_.fault_at_tick) {
        throw std::runtime_error("injected fault at tick " + std::to_string(t.tick));
      }
      sim_time_ns = transport::to_ns(t.now_s);
      const auto& m = rover_->mission();
      const mission::RoverCommand c = rover_->step(t, scout_.alive());
      position_ = t.pose.p;
      answers_.write(*cmd_out_,
                     transport::encode_rover_command(agent, mission_id, t.tick, t.now_s, c,
                                                     m.done(), m.plan_certificate_seq()));
      answered_ = true;
      if (const auto& tr = rover_->transition()) report(*tr);
      if (rover_->transition() || m.plans() != plans_seen_ || t.tick % 10 == 0) {
        plans_seen_ = m.plans();
        publish_status();
      }
    }
  }

  // A rover that has not answered a tick yet serves from the newest valid state it got: the
  // simulator waits for the answer to that tick, so a rover restarted while a mission runs
  // rejoins there, from the pose the simulator reports (its state history of 8 holds older
  // ticks, whose answers it would drop). At a mission's start that state is tick 0. Only a state
  // whose sim time is its tick's (tick * control period, as the World steps) may move it: a state
  // numbered far ahead with another time is refused by the lockstep window as before.
  template <typename Invalid>
  void rejoin(const std::vector<transport::Sample<msg::AgentState>>& got, Invalid&& invalid) {
    std::optional<std::uint64_t> newest;
    const auto dt_ns = static_cast<std::uint64_t>(std::llround(control_dt_ * 1e9));
    for (const auto& s : got) {
      if (s.data.header().mission_id() != mission_id || invalid(s.data)) continue;
      const std::uint64_t seq = s.data.header().seq(), t_ns = s.data.header().sim_time_ns();
      if (dt_ns == 0 || seq > t_ns / dt_ns + 1) continue;  // no overflow below
      const std::uint64_t expected = seq * dt_ns;
      if ((t_ns > expected ? t_ns - expected : expected - t_ns) > dt_ns / 2) continue;
      newest = std::max(newest.value_or(0), seq);
    }
    if (!newest || *newest <= pending_.next()) return;
    pending_.advance(*newest);
    event(msg::SEVERITY_INFO, msg::EVENT_REJOINED,
          "rover rejoined the mission at tick " + std::to_string(*newest));
    log::info("rejoined the mission at tick " + std::to_string(*newest));
  }

  // Events for a state change; staleness is RoverMission's (sim time), reported here.
  void report(const mission::RoverTransition& tr) {
    event(msg::SEVERITY_INFO, msg::EVENT_ROVER_STATE, tr.text);
    const std::string seq = std::to_string(latest_ ? latest_->claim.seq : 0);
    if (tr.became_stale) {
      event(msg::SEVERITY_WARN, msg::EVENT_CERTIFICATE_STALE,
            "no new certificate for " + std::to_string(rover_->mission().params().stale_after_s) +
                " s of sim time (latest seq " + seq + "); holding");
    } else if (tr.became_fresh) {
      event(msg::SEVERITY_INFO, msg::EVENT_CERTIFICATE_FRESH,
            "the certificate is current again (seq " + seq + ")");
    }
  }

  void publish_status() {
    msg::MissionStatus st;
    msg::RoverPlan p;
    if (rover_) {
      st = transport::encode_rover_status(rover_->mission(), position_);
      p = transport::encode_rover_plan(rover_->mission());
    } else {  // without a rover section it only validates and holds
      st.state(latest_ ? msg::MODE_HOLD : msg::MODE_WAIT);
      st.detail(!scout_.seen()    ? "waiting for the scout"
                : !scout_.alive() ? "scout lost"
                : !latest_        ? "no certificate yet"
                                  : "no rover section: holding");
      st.distance_to_goal_m(-1.0);
      p.status(msg::PLAN_HOLD);
      p.certificate_seq(latest_ ? latest_->claim.seq : 0);
    }
    if (error_) {
      st.state(msg::MODE_ERROR);
      st.detail("internal error; stopped with a zero command");
    } else if (sim_lost_) {
      st.state(msg::MODE_STOPPED);
      st.detail("simulator lost; stopped with a zero command");
    }
    const double cell = grid_.resolution() * grid_.resolution();
    st.agent_id(agent);
    st.header(header(next_status_seq()));
    st.iteration(latest_ ? latest_->claim.iteration : 0);
    st.certified_area_m2(latest_ ? static_cast<double>(latest_->safe_count) * cell : 0.0);
    st.error_code(scout_.alive() ? 0 : 1);
    st.rejected_messages(rejected);
    status_out_.write(st);
    p.agent_id(agent);
    p.header(st.header());
    plan_out_.write(p);
  }

  Options o_;
  core::Grid grid_;
  std::vector<std::unique_ptr<transport::CertificateIntake>> intakes_;
  std::vector<std::unique_ptr<transport::CertificateFeed>> feeds_;
  transport::Reader<msg::MissionStatus> sim_status_in_;
  transport::Writer<msg::MissionStatus> status_out_;
  transport::Writer<msg::RoverPlan> plan_out_;
  std::optional<transport::Reader<msg::AgentState>> state_in_;
  std::optional<transport::Writer<msg::VelocityCommand>> cmd_out_;
  transport::AnswerRepeater answers_;
  transport::WaitSet waitset_;
  std::shared_ptr<const mission::AcceptedCertificate> latest_;
  std::optional<mission::RoverAgent> rover_;
  transport::LockstepInbox<msg::AgentState> pending_{
      transport::LockstepInbox<msg::AgentState>::Bound::kWindow};
  mission::LivelinessWatch scout_, sim_;
  bool sim_done_ = false, sim_lost_ = false;
  bool answered_ = false;  // a command for some tick was sent
  double control_dt_ = 0.0;
  int plans_seen_ = 0;
  core::Vec2 position_;
  Clock::time_point started_ = Clock::now();
  std::optional<Clock::time_point> last_accepted_;
  bool error_ = false;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "saegt-rover: the rover over DDS (validates certificates; with a rover: section it plans "
      "with OMPL and drives)",
      "saegt-rover"};
  app.set_version_flag("--version", saegt::version::line("saegt-rover"));
  app.option_defaults()->always_capture_default();  // help shows every default
  app.footer(
      "Example:\n"
      "  saegt-rover --scenario /etc/saegt/scenario.yaml --security /etc/saegt/security\n"
      "Exit status: 0 done, 2 bad input, 3 internal error, 4 the simulator was lost, 128+N stopped "
      "by\n"
      "signal N. Environment: SAEGT_LOG_LEVEL, SAEGT_DDS_DOMAIN, SAEGT_DDS_PROFILE, "
      "SAEGT_SECURITY.\n"
      "Under systemd: Type=notify and WatchdogSec= (sd_notify).");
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
  service_cli::SecurityOption security;
  security.add_to(app);
  service_cli::LogOption log_option;
  log_option.add_to(app);
  if (const auto code = service_cli::parse(app, argc, argv, "saegt-rover")) return *code;
  o.exit_with_sim = !stay;
  transport::install_stop_handlers();
  transport::install_fatal_signal_report("saegt-rover");
  return service_cli::guarded("saegt-rover", [&] {
    log_option.start("saegt-rover");
    const scenario::Scenario s = scenario::load_scenario(o.scenario_file, o.seed);
    return RoverNode(s, o, security.resolve(o.agent)).run();
  });
}
