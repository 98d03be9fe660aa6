// saegt-scout: the scout (mission::ScoutAgent, the same class `saegt mission` runs) over DDS.
// Lockstep with saegt-sim: for every tick it takes the scout's AgentState (and the readings
// announced with it), runs one control period and answers with a VelocityCommand carrying the
// same seq. After every SAEGT time step it publishes the certificate, the frontier, the subgoal,
// the changed map tiles and its status. A scout started while a mission is under way replays the
// simulator's history (ScoutHistory) and rejoins. It never crashes on a bad message; an internal
// error stops it safely (event, ERROR status, zero command, exit 1).
#include <CLI/CLI.hpp>
#include <chrono>
#include <iostream>
#include <iterator>
#include <map>
#include <thread>

#include "codec.hpp"
#include "intake.hpp"
#include "parse.hpp"
#include "protocol.hpp"
#include "record.hpp"
#include "saegt/core/error.hpp"
#include "saegt/mission/scout_agent.hpp"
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

class ScoutNode {
 public:
  ScoutNode(const scenario::Scenario& s, const std::string& agent, double linger_s)
      : s_(s),
        linger_s_(linger_s),
        agent_(agent),
        mission_id_(scenario::mission_id(s)),
        grid_(s.grid),
        agent_state_(grid_, s.scout, s.initial_safe, s.scout_start, s.control_dt),
        participant_(transport::ParticipantOptions::named("saegt-scout")),
        state_in_(participant_, topics::state(agent), Role::kStream),
        meas_in_(participant_, topics::measurement(agent), Role::kStream),
        history_in_(participant_, topics::history(agent), Role::kCertificate),
        sim_status_in_(participant_, topics::status("sim"), Role::kStream),
        cmd_out_(participant_, topics::cmd_vel(agent), Role::kStream),
        region_out_(participant_, topics::safe_region(agent), Role::kCertificate),
        map_out_(participant_, topics::map(agent), Role::kStream),
        frontier_out_(participant_, topics::frontier(agent), Role::kStream),
        subgoal_out_(participant_, topics::subgoal(agent), Role::kStream),
        status_out_(participant_, topics::status(agent), Role::kStream),
        events_(participant_, agent, mission_id_) {
    waitset_.attach(state_in_);
    waitset_.attach(meas_in_);
    waitset_.attach(sim_status_in_);
  }

