// saegt-scout: the scout behaviour (common/mission ScoutMission) over DDS. Lockstep with saegt-sim:
// for every tick it takes the scout's AgentState (and the readings announced with it), runs one
// control period and answers with a VelocityCommand carrying the same seq. After every SAEGT time
// step it publishes the certificate, the frontier, the subgoal, the changed map tiles and its
// status.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <iostream>
#include <iterator>
#include <map>
#include <set>
#include <thread>

#include "codec.hpp"
#include "parse.hpp"
#include "record.hpp"
#include "saegt/core/error.hpp"
#include "saegt/mission/scout_mission.hpp"
#include "scenario.hpp"
#include "service.hpp"
#include "topics.hpp"
#include "transport.hpp"

namespace {

using namespace saegt;
using transport::Role;
namespace topics = transport::topics;

constexpr std::uint32_t kTile = 64;

std::string reasons_string(const std::map<std::string, long>& reasons) {
  std::string s;
  for (const auto& [k, v] : reasons) s += (s.empty() ? "" : ";") + k + "=" + std::to_string(v);
  return s;
}

// Quantises v into 0..65534 (65535: unbounded / not finite). `up` rounds up, else down.
std::uint16_t quantise(double v, double offset, double scale, int rounding) {
  if (!std::isfinite(v)) return 65535;
  double q = (v - offset) / scale;
  q = rounding > 0 ? std::ceil(q) : rounding < 0 ? std::floor(q) : std::round(q);
  return static_cast<std::uint16_t>(std::clamp(q, 0.0, 65534.0));
}

class ScoutNode {
 public:
  ScoutNode(const scenario::Scenario& s, const std::string& agent, const std::string& mission_id,
            double linger_s)
      : s_(s),
        linger_s_(linger_s),
        agent_(agent),
        mission_id_(mission_id),
        grid_(s.grid),
        mission_(grid_, s.scout, s.initial_safe, s.scout_start),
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
        events_(participant_, agent, mission_id) {
    waitset_.attach(state_in_);
    waitset_.attach(meas_in_);
    waitset_.attach(sim_status_in_);
  }

  int run() {
    events_.publish("info", "started", "scout ready for mission " + mission_id_);
    publish_status("EXPLORE");
    bool finished = false;
    auto finished_at = std::chrono::steady_clock::now();
    while (!transport::stop_requested()) {
      waitset_.wait(std::chrono::milliseconds(50));
      drain();
      if (sim_done_) {
        // Keep the final certificate available to late joiners for --linger seconds.
        const auto until = std::chrono::steady_clock::now() +
                           std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                               std::chrono::duration<double>(linger_s_));
        while (!transport::stop_requested() && std::chrono::steady_clock::now() < until) {
          std::this_thread::sleep_for(std::chrono::milliseconds(50));
        }
        break;
      }
      if (finished) {
        // Stay (the rover may still be driving on the final certificate, and needs this
        // process alive) until the sim reports the end or disappears.
        const transport::WriterStatus sim = sim_status_in_.writers();
        if (sim.alive > 0) sim_seen_ = true;
        if ((sim_seen_ && sim.alive == 0) ||
            std::chrono::steady_clock::now() - finished_at > std::chrono::hours(1)) {
          break;
        }
        continue;
      }
      try {
        if (tick_ == 0 && !pending_states_.empty() && pending_states_.count(0) == 0) {
          // The mission is under way: this is a restarted scout. Rejoin once the simulator's
          // history of this agent has arrived.
          histories_.clear();
          history_in_.take(histories_);
          for (const auto& h : histories_) {
            if (h.data.header().mission_id() == mission_id_ &&
                h.data.header().seq() >= pending_states_.begin()->first) {
              replay(h.data);
              break;
            }
          }
        }
        while (!finished && ready()) {
          finished = step();
          if (finished) finished_at = std::chrono::steady_clock::now();
        }
      } catch (const std::exception& e) {
        // Stop safely: an error status, an event, and a final zero-velocity command.
        events_.publish("error", "internal_error", e.what(), sim_time_ns_);
        publish_status("ERROR");
        stop_command();
        // The last word must arrive before the process is gone.
        cmd_out_.wait_for_acknowledgments(std::chrono::milliseconds(1000));
        status_out_.wait_for_acknowledgments(std::chrono::milliseconds(1000));
        return 1;
      }
    }
    if (!finished) publish_status(transport::stop_requested() ? "STOPPED" : "DONE");
    return 0;
  }

