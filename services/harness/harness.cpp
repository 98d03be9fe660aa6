#include "harness.hpp"
#include "saegt/core/error.hpp"
#include "setup.hpp"

#include <algorithm>
#include <chrono>
#include <filesystem>

namespace saegt::harness {

namespace fs = std::filesystem;
using core::Vec2;

namespace {

std::vector<sim::AgentSpec> specs_for(const scenario::Scenario& s, std::optional<double> radius) {
  std::vector<sim::AgentSpec> specs = scenario::agent_specs(s);
  if (radius) {
    for (std::size_t j = s.scout_count(); j < specs.size(); ++j) specs[j].radius = *radius;
  }
  return specs;
}

}  // namespace

MissionHarness::MissionHarness(const scenario::Scenario& s, HarnessOptions o)
    : s_(s),
      o_(std::move(o)),
      grid_(s.grid),
      world_(s.terrain, s.scout.explorer.safety.h, specs_for(s, o_.rover_true_radius)),
      sensor_(s.terrain, s.sensor_noise, s.seed),
      trace_(!o_.out_dir.empty() && o_.write_trace ? (fs::path(o_.out_dir) / "trace.csv").string()
                                                   : std::string()),
      boot_(scenario::bootstrap_readings(s, sensor_)),
      truth_safe_(record::truth_safe_mask(s)),
      series_(!o_.out_dir.empty() && o_.write_trace ? (fs::path(o_.out_dir) / "series.csv").string()
                                                    : std::string()) {
  for (const auto& m : boot_) measured_.push_back(m.position);
  if (!o_.out_dir.empty() && o_.write_picture) {
    truth_field_.resize(static_cast<std::size_t>(grid_.size()));
    for (core::CellIndex k = 0; k < grid_.size(); ++k) {
      truth_field_[k] = static_cast<float>(s.terrain->value(grid_.centre(k)));
    }
  }
}

void MissionHarness::series_row() {
  const ScoutEndpoint::Progress p = scouts_[newest_]->progress();
  record::SeriesRow r;
  r.iteration = p.iteration;
  r.sim_time_s = world_.now_seconds();
  r.certified_area_m2 = p.certified_area_m2;
  r.frontier_cells = p.frontier_cells;
  if (s_.scout.explorer.goal)
    r.distance_to_goal_m = (world_.state(0).position - *s_.scout.explorer.goal).norm();
  r.step_compute_ms = p.step_ms;
  if (!rovers_.empty()) r.rover_state = rovers_.front()->report().state;
  series_.row(r);
}

void MissionHarness::trace_row() {
  for (std::size_t a = 0; a < world_.agent_count(); ++a) {
    const Vec2 p = world_.state(a).position;
    trace_.row(world_.now_seconds(), world_.spec(a).name, p, s_.terrain->value(p));
  }
}

render::MapPicture MissionHarness::picture(const std::string& title) const {
  render::MapPicture pic;
  pic.title = title;
  pic.truth_safe = truth_safe_;
  pic.truth_field = truth_field_;
  pic.goal = s_.scout.explorer.goal;
  if (!scouts_driven_.empty()) pic.driven_path = scouts_driven_.front();
  pic.scout = world_.state(0).position;
  pic.measurements = measured_;
  // The map layers from the newest certificate's scout (a fleet's scouts that finished early
  // hold older ones); the first scout's plan and subgoal stay with it.
  if (!scouts_.empty()) {
    scouts_[newest_]->draw(pic, world_.state(newest_).position);
    if (newest_ != 0) {
      render::MapPicture own;
      scouts_.front()->draw(own, world_.state(0).position);
      pic.planned_path = own.planned_path;
      pic.subgoal = own.subgoal;
    }
  }
  for (std::size_t i = 1; i < scouts_.size(); ++i) {
    render::MapPicture own;
    scouts_[i]->draw(own, world_.state(i).position);
    pic.more_scouts.push_back({world_.state(i).position, scouts_driven_[i], own.planned_path,
                               own.subgoal, 0.0, s_.scout_params(i).explorer.goal});
  }
  const std::size_t n = s_.scout_count();
  for (std::size_t j = 0; j < s_.rover_count(); ++j) {
    const Vec2 at = world_.state(n + j).position;
    const double radius = s_.rover_params(j).radius;
    const std::vector<Vec2> plan = j < rovers_.size() ? rovers_[j]->plan() : std::vector<Vec2>{};
    const std::vector<Vec2> driven =
        j < rovers_driven_.size() ? rovers_driven_[j] : std::vector<Vec2>{};
    if (j == 0) {
      pic.rover = at;
      pic.rover_radius = radius;
      pic.rover_driven = driven;
      pic.rover_plan = plan;
    } else {
      pic.more_rovers.push_back({at, driven, plan, std::nullopt, radius, std::nullopt});
    }
  }
  return pic;
}

record::MissionResult MissionHarness::run(ScoutEndpoint& scout, RoverEndpoint* rover) {
  std::vector<RoverEndpoint*> rovers;
  if (s_.rover && rover) rovers.push_back(rover);
  return run({&scout}, rovers);
}

namespace {

// The harness's view of one scout during a run.
struct ScoutSlot {
  ScoutEndpoint* endpoint = nullptr;
  explicit ScoutSlot(const core::Grid& grid) : judge(grid) {}
  bool active = true, finished = false;
  std::uint64_t tick = 0;
  std::vector<gp::Measurement> readings;  // to deliver at its next tick (the fleet's batch)
  bool bootstrap = true;
  bool fleet_time_step = false;  // another scout's reading among them ends its iteration
  std::optional<Vec2> claim;     // its subgoal, from its last answer
  CertificateJudge judge;
  std::shared_ptr<const safety::Certificate> judged;
  std::uint64_t certificate_seq = 0;
  long uncertified = 0;
  // This tick.
  bool alive = true, ticked = false, measure = false, closes = false;
  Vec2 velocity;
};

struct RoverSlot {
  RoverEndpoint* endpoint = nullptr;
  bool active = true;
  double time = 0.0;
  double moved = -1.0;  // sim time of its first motion command
  long uncertified = 0;
  mission::RoverCommand command;
};

}  // namespace

record::MissionResult MissionHarness::run(const std::vector<ScoutEndpoint*>& scouts,
                                          const std::vector<RoverEndpoint*>& rovers) {
  SAEGT_THROW_UNLESS(scouts.size() == s_.scout_count(), "harness.scouts",
                     std::to_string(scouts.size()),
                     std::to_string(s_.scout_count()) + " scout endpoints (the scenario's)");
  SAEGT_THROW_UNLESS(rovers.size() == s_.rover_count(), "harness.rovers",
                     std::to_string(rovers.size()),
                     std::to_string(s_.rover_count()) + " rover endpoints (the scenario's)");
  const auto wall0 = std::chrono::steady_clock::now();
  scouts_ = scouts;
  rovers_ = rovers;
  newest_ = 0;
  const std::size_t n = scouts.size(), m = rovers.size();
  const bool fleet = n > 1;
  const double dt = s_.control_dt;
  trace_row();
  std::vector<ScoutSlot> sl;
  for (std::size_t i = 0; i < n; ++i) {
    sl.emplace_back(grid_);
    sl[i].endpoint = scouts[i];
    sl[i].readings = boot_;
  }
  std::vector<RoverSlot> rl(m);
  for (std::size_t j = 0; j < m; ++j) rl[j].endpoint = rovers[j];
  scouts_driven_.assign(n, {});
  rovers_driven_.assign(m, {});
  for (std::size_t i = 0; i < n; ++i) scouts_driven_[i] = {world_.state(i).position};
  for (std::size_t j = 0; j < m; ++j) rovers_driven_[j] = {world_.state(n + j).position};

  std::uint64_t fleet_seq = 0;  // the newest certificate any scout has answered with
  std::size_t fleet_source = 0;
  CertificateJudge fleet_judge(grid_);
  std::shared_ptr<const safety::Certificate> fleet_judged;
  std::string end = "time_limit";
  const auto any = [](const auto& v, auto pred) { return std::any_of(v.begin(), v.end(), pred); };
  // The other agents as agent `a` sees them at the start of the period.
  const auto others_of = [this, fleet, n](std::size_t a) {
    std::vector<core::AgentDisc> out;
    for (std::size_t i = 0; i < world_.agent_count() && !o_.agents_blind; ++i) {
      if (i == a) continue;
      // A fleet's earlier scouts rank before its later ones (core::AgentDisc::precedes).
      const bool precedes = fleet && a < n && i < a;
      out.push_back({world_.state(i).position, world_.spec(i).contact_radius(),
                     world_.spec(i).max_speed, precedes});
    }
    return out;
  };
  tick_ = 0;
  bool stop = false;
  while (!stop) {
    // The scouts, in fleet order; the claims are those of the last answers (the same view over
    // DDS, where the scouts answer in parallel).
    bool stepped = false;
    std::vector<std::optional<Vec2>> claims(n);
    for (std::size_t i = 0; i < n; ++i) claims[i] = sl[i].claim;
    // Every active scout's tick, posted before any answer is collected.
    std::vector<mission::ScoutTick> ticks(n);
    for (std::size_t i = 0; i < n; ++i) {
      ScoutSlot& c = sl[i];
      if (!c.active) continue;
      mission::ScoutTick& t = ticks[i];
      t.tick = c.tick;
      t.position = world_.state(i).position;
      t.now_s = world_.now_seconds();
      t.readings = c.readings;
      t.bootstrap = c.bootstrap;
      t.others = others_of(i);
      t.fleet_time_step = c.fleet_time_step;
      for (std::size_t k = 0; k < n && !o_.fleet_unshared; ++k) {
        if (k != i && claims[k] && sl[k].active) t.claims.push_back({*claims[k], k < i});
        // A scout that finished stands where it stopped for good: no subgoal there.
        if (k != i && sl[k].finished) t.claims.push_back({world_.state(k).position, true});
      }
      for (std::size_t j = 0; j < m && fleet && !o_.fleet_unshared; ++j) {  // a rover at its goal
        if (!rl[j].active) t.claims.push_back({world_.state(n + j).position, true});
      }
      c.endpoint->post(t);
    }
    for (std::size_t i = 0; i < n && !stop; ++i) {
      ScoutSlot& c = sl[i];
      c.ticked = c.measure = c.closes = false;
      c.velocity = {};
      ScoutReply sr;
      if (c.active) {
        sr = c.endpoint->step(ticks[i]);
      } else if (c.finished) {
        sr = c.endpoint->idle(world_.now_seconds());
      }
      if (sr.kind == Reply::kEnd) {
        end = sr.end;
        stop = true;
        break;
      }
      c.alive = sr.kind != Reply::kAbsent;
      c.ticked = c.active && sr.kind == Reply::kAnswer;
      if (!c.ticked) continue;
      c.readings.clear();
      c.bootstrap = false;
      c.fleet_time_step = false;
      if (sr.certificate && sr.certificate != c.judged) {
        c.judged = sr.certificate;
        c.judge.set(c.judged);
      }
      c.certificate_seq = sr.answer.certificate_seq;
      // The newest certificate, from the first scout that answered with it (the others with
      // the same seq hold the same certificate: docs/fleets.md).
      if (c.certificate_seq > fleet_seq || (c.certificate_seq == fleet_seq && i == fleet_source)) {
        fleet_seq = c.certificate_seq;
        fleet_source = newest_ = i;
        if (c.judged && c.judged != fleet_judged) {
          fleet_judged = c.judged;
          fleet_judge.set(fleet_judged);
        }
      }
      c.claim = sr.answer.claim;
      if (sr.answer.done) {
        c.active = false;
        c.finished = true;
        c.claim.reset();
      } else {
        c.velocity = sr.answer.velocity;
        c.measure = sr.answer.measure;
        c.closes = sr.answer.closes;
      }
      if (sr.answer.time_step && !stepped) {  // once per tick (a fleet steps together)
        stepped = true;
        series_row();
        if (on_time_step) on_time_step(*this);
      }
    }
    if (stop) break;
    const bool scouts_active = any(sl, [](const ScoutSlot& c) { return c.active; });
    const bool rovers_active = any(rl, [](const RoverSlot& r) { return r.active; });
    if (scouts_active && !rovers_active &&
        !any(sl, [](const ScoutSlot& c) { return c.active && c.alive; })) {
      end = "agent_lost";  // nothing else to run while the scouts are away
      break;
    }
    if (!scouts_active && m == 0) {
      end = "scout_done";
      break;
    }
    // The rovers, naming the fleet's newest certificate.
    const bool any_alive = any(sl, [](const ScoutSlot& c) { return c.alive; });
    const bool current = any(sl, [fleet_seq](const ScoutSlot& c) {
      return c.alive && (c.ticked || c.finished) && c.certificate_seq == fleet_seq;
    });
    const bool all_finished =
        std::all_of(sl.begin(), sl.end(), [](const ScoutSlot& c) { return c.finished; });
    std::vector<mission::RoverTick> rticks(m);
    for (std::size_t j = 0; j < m; ++j) {
      RoverSlot& r = rl[j];
      if (!r.active) continue;
      mission::RoverTick& t = rticks[j];
      t.tick = tick_;
      t.pose = {world_.state(n + j).position, world_.state(n + j).heading};
      t.others = others_of(n + j);
      t.now_s = world_.now_seconds();
      t.certificate_seq = fleet_seq;
      t.scout_alive = any_alive;
      t.scout_current = current;
      t.scout_finished = all_finished;
      r.endpoint->post(t);
    }
    for (std::size_t j = 0; j < m && !stop; ++j) {
      RoverSlot& r = rl[j];
      r.command = {};
      if (!r.active) continue;
      const RoverReply rr = r.endpoint->step(rticks[j]);
      if (rr.kind == Reply::kEnd) {
        end = rr.end;
        stop = true;
        break;
      }
      if (rr.done) {
        r.active = false;
        r.time = world_.now_seconds();
      } else {
        r.command = rr.command;
        if (r.moved < 0.0 && (r.command.v != 0.0 || r.command.omega != 0.0))
          r.moved = world_.now_seconds();
      }
    }
    if (stop) break;
    if (m > 0 && !scouts_active && !any(rl, [](const RoverSlot& r) { return r.active; })) {
      end = "scout_done";
      break;
    }
    for (std::size_t i = 0; i < n; ++i) world_.command_velocity(i, sl[i].velocity);
    for (std::size_t j = 0; j < m; ++j) {
      world_.command_unicycle(n + j, rl[j].command.v, rl[j].command.omega);
    }
    world_.step(dt);
    for (std::size_t i = 0; i < n; ++i) {
      const ScoutSlot& c = sl[i];
      if (!(c.ticked && c.active)) continue;
      const auto& a = world_.state(i);
      if (!c.judge.segment_certified(a.motion.a, a.motion.b)) ++sl[i].uncertified;
      if ((a.position - scouts_driven_[i].back()).norm() > 0.0) {
        scouts_driven_[i].push_back(a.position);
      }
    }
    trace_row();
    for (std::size_t j = 0; j < m; ++j) {
      const auto& a = world_.state(n + j);
      if (!fleet_judge.footprint_certified(a.motion, world_.spec(n + j).radius)) {
        ++rl[j].uncertified;
      }
      if ((a.position - rovers_driven_[j].back()).norm() > 0.0) {
        rovers_driven_[j].push_back(a.position);
      }
    }
    bool trapped = false;
    for (std::size_t a = 0; a < world_.agent_count(); ++a) trapped |= world_.state(a).trapped;
    if (trapped) {
      end = "trapped";
      break;
    }
    // The readings: one scout's own alone; a fleet's shared, in fleet order, by every scout.
    std::vector<gp::Measurement> batch;
    std::vector<bool> closed(n, false);
    for (std::size_t i = 0; i < n; ++i) {
      if (!(sl[i].ticked && sl[i].measure)) continue;
      const Vec2 p = world_.state(i).position;
      batch.push_back({p, sensor_.measure(p)});
      measured_.push_back(p);
      closed[i] = sl[i].closes;
    }
    for (std::size_t i = 0, b = 0; i < n; ++i) {
      const bool measured = sl[i].ticked && sl[i].measure;
      if (sl[i].active && (!fleet || !o_.fleet_unshared)) {
        sl[i].readings.insert(sl[i].readings.end(), batch.begin(), batch.end());
        for (std::size_t k = 0; k < n && fleet; ++k) sl[i].fleet_time_step |= k != i && closed[k];
      } else if (sl[i].active && measured) {
        sl[i].readings.push_back(batch[b]);  // the negative control: its own reading alone
      }
      b += measured;
    }
    if (world_.now_seconds() > s_.max_sim_time) break;
    if (on_tick) on_tick(*this);
    ++tick_;
    for (ScoutSlot& c : sl) {
      if (c.ticked && c.active) ++c.tick;
    }
  }
  const auto wall1 = std::chrono::steady_clock::now();
  end_ = end;

  std::vector<record::ScoutMember> members;
  for (std::size_t i = 0; i < n; ++i) {
    record::ScoutMember mb;
    mb.id = world_.spec(i).name;
    mb.summary = scouts[i]->summary();
    const std::string outcome = mb.summary.outcome;
    mb.summary.outcome = world_.state(i).trapped ? "trapped" : sl[i].finished ? outcome : end;
    mb.summary.reached_goal = sl[i].finished && outcome == "reached_goal";
    if (mb.summary.safe.size() != static_cast<std::size_t>(grid_.size())) {
      mb.summary.safe.assign(static_cast<std::size_t>(grid_.size()), 0);
    }
    mb.has_goal = s_.scout_params(i).explorer.goal.has_value();
    mb.unsafe_steps = world_.state(i).unsafe_steps;
    mb.uncertified_steps = sl[i].uncertified;
    mb.path_length_m = world_.state(i).distance;
    mb.heading_reversals = record::heading_reversals(scouts_driven_[i]);
    members.push_back(std::move(mb));
  }
  record::SimSummary sim;
  for (std::size_t a = 0; a < world_.agent_count(); ++a) {
    sim.undecided_steps += world_.state(a).undecided_steps;
  }
  sim.control_periods = static_cast<long>(tick_);
  sim.contacts = static_cast<long>(world_.contacts());
  sim.closest_approach_m = world_.closest_approach();
  sim.sim_time_s = world_.now_seconds();
  sim.wall_time_s = std::chrono::duration<double>(wall1 - wall0).count();
  std::vector<record::RoverMember> rover_members;
  for (std::size_t j = 0; j < m; ++j) {
    const RoverReport rep = rovers[j]->report();
    const auto& a = world_.state(n + j);
    record::RoverMember rm;
    rm.id = world_.spec(n + j).name;
    record::RoverSummary& rs = rm.summary;
    rs.reached_goal = rep.reached_goal;
    rs.state = rep.state;
    rs.reason = rep.reached_goal ? std::string() : rep.reason;
    rs.path_length_m = a.distance;
    rs.unsafe_steps = a.unsafe_steps;
    rs.uncertified_steps = rl[j].uncertified;
    rs.time_s = rep.reached_goal && rl[j].time > 0 ? rl[j].time : world_.now_seconds();
    rs.drive_time_s = rl[j].moved >= 0.0 ? rs.time_s - rl[j].moved : 0.0;
    rs.speed = s_.rover_params(j).tracker.speed;
    rs.plans = rep.plans;
    rs.replans = rep.replans;
    rs.holds = rep.holds;
    rs.shielded_periods = rep.shielded_periods;
    rs.agent_waits = rep.agent_waits;
    rs.give_ways = rep.give_ways;
    rs.last_plan_status = rep.last_plan_status;
    rover_members.push_back(std::move(rm));
  }
  record::MissionResult r = record::evaluate(s_, members, sim, rover_members);
  r.final_polygons = scouts[newest_]->final_polygons(world_.state(newest_).position);
  if (annotate) annotate(r.metrics);
  if (!o_.out_dir.empty()) {
    trace_.close();
    if (o_.write_picture) {
      const record::ScoutSummary& sc = members.front().summary;
      render::write_png(grid_,
                        picture(s_.name + "  " + o_.picture_label + " (" + sc.outcome + ", " +
                                std::to_string(sc.iterations) + " iterations)"),
                        (fs::path(o_.out_dir) / "final.png").string());
      std::vector<double> it, area, dist;
      for (const record::SeriesRow& row : series_.rows()) {
        it.push_back(static_cast<double>(row.iteration));
        area.push_back(row.certified_area_m2);
        if (s_.scout.explorer.goal) dist.push_back(row.distance_to_goal_m);
      }
      render::write_series_png(s_.name + "  " + o_.picture_label + ": per time step", it, area,
                               dist, (fs::path(o_.out_dir) / "series.png").string());
    }
    record::write_file_atomically((fs::path(o_.out_dir) / "metrics.json").string(),
                                  r.metrics.dump(2) + "\n", "--out");
  }
  return r;
}

}  // namespace saegt::harness
