#include "harness.hpp"
#include "setup.hpp"

#include <chrono>
#include <filesystem>

namespace saegt::harness {

namespace fs = std::filesystem;
using core::Vec2;

namespace {

std::vector<sim::AgentSpec> specs_for(const scenario::Scenario& s, std::optional<double> radius) {
  std::vector<sim::AgentSpec> specs = scenario::agent_specs(s);
  if (radius && specs.size() > 1) specs[1].radius = *radius;
  return specs;
}

}  // namespace

MissionHarness::MissionHarness(const scenario::Scenario& s, HarnessOptions o)
    : s_(s),
      o_(std::move(o)),
      grid_(s.grid),
      world_(s.terrain, s.scout.explorer.safety.h, specs_for(s, o_.rover_true_radius)),
      sensor_(s.terrain, s.sensor_noise, s.seed),
      judge_(grid_),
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
  const ScoutEndpoint::Progress p = scout_->progress();
  record::SeriesRow r;
  r.iteration = p.iteration;
  r.sim_time_s = world_.now_seconds();
  r.certified_area_m2 = p.certified_area_m2;
  r.frontier_cells = p.frontier_cells;
  if (s_.scout.explorer.goal)
    r.distance_to_goal_m = (world_.state(0).position - *s_.scout.explorer.goal).norm();
  r.step_compute_ms = p.step_ms;
  if (rover_) r.rover_state = rover_->report().state;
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
  pic.driven_path = driven_;
  pic.scout = world_.state(0).position;
  pic.measurements = measured_;
  if (scout_) scout_->draw(pic, world_.state(0).position);
  if (s_.rover) {
    pic.rover = world_.state(1).position;
    pic.rover_radius = s_.rover->radius;
    pic.rover_driven = rover_driven_;
    if (rover_) pic.rover_plan = rover_->plan();
  }
  return pic;
}

record::MissionResult MissionHarness::run(ScoutEndpoint& scout, RoverEndpoint* rover) {
  const auto wall0 = std::chrono::steady_clock::now();
  scout_ = &scout;
  rover_ = s_.rover ? rover : nullptr;
  const double dt = s_.control_dt;
  driven_ = {world_.state(0).position};
  trace_row();
  if (rover_) rover_driven_ = {world_.state(1).position};

  std::vector<gp::Measurement> readings = boot_;
  bool bootstrap = true;
  bool scout_active = true, scout_finished = false, rover_active = rover_ != nullptr;
  std::uint64_t scout_tick = 0, certificate_seq = 0;
  std::shared_ptr<const safety::Certificate> judged;
  long uncertified = 0, rover_uncertified = 0;
  double rover_time = 0.0;
  double rover_moved = -1.0;  // sim time of the rover's first motion command
  std::string end = "time_limit";
  // The other agents as agent `a` sees them at the start of the period.
  const auto others_of = [this](std::size_t a) {
    std::vector<core::AgentDisc> out;
    for (std::size_t i = 0; i < world_.agent_count() && !o_.agents_blind; ++i) {
      if (i == a) continue;
      out.push_back(
          {world_.state(i).position, world_.spec(i).contact_radius(), world_.spec(i).max_speed});
    }
    return out;
  };
  tick_ = 0;
  while (true) {
    ScoutReply sr;
    if (scout_active) {
      mission::ScoutTick t;
      t.tick = scout_tick;
      t.position = world_.state(0).position;
      t.now_s = world_.now_seconds();
      t.readings = readings;
      t.bootstrap = bootstrap;
      t.others = others_of(0);
      sr = scout.step(t);
    } else if (scout_finished) {
      sr = scout.idle(world_.now_seconds());
    }
    if (sr.kind == Reply::kEnd) {
      end = sr.end;
      break;
    }
    if (sr.kind == Reply::kAbsent && scout_active && !rover_active) {
      end = "agent_lost";  // nothing else to run while the scout is away
      break;
    }
    const bool scout_alive = sr.kind != Reply::kAbsent;
    const bool scout_ticked = scout_active && sr.kind == Reply::kAnswer;
    Vec2 velocity;
    bool measure = false;
    if (scout_ticked) {
      readings.clear();
      bootstrap = false;
      if (sr.certificate && sr.certificate != judged) {
        judged = sr.certificate;
        judge_.set(judged);
      }
      certificate_seq = sr.answer.certificate_seq;
      if (sr.answer.done) {
        scout_active = false;
        scout_finished = true;
      } else {
        velocity = sr.answer.velocity;
        measure = sr.answer.measure;
      }
      if (sr.answer.time_step) {
        series_row();
        if (on_time_step) on_time_step(*this);
      }
    }
    if (!scout_active && !rover_) {
      end = scout_finished ? "scout_done" : "agent_lost";
      break;
    }
    mission::RoverCommand rc;
    if (rover_active) {
      mission::RoverTick t;
      t.tick = tick_;
      t.pose = {world_.state(1).position, world_.state(1).heading};
      t.others = others_of(1);
      t.now_s = world_.now_seconds();
      t.certificate_seq = certificate_seq;
      t.scout_alive = scout_alive;
      t.scout_current = scout_alive && (scout_ticked || scout_finished);
      t.scout_finished = scout_finished;
      const RoverReply rr = rover_->step(t);
      if (rr.kind == Reply::kEnd) {
        end = rr.end;
        break;
      }
      if (rr.done) {
        rover_active = false;
        rover_time = world_.now_seconds();
      } else {
        rc = rr.command;
        if (rover_moved < 0.0 && (rc.v != 0.0 || rc.omega != 0.0))
          rover_moved = world_.now_seconds();
      }
    }
    if (rover_ && !scout_active && !rover_active) {
      end = scout_finished ? "scout_done" : "agent_lost";
      break;
    }
    world_.command_velocity(0, velocity);
    if (rover_) world_.command_unicycle(1, rc.v, rc.omega);
    world_.step(dt);
    if (scout_ticked && scout_active) {
      const auto& a = world_.state(0);
      if (!judge_.segment_certified(a.motion.a, a.motion.b)) ++uncertified;
      if ((a.position - driven_.back()).norm() > 0.0) driven_.push_back(a.position);
    }
    trace_row();
    if (rover_) {
      const auto& r = world_.state(1);
      if (!judge_.footprint_certified(r.motion, world_.spec(1).radius)) ++rover_uncertified;
      if ((r.position - rover_driven_.back()).norm() > 0.0) rover_driven_.push_back(r.position);
    }
    if (world_.state(0).trapped || (rover_ && world_.state(1).trapped)) {
      end = "trapped";
      break;
    }
    if (scout_ticked && measure) {
      const Vec2 p = world_.state(0).position;
      readings.push_back({p, sensor_.measure(p)});
      measured_.push_back(p);
    }
    if (world_.now_seconds() > s_.max_sim_time) break;
    if (on_tick) on_tick(*this);
    ++tick_;
    if (scout_ticked && scout_active) ++scout_tick;
  }
  const auto wall1 = std::chrono::steady_clock::now();
  end_ = end;

