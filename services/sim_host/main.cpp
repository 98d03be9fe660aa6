// saegt-sim: hosts the World (terrain, agents, sensor) over DDS and records the mission.
//
// Lockstep (default): tick k publishes the scout's AgentState (seq k) and the readings taken at
// that position, then waits for the scout's VelocityCommand with seq k (and for the certificate it
// names), applies it for one control period and moves to tick k + 1. Sim time advances only when
// the agent has answered, so a DDS mission makes the same decisions as `saegt mission` for a seed.
// Real-time mode (--realtime) steps every control period of wall time with the latest command
// (zero when none arrived), for interactive use.
//
// Certificates are trusted only once mission::CertificateAcceptor accepts them; every period is
// judged against the accepted certificate valid for it (record::CertificateJudge: whole steps,
// whole footprints) and against the ground truth (the World: swept bodies).
// At the end it writes metrics.json, trace.csv and final.png like `saegt mission` (ground truth
// from the World, the scout's counters from its final MissionStatus, S_t from its last
// SafeRegion), publishes its DONE status and exits 0 (passed), 1 (failed, including a mission
// that left its certificate) or 2 (bad input).
#include <CLI/CLI.hpp>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <optional>
#include <thread>

#include "codec.hpp"
#include "parse.hpp"
#include "record.hpp"
#include "render.hpp"
#include "saegt/core/error.hpp"
#include "saegt/geometry/certified_region.hpp"
#include "saegt/mission/certificate_acceptance.hpp"
#include "scenario.hpp"
#include "service.hpp"
#include "topics.hpp"
#include "transport.hpp"

namespace {

using namespace saegt;
using transport::Role;
namespace topics = transport::topics;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::map<std::string, long> parse_reasons(const std::string& s) {
  std::map<std::string, long> m;
  std::size_t i = 0;
  while (i < s.size()) {
    const std::size_t j = std::min(s.find(';', i), s.size());
    const std::string item = s.substr(i, j - i);
    const std::size_t eq = item.find('=');
    if (eq != std::string::npos) {
      // From another process: malformed counts are skipped, never thrown.
      char* end = nullptr;
      const std::string num = item.substr(eq + 1);
      const long v = std::strtol(num.c_str(), &end, 10);
      if (!num.empty() && end != nullptr && *end == '\0') m[item.substr(0, eq)] = v;
    }
    i = j + 1;
  }
  return m;
}

struct Options {
  std::string scenario_file, out_dir, agent = "scout";
  std::optional<std::uint64_t> seed;
  double agent_timeout_s = 30.0;
  bool realtime = false;
  double rate = 0.0;  // lockstep pacing, sim seconds per wall second (0: as fast as possible)
};

class SimHost {
 public:
  SimHost(const scenario::Scenario& s, const Options& o)
      : s_(s),
        o_(o),
        mission_id_(record::mission_id(s)),
        grid_(s.grid),
        world_(s.terrain, s.scout.explorer.safety.h, record::agent_specs(s)),
        sensor_(s.terrain, s.sensor_noise, s.seed),
        participant_(transport::ParticipantOptions::named("saegt-sim")),
        state_out_(participant_, topics::state(o.agent), Role::kStream),
        meas_out_(participant_, topics::measurement(o.agent), Role::kStream),
        goal_out_(participant_, topics::kGoal, Role::kCertificate),
        history_out_(participant_, topics::history(o.agent), Role::kCertificate),
        status_out_(participant_, topics::status("sim"), Role::kStream),
        events_(participant_, "sim", mission_id_),
        cmd_in_(participant_, topics::cmd_vel(o.agent), Role::kStream),
        region_in_(participant_, topics::safe_region(o.agent), Role::kCertificate),
        scout_status_in_(participant_, topics::status(o.agent), Role::kStream),
        frontier_in_(participant_, topics::frontier(o.agent), Role::kStream),
        subgoal_in_(participant_, topics::subgoal(o.agent), Role::kStream),
        trace_(o.out_dir.empty() ? std::string() : (fs::path(o.out_dir) / "trace.csv").string()),
        acceptor_(mission::AcceptanceParams{mission_id_, s.grid, s.scout.explorer.safety.h,
                                            s.scout.explorer.safety.lipschitz,
                                            s.scout.explorer.safety.beta}),
        judge_(grid_) {
    waitset_.attach(cmd_in_);
    waitset_.attach(region_in_);
    waitset_.attach(scout_status_in_);
    if (s.rover) {
      rover_state_out_ = std::make_unique<transport::Writer<msg::AgentState>>(
          participant_, topics::state("rover"), Role::kStream);
      rover_cmd_in_ = std::make_unique<transport::Reader<msg::VelocityCommand>>(
          participant_, topics::cmd_vel("rover"), Role::kStream);
      rover_status_in_ = std::make_unique<transport::Reader<msg::MissionStatus>>(
          participant_, topics::status("rover"), Role::kStream);
      rover_plan_in_ = std::make_unique<transport::Reader<msg::RoverPlan>>(
          participant_, topics::plan("rover"), Role::kStream);
      waitset_.attach(*rover_cmd_in_);
      rover_active_ = true;
    }
  }

