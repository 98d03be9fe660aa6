// saegt-scout: the scout (mission::ScoutAgent, the same class `saegt mission` runs) over DDS.
// Lockstep with saegt-sim: for every tick it takes the scout's AgentState (and the readings
// announced with it), runs one control period and answers with a VelocityCommand carrying the
// same seq. After every SAEGT time step it publishes the certificate, the frontier, the subgoal,
// the changed map tiles and its status. A scout started while a mission is under way replays the
// simulator's history (ScoutHistory) and rejoins. It never crashes on a bad message; an internal
// error stops it safely (event, ERROR status, zero command, exit 3); so does the loss of the
// simulator before the end (event sim_lost, STOPPED status, zero command, exit 4). Every event is
// also a log line; under systemd it notifies readiness and kicks the watchdog from its loop.
#include <CLI/CLI.hpp>
#include <chrono>
#include <iostream>

#include "codec.hpp"
#include "exit_codes.hpp"
#include "fatal_signal.hpp"
#include "intake.hpp"
#include "log_option.hpp"
#include "parse.hpp"
#include "protocol.hpp"
#include "saegt/mission/agent_link.hpp"
#include "saegt/mission/scout_agent.hpp"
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
template <typename M>
using Inbox = transport::LockstepInbox<M>;

class ScoutNode : transport::Node {
 public:
  ScoutNode(const scenario::Scenario& s, const std::string& agent_id, double linger_s,
            transport::DeltaParams deltas, const std::optional<security::Credentials>& security)
      : Node("saegt-scout", agent_id, scenario::mission_id(s), security),
        s_(s),
        linger_s_(linger_s),
        grid_(s.grid),
        index_(s.scout_index(agent_id, "--agent")),
        scout_(grid_, s.scout_params(index_), s.initial_safe, s.start_of_scout(index_),
               s.control_dt),
        state_in_(participant, topics::state(agent), Role::kStream),
        meas_in_(participant, topics::measurement(agent), Role::kStream),
        history_in_(participant, topics::history(agent), Role::kCertificate),
        sim_status_in_(participant, topics::status("sim"), Role::kStream),
        cmd_out_(participant, topics::cmd_vel(agent), Role::kStream),
        region_out_(participant, topics::safe_region(agent), Role::kCertificate),
        delta_out_(participant, topics::safe_region_delta(agent), Role::kStream),
        deltas_(deltas),
        map_out_(participant, topics::map(agent), Role::kStream),
        frontier_out_(participant, topics::frontier(agent), Role::kStream),
        subgoal_out_(participant, topics::subgoal(agent), Role::kStream),
        status_out_(participant, topics::status(agent), Role::kStream) {
    waitset_.attach(state_in_);
    waitset_.attach(meas_in_);
    waitset_.attach(sim_status_in_);
  }

  int run() {
    event(msg::SEVERITY_INFO, msg::EVENT_STARTED, "scout ready for mission " + mission_id);
    publish_status(msg::MODE_EXPLORE);
    notify::ready("scout " + agent + " ready for mission " + mission_id);
    bool finished = false;
    auto finished_at = Clock::now();
    while (!transport::stop_requested()) {
      waitset_.wait(std::chrono::milliseconds(50));
      poll();
      drain();
      if (sim_done_) {
        linger(linger_s_);  // the final certificate stays available to late joiners
        break;
      }
      // The simulator's writers (status, state, measurements), once alive, lost liveliness
      // (lease 1 s) before it reported the end: its process is gone or frozen. All three,
      // because Fast DDS may never count one of them alive (transport::any_writer_alive).
      const bool sim_lost =
          sim_.observe(transport::any_writer_alive(sim_status_in_, state_in_, meas_in_)) ==
          mission::LivelinessWatch::Change::kLost;
      if (finished) {
        // Stay (the rover may still drive on the final certificate, and needs this process
        // alive) until the sim reports the end or disappears.
        if (sim_lost || (sim_.seen() && !sim_.alive()) ||
            Clock::now() - finished_at > std::chrono::hours(1)) {
          break;
        }
        continue;
      }
      if (sim_lost) {
        // No tick comes without it: stop safely, as on an internal error, and exit 4.
        event(msg::SEVERITY_ERROR, msg::EVENT_SIM_LOST,
              "the simulator lost liveliness (lease 1 s) at tick " +
                  std::to_string(scout_.next_tick()) + "; stopping with a zero command");
        last_answer(msg::MODE_STOPPED, kAckWaitSimLost);
        return service_cli::exit_code::kPeerLost;
      }
      try {
        if (scout_.next_tick() == 0 && states_.first().value_or(0) > 0) {
          rejoin();  // the mission is under way: this is a restarted scout
        }
        while (!finished && ready()) {
          finished = step();
          if (finished) finished_at = Clock::now();
        }
        answers_.repeat(cmd_out_);  // while no next tick comes (see AnswerRepeater)
      } catch (const std::exception& e) {
        // Stop safely: an error status, an event, and a final zero-velocity command.
        event(msg::SEVERITY_ERROR, msg::EVENT_INTERNAL_ERROR, e.what());
        last_answer(msg::MODE_ERROR);
        return service_cli::exit_code::kInternal;
      }
    }
    notify::stopping(transport::stop_requested() ? "stopping on a signal" : "mission ended");
    if (!finished) {
      publish_status(transport::stop_requested() ? msg::MODE_STOPPED : msg::MODE_DONE);
    }
    return transport::exit_status(service_cli::exit_code::kOk);
  }