  record::ScoutSummary sc = scout.summary();
  const std::string scout_outcome = sc.outcome;
  sc.outcome = world_.state(0).trapped ? "trapped" : scout_finished ? scout_outcome : end;
  sc.reached_goal = scout_finished && scout_outcome == "reached_goal";
  if (sc.safe.size() != static_cast<std::size_t>(grid_.size())) {
    sc.safe.assign(static_cast<std::size_t>(grid_.size()), 0);
  }
  record::SimSummary sim;
  sim.unsafe_steps = world_.state(0).unsafe_steps;
  sim.uncertified_steps = uncertified;
  for (std::size_t a = 0; a < world_.agent_count(); ++a) {
    sim.undecided_steps += world_.state(a).undecided_steps;
  }
  sim.path_length_m = world_.state(0).distance;
  sim.heading_reversals = record::heading_reversals(driven_);
  sim.control_periods = static_cast<long>(tick_);
  sim.contacts = static_cast<long>(world_.contacts());
  sim.closest_approach_m = world_.closest_approach();
  sim.sim_time_s = world_.now_seconds();
  sim.wall_time_s = std::chrono::duration<double>(wall1 - wall0).count();
  record::RoverSummary rs;
  if (rover_) {
    const RoverReport rep = rover_->report();
    rs.reached_goal = rep.reached_goal;
    rs.state = rep.state;
    rs.reason = rep.reached_goal ? std::string() : rep.reason;
    rs.path_length_m = world_.state(1).distance;
    rs.unsafe_steps = world_.state(1).unsafe_steps;
    rs.uncertified_steps = rover_uncertified;
    rs.time_s = rep.reached_goal && rover_time > 0 ? rover_time : world_.now_seconds();
    rs.drive_time_s = rover_moved >= 0.0 ? rs.time_s - rover_moved : 0.0;
    rs.speed = s_.rover ? s_.rover->tracker.speed : 0.0;
    rs.plans = rep.plans;
    rs.replans = rep.replans;
    rs.holds = rep.holds;
    rs.shielded_periods = rep.shielded_periods;
    rs.agent_waits = rep.agent_waits;
    rs.give_ways = rep.give_ways;
    rs.last_plan_status = rep.last_plan_status;
  }
  record::MissionResult r = record::evaluate(s_, sc, sim, rover_ ? &rs : nullptr);
  r.final_polygons = scout.final_polygons(world_.state(0).position);
  if (annotate) annotate(r.metrics);
  if (!o_.out_dir.empty()) {
    trace_.close();
    if (o_.write_picture) {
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