  int run() {
    const auto wall0 = Clock::now();
    publish_goal();
    publish_sim_status("RUNNING");
    // Tick 0: the bootstrap readings and the start state.
    const std::vector<gp::Measurement> boot = record::bootstrap_readings(s_, sensor_);
    for (const auto& m : boot) measured_.push_back(m.position);
    driven_.push_back(world_.state(0).position);
    trace_row();
    publish_tick(boot, true, true);
    std::string end = "time_limit";
    if (rover_active_) rover_driven_.push_back(world_.state(1).position);
    while (true) {
      std::optional<msg::VelocityCommand> cmd;
      if (scout_active_ && scout_lost_) {
        // A restarted scout rejoins by answering the tick it was lost at (after replaying the
        // history published below).
        drain();
        if (commands_.count(scout_tick_) > 0) {
          cmd = commands_.at(scout_tick_);
          commands_.erase(commands_.begin(), commands_.upper_bound(scout_tick_));
          scout_lost_ = false;
          events_.publish("info", "agent_back",
                          o_.agent + " rejoined at tick " + std::to_string(scout_tick_),
                          world_.now());
          if (!await_certificate(*cmd)) {
            end = "agent_lost";
            break;
          }
        }
      } else if (scout_active_) {
        cmd = o_.realtime ? wait_realtime() : wait_command();
        if (!cmd) {
          if (transport::stop_requested() || !scout_lost_ || !rover_active_) {
            end = transport::stop_requested() ? "stopped" : "agent_lost";
            break;
          }
          // The scout is gone: keep ticking the rover (it holds) for --agent-timeout seconds,
          // and publish what a restarted scout needs to rejoin.
          publish_history();
        }
      }
      const bool scout_ticked = cmd.has_value();
      if (cmd && cmd->done()) {
        scout_active_ = false;
        scout_finished_ = true;
        cmd.reset();
      }
      std::optional<msg::VelocityCommand> rc;
      if (rover_active_) {
        rc = wait_rover_command();
        if (!rc) {
          end = transport::stop_requested() ? "stopped" : "agent_lost";
          break;
        }
        if (rc->done()) {
          rover_active_ = false;
          rover_time_ = world_.now_seconds();
          rc.reset();
        }
      }
      if (!scout_active_ && !rover_active_) {
        end = scout_finished_ ? "scout_done" : "agent_lost";
        break;
      }
      if (!scout_active_ && scout_finished_) {
        // A finished scout still serves the certificate the rover drives on: notice its loss,
        // and its return (a restarted scout replays to the end and stays).
        const transport::WriterStatus w = cmd_in_.writers();
        if (w.alive > 0) scout_seen_ = true;
        if (scout_lost_ && w.alive > 0 && w.not_alive_total == scout_losses_seen_ &&
            commands_.count(scout_tick_) > 0) {
          scout_lost_ = false;
          events_.publish("info", "agent_back", o_.agent + " is back (finished)", world_.now());
        } else if (!scout_lost_ && scout_seen_ &&
                   (w.alive == 0 || w.not_alive_total > scout_losses_seen_)) {
          scout_losses_seen_ = w.not_alive_total;
          scout_lost_ = true;
          scout_lost_at_ = Clock::now();
          events_.publish("error", "agent_lost", o_.agent + " lost liveliness after finishing",
                          world_.now());
          publish_history();
        }
      }
      if (scout_lost_ &&
          Clock::now() - scout_lost_at_ > std::chrono::duration<double>(o_.agent_timeout_s)) {
        end = "agent_lost";
        break;
      }
      world_.command_velocity(0, cmd ? core::Vec2{cmd->vx(), cmd->vy()} : core::Vec2{});
      if (s_.rover) world_.command_unicycle(1, rc ? rc->vx() : 0.0, rc ? rc->omega() : 0.0);
      world_.step(s_.control_dt);
      if (scout_active_ && scout_ticked) {
        const core::Vec2 p = world_.state(0).position;
        if (!judge_.segment_certified(world_.state(0).motion.a, world_.state(0).motion.b)) {
          ++uncertified_;
        }
        if ((p - driven_.back()).norm() > 0.0) driven_.push_back(p);
      }
      if (s_.rover) {
        const core::Vec2 q = world_.state(1).position;
        if (!judge_.footprint_certified(world_.state(1).motion, world_.spec(1).radius)) {
          ++rover_uncertified_;
        }
        if ((q - rover_driven_.back()).norm() > 0.0) rover_driven_.push_back(q);
      }
      trace_row();
      if (world_.state(0).trapped || (s_.rover && world_.state(1).trapped)) {
        end = "trapped";
        break;
      }
      std::vector<gp::Measurement> readings;
      if (cmd && cmd->measure()) {
        const core::Vec2 p = world_.state(0).position;
        readings.push_back({p, sensor_.measure(p)});
        measured_.push_back(p);
      }
      if (world_.now_seconds() > s_.max_sim_time) break;
      if (o_.rate > 0.0) {
        // Paced lockstep: at most `rate` sim seconds per wall second.
        std::this_thread::sleep_until(
            wall0 + std::chrono::duration_cast<Clock::duration>(
                        std::chrono::duration<double>(world_.now_seconds() / o_.rate)));
      }
      ++tick_;
      if (scout_active_ && scout_ticked) ++scout_tick_;
      publish_tick(readings, false, scout_active_ && scout_ticked);
    }
    // The scout's final status (it is published before its last command).
    wait_for([&] { return scout_status_ && scout_status_->state() == "DONE"; },
             end == "scout_done" || scout_finished_ ? 5.0 : 0.5);
    if (s_.rover) {
      wait_for([&] { return rover_status_ && (rover_active_ || rover_status_->state() == "DONE"); },
               0.5);
    }
    const auto wall1 = Clock::now();
    record::MissionResult r = finish(end, std::chrono::duration<double>(wall1 - wall0).count());
    publish_sim_status("DONE");
    events_.publish("info", "mission_end",
                    "mission ended (" + r.metrics.value("outcome", std::string()) + "), " +
                        (r.passed ? "passed" : "failed: " + r.failed_because),
                    world_.now());
    std::cout << s_.name << ": " << r.metrics.value("outcome", std::string()) << " after "
              << r.metrics.value("iterations", 0) << " iterations, "
              << r.metrics.value("unsafe_steps", 0L) << " unsafe steps, "
              << r.metrics.value("certified_area_m2", 0.0) << " m^2 certified\n"
              << (r.passed ? "PASS" : "FAIL: " + r.failed_because) << "\n";
    // Let late samples (DONE status) reach the others before the writers go away.
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    if (end == "agent_lost" || end == "stopped") return 1;
    return r.passed ? 0 : 1;
  }