  int run() {
    events_.publish(msg::SEVERITY_INFO, msg::EVENT_STARTED,
                    "scout ready for mission " + mission_id_);
    publish_status(msg::MODE_EXPLORE);
    bool finished = false;
    auto finished_at = Clock::now();
    while (!transport::stop_requested()) {
      waitset_.wait(std::chrono::milliseconds(50));
      drain();
      if (sim_done_) {
        // Keep the final certificate available to late joiners for --linger seconds.
        const auto until = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                              std::chrono::duration<double>(linger_s_));
        while (!transport::stop_requested() && Clock::now() < until) {
          std::this_thread::sleep_for(std::chrono::milliseconds(50));
        }
        break;
      }
      if (finished) {
        // Stay (the rover may still be driving on the final certificate, and needs this
        // process alive) until the sim reports the end or disappears.
        const transport::WriterStatus sim = sim_status_in_.writers();
        if (sim.alive > 0) sim_seen_ = true;
        if ((sim_seen_ && sim.alive == 0) || Clock::now() - finished_at > std::chrono::hours(1)) {
          break;
        }
        continue;
      }
      try {
        if (agent_state_.next_tick() == 0 && states_.first().value_or(0) > 0) {
          rejoin();  // the mission is under way: this is a restarted scout
        }
        while (!finished && ready()) {
          finished = step();
          if (finished) finished_at = Clock::now();
        }
      } catch (const std::exception& e) {
        // Stop safely: an error status, an event, and a final zero-velocity command.
        events_.publish(msg::SEVERITY_ERROR, msg::EVENT_INTERNAL_ERROR, e.what(), sim_time_ns_);
        publish_status(msg::MODE_ERROR);
        mission::ScoutAnswer stop;
        stop.done = true;
        stop.certificate_seq = agent_state_.certificate_seq();
        cmd_out_.write(
            transport::encode_answer(agent_, mission_id_, agent_state_.next_tick(), now_s(), stop));
        // The last word must arrive before the process is gone.
        cmd_out_.wait_for_acknowledgments(std::chrono::milliseconds(1000));
        status_out_.wait_for_acknowledgments(std::chrono::milliseconds(1000));
        return 1;
      }
    }
    if (!finished) {
      publish_status(transport::stop_requested() ? msg::MODE_STOPPED : msg::MODE_DONE);
    }
    return 0;
  }

 private:
  double now_s() const { return transport::to_seconds(sim_time_ns_); }

  void reject(const std::string& why) {
    ++rejected_;
    events_.publish(msg::SEVERITY_WARN, msg::EVENT_INPUT_REJECTED, why, sim_time_ns_);
  }

  bool inside(double x, double y) const {
    return std::isfinite(x) && std::isfinite(y) && grid_.cell_of({x, y}).has_value();
  }

  void drain() {
    std::vector<transport::Sample<msg::AgentState>> states;
    state_in_.take(states);
    for (const auto& st : states) {
      if (st.data.header().mission_id() != mission_id_ || st.data.agent_id() != agent_) {
        reject("foreign state sample (mission " + st.data.header().mission_id() + ")");
      } else if (!inside(st.data.x(), st.data.y())) {
        reject("state: position (" + std::to_string(st.data.x()) + ", " +
               std::to_string(st.data.y()) + ") is not a finite point inside the grid");
      } else {
        buffer(states_, st.data, "state");
      }
    }
    std::vector<transport::Sample<msg::Measurement>> meas;
    meas_in_.take(meas);
    for (const auto& m : meas) {
      if (m.data.header().mission_id() != mission_id_) continue;
      bool ok = true;
      for (const auto& r : m.data.readings()) {
        ok = ok && std::isfinite(r.value()) && inside(r.x(), r.y());
      }
      if (!ok) {
        reject("measurement with a non-finite or off-grid reading");
        continue;
      }
      buffer(readings_, m.data, "measurement");
    }
    std::vector<transport::Sample<msg::MissionStatus>> sim;
    sim_status_in_.take(sim);
    for (const auto& st : sim) {
      if (st.data.header().mission_id() == mission_id_ && st.data.state() == msg::MODE_DONE) {
        sim_done_ = true;
      }
    }
  }

  template <typename M>
  void buffer(transport::LockstepInbox<M>& inbox, const M& m, const std::string& what) {
    if (const auto why = inbox.put(m.header().seq(), m, what)) reject(*why);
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
      if (h.data.header().mission_id() != mission_id_ || h.data.header().seq() < *states_.first()) {
        continue;
      }
      const mission::ScoutHistory history = transport::decode_history(h.data);
      if (const auto why = agent_state_.replay(history)) {
        reject(*why);
        return;
      }
      const std::uint64_t n = history.next_tick;
      states_.advance(n);
      readings_.advance(n);
      if (const auto it = history.readings.find(n); it != history.readings.end()) {
        mission::ScoutTick t;
        t.tick = n;
        t.readings = it->second;
        buffer(readings_, *transport::encode_scout_tick(agent_, mission_id_, t).readings,
               "history");
      }
      events_.publish(msg::SEVERITY_INFO, msg::EVENT_REJOINED,
                      "replayed " + std::to_string(n) + " ticks (" +
                          std::to_string(agent_state_.mission().iterations()) +
                          " iterations); live from tick " + std::to_string(n),
                      sim_time_ns_);
      return;
    }
  }

  // One control period. Returns true when the mission is over.
  bool step() {
    const std::uint64_t k = agent_state_.next_tick();
    const mission::ScoutTick tick =
        transport::decode_scout_tick(*states_.find(k), readings_.find(k));
    states_.advance(k + 1);
    readings_.advance(k + 1);
    sim_time_ns_ = transport::to_ns(tick.now_s);
    position_ = tick.position;
    const mission::ScoutAnswer a = agent_state_.step(tick);
    if (a.time_step) publish_time_step();
    const auto& mission = agent_state_.mission();
    if (a.done) {
      publish_status(msg::MODE_DONE);
      events_.publish(msg::SEVERITY_INFO, msg::EVENT_MISSION_END,
                      std::string("scout finished: ") + mission::to_string(mission.outcome()) +
                          " after " + std::to_string(mission.iterations()) + " iterations",
                      sim_time_ns_);
    }
    cmd_out_.write(transport::encode_answer(agent_, mission_id_, k, now_s(), a));
    // A status every 20 ticks at least, for the tools.
    if (!a.done && k % 20 == 0) publish_status(msg::MODE_EXPLORE);
    return a.done;
  }

  template <typename M>
  void stamp(M& m) {
    m.agent_id(agent_);
    m.header(transport::make_header(mission_id_, agent_state_.certificate_seq(), sim_time_ns_));
  }

  void publish_time_step() {
    const auto& mission = agent_state_.mission();
    msg::SafeRegion region = transport::encode_safe_region(transport::certificate_content(
        mission, s_.grid, mission::published_polygons(mission, grid_, position_)));
    stamp(region);
    transport::seal(region);
    region_out_.write(region);
    msg::Frontier f = transport::encode_frontier(mission);
    stamp(f);
    frontier_out_.write(f);
    msg::Subgoal g = transport::encode_subgoal(mission);
    stamp(g);
    subgoal_out_.write(g);
    // Tiles whose intervals changed in the last update (all tiles the first time).
    for (msg::TraversabilityMap& tile : transport::encode_map_tiles(mission, s_.grid, first_map_)) {
      stamp(tile);
      map_out_.write(tile);
    }
    first_map_ = false;
    publish_status(mission.done() ? msg::MODE_DONE : msg::MODE_EXPLORE);
  }

  void publish_status(msg::AgentMode state) {
    msg::MissionStatus st = transport::encode_scout_status(
        agent_state_, state, position_, grid_.resolution(), s_.scout.explorer.goal);
    st.agent_id(agent_);
    st.header(transport::make_header(mission_id_, ++status_seq_, sim_time_ns_));
    st.rejected_messages(rejected_);
    status_out_.write(st);
  }

  const scenario::Scenario& s_;
  double linger_s_;
  std::string agent_, mission_id_;
  core::Grid grid_;
  mission::ScoutAgent agent_state_;
  transport::Participant participant_;
  transport::Reader<msg::AgentState> state_in_;
  transport::Reader<msg::Measurement> meas_in_;
  transport::Reader<msg::ScoutHistory> history_in_;
  transport::Reader<msg::MissionStatus> sim_status_in_;
  transport::Writer<msg::VelocityCommand> cmd_out_;
  transport::Writer<msg::SafeRegion> region_out_;
  transport::Writer<msg::TraversabilityMap> map_out_;
  transport::Writer<msg::Frontier> frontier_out_;
  transport::Writer<msg::Subgoal> subgoal_out_;
  transport::Writer<msg::MissionStatus> status_out_;
  transport::EventPublisher events_;
  transport::WaitSet waitset_;
  // Bounded by size: a restarted scout does not know the simulator's tick before it replayed
  // the history.
  transport::LockstepInbox<msg::AgentState> states_{
      transport::LockstepInbox<msg::AgentState>::Bound::kSize};
  transport::LockstepInbox<msg::Measurement> readings_{
      transport::LockstepInbox<msg::Measurement>::Bound::kSize};
  std::uint64_t status_seq_ = 0, sim_time_ns_ = 0, rejected_ = 0;
  core::Vec2 position_;
  bool first_map_ = true, sim_done_ = false, sim_seen_ = false;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"saegt-scout: the SAEGT scout over DDS (lockstep with saegt-sim)"};
  std::string scenario_file, agent = "scout";
  std::optional<std::uint64_t> seed;
  double linger_s = 0.0;
  app.add_option("--scenario", scenario_file, "scenario YAML")->required();
  app.add_option("--seed", seed, "override the scenario's seed");
  app.add_option("--agent", agent, "agent id (topic prefix)");
  app.add_option("--linger", linger_s,
                 "seconds to keep serving the final certificate after the mission ends")
      ->check(CLI::NonNegativeNumber);
  if (const auto code = service_cli::parse(app, argc, argv, "saegt-scout")) return *code;
  transport::install_stop_handlers();
  try {
    const scenario::Scenario s = scenario::load_scenario(scenario_file, seed);
    ScoutNode node(s, agent, linger_s);
    return node.run();
  } catch (const core::ConfigError& e) {
    std::cerr << "saegt-scout: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "saegt-scout: " << e.what() << "\n";
    return 1;
  }
}