 private:
  // A stopping scout's last word: the status `mode` and a final zero-velocity command.
  void last_answer(msg::AgentMode mode,
                   std::chrono::milliseconds ack_wait = std::chrono::milliseconds(1000)) {
    publish_status(mode);
    mission::ScoutAnswer stop;
    stop.done = true;
    stop.certificate_seq = scout_.certificate_seq();
    last_word(&cmd_out_,
              transport::encode_answer(agent, mission_id, scout_.next_tick(),
                                       transport::to_seconds(sim_time_ns), stop),
              status_out_, ack_wait);
  }

  template <typename M>
  void buffer(Inbox<M>& inbox, const M& m, const std::string& what) {
    if (const auto why = inbox.put(m.header().seq(), m, what)) {
      reject(msg::EVENT_INPUT_REJECTED, *why);
    }
  }

  void drain() {
    transport::take_into(state_in_, *this, states_, "state", [&](const msg::AgentState& st) {
      return st.agent_id() != agent ? std::optional<std::string>("state of agent " + st.agent_id())
                                    : transport::invalid_state(st, grid_);
    });
    transport::take_into(meas_in_, *this, readings_, "measurement", [&](const msg::Measurement& m) {
      return transport::invalid_readings(m, grid_);
    });
    std::vector<transport::Sample<msg::MissionStatus>> sim;
    sim_status_in_.take(sim);
    sim_done_ = sim_done_ || transport::reports_done(sim, mission_id);
  }

  bool ready() const {
    const msg::AgentState* st = states_.find(states_.next());
    return st != nullptr && (st->pending_measurements() == 0 || readings_.find(states_.next()));
  }

  // Rejoins once the simulator's history of this agent (for a tick it has a state of) arrived.
  void rejoin() {
    std::vector<transport::Sample<msg::ScoutHistory>> histories;
    history_in_.take(histories);
    for (const auto& h : histories) {
      if (h.data.header().mission_id() != mission_id || h.data.header().seq() < *states_.first()) {
        continue;
      }
      const mission::ScoutHistory history = transport::decode_history(h.data);
      if (const auto why = scout_.replay(history)) return reject(msg::EVENT_INPUT_REJECTED, *why);
      const std::uint64_t n = history.next_tick;
      states_.advance(n);
      readings_.advance(n);
      if (const auto it = history.readings.find(n); it != history.readings.end()) {
        mission::ScoutTick t;
        t.tick = n;
        t.readings = it->second;
        buffer(readings_, *transport::encode_scout_tick(agent, mission_id, t).readings, "history");
      }
      event(msg::SEVERITY_INFO, msg::EVENT_REJOINED,
            "replayed " + std::to_string(n) + " ticks (" +
                std::to_string(scout_.mission().iterations()) + " iterations); live from tick " +
                std::to_string(n));
      return;
    }
  }

  // One control period. Returns true when the mission is over.
  bool step() {
    const std::uint64_t k = scout_.next_tick();
    const mission::ScoutTick tick =
        transport::decode_scout_tick(*states_.find(k), readings_.find(k));
    states_.advance(k + 1);
    readings_.advance(k + 1);
    sim_time_ns = transport::to_ns(tick.now_s);
    position_ = tick.position;
    others_ = tick.others;
    const mission::ScoutAnswer a = scout_.step(tick);
    if (a.time_step) publish_time_step();
    const auto& mission = scout_.mission();
    if (a.done) {
      publish_status(msg::MODE_DONE);
      event(msg::SEVERITY_INFO, msg::EVENT_MISSION_END,
            std::string("scout finished: ") + mission::to_string(mission.outcome()) + " after " +
                std::to_string(mission.iterations()) + " iterations");
    }
    answers_.write(cmd_out_, transport::encode_answer(agent, mission_id, k, tick.now_s, a));
    if (!a.done && k % 20 == 0) publish_status(msg::MODE_EXPLORE);  // for the tools
    return a.done;
  }

  template <typename M>
  void stamp(M& m) {
    m.agent_id(agent);
    m.header(header(scout_.certificate_seq()));
  }

