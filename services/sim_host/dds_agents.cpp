#include "dds_agents.hpp"

#include <algorithm>
#include <cmath>
#include <iostream>

#include "codec.hpp"
#include "protocol.hpp"
#include "saegt/geometry/certified_region.hpp"
#include "setup.hpp"
#include "topics.hpp"

namespace saegt::sim_host {

using transport::Role;
namespace topics = transport::topics;
using harness::Reply;

namespace {
// The scout's liveliness as its command writer shows it. Not combined with its status writer,
// although Fast DDS 2.9.1 may never count one live writer alive (transport::any_writer_alive):
// AgentLink counts losses, and two writers' losses a few milliseconds apart would report a
// rejoined scout lost again. A scout whose command writer is never counted alive is caught by
// the agent timeout instead.
mission::WriterLiveliness liveliness(const transport::WriterStatus& w) {
  return {w.alive, w.not_alive_total};
}
}  // namespace

void Link::reject(msg::EventCode code, const std::string& text) {
  ++rejected;
  events.publish(msg::SEVERITY_WARN, code, text, now_ns());
}

void Link::take_commands(transport::Reader<msg::VelocityCommand>& reader, std::uint64_t tick,
                         const std::string& who,
                         std::map<std::uint64_t, msg::VelocityCommand>& commands) {
  std::vector<transport::Sample<msg::VelocityCommand>> got;
  reader.take(got);
  for (const auto& c : got) {
    if (c.data.header().mission_id() != mission_id) continue;
    if (const auto why = transport::invalid_command(c.data)) {
      reject(msg::EVENT_COMMAND_REJECTED, who + ": " + *why);
    } else if (in_window(c.data.header().seq(), tick, who + " command")) {
      commands[c.data.header().seq()] = c.data;
    }
  }
}

bool Link::in_window(std::uint64_t seq, std::uint64_t tick, const std::string& what) {
  if (transport::in_lockstep_window(seq, tick)) return true;
  if (seq >= tick) {
    reject(msg::EVENT_COMMAND_REJECTED, what + ": header.seq " + std::to_string(seq) +
                                            " is more than " +
                                            std::to_string(transport::kLockstepWindow) +
                                            " ticks ahead of tick " + std::to_string(tick));
  }
  return false;
}

// --- The scout. -------------------------------------------------------------------------------

DdsScout::DdsScout(Link& l, const std::string& agent, std::size_t index)
    : l_(l),
      agent_(agent),
      index_(index),
      grid_(l.scenario.grid),
      state_out_(l.participant, topics::state(agent), Role::kStream),
      meas_out_(l.participant, topics::measurement(agent), Role::kStream),
      history_out_(l.participant, topics::history(agent), Role::kCertificate),
      cmd_in_(l.participant, topics::cmd_vel(agent), Role::kStream),
      region_in_(l.participant, agent, &l.scenario.grid),
      status_in_(l.participant, topics::status(agent), Role::kStream),
      frontier_in_(l.participant, topics::frontier(agent), Role::kStream),
      subgoal_in_(l.participant, topics::subgoal(agent), Role::kStream),
      intake_(scenario::acceptance_params(l.scenario)),
      link_(l.agent_timeout_s) {
  waitset_.attach(cmd_in_);
  region_in_.attach(waitset_);
  waitset_.attach(status_in_);
  history_.bootstrap = l.scenario.bootstrap_measurements > 0;
}

double DdsScout::wall_s() const {
  return std::chrono::duration<double>(Clock::now() - started_).count();
}

// Takes everything available; keeps the newest valid certificate, status, frontier, subgoal.
void DdsScout::drain() {
  l_.watchdog.kick();  // every wait for the agents drains: the lockstep loop is alive
  l_.take_commands(cmd_in_, tick_, agent_, commands_);
  // The simulator judges the agents against certificates it has verified itself: a refused one
  // changes nothing.
  std::vector<std::string> refused;
  region_in_.take(
      [&](const msg::SafeRegion& r) {
        std::string why;
        auto accepted = intake_.offer(r, wall_s(), why);
        if (!accepted) {
          l_.reject(msg::EVENT_CERTIFICATE_REJECTED, why);
          return false;
        }
        certificate_ = std::move(accepted);
        return true;
      },
      refused);
  for (const std::string& why : refused) l_.reject(msg::EVENT_CERTIFICATE_REJECTED, why);
  transport::take_latest(status_in_, l_.mission_id, status_);
  transport::take_latest(frontier_in_, l_.mission_id, frontier_);
  transport::take_latest(subgoal_in_, l_.mission_id, subgoal_);
}

template <typename Pred>
bool DdsScout::wait_for(Pred&& pred, double timeout_s) {
  const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
  while (true) {
    drain();
    if (pred()) return true;
    if (transport::stop_requested() || Clock::now() > deadline) return false;
    waitset_.wait(std::chrono::milliseconds(20));
  }
}

// Everything the scout was told (its history) is kept, for a restarted scout to replay.
void DdsScout::publish_tick(const mission::ScoutTick& t) {
  if (published_ && *published_ == t.tick) return;  // a lost scout's tick is not repeated
  published_ = t.tick;
  history_.positions.push_back(t.position);
  if (!t.readings.empty()) history_.readings[t.tick] = t.readings;
  {  // the other agents, only when they changed
    const auto last =
        history_.others.empty() ? std::vector<core::AgentDisc>{} : history_.others.rbegin()->second;
    const bool same = last.size() == t.others.size() &&
                      std::equal(last.begin(), last.end(), t.others.begin(),
                                 [](const core::AgentDisc& a, const core::AgentDisc& b) {
                                   return a.position.x == b.position.x &&
                                          a.position.y == b.position.y && a.radius == b.radius &&
                                          a.max_speed == b.max_speed && a.precedes == b.precedes;
                                 });
    if (!same) history_.others[t.tick] = t.others;
  }
  if (t.fleet_time_step) history_.fleet_time_steps.push_back(t.tick);
  {  // the claims, only when they changed
    const auto last = history_.claims.empty() ? std::vector<mission::SubgoalClaim>{}
                                              : history_.claims.rbegin()->second;
    const bool same =
        last.size() == t.claims.size() &&
        std::equal(last.begin(), last.end(), t.claims.begin(),
                   [](const mission::SubgoalClaim& a, const mission::SubgoalClaim& b) {
                     return a.position.x == b.position.x && a.position.y == b.position.y &&
                            a.precedes == b.precedes;
                   });
    if (!same) history_.claims[t.tick] = t.claims;
  }
  transport::ScoutTickMessages m = transport::encode_scout_tick(agent_, l_.mission_id, t);
  if (l_.world) {
    const auto& a = l_.world->state(index_);
    m.state.heading(a.heading);
    m.state.distance_m(a.distance);
    m.state.unsafe_steps(static_cast<std::uint32_t>(a.unsafe_steps));
    m.state.trapped(a.trapped);
  }
  m.state.vx(last_velocity_.x);
  m.state.vy(last_velocity_.y);
  if (m.readings) meas_out_.write(*m.readings);
  state_out_.write(m.state);
  if (l_.ack_first_state && !first_state_acked_) {
    first_state_acked_ = true;
    state_out_.wait_for_acknowledgments(std::chrono::milliseconds(10000));
  }
}

void DdsScout::publish_history() {
  history_.next_tick = tick_;
  history_out_.write(transport::encode_history(agent_, l_.mission_id,
                                               transport::to_seconds(l_.now_ns()), history_));
}

harness::ScoutReply DdsScout::end(const std::string& why) {
  harness::ScoutReply r;
  r.kind = Reply::kEnd;
  r.end = transport::stop_requested() ? "stopped" : why;
  return r;
}

// The command answering `tick` (there), once the certificate it names is here.
harness::ScoutReply DdsScout::answer(std::uint64_t tick) {
  const msg::VelocityCommand c = commands_.at(tick);
  commands_.erase(commands_.begin(), commands_.upper_bound(tick));
  const std::uint64_t need = c.certificate_seq();
  if (need > 0 && !wait_for([&] { return certificate_ && certificate_->claim.seq >= need; },
                            l_.agent_timeout_s)) {
    l_.events.publish(msg::SEVERITY_ERROR, msg::EVENT_AGENT_LOST,
                      "certificate " + std::to_string(need) + " never arrived", l_.now_ns());
    return end("agent_lost");
  }
  return reply(c);
}

// Real time: one control period of wall time, the latest command (zero without one).
harness::ScoutReply DdsScout::realtime_answer() {
  while (Clock::now() < next_tick_at_ && !transport::stop_requested()) {
    drain();
    waitset_.wait(std::chrono::milliseconds(2));
  }
  if (transport::stop_requested()) return end("stopped");
  next_tick_at_ = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                     std::chrono::duration<double>(l_.scenario.control_dt));
  drain();
  msg::VelocityCommand c;
  if (!commands_.empty()) c = commands_.rbegin()->second;
  commands_.clear();
  return reply(c);
}