 private:
  void publish_goal() {
    msg::MissionGoal g;
    g.agent_id(o_.agent);
    g.header(transport::make_header(mission_id_, 1, 0));
    g.has_goal(s_.scout.explorer.goal.has_value());
    if (s_.scout.explorer.goal) {
      msg::Point2 p;
      p.x(s_.scout.explorer.goal->x);
      p.y(s_.scout.explorer.goal->y);
      g.goal(p);
    }
    g.tolerance_m(s_.scout.goal_tolerance);
    goal_out_.write(g);
  }

  void publish_sim_status(const std::string& state) {
    msg::MissionStatus st;
    st.agent_id("sim");
    st.header(transport::make_header(mission_id_, ++status_seq_, world_.now()));
    st.state(state);
    st.outcome(state == "DONE" ? outcome_ : "running");
    st.x(world_.state(0).position.x);
    st.y(world_.state(0).position.y);
    st.iteration(scout_status_ ? scout_status_->iteration() : 0);
    st.rejected_messages(rejected_);
    status_out_.write(st);
  }

  void publish_tick(const std::vector<gp::Measurement>& readings, bool bootstrap, bool scout) {
    if (scout) publish_scout_tick(readings, bootstrap);
    publish_rover_tick();
  }

  // Everything the scout saw (its history) is kept, for a restarted scout to replay.
  void publish_scout_tick(const std::vector<gp::Measurement>& readings, bool bootstrap) {
    const auto& a = world_.state(0);
    hist_positions_.push_back(a.position);
    if (!readings.empty()) hist_readings_[scout_tick_] = readings;
    if (!readings.empty()) {
      msg::Measurement m;
      m.agent_id(o_.agent);
      m.header(transport::make_header(mission_id_, scout_tick_, world_.now()));
      m.bootstrap(bootstrap);
      for (const auto& r : readings) {
        msg::Reading x;
        x.x(r.position.x);
        x.y(r.position.y);
        x.value(r.value);
        m.readings().push_back(x);
      }
      meas_out_.write(m);
    }
    msg::AgentState st;
    st.agent_id(o_.agent);
    st.header(transport::make_header(mission_id_, scout_tick_, world_.now()));
    st.x(a.position.x);
    st.y(a.position.y);
    st.heading(a.heading);
    st.vx(last_velocity_.x);
    st.vy(last_velocity_.y);
    st.distance_m(a.distance);
    st.unsafe_steps(static_cast<std::uint32_t>(a.unsafe_steps));
    st.trapped(a.trapped);
    st.pending_measurements(static_cast<std::uint32_t>(readings.size()));
    state_out_.write(st);
  }

