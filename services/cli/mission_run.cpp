#include "mission_run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>

#include "render.hpp"
#include "replay.hpp"
#include "saegt/geometry/certified_region.hpp"
#include "saegt/mission/rover_mission.hpp"
#include "saegt/mission/scout_mission.hpp"
#include "saegt/safety/certificate.hpp"
#include "saegt/sim/world.hpp"

namespace saegt::cli {

namespace fs = std::filesystem;
using core::CellIndex;
using core::Vec2;
using nlohmann::json;

namespace {

json ring_json(const geometry::Ring& r) {
  json a = json::array();
  for (const Vec2& p : r) a.push_back({p.x, p.y});
  return a;
}

json certificate_json(int iteration, const safety::Certificate& cert, const core::Grid& grid,
                      Vec2 robot) {
  json discs = json::array();
  for (const auto& d : cert.discs()) {
    discs.push_back({d.centre.x, d.centre.y, std::isinf(d.radius) ? json("inf") : json(d.radius)});
  }
  // The certified polygon of the robot's component (strictly certified squares), when it has one.
  json polygons = json::array();
  if (const auto r = geometry::build_certified_region(grid, cert, robot)) {
    json holes = json::array();
    for (const auto& h : r.region->polygon.holes) holes.push_back(ring_json(h));
    polygons.push_back(
        {{"outer", ring_json(r.region->polygon.outer)}, {"holes", std::move(holes)}});
  }
  return {{"iteration", iteration}, {"discs", std::move(discs)}, {"polygons", std::move(polygons)}};
}

std::string numbered(const std::string& prefix, int i, const char* ext) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%04d", i);
  return prefix + buf + ext;
}

}  // namespace