// The reply for command `c`, with the latest accepted certificate.
harness::ScoutReply DdsScout::reply(const msg::VelocityCommand& c) {
  harness::ScoutReply r;
  r.answer = transport::decode_answer(c, certificate_seq_);
  certificate_seq_ = r.answer.certificate_seq;
  if (certificate_) r.certificate = certificate_->certificate;
  last_velocity_ = r.answer.velocity;
  if (r.answer.done) {
    link_.finish();  // tick_ stays at the tick it answered `done` (a restarted scout's history)
  } else {
    ++tick_;
  }
  return r;
}

void DdsScout::post(const mission::ScoutTick& t) {
  if (!link_.lost()) publish_tick(t);  // step() does not publish it again
}

harness::ScoutReply DdsScout::step(const mission::ScoutTick& t) {
  using Change = mission::AgentLink::Change;
  if (link_.lost()) {
    // A restarted scout rejoins by answering the tick it was lost at (after replaying the
    // history published when it was lost).
    drain();
    if (link_.observe(liveliness(cmd_in_.writers()), commands_.count(tick_) > 0, wall_s()) ==
        Change::kBack) {
      l_.events.publish(msg::SEVERITY_INFO, msg::EVENT_AGENT_BACK,
                        agent_ + " rejoined at tick " + std::to_string(tick_), l_.now_ns());
      return answer(tick_);
    }
    if (link_.timed_out(wall_s())) return end("agent_lost");
    harness::ScoutReply r;
    r.kind = Reply::kAbsent;
    return r;
  }
  publish_tick(t);
  if (l_.realtime) return realtime_answer();
  Change change = Change::kNone;
  const bool got = wait_for(
      [&] {
        change = link_.observe(liveliness(cmd_in_.writers()), commands_.count(tick_) > 0, wall_s());
        return change == Change::kLost || commands_.count(tick_) > 0;
      },
      l_.agent_timeout_s);
  if (change == Change::kLost) {
    // Liveliness lost (lease 1 s): the process is gone. Publish what a restarted scout needs.
    l_.events.publish(msg::SEVERITY_ERROR, msg::EVENT_AGENT_LOST,
                      agent_ + " lost liveliness at tick " + std::to_string(tick_), l_.now_ns());
    publish_history();
    harness::ScoutReply r;
    r.kind = Reply::kAbsent;
    return r;
  }
  if (!got) {
    if (!transport::stop_requested()) {
      l_.events.publish(msg::SEVERITY_ERROR, msg::EVENT_AGENT_LOST,
                        "no command from " + agent_ + " for tick " + std::to_string(tick_) +
                            " within " + std::to_string(l_.agent_timeout_s) + " s",
                        l_.now_ns());
    }
    return end("agent_lost");
  }
  return answer(tick_);
}

