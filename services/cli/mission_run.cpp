#include "mission_run.hpp"

#include "mission_record.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>

#include "harness.hpp"
#include "in_process.hpp"
#include "render.hpp"
#include "replay.hpp"
#include "saegt/geometry/certified_region.hpp"
#include "saegt/safety/certificate.hpp"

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
  const core::Grid grid(s.grid);
  if (!opt.out_dir.empty()) {
    record::make_directory(opt.out_dir, "--out");
    if (opt.frames) record::make_directory((fs::path(opt.out_dir) / "frames").string(), "--out");
    if (opt.dump_certificates > 0) {
      record::make_directory((fs::path(opt.out_dir) / "certificates").string(), "--out");
    }
  }
  harness::HarnessOptions ho;
  ho.out_dir = opt.out_dir;
  ho.write_trace = opt.write_trace;
  ho.write_picture = opt.write_picture;
  ho.rover_true_radius = opt.rover_true_radius;
  ho.agents_blind = opt.agents_blind;
  harness::MissionHarness h(s, ho);
  // The agents: one scout (and its rover), or a fleet whose scouts hand the rovers the shared
  // certificate (docs/fleets.md).
  const harness::InProcessFleet fleet(s);
  const mission::ScoutMission& mission = fleet.scouts().front()->agent().mission();
  std::vector<const harness::InProcessScout*> scout_views;
  for (const auto& sc : fleet.scouts()) scout_views.push_back(sc.get());
  std::vector<const harness::InProcessRover*> rover_views;
  for (const auto& r : fleet.rovers()) rover_views.push_back(r.get());

  auto progress = [&](bool final_line) {
    if (!opt.progress) return;
    const auto& sm = mission.explorer().safety();
    const double area =
        static_cast<double>(sm.safe_count()) * grid.resolution() * grid.resolution();
    char line[200];
    const auto& goal = s.scout.explorer.goal;
    const double dgoal = goal ? (h.world().state(0).position - *goal).norm() : 0.0;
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
  auto dump = [&](int it) {
    write_file_atomically(
        numbered((fs::path(opt.out_dir) / "certificates" / "iter_").string(), it, ".json"),
        certificate_json(it, mission.certificate(), grid, h.world().state(0).position).dump() +
            "\n");
  };
  std::optional<MissionRecording> rec;
  if (!opt.record_file.empty()) rec.emplace(opt.record_file, s, opt.scenario_text);
  if (rec) h.on_tick = [&](const harness::MissionHarness& hh) { rec->tick(hh); };
  int last_frame_iter = -1;
  h.on_time_step = [&](const harness::MissionHarness& hh) {
    if (rec) rec->time_step(hh, scout_views, rover_views);
    const int it = mission.iterations();
    if (it == last_frame_iter) return;
    last_frame_iter = it;
    progress(false);
    if (opt.frames && !opt.out_dir.empty()) {
      render::write_png(grid, hh.picture(s.name + "  iteration " + std::to_string(it)),
                        numbered((fs::path(opt.out_dir) / "frames" / "").string(), it, ".png"));
    }
    if (opt.dump_certificates > 0 && !opt.out_dir.empty() && it % opt.dump_certificates == 0) {
      dump(it);
    }
  };
  MissionResult r = h.run(fleet.scout_endpoints(), fleet.rover_endpoints());
  progress(true);
  if (rec) {
    const auto& recorder = rec->finish();
    if (opt.progress) {
      *opt.progress << "recorded " << recorder.messages() << " messages on "
                    << recorder.topics().size() << " topics to " << opt.record_file << "\n";
    }
  }
  if (!opt.out_dir.empty() && opt.dump_certificates > 0 &&
      mission.iterations() % opt.dump_certificates != 0) {
    dump(mission.iterations());
  }
  return r;
}

}  // namespace saegt::cli