  void publish_history() {
    msg::ScoutHistory h;
    h.agent_id(o_.agent);
    h.header(transport::make_header(mission_id_, scout_tick_, world_.now()));
    h.bootstrap(s_.bootstrap_measurements > 0);
    for (const core::Vec2& p : hist_positions_) {
      msg::Point2 q;
      q.x(p.x);
      q.y(p.y);
      h.positions().push_back(q);
    }
    for (const auto& [t, rs] : hist_readings_) {
      msg::TickReadings tr;
      tr.tick(t);
      for (const auto& r : rs) {
        msg::Reading x;
        x.x(r.position.x);
        x.y(r.position.y);
        x.value(r.value);
        tr.readings().push_back(x);
      }
      h.readings().push_back(tr);
    }
    history_out_.write(h);
  }

  void publish_rover_tick() {
    if (rover_state_out_) {
      const auto& r = world_.state(1);
      msg::AgentState rs;
      rs.agent_id("rover");
      rs.header(transport::make_header(mission_id_, tick_, world_.now()));
      rs.x(r.position.x);
      rs.y(r.position.y);
      rs.heading(r.heading);
      rs.distance_m(r.distance);
      rs.unsafe_steps(static_cast<std::uint32_t>(r.unsafe_steps));
      rs.trapped(r.trapped);
      rover_state_out_->write(rs);
    }
  }

  void trace_row() {
    for (std::size_t a = 0; a < world_.agent_count(); ++a) {
      const core::Vec2 p = world_.state(a).position;
      trace_.row(world_.now_seconds(), world_.spec(a).name, p, s_.terrain->value(p));
    }
  }