MissionResult run_mission(const scenario::Scenario& s, const MissionOptions& opt) {
  const auto wall0 = std::chrono::steady_clock::now();
  const core::Grid grid(s.grid);
  const double h = s.scout.explorer.safety.h;
  std::vector<sim::AgentSpec> specs = record::agent_specs(s);
  if (opt.rover_true_radius && specs.size() > 1) specs[1].radius = *opt.rover_true_radius;
  sim::World world(s.terrain, h, specs);
  record::CertificateJudge judge(grid);
  std::optional<mission::RoverMission> rover;
  if (s.rover) rover.emplace(*s.rover);
  std::shared_ptr<const mission::RoverCertificate> rover_cert;
  std::vector<Vec2> rover_driven;
  long rover_uncertified = 0;
  double rover_time = 0.0;
  sim::ProprioceptiveSensor sensor(s.terrain, s.sensor_noise, s.seed);
  mission::ScoutMission mission(grid, s.scout, s.initial_safe, s.scout_start);

  const std::vector<std::uint8_t> truth_safe = record::truth_safe_mask(s);

  if (!opt.out_dir.empty()) {
    record::make_directory(opt.out_dir, "--out");
    if (opt.frames) record::make_directory((fs::path(opt.out_dir) / "frames").string(), "--out");
    if (opt.dump_certificates > 0) {
      record::make_directory((fs::path(opt.out_dir) / "certificates").string(), "--out");
    }
  }
  record::TraceWriter trace(!opt.out_dir.empty() && opt.write_trace
                                ? (fs::path(opt.out_dir) / "trace.csv").string()
                                : std::string());
  auto trace_row = [&]() {
    for (std::size_t a = 0; a < world.agent_count(); ++a) {
      const Vec2 p = world.state(a).position;
      trace.row(world.now_seconds(), world.spec(a).name, p, s.terrain->value(p));
    }
  };

  // Bootstrap: random readings inside the initial safe disc (the paper's initialisation).
  std::vector<Vec2> measured;
  {
    const std::vector<gp::Measurement> boot = record::bootstrap_readings(s, sensor);
    for (const auto& m : boot) measured.push_back(m.position);
    mission.bootstrap(boot);
  }

  std::vector<Vec2> driven{world.state(0).position};
  std::vector<double> step_ms;
  std::vector<gp::Measurement> readings;
  long uncertified_steps = 0;
  int last_t = 0, last_frame_iter = -1, judge_t = -1;
  auto picture = [&](const std::string& title) {
    render::MapPicture pic;
    pic.title = title;
    pic.truth_safe = truth_safe;
    const auto& sm = mission.explorer().safety();
    pic.safe.resize(truth_safe.size());
    pic.frontier.resize(truth_safe.size());
    for (CellIndex k = 0; k < grid.size(); ++k) {
      pic.safe[k] = sm.is_safe(k);
      pic.frontier[k] = sm.is_frontier(k);
    }
    if (mission.explorer().subgoal()) pic.subgoal = mission.explorer().subgoal()->position;
    pic.goal = s.scout.explorer.goal;
    pic.driven_path = driven;
    pic.planned_path = mission.path();
    pic.scout = world.state(0).position;
    pic.measurements = measured;
    if (const auto& reg = mission.region()) {
      pic.obstacles = reg->pockets;
      pic.obstacles.insert(pic.obstacles.end(), reg->interior.begin(), reg->interior.end());
    }
    pic.local_free_space = mission.local_free_space();
    // The diffeomorphic controller's LF is a model-space cell (drawn in map coordinates, as the
    // paper's figures do); the fallback's is the physical local free space.
    pic.local_free_space_label =
        mission.diffeomorphic_leg() ? "free space (model cell)" : "free space (physical)";
    if (rover) {
      pic.rover = world.state(1).position;
      pic.rover_radius = s.rover->radius;
      pic.rover_plan = rover->plan();
      pic.rover_driven = rover_driven;
    }
    return pic;
  };
  auto progress = [&](bool final_line) {
    if (!opt.progress) return;
    const auto& sm = mission.explorer().safety();
    const double area =
        static_cast<double>(sm.safe_count()) * grid.resolution() * grid.resolution();
    char line[200];
    const auto& goal = s.scout.explorer.goal;
    const double dgoal = goal ? (world.state(0).position - *goal).norm() : 0.0;
    std::snprintf(line, sizeof(line),
                  "iteration %4d  certified %8.2f m^2  frontier %6zu  distance to goal %s",
                  mission.iterations(), area, sm.frontier_count(),
                  goal ? (std::to_string(dgoal).substr(0, 7) + " m").c_str() : "n/a (goal-free)");
    if (opt.progress_in_place) {
      *opt.progress << '\r' << line << "\033[K" << (final_line ? "\n" : "") << std::flush;
    } else if (final_line || mission.iterations() % 25 == 0) {
      *opt.progress << line << '\n' << std::flush;
    }
  };

  trace_row();
  if (rover) rover_driven.push_back(world.state(1).position);
  const double dt = s.control_dt;
  bool scout_active = true;
  while (scout_active || (rover && !rover->done())) {
    mission::ScoutCommand cmd;
    if (scout_active) {
      const auto c0 = std::chrono::steady_clock::now();
      cmd = mission.tick(world.state(0).position, dt, readings);
      const auto c1 = std::chrono::steady_clock::now();
      readings.clear();
      const int t_now = mission.explorer().t();
      if (t_now != last_t) {  // a time step of Algorithm 1 ran in this tick
        step_ms.push_back(std::chrono::duration<double, std::milli>(c1 - c0).count());
        last_t = t_now;
        if (rover && !rover->done()) {
          // The certificate as the scout publishes it, seen through the rover's footprint.
          rover_cert = mission::rover_certificate(
              *s.rover, record::certificate_polygons(mission, grid, world.state(0).position),
              static_cast<std::uint64_t>(t_now), world.now_seconds());
        }
        const int it = mission.iterations();
        if (it != last_frame_iter) {
          last_frame_iter = it;
          progress(false);
          if (opt.frames && !opt.out_dir.empty()) {
            render::write_png(
                grid, picture(s.name + "  iteration " + std::to_string(it)),
                numbered((fs::path(opt.out_dir) / "frames" / "").string(), it, ".png"));
          }
          if (opt.dump_certificates > 0 && !opt.out_dir.empty() &&
              it % opt.dump_certificates == 0) {
            write_file_atomically(
                numbered((fs::path(opt.out_dir) / "certificates" / "iter_").string(), it, ".json"),
                certificate_json(it, mission.certificate(), grid, world.state(0).position).dump() +
                    "\n");
          }
        }
      }
      if (mission.done()) {
        scout_active = false;
        cmd = {};
      }
    }
    if (!scout_active && !rover) break;
    world.command_velocity(0, cmd.velocity);
    if (rover) {
      mission::RoverInputs in;
      in.pose = {world.state(1).position, world.state(1).heading};
      in.now_s = world.now_seconds();
      in.scout_alive = true;
      in.certificate_final = !scout_active;
      in.confirmed_s = world.now_seconds();  // the scout runs in this process: always current
      in.certificate = rover_cert;
      const mission::RoverCommand rc = rover->tick(in, dt);
      world.command_unicycle(1, rc.v, rc.omega);
      if (rover->done()) {
        rover_time = world.now_seconds();
        if (!scout_active) break;
      }
    }
    if (mission.explorer().t() != judge_t) {
      // The certificate valid for this period (the one the scout's command was computed with).
      judge.set(std::make_shared<const safety::Certificate>(mission.certificate()));
      judge_t = mission.explorer().t();
    }
    world.step(dt);
    if (scout_active) {
      const Vec2 p = world.state(0).position;
      if (!judge.segment_certified(world.state(0).motion.a, world.state(0).motion.b)) {
        ++uncertified_steps;
      }
      if ((p - driven.back()).norm() > 0.0) driven.push_back(p);
    }
    trace_row();
    if (rover) {
      const Vec2 q = world.state(1).position;
      if (!judge.footprint_certified(world.state(1).motion, world.spec(1).radius)) {
        ++rover_uncertified;
      }
      if ((q - rover_driven.back()).norm() > 0.0) rover_driven.push_back(q);
      if (world.state(1).trapped) break;
    }
    if (world.state(0).trapped) break;
    if (scout_active && cmd.measure) {
      const Vec2 p = world.state(0).position;
      readings.push_back({p, sensor.measure(p)});
      measured.push_back(p);
    }
    if (world.now_seconds() > s.max_sim_time) break;
  }
  progress(true);
  const auto wall1 = std::chrono::steady_clock::now();

  const auto& sm = mission.explorer().safety();
  const bool reached = mission.outcome() == mission::Outcome::kReachedGoal;
  const std::string outcome = world.state(0).trapped ? "trapped"
                              : mission.done()       ? mission::to_string(mission.outcome())
                                                     : "time_limit";
  record::ScoutSummary scout;
  scout.outcome = outcome;
  scout.reached_goal = reached;
  scout.iterations = mission.iterations();
  scout.time_steps = mission.explorer().t();
  scout.measurements = static_cast<long>(mission.explorer().measurements());
  scout.safe.assign(static_cast<std::size_t>(grid.size()), 0);
  for (CellIndex k : sm.safe_cells()) scout.safe[k] = 1;
  scout.shield_activations = mission.shield_activations();
  scout.controller_fallbacks = mission.controller_fallbacks();
  scout.fallback_reasons = mission.fallback_reasons();
  scout.step_ms_median = record::percentile(step_ms, 0.5);
  scout.step_ms_p95 = record::percentile(step_ms, 0.95);
  scout.step_ms_max = record::percentile(step_ms, 1.0);
  record::SimSummary simsum;
  simsum.unsafe_steps = world.state(0).unsafe_steps;
  simsum.uncertified_steps = uncertified_steps;
  for (std::size_t a = 0; a < world.agent_count(); ++a) {
    simsum.undecided_steps += world.state(a).undecided_steps;
  }
  simsum.path_length_m = world.state(0).distance;
  simsum.sim_time_s = world.now_seconds();
  simsum.wall_time_s = std::chrono::duration<double>(wall1 - wall0).count();
  record::RoverSummary rs;
  if (rover) {
    rs.reached_goal = rover->done();
    rs.state = mission::to_string(rover->state());
    rs.reason = rover->reason();
    rs.path_length_m = world.state(1).distance;
    rs.unsafe_steps = world.state(1).unsafe_steps;
    rs.uncertified_steps = rover_uncertified;
    rs.time_s = rover->done() ? rover_time : world.now_seconds();
    rs.plans = rover->plans();
    rs.replans = rover->replans();
    rs.holds = rover->holds();
    rs.shielded_periods = rover->shielded_periods();
    rs.last_plan_status = planning::to_string(rover->last_status());
  }
  MissionResult r = record::evaluate(s, scout, simsum, rover ? &rs : nullptr);
  r.final_polygons = record::certificate_polygons(mission, grid, world.state(0).position);

  if (!opt.out_dir.empty()) {
    trace.close();
    if (opt.write_picture) {
      render::write_png(grid,
                        picture(s.name + "  final (" + outcome + ", " +
                                std::to_string(mission.iterations()) + " iterations)"),
                        (fs::path(opt.out_dir) / "final.png").string());
    }
    if (opt.dump_certificates > 0 && mission.iterations() % opt.dump_certificates != 0) {
      write_file_atomically(numbered((fs::path(opt.out_dir) / "certificates" / "iter_").string(),
                                     mission.iterations(), ".json"),
                            certificate_json(mission.iterations(), mission.certificate(), grid,
                                             world.state(0).position)
                                    .dump() +
                                "\n");
    }
    write_file_atomically((fs::path(opt.out_dir) / "metrics.json").string(),
                          r.metrics.dump(2) + "\n");
  }
  return r;
}

}  // namespace saegt::cli