// A finished scout still serves the certificate the rover drives on: notice its loss, and its
// return (a restarted scout replays to the end and answers its last tick again).
harness::ScoutReply DdsScout::idle(double) {
  using Change = mission::AgentLink::Change;
  drain();
  harness::ScoutReply r;
  // tick_ is the tick it answered `done`: a restarted scout replays up to it and answers it.
  const Change c =
      link_.observe(liveliness(cmd_in_.writers()), commands_.count(tick_) > 0, wall_s());
  if (c == Change::kBack) {
    commands_.erase(commands_.begin(), commands_.upper_bound(tick_));
    l_.events.publish(msg::SEVERITY_INFO, msg::EVENT_AGENT_BACK, agent_ + " is back (finished)",
                      l_.now_ns());
  } else if (c == Change::kLost) {
    l_.events.publish(msg::SEVERITY_ERROR, msg::EVENT_AGENT_LOST,
                      agent_ + " lost liveliness after finishing", l_.now_ns());
    publish_history();
  }
  if (link_.timed_out(wall_s())) return end("agent_lost");
  if (link_.lost()) r.kind = Reply::kAbsent;
  return r;
}

record::ScoutSummary DdsScout::summary() {
  // The scout's final status (it is published before its last command).
  wait_for([&] { return status_ && status_->state() == msg::MODE_DONE; },
           link_.finished() ? 5.0 : 0.5);
  record::ScoutSummary sc;
  sc.outcome = status_ ? transport::to_string(status_->outcome()) : "running";
  if (status_) {
    const auto& st = *status_;
    sc.iterations = static_cast<int>(st.iteration());
    sc.time_steps = static_cast<int>(st.time_steps());
    sc.measurements = static_cast<long>(st.measurements());
    sc.shield_activations = static_cast<long>(st.shield_activations());
    sc.controller_fallbacks = static_cast<long>(st.controller_fallbacks());
    sc.fallback_reasons = transport::decode_reasons(st.fallback_reasons());
    sc.agent_waits = static_cast<long>(st.agent_waits());
    sc.reference_path_m = st.reference_path_m();
    sc.straight_legs = static_cast<long>(st.straight_legs());
    sc.excursions = static_cast<long>(st.excursions());
    sc.retargets = static_cast<long>(st.retargets());
    sc.give_ways = static_cast<long>(st.give_ways());
    sc.step_ms_median = st.step_compute_ms_median();
    sc.step_ms_p95 = st.step_compute_ms_p95();
    sc.step_ms_max = st.step_compute_ms_max();
  }
  if (certificate_) sc.safe = certificate_->claim.safe;
  return sc;
}