  // Takes everything available; keeps the newest valid certificate, status, frontier, subgoal.
  void drain() {
    cmds_.clear();
    cmd_in_.take(cmds_);
    for (const auto& c : cmds_) {
      if (c.data.header().mission_id() != mission_id_) continue;
      if (!std::isfinite(c.data.vx()) || !std::isfinite(c.data.vy())) {
        ++rejected_;
        events_.publish("warn", "command_rejected", "non-finite velocity", world_.now());
        continue;
      }
      if (!lockstep_sample(c.data.header().seq(), scout_tick_, "scout command")) continue;
      commands_[c.data.header().seq()] = c.data;
    }
    regions_.clear();
    region_in_.take(regions_);
    for (const auto& r : regions_) {
      // The simulator judges the agents against certificates it has verified itself
      // (mission::CertificateAcceptor): a refused one changes nothing.
      std::string why;
      auto claim = transport::decode_safe_region(r.data, &s_.grid, why);
      std::optional<mission::Verdict> v;
      if (claim) v = acceptor_.offer(std::move(*claim), world_.now_seconds());
      if (!claim || !*v) {
        ++rejected_;
        const std::string text = claim ? v->rejection->text() : why;
        events_.publish("warn", "certificate_rejected", text, world_.now());
        std::cerr << "saegt-sim: certificate rejected: " << text << "\n";
        continue;
      }
      certificate_ = v->accepted;
      judge_.set(certificate_->certificate);
    }
    statuses_.clear();
    scout_status_in_.take(statuses_);
    for (const auto& st : statuses_) {
      if (st.data.header().mission_id() == mission_id_) scout_status_ = st.data;
    }
    frontiers_.clear();
    frontier_in_.take(frontiers_);
    for (const auto& f : frontiers_) {
      if (f.data.header().mission_id() == mission_id_) frontier_ = f.data;
    }
    if (rover_cmd_in_) {
      rover_cmds_.clear();
      rover_cmd_in_->take(rover_cmds_);
      for (const auto& c : rover_cmds_) {
        if (c.data.header().mission_id() != mission_id_) continue;
        if (!std::isfinite(c.data.vx()) || !std::isfinite(c.data.omega())) {
          ++rejected_;
          events_.publish("warn", "command_rejected", "rover: non-finite velocity", world_.now());
          continue;
        }
        if (!lockstep_sample(c.data.header().seq(), tick_, "rover command")) continue;
        rover_commands_[c.data.header().seq()] = c.data;
      }
      rover_statuses_.clear();
      rover_status_in_->take(rover_statuses_);
      for (const auto& st : rover_statuses_) {
        if (st.data.header().mission_id() == mission_id_) rover_status_ = st.data;
      }
      rover_plans_.clear();
      rover_plan_in_->take(rover_plans_);
      for (const auto& pl : rover_plans_) {
        if (pl.data.header().mission_id() == mission_id_) rover_plan_ = pl.data;
      }
    }
    subgoals_.clear();
    subgoal_in_.take(subgoals_);
    for (const auto& g : subgoals_) {
      if (g.data.header().mission_id() == mission_id_) subgoal_ = g.data;
    }
  }

  // Whether a lockstep sample may be buffered; one too far ahead is rejected and reported.
  bool lockstep_sample(std::uint64_t seq, std::uint64_t tick, const std::string& what) {
    if (transport::in_lockstep_window(seq, tick)) return true;
    if (seq >= tick) {
      ++rejected_;
      events_.publish("warn", "command_rejected",
                      what + ": header.seq " + std::to_string(seq) + " is more than " +
                          std::to_string(transport::kLockstepWindow) + " ticks ahead of tick " +
                          std::to_string(tick),
                      world_.now());
    }
    return false;
  }

  template <typename Pred>
  bool wait_for(Pred&& pred, double timeout_s) {
    const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
    while (true) {
      drain();
      if (pred()) return true;
      if (transport::stop_requested() || Clock::now() > deadline) return false;
      waitset_.wait(std::chrono::milliseconds(20));
    }
  }