 private:
  void drain() {
    states_.clear();
    state_in_.take(states_);
    for (const auto& st : states_) {
      if (st.data.header().mission_id() != mission_id_ || st.data.agent_id() != agent_) {
        reject("foreign state sample (mission " + st.data.header().mission_id() + ")");
        continue;
      }
      if (!std::isfinite(st.data.x()) || !std::isfinite(st.data.y()) ||
          !grid_.cell_of({st.data.x(), st.data.y()})) {
        reject("state: position (" + std::to_string(st.data.x()) + ", " +
               std::to_string(st.data.y()) + ") is not a finite point inside the grid");
        continue;
      }
      buffer(pending_states_, st.data.header().seq(), st.data, "state");
    }
    meas_.clear();
    meas_in_.take(meas_);
    for (const auto& m : meas_) {
      if (m.data.header().mission_id() != mission_id_) continue;
      bool ok = true;
      for (const auto& r : m.data.readings()) {
        ok = ok && std::isfinite(r.x()) && std::isfinite(r.y()) && std::isfinite(r.value()) &&
             grid_.cell_of({r.x(), r.y()}).has_value();
      }
      if (!ok) {
        reject("measurement with a non-finite or off-grid reading");
        continue;
      }
      buffer(pending_meas_, m.data.header().seq(), m.data, "measurement");
    }
    sim_status_.clear();
    sim_status_in_.take(sim_status_);
    for (const auto& st : sim_status_) {
      if (st.data.header().mission_id() == mission_id_ && st.data.state() == "DONE") {
        sim_done_ = true;
      }
    }
  }

  // Buffers a lockstep sample. A restarted scout does not know the simulator's tick before it
  // has replayed the history, so the buffer is bounded by size: beyond kLockstepWindow samples
  // the one farthest ahead is dropped (and counted); the tick to serve next is always the
  // lowest, so no participant can grow the buffer or push the genuine samples out.
  template <typename M>
  void buffer(std::map<std::uint64_t, M>& pending, std::uint64_t seq, const M& sample,
              const std::string& what) {
    if (seq < tick_) return;
    pending[seq] = sample;
    if (pending.size() > transport::kLockstepWindow) {
      const auto last = std::prev(pending.end());
      reject(what + ": header.seq " + std::to_string(last->first) + " dropped, more than " +
             std::to_string(transport::kLockstepWindow) + " samples ahead");
      pending.erase(last);
    }
  }

  bool ready() const {
    const auto it = pending_states_.find(tick_);
    if (it == pending_states_.end()) return false;
    return it->second.pending_measurements() == 0 || pending_meas_.count(tick_) > 0;
  }

  // One control period. Returns true when the mission is over.
  bool step() {
    const msg::AgentState st = pending_states_.at(tick_);
    pending_states_.erase(pending_states_.begin(), pending_states_.upper_bound(tick_));
    std::vector<gp::Measurement> readings;
    bool bootstrap = false;
    if (st.pending_measurements() > 0) {
      const msg::Measurement m = pending_meas_.at(tick_);
      bootstrap = m.bootstrap();
      for (const auto& r : m.readings()) readings.push_back({{r.x(), r.y()}, r.value()});
    }
    pending_meas_.erase(pending_meas_.begin(), pending_meas_.upper_bound(tick_));
    sim_time_ns_ = st.header().sim_time_ns();
    position_ = {st.x(), st.y()};
    const int t_before = mission_.explorer().t();
    if (bootstrap) {
      mission_.bootstrap(readings);
      readings.clear();
    }
    const auto c0 = std::chrono::steady_clock::now();
    const mission::ScoutCommand cmd = mission_.tick(position_, s_.control_dt, readings);
    const auto c1 = std::chrono::steady_clock::now();
    if (mission_.explorer().t() != t_before) {
      step_ms_.push_back(std::chrono::duration<double, std::milli>(c1 - c0).count());
      publish_time_step();
    }
    const bool done = mission_.done();
    if (done) {
      publish_status("DONE");
      events_.publish("info", "mission_end",
                      std::string("scout finished: ") + mission::to_string(mission_.outcome()) +
                          " after " + std::to_string(mission_.iterations()) + " iterations",
                      sim_time_ns_);
    }
    msg::VelocityCommand c;
    c.agent_id(agent_);
    c.header(transport::make_header(mission_id_, tick_, sim_time_ns_));
    c.vx(done ? 0.0 : cmd.velocity.x);
    c.vy(done ? 0.0 : cmd.velocity.y);
    c.measure(cmd.measure && !done);
    c.done(done);
    c.certificate_seq(region_seq_);
    cmd_out_.write(c);
    // A status every 20 ticks at least: the rover takes it as the scout confirming that its
    // newest certificate is current.
    if (!done && tick_ % 20 == 0) publish_status("EXPLORE");
    ++tick_;
    return done;
  }