  void publish_time_step() {
    // The tiles whose intervals changed (all of them the first time).
    // A fleet's scouts publish the components that hold any agent (every scout the same ones).
    std::vector<core::Vec2> at{position_};
    if (s_.scout_count() > 1) {
      for (const core::AgentDisc& o : others_) at.push_back(o.position);
    }
    transport::TimeStepMessages m =
        s_.scout_count() > 1
            ? transport::encode_time_step(scout_.mission(), s_.grid, at, first_map_)
            : transport::encode_time_step(scout_.mission(), s_.grid, position_, first_map_);
    stamp(m.region);
    transport::seal(m.region);
    // A delta against the last keyframe when it is small, else a new keyframe (region_delta.hpp).
    if (const auto delta = deltas_.encode(m.region)) {
      delta_out_.write(*delta);
    } else {
      region_out_.write(m.region);
    }
    stamp(m.frontier);
    frontier_out_.write(m.frontier);
    stamp(m.subgoal);
    subgoal_out_.write(m.subgoal);
    for (msg::TraversabilityMap& tile : m.tiles) {
      stamp(tile);
      map_out_.write(tile);
    }
    first_map_ = false;
    publish_status(scout_.mission().done() ? msg::MODE_DONE : msg::MODE_EXPLORE);
  }

  void publish_status(msg::AgentMode state) {
    msg::MissionStatus st = transport::encode_scout_status(
        scout_, state, position_, grid_.resolution(), s_.scout_params(index_).explorer.goal);
    st.agent_id(agent);
    st.header(header(next_status_seq()));
    st.rejected_messages(rejected);
    status_out_.write(st);
  }

  const scenario::Scenario& s_;
  double linger_s_;
  core::Grid grid_;
  std::size_t index_;  // its fleet index
  mission::ScoutAgent scout_;
  transport::Reader<msg::AgentState> state_in_;
  transport::Reader<msg::Measurement> meas_in_;
  transport::Reader<msg::ScoutHistory> history_in_;
  transport::Reader<msg::MissionStatus> sim_status_in_;
  transport::Writer<msg::VelocityCommand> cmd_out_;
  transport::AnswerRepeater answers_;
  transport::Writer<msg::SafeRegion> region_out_;
  transport::Writer<msg::SafeRegionDelta> delta_out_;
  transport::RegionDeltaEncoder deltas_;
  transport::Writer<msg::TraversabilityMap> map_out_;
  transport::Writer<msg::Frontier> frontier_out_;
  transport::Writer<msg::Subgoal> subgoal_out_;
  transport::Writer<msg::MissionStatus> status_out_;
  transport::WaitSet waitset_;
  // Bounded by size: a restarted scout does not know the tick before it replayed the history.
  Inbox<msg::AgentState> states_{Inbox<msg::AgentState>::Bound::kSize};
  Inbox<msg::Measurement> readings_{Inbox<msg::Measurement>::Bound::kSize};
  core::Vec2 position_;
  std::vector<core::AgentDisc> others_;
  bool first_map_ = true, sim_done_ = false;
  mission::LivelinessWatch sim_;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"saegt-scout: the SAEGT scout over DDS (lockstep with saegt-sim)", "saegt-scout"};
  app.set_version_flag("--version", saegt::version::line("saegt-scout"));
  app.option_defaults()->always_capture_default();  // help shows every default
  app.footer(
      "Example:\n"
      "  saegt-scout --scenario /etc/saegt/scenario.yaml --security /etc/saegt/security\n"
      "Exit status: 0 done, 2 bad input, 3 internal error, 4 the simulator was lost, 128+N stopped "
      "by\n"
      "signal N. Environment: SAEGT_LOG_LEVEL, SAEGT_DDS_DOMAIN, SAEGT_DDS_PROFILE, "
      "SAEGT_SECURITY.\n"
      "Under systemd: Type=notify and WatchdogSec= (sd_notify).");
  std::string scenario_file, agent = "scout";
  std::optional<std::uint64_t> seed;
  double linger_s = 0.0;
  app.add_option("--scenario", scenario_file, "scenario YAML")->required();
  app.add_option("--seed", seed, "override the scenario's seed");
  app.add_option("--agent", agent, "agent id (topic prefix)");
  app.add_option("--linger", linger_s,
                 "seconds to keep serving the final certificate after the mission ends")
      ->check(CLI::NonNegativeNumber);
  std::size_t delta_bytes = transport::DeltaParams{}.max_delta_bytes;
  app.add_option("--certificate-delta-bytes", delta_bytes,
                 "largest certificate update written as a delta against the last keyframe "
                 "(saegt/<agent>/safe_region_delta); larger ones are new keyframes on "
                 "saegt/<agent>/safe_region; 0: keyframes only")
      ->check(CLI::NonNegativeNumber);
  service_cli::SecurityOption security;
  security.add_to(app);
  service_cli::LogOption log_option;
  log_option.add_to(app);
  if (const auto code = service_cli::parse(app, argc, argv, "saegt-scout")) return *code;
  transport::install_stop_handlers();
  transport::install_fatal_signal_report("saegt-scout");
  return service_cli::guarded("saegt-scout", [&] {
    log_option.start("saegt-scout");
    const scenario::Scenario s = scenario::load_scenario(scenario_file, seed);
    transport::DeltaParams deltas;
    deltas.enabled = delta_bytes > 0;
    deltas.max_delta_bytes = delta_bytes;
    return ScoutNode(s, agent, linger_s, deltas, security.resolve(agent)).run();
  });
}