  // Lockstep: the command answering this tick, and the certificate it names.
  std::optional<msg::VelocityCommand> wait_command() {
    if (!wait_for(
            [&] {
              const transport::WriterStatus w = cmd_in_.writers();
              if (w.alive > 0) scout_seen_ = true;
              // Lost: no live writer, or one lost its liveliness (a restarted scout may already
              // be there, waiting for the history before it answers).
              const bool lost = w.alive == 0 || w.not_alive_total > scout_losses_seen_;
              if (scout_seen_ && lost && commands_.count(scout_tick_) == 0) {
                scout_losses_seen_ = w.not_alive_total;
                scout_lost_ = true;  // liveliness lost (lease 1 s): the process is gone
                return true;
              }
              return commands_.count(scout_tick_) > 0;
            },
            o_.agent_timeout_s) ||
        scout_lost_) {
      if (scout_lost_) {
        scout_lost_at_ = Clock::now();
        events_.publish("error", "agent_lost",
                        o_.agent + " lost liveliness at tick " + std::to_string(scout_tick_),
                        world_.now());
      } else if (!transport::stop_requested()) {
        events_.publish("error", "agent_lost",
                        "no command from " + o_.agent + " for tick " + std::to_string(scout_tick_) +
                            " within " + std::to_string(o_.agent_timeout_s) + " s",
                        world_.now());
      }
      return std::nullopt;
    }
    msg::VelocityCommand c = commands_.at(scout_tick_);
    commands_.erase(commands_.begin(), commands_.upper_bound(scout_tick_));
    if (!await_certificate(c)) return std::nullopt;
    return c;
  }

  // The certificate a command names must be here before the period it covers is judged.
  bool await_certificate(const msg::VelocityCommand& c) {
    const std::uint64_t need = c.certificate_seq();
    if (need > 0 && !wait_for([&] { return certificate_ && certificate_->claim.seq >= need; },
                              o_.agent_timeout_s)) {
      events_.publish("error", "agent_lost",
                      "certificate " + std::to_string(need) + " never arrived", world_.now());
      return false;
    }
    last_velocity_ = {c.vx(), c.vy()};
    return true;
  }

  std::optional<msg::VelocityCommand> wait_rover_command() {
    if (!wait_for([&] { return rover_commands_.count(tick_) > 0; }, o_.agent_timeout_s)) {
      if (!transport::stop_requested()) {
        events_.publish("error", "agent_lost",
                        "no command from rover for tick " + std::to_string(tick_), world_.now());
      }
      return std::nullopt;
    }
    msg::VelocityCommand c = rover_commands_.at(tick_);
    rover_commands_.erase(rover_commands_.begin(), rover_commands_.upper_bound(tick_));
    return c;
  }

  // Real time: one control period of wall time, the latest command (zero without one).
  std::optional<msg::VelocityCommand> wait_realtime() {
    const auto until = next_tick_at_;
    while (Clock::now() < until && !transport::stop_requested()) {
      drain();
      waitset_.wait(std::chrono::milliseconds(2));
    }
    if (transport::stop_requested()) return std::nullopt;
    next_tick_at_ = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                       std::chrono::duration<double>(s_.control_dt));
    drain();
    msg::VelocityCommand c;
    if (!commands_.empty()) c = commands_.rbegin()->second;
    commands_.clear();
    last_velocity_ = {c.vx(), c.vy()};
    return c;
  }