void DdsScout::draw(render::MapPicture& pic, core::Vec2 scout_position) const {
  const core::Grid grid(grid_);
  const std::size_t n = static_cast<std::size_t>(grid.size());
  pic.safe = certificate_ ? certificate_->claim.safe : std::vector<std::uint8_t>(n, 0);
  pic.frontier.assign(n, 0);
  if (frontier_) {
    for (std::uint32_t k : frontier_->cells()) {
      if (k < n) pic.frontier[k] = 1;
    }
  }
  if (subgoal_ && subgoal_->valid()) {
    pic.subgoal = core::Vec2{subgoal_->target().x(), subgoal_->target().y()};
    for (const auto& p : subgoal_->path()) pic.planned_path.push_back({p.x(), p.y()});
  }
  if (certificate_) {
    // The obstacles of the certified polygon around the scout, rebuilt from the certificate as
    // received (workspace minus P), as the in-process picture shows them.
    if (const auto reg =
            geometry::build_certified_region(grid, *certificate_->certificate, scout_position);
        reg.region) {
      pic.obstacles = reg.region->pockets;
      pic.obstacles.insert(pic.obstacles.end(), reg.region->interior.begin(),
                           reg.region->interior.end());
    }
  }
}

std::vector<geometry::PolygonWithHoles> DdsScout::final_polygons(core::Vec2) const {
  return certificate_ ? certificate_->claim.polygons : std::vector<geometry::PolygonWithHoles>{};
}

// --- The rover. -------------------------------------------------------------------------------