  // Replays ticks 0..n-1 of the history through a fresh ScoutMission (deterministic: the same
  // inputs give the same state), publishing nothing, then goes on live at tick n.
  void replay(const msg::ScoutHistory& h) {
    const std::uint64_t n = h.header().seq();
    std::map<std::uint64_t, std::vector<gp::Measurement>> readings;
    for (const auto& t : h.readings()) {
      for (const auto& r : t.readings()) readings[t.tick()].push_back({{r.x(), r.y()}, r.value()});
    }
    for (const auto& p : h.positions()) {
      if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !grid_.cell_of({p.x(), p.y()})) {
        reject("history: a position is not a finite point inside the grid");
        return;
      }
    }
    for (const auto& [t, rs] : readings) {
      for (const auto& r : rs) {
        if (!std::isfinite(r.value) || !grid_.cell_of(r.position)) {
          reject("history: a reading at tick " + std::to_string(t) +
                 " is not finite or not inside the grid");
          return;
        }
      }
    }
    // n + 1 positions (written so that n = UINT64_MAX cannot wrap around).
    if (h.positions().empty() || n > h.positions().size() - 1) {
      reject("history: " + std::to_string(h.positions().size()) + " positions for tick " +
             std::to_string(n) + ", expected " + std::to_string(n + 1));
      return;
    }
    for (std::uint64_t k = 0; k < n && !mission_.done(); ++k) {
      std::vector<gp::Measurement> rs =
          readings.count(k) ? readings[k] : std::vector<gp::Measurement>{};
      const int t_before = mission_.explorer().t();
      if (k == 0 && h.bootstrap()) {
        mission_.bootstrap(rs);
        rs.clear();
      }
      position_ = {h.positions()[k].x(), h.positions()[k].y()};
      mission_.tick(position_, s_.control_dt, rs);
      if (mission_.explorer().t() != t_before) ++region_seq_;  // the numbering it had
    }
    tick_ = n;
    pending_states_.erase(pending_states_.begin(), pending_states_.lower_bound(n));
    if (readings.count(n)) {
      msg::Measurement m;
      m.agent_id(agent_);
      m.header(transport::make_header(mission_id_, n, 0));
      for (const auto& r : readings[n]) {
        msg::Reading x;
        x.x(r.position.x);
        x.y(r.position.y);
        x.value(r.value);
        m.readings().push_back(x);
      }
      pending_meas_[n] = m;
    }
    events_.publish("info", "rejoined",
                    "replayed " + std::to_string(n) + " ticks (" +
                        std::to_string(mission_.iterations()) + " iterations); live from tick " +
                        std::to_string(n),
                    sim_time_ns_);
  }

  void stop_command() {
    msg::VelocityCommand c;
    c.agent_id(agent_);
    c.header(transport::make_header(mission_id_, tick_, sim_time_ns_));
    c.done(true);
    c.certificate_seq(region_seq_);
    cmd_out_.write(c);
  }

  void publish_time_step() {
    const auto& ex = mission_.explorer();
    const auto& sm = ex.safety();
    // Certificate.
    transport::CertificateContent content;
    content.grid = s_.grid;
    content.safe.assign(static_cast<std::size_t>(grid_.size()), 0);
    for (core::CellIndex k : sm.safe_cells()) content.safe[k] = 1;
    content.certificate = &mission_.certificate();
    content.polygons = record::certificate_polygons(mission_, grid_, position_);
    content.beta = sm.params().beta;
    content.lipschitz = sm.params().lipschitz;
    content.h = sm.params().h;
    content.epoch = static_cast<std::uint32_t>(ex.t());
    content.iteration = static_cast<std::uint32_t>(mission_.iterations());
    content.measurement_count = static_cast<std::uint32_t>(ex.measurements());
    msg::SafeRegion region = transport::encode_safe_region(content);
    region.agent_id(agent_);
    region.header(transport::make_header(mission_id_, ++region_seq_, sim_time_ns_));
    transport::seal(region);
    region_out_.write(region);

    // Frontier.
    msg::Frontier f;
    f.agent_id(agent_);
    f.header(transport::make_header(mission_id_, region_seq_, sim_time_ns_));
    f.epoch(content.epoch);
    for (core::CellIndex k : sm.frontier_cells()) {
      f.cells().push_back(static_cast<std::uint32_t>(k));
      f.expansion().push_back(static_cast<std::uint32_t>(
          std::clamp<std::int64_t>(sm.expansion_count(k), 0, 0xffffffffLL)));
    }
    frontier_out_.write(f);

    // Subgoal and path.
    msg::Subgoal g;
    g.agent_id(agent_);
    g.header(transport::make_header(mission_id_, region_seq_, sim_time_ns_));
    g.iteration(static_cast<std::uint32_t>(mission_.iterations()));
    g.valid(mission_.target().has_value());
    g.is_goal(mission_.heading_for_goal());
    if (mission_.target()) {
      msg::Point2 p;
      p.x(mission_.target()->x);
      p.y(mission_.target()->y);
      g.target(p);
    }
    for (const core::Vec2& v : mission_.path()) {
      msg::Point2 p;
      p.x(v.x);
      p.y(v.y);
      g.path().push_back(p);
    }
    subgoal_out_.write(g);

    publish_map(first_map_);
    first_map_ = false;
    publish_status(mission_.done() ? "DONE" : "EXPLORE");
  }

  // Tiles whose intervals changed in the last update (all tiles the first time).
  void publish_map(bool all) {
    const auto& ex = mission_.explorer();
    const auto& sm = ex.safety();
    const std::uint32_t tiles_x = (static_cast<std::uint32_t>(grid_.nx()) + kTile - 1) / kTile;
    const std::uint32_t tiles_y = (static_cast<std::uint32_t>(grid_.ny()) + kTile - 1) / kTile;
    std::set<std::uint32_t> dirty;
    if (all) {
      for (std::uint32_t i = 0; i < tiles_x * tiles_y; ++i) dirty.insert(i);
    } else {
      for (core::CellIndex k : sm.interval_changed()) {
        dirty.insert(static_cast<std::uint32_t>(grid_.iy(k)) / kTile * tiles_x +
                     static_cast<std::uint32_t>(grid_.ix(k)) / kTile);
      }
    }
    const auto& mean = ex.gp().mean();
    for (std::uint32_t id : dirty) {
      const std::uint32_t ix0 = id % tiles_x * kTile, iy0 = id / tiles_x * kTile;
      const std::uint32_t nx = std::min(kTile, static_cast<std::uint32_t>(grid_.nx()) - ix0);
      const std::uint32_t ny = std::min(kTile, static_cast<std::uint32_t>(grid_.ny()) - iy0);
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      auto widen = [&](double v) {
        if (std::isfinite(v)) {
          lo = std::min(lo, v);
          hi = std::max(hi, v);
        }
      };
      for (std::uint32_t y = iy0; y < iy0 + ny; ++y) {
        for (std::uint32_t x = ix0; x < ix0 + nx; ++x) {
          const auto k = grid_.index(static_cast<int>(x), static_cast<int>(y));
          widen(mean[k]);
          widen(sm.lower()[k]);
          widen(sm.upper()[k]);
        }
      }
      if (!(lo <= hi)) lo = hi = 0.0;
      const double scale = hi > lo ? (hi - lo) / 65534.0 : 1.0;
      msg::TraversabilityMap m;
      m.agent_id(agent_);
      m.tile_id(id);
      m.header(transport::make_header(mission_id_, region_seq_, sim_time_ns_));
      m.grid(transport::to_msg(s_.grid));
      m.tile_size(kTile);
      m.tile_ix0(ix0);
      m.tile_iy0(iy0);
      m.tile_nx(nx);
      m.tile_ny(ny);
      m.value_offset(lo);
      m.value_scale(scale);
      for (std::uint32_t y = iy0; y < iy0 + ny; ++y) {
        for (std::uint32_t x = ix0; x < ix0 + nx; ++x) {
          const auto k = grid_.index(static_cast<int>(x), static_cast<int>(y));
          m.mean().push_back(quantise(mean[k], lo, scale, 0));
          m.lower().push_back(quantise(sm.lower()[k], lo, scale, -1));
          m.upper().push_back(quantise(sm.upper()[k], lo, scale, +1));
        }
      }
      map_out_.write(m);
    }
  }

  void publish_status(const std::string& state) {
    const auto& ex = mission_.explorer();
    msg::MissionStatus st;
    st.agent_id(agent_);
    st.header(transport::make_header(mission_id_, ++status_seq_, sim_time_ns_));
    st.state(state);
    st.outcome(mission::to_string(mission_.outcome()));
    st.iteration(static_cast<std::uint32_t>(mission_.iterations()));
    st.time_steps(static_cast<std::uint32_t>(ex.t()));
    st.measurements(static_cast<std::uint32_t>(ex.measurements()));
    st.certified_area_m2(static_cast<double>(ex.safety().safe_count()) * grid_.resolution() *
                         grid_.resolution());
    const auto& goal = s_.scout.explorer.goal;
    st.distance_to_goal_m(goal ? (position_ - *goal).norm() : -1.0);
    st.x(position_.x);
    st.y(position_.y);
    st.shield_activations(mission_.shield_activations());
    st.controller_fallbacks(mission_.controller_fallbacks());
    st.fallback_reasons(reasons_string(mission_.fallback_reasons()));
    st.rejected_messages(rejected_);
    st.step_compute_ms_median(record::percentile(step_ms_, 0.5));
    st.step_compute_ms_p95(record::percentile(step_ms_, 0.95));
    st.step_compute_ms_max(record::percentile(step_ms_, 1.0));
    status_out_.write(st);
  }

  void reject(const std::string& why) {
    ++rejected_;
    events_.publish("warn", "input_rejected", why, sim_time_ns_);
  }

  const scenario::Scenario& s_;
  double linger_s_;
  std::string agent_, mission_id_;
  core::Grid grid_;
  mission::ScoutMission mission_;
  transport::Participant participant_;
  transport::Reader<msg::AgentState> state_in_;
  transport::Reader<msg::Measurement> meas_in_;
  transport::Reader<msg::ScoutHistory> history_in_;
  std::vector<transport::Sample<msg::ScoutHistory>> histories_;
  transport::Reader<msg::MissionStatus> sim_status_in_;
  transport::Writer<msg::VelocityCommand> cmd_out_;
  transport::Writer<msg::SafeRegion> region_out_;
  transport::Writer<msg::TraversabilityMap> map_out_;
  transport::Writer<msg::Frontier> frontier_out_;
  transport::Writer<msg::Subgoal> subgoal_out_;
  transport::Writer<msg::MissionStatus> status_out_;
  transport::EventPublisher events_;
  transport::WaitSet waitset_;
  std::vector<transport::Sample<msg::AgentState>> states_;
  std::vector<transport::Sample<msg::Measurement>> meas_;
  std::vector<transport::Sample<msg::MissionStatus>> sim_status_;
  std::map<std::uint64_t, msg::AgentState> pending_states_;
  std::map<std::uint64_t, msg::Measurement> pending_meas_;
  std::uint64_t tick_ = 0, region_seq_ = 0, status_seq_ = 0, sim_time_ns_ = 0;
  std::uint64_t rejected_ = 0;
  core::Vec2 position_;
  std::vector<double> step_ms_;
  bool first_map_ = true;
  bool sim_done_ = false;
  bool sim_seen_ = false;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"saegt-scout: the SAEGT scout over DDS (lockstep with saegt-sim)"};
  std::string scenario_file, agent = "scout";
  std::optional<std::uint64_t> seed;
  app.add_option("--scenario", scenario_file, "scenario YAML")->required();
  app.add_option("--seed", seed, "override the scenario's seed");
  app.add_option("--agent", agent, "agent id (topic prefix)");
  double linger_s = 0.0;
  app.add_option("--linger", linger_s,
                 "seconds to keep serving the final certificate after the mission ends")
      ->check(CLI::NonNegativeNumber);
  if (const auto code = service_cli::parse(app, argc, argv, "saegt-scout")) return *code;
  transport::install_stop_handlers();
  try {
    const scenario::Scenario s = scenario::load_scenario(scenario_file, seed);
    ScoutNode node(s, agent, record::mission_id(s), linger_s);
    return node.run();
  } catch (const core::ConfigError& e) {
    std::cerr << "saegt-scout: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "saegt-scout: " << e.what() << "\n";
    return 1;
  }
}