  record::MissionResult finish(const std::string& end, double wall_s) {
    record::ScoutSummary sc;
    const auto& st = scout_status_;
    const std::string scout_outcome = st ? st->outcome() : "running";
    outcome_ = world_.state(0).trapped ? "trapped"
               : scout_finished_       ? scout_outcome
               : end == "time_limit"   ? "time_limit"
                                       : end;
    sc.outcome = outcome_;
    sc.reached_goal = scout_finished_ && scout_outcome == "reached_goal";
    if (st) {
      sc.iterations = static_cast<int>(st->iteration());
      sc.time_steps = static_cast<int>(st->time_steps());
      sc.measurements = static_cast<long>(st->measurements());
      sc.shield_activations = static_cast<long>(st->shield_activations());
      sc.controller_fallbacks = static_cast<long>(st->controller_fallbacks());
      sc.fallback_reasons = parse_reasons(st->fallback_reasons());
      sc.step_ms_median = st->step_compute_ms_median();
      sc.step_ms_p95 = st->step_compute_ms_p95();
      sc.step_ms_max = st->step_compute_ms_max();
    }
    sc.safe = certificate_ ? certificate_->claim.safe
                           : std::vector<std::uint8_t>(static_cast<std::size_t>(grid_.size()), 0);
    record::SimSummary sim;
    sim.unsafe_steps = world_.state(0).unsafe_steps;
    sim.uncertified_steps = uncertified_;
    for (std::size_t a = 0; a < world_.agent_count(); ++a) {
      sim.undecided_steps += world_.state(a).undecided_steps;
    }
    sim.path_length_m = world_.state(0).distance;
    sim.sim_time_s = world_.now_seconds();
    sim.wall_time_s = wall_s;
    record::RoverSummary rs;
    if (s_.rover) {
      rs.reached_goal = rover_status_ && rover_status_->state() == "DONE";
      rs.state = rover_status_ ? rover_status_->state() : "WAIT";
      rs.reason = rover_status_ ? rover_status_->outcome() : "no status from the rover";
      if (rs.reached_goal) rs.reason.clear();
      rs.path_length_m = world_.state(1).distance;
      rs.unsafe_steps = world_.state(1).unsafe_steps;
      rs.uncertified_steps = rover_uncertified_;
      rs.time_s = rs.reached_goal && rover_time_ > 0 ? rover_time_ : world_.now_seconds();
      if (rover_status_) {
        rs.plans = static_cast<int>(rover_status_->plans());
        rs.replans = static_cast<int>(rover_status_->replans());
        rs.holds = static_cast<int>(rover_status_->holds());
        rs.shielded_periods = static_cast<long>(rover_status_->shield_activations());
      }
      rs.last_plan_status = rover_plan_ ? rover_plan_->status() : "";
    }
    record::MissionResult r = record::evaluate(s_, sc, sim, s_.rover ? &rs : nullptr);
    r.metrics["transport"] = "dds";
    r.metrics["lockstep"] = !o_.realtime;
    r.metrics["ticks"] = tick_;
    r.metrics["rejected_messages"] = rejected_;
    if (!o_.out_dir.empty()) {
      trace_.close();
      render::MapPicture pic;
      pic.title = s_.name + "  final over DDS (" + outcome_ + ", " + std::to_string(sc.iterations) +
                  " iterations)";
      pic.truth_safe = record::truth_safe_mask(s_);
      pic.safe = sc.safe;
      pic.frontier.assign(sc.safe.size(), 0);
      if (frontier_) {
        for (std::uint32_t k : frontier_->cells()) {
          if (k < pic.frontier.size()) pic.frontier[k] = 1;
        }
      }
      if (subgoal_ && subgoal_->valid()) {
        pic.subgoal = core::Vec2{subgoal_->target().x(), subgoal_->target().y()};
        for (const auto& p : subgoal_->path()) pic.planned_path.push_back({p.x(), p.y()});
      }
      pic.goal = s_.scout.explorer.goal;
      if (certificate_) {
        // The obstacles of the certified polygon around the scout, rebuilt from the certificate
        // as received (workspace minus P), as the in-process picture shows them.
        if (const auto reg = geometry::build_certified_region(grid_, *certificate_->certificate,
                                                              world_.state(0).position);
            reg.region) {
          pic.obstacles = reg.region->pockets;
          pic.obstacles.insert(pic.obstacles.end(), reg.region->interior.begin(),
                               reg.region->interior.end());
        }
      }
      pic.driven_path = driven_;
      if (s_.rover) {
        pic.rover = world_.state(1).position;
        pic.rover_radius = s_.rover->radius;
        pic.rover_driven = rover_driven_;
        if (rover_plan_) {
          for (const auto& q : rover_plan_->path()) pic.rover_plan.push_back({q.x(), q.y()});
        }
      }
      pic.scout = world_.state(0).position;
      pic.measurements = measured_;
      render::write_png(grid_, pic, (fs::path(o_.out_dir) / "final.png").string());
      record::write_file_atomically((fs::path(o_.out_dir) / "metrics.json").string(),
                                    r.metrics.dump(2) + "\n", "--out");
    }
    return r;
  }