DdsRover::DdsRover(Link& l, const std::string& agent, std::size_t index)
    : l_(l),
      agent_(agent),
      index_(index),
      state_out_(l.participant, topics::state(agent), Role::kStream),
      cmd_in_(l.participant, topics::cmd_vel(agent), Role::kStream),
      status_in_(l.participant, topics::status(agent), Role::kStream),
      plan_in_(l.participant, topics::plan(agent), Role::kStream) {
  waitset_.attach(cmd_in_);
  waitset_.attach(status_in_);
}

void DdsRover::drain() {
  l_.watchdog.kick();
  l_.take_commands(cmd_in_, tick_, agent_, commands_);
  transport::take_latest(status_in_, l_.mission_id, status_);
  transport::take_latest(plan_in_, l_.mission_id, plan_);
}

void DdsRover::post(const mission::RoverTick& t) {
  if (posted_ && *posted_ == t.tick) return;
  posted_ = t.tick;
  tick_ = t.tick;
  msg::AgentState st = transport::encode_rover_tick(agent_, l_.mission_id, t);
  if (l_.world) {
    const auto& r = l_.world->state(index_);
    st.distance_m(r.distance);
    st.unsafe_steps(static_cast<std::uint32_t>(r.unsafe_steps));
    st.trapped(r.trapped);
  }
  state_out_.write(st);
  if (l_.ack_first_state && !first_state_acked_) {
    first_state_acked_ = true;
    state_out_.wait_for_acknowledgments(std::chrono::milliseconds(10000));
  }
}

harness::RoverReply DdsRover::step(const mission::RoverTick& t) {
  tick_ = t.tick;
  post(t);  // a no-op when the harness posted it
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(l_.agent_timeout_s);
  harness::RoverReply r;
  while (true) {
    drain();
    if (commands_.count(tick_) > 0) break;
    if (transport::stop_requested() || std::chrono::steady_clock::now() > deadline) {
      if (!transport::stop_requested()) {
        l_.events.publish(msg::SEVERITY_ERROR, msg::EVENT_AGENT_LOST,
                          "no command from " + agent_ + " for tick " + std::to_string(tick_),
                          l_.now_ns());
      }
      r.kind = Reply::kEnd;
      r.end = transport::stop_requested() ? "stopped" : "agent_lost";
      return r;
    }
    waitset_.wait(std::chrono::milliseconds(20));
  }
  const msg::VelocityCommand c = commands_.at(tick_);
  commands_.erase(commands_.begin(), commands_.upper_bound(tick_));
  r.command = {c.vx(), c.omega()};
  r.done = c.done();
  done_ = done_ || r.done;
  return r;
}

harness::RoverReport DdsRover::report() {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(500);
  while (true) {
    drain();
    if (status_ && (!done_ || status_->state() == msg::MODE_DONE)) break;
    if (transport::stop_requested() || std::chrono::steady_clock::now() > deadline) break;
    waitset_.wait(std::chrono::milliseconds(20));
  }
  harness::RoverReport rep;
  rep.reached_goal = status_ && status_->state() == msg::MODE_DONE;
  rep.state = status_ ? transport::to_string(status_->state()) : "WAIT";
  rep.reason = status_ ? status_->detail() : "no status from the rover";
  if (status_) {
    rep.plans = static_cast<int>(status_->plans());
    rep.replans = static_cast<int>(status_->replans());
    rep.holds = static_cast<int>(status_->holds());
    rep.shielded_periods = static_cast<long>(status_->shield_activations());
    rep.agent_waits = static_cast<long>(status_->agent_waits());
    rep.give_ways = static_cast<long>(status_->give_ways());
  }
  rep.last_plan_status = plan_ ? transport::to_string(plan_->status()) : "";
  return rep;
}

std::vector<core::Vec2> DdsRover::plan() const {
  std::vector<core::Vec2> out;
  if (plan_) {
    for (const auto& q : plan_->path()) out.push_back({q.x(), q.y()});
  }
  return out;
}

}  // namespace saegt::sim_host