  const scenario::Scenario& s_;
  Options o_;
  std::string mission_id_;
  core::Grid grid_;
  sim::World world_;
  sim::ProprioceptiveSensor sensor_;
  transport::Participant participant_;
  transport::Writer<msg::AgentState> state_out_;
  transport::Writer<msg::Measurement> meas_out_;
  transport::Writer<msg::MissionGoal> goal_out_;
  transport::Writer<msg::ScoutHistory> history_out_;
  transport::Writer<msg::MissionStatus> status_out_;
  transport::EventPublisher events_;
  transport::Reader<msg::VelocityCommand> cmd_in_;
  transport::Reader<msg::SafeRegion> region_in_;
  transport::Reader<msg::MissionStatus> scout_status_in_;
  transport::Reader<msg::Frontier> frontier_in_;
  transport::Reader<msg::Subgoal> subgoal_in_;
  transport::WaitSet waitset_;
  record::TraceWriter trace_;
  std::vector<transport::Sample<msg::VelocityCommand>> cmds_;
  std::vector<transport::Sample<msg::SafeRegion>> regions_;
  std::vector<transport::Sample<msg::MissionStatus>> statuses_;
  std::vector<transport::Sample<msg::Frontier>> frontiers_;
  std::vector<transport::Sample<msg::Subgoal>> subgoals_;
  std::map<std::uint64_t, msg::VelocityCommand> commands_;
  std::unique_ptr<transport::Writer<msg::AgentState>> rover_state_out_;
  std::unique_ptr<transport::Reader<msg::VelocityCommand>> rover_cmd_in_;
  std::unique_ptr<transport::Reader<msg::MissionStatus>> rover_status_in_;
  std::unique_ptr<transport::Reader<msg::RoverPlan>> rover_plan_in_;
  std::vector<transport::Sample<msg::VelocityCommand>> rover_cmds_;
  std::vector<transport::Sample<msg::MissionStatus>> rover_statuses_;
  std::vector<transport::Sample<msg::RoverPlan>> rover_plans_;
  std::map<std::uint64_t, msg::VelocityCommand> rover_commands_;
  std::optional<msg::MissionStatus> rover_status_;
  std::optional<msg::RoverPlan> rover_plan_;
  std::vector<core::Vec2> rover_driven_;
  long rover_uncertified_ = 0;
  double rover_time_ = 0.0;
  bool scout_active_ = true, scout_finished_ = false, scout_seen_ = false, scout_lost_ = false;
  bool rover_active_ = false;
  Clock::time_point scout_lost_at_;
  long scout_losses_seen_ = 0;  // liveliness losses of the scout's command writers handled
  mission::CertificateAcceptor acceptor_;
  record::CertificateJudge judge_;
  std::shared_ptr<const mission::AcceptedCertificate> certificate_;
  std::optional<msg::MissionStatus> scout_status_;
  std::optional<msg::Frontier> frontier_;
  std::optional<msg::Subgoal> subgoal_;
  std::vector<core::Vec2> driven_, measured_;
  core::Vec2 last_velocity_;
  std::uint64_t tick_ = 0, status_seq_ = 0;
  std::uint64_t scout_tick_ = 0;  // the scout's own lockstep tick (frozen while it is lost)
  std::vector<core::Vec2> hist_positions_;
  std::map<std::uint64_t, std::vector<gp::Measurement>> hist_readings_;
  long uncertified_ = 0;
  std::uint64_t rejected_ = 0;
  std::string outcome_ = "running";
  Clock::time_point next_tick_at_ = Clock::now();
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"saegt-sim: the shared simulator over DDS (lockstep by default)"};
  Options o;
  app.add_option("--scenario", o.scenario_file, "scenario YAML")->required();
  app.add_option("--seed", o.seed, "override the scenario's seed");
  app.add_option("--out", o.out_dir, "write metrics.json, trace.csv, final.png here");
  app.add_option("--agent-timeout", o.agent_timeout_s,
                 "seconds to wait for an agent's answer before ending the mission")
      ->check(CLI::PositiveNumber);
  app.add_option("--rate", o.rate,
                 "lockstep pacing: at most this many sim seconds per wall second (default 0: as "
                 "fast as the agents answer)")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--realtime", o.realtime,
               "step every control period of wall time instead of in lockstep");
  if (const auto code = service_cli::parse(app, argc, argv, "saegt-sim")) return *code;
  transport::install_stop_handlers();
  try {
    const scenario::Scenario s = scenario::load_scenario(o.scenario_file, o.seed);
    if (!o.out_dir.empty()) record::make_directory(o.out_dir, "--out");
    SimHost host(s, o);
    return host.run();
  } catch (const core::ConfigError& e) {
    std::cerr << "saegt-sim: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "saegt-sim: " << e.what() << "\n";
    return 1;
  }
}
