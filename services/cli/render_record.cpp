// Pictures of a recorded mission (see render_record.hpp).
#include "render_record.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>

#include "codec.hpp"
#include "record.hpp"
#include "recording.hpp"
#include "region_delta.hpp"
#include "render.hpp"
#include "saegt/core/error.hpp"
#include "saegt/mission/certificate_acceptance.hpp"
#include "scenario.hpp"

namespace saegt::cli {

namespace fs = std::filesystem;

namespace {

std::string frame_path(const std::string& dir, int n) {
  char name[32];
  std::snprintf(name, sizeof(name), "%04d.png", n);
  return (fs::path(dir) / "frames" / name).string();
}

}  // namespace

int render_record(const RenderRecordOptions& o) {
  std::vector<recording::Entry> entries;
  mcap::ReadReport report;
  std::map<std::string, std::map<std::string, std::string>> metadata;
  try {
    entries = recording::read_entries(o.record_file, &report);
    metadata = recording::inspect(o.record_file).metadata;
  } catch (const std::exception& e) {
    throw core::ConfigError("--record", o.record_file,
                            std::string("an MCAP recording (") + e.what() + ")");
  }
  if (!report.complete) {
    std::cerr << "saegt: " << o.record_file << " is incomplete (" << report.stopped_because
              << "); rendering its " << entries.size() << " complete messages\n";
  }
  record::make_directory(o.out_dir, "--out");
  if (o.every > 0) record::make_directory((fs::path(o.out_dir) / "frames").string(), "--out");

  // The true field, when the recording carries a scenario that loads on its own.
  std::optional<scenario::Scenario> truth;
  const auto mission = metadata.find("saegt.mission");
  if (mission != metadata.end() && !mission->second["scenario"].empty()) {
    const std::string path = (fs::path(o.out_dir) / "scenario.yaml").string();
    record::write_file_atomically(path, mission->second["scenario"], "--out");
    try {
      const std::string seed = mission->second["seed"];
      truth = scenario::load_scenario(
          path, seed.empty() ? std::nullopt : std::optional<std::uint64_t>(std::stoull(seed)));
    } catch (const std::exception& e) {
      std::cerr << "saegt: the recorded scenario does not load on its own (" << e.what()
                << "); drawing without the true field\n";
    }
  }

  render::MapPicture pic;
  std::optional<core::GridParams> grid;
  if (truth) {
    pic.truth_safe = record::truth_safe_mask(*truth);
    const core::Grid g(truth->grid);
    pic.truth_field.resize(static_cast<std::size_t>(g.size()));
    for (core::CellIndex k = 0; k < g.size(); ++k) {
      pic.truth_field[k] = static_cast<float>(truth->terrain->value(g.centre(k)));
    }
  }
  const std::string region_topic = "saegt/" + o.scout + "/safe_region";
  const std::string delta_topic = "saegt/" + o.scout + "/safe_region_delta";
  // Keyframes and deltas rebuilt into whole certificates (region_delta.hpp), each verified
  // against itself before it is drawn (and, for a keyframe, before deltas are applied to it).
  transport::RegionAssembler assembler;
  std::vector<std::string> broken;
  int certificates = 0, refused = 0, frames = 0;
  std::uint64_t last_seq = 0;
  std::string mission_id;
  std::optional<msg::Frontier> frontier;
  auto draw = [&](const std::string& path, const std::string& title) {
    const core::Grid g(*grid);
    render::MapPicture p = pic;
    p.title = title;
    if (p.truth_field.size() != static_cast<std::size_t>(g.size())) {
      p.truth_field.clear();
      p.truth_safe.clear();
    }
    if (frontier) {
      p.frontier.assign(p.safe.size(), 0);
      for (std::uint32_t k : frontier->cells()) {
        if (k < p.frontier.size()) p.frontier[k] = 1;
      }
    }
    render::write_png(g, p, path);
  };
  const transport::AcceptRegion accept = [&](const msg::SafeRegion& m) {
    std::string why;
    std::optional<mission::CertificateClaim> claim = transport::decode_safe_region(m, nullptr, why);
    if (claim) {
      mission::AcceptanceParams self;
      self.mission_id = claim->mission_id;
      self.grid = claim->grid;
      if (const auto bad = mission::verify_certificate(*claim, self, nullptr, nullptr)) {
        why = bad->text();
        claim.reset();
      }
    }
    if (!claim) {
      ++refused;
      std::cerr << "saegt: certificate refused, not drawn: " << why << "\n";
      return false;
    }
    grid = claim->grid;
    pic.safe = claim->safe;
    last_seq = claim->seq;
    mission_id = claim->mission_id;
    ++certificates;
    if (o.every > 0 && certificates % o.every == 0) {
      draw(frame_path(o.out_dir, ++frames), mission_id + "  certificate " +
                                                std::to_string(claim->seq) + ", iteration " +
                                                std::to_string(claim->iteration));
    }
    return true;
  };
  for (const auto& e : entries) {
    const bool keyframe = e.type == "saegt::msg::SafeRegion" && e.topic == region_topic;
    const bool delta = e.type == "saegt::msg::SafeRegionDelta" && e.topic == delta_topic;
    if (keyframe || delta) {
      broken.clear();
      if (keyframe) {
        msg::SafeRegion m;
        if (transport::from_cdr(e.cdr, m)) {
          assembler.add(m, accept, broken);
        } else {
          broken.push_back("does not decode");
        }
      } else {
        msg::SafeRegionDelta m;
        if (transport::from_cdr(e.cdr, m)) {
          assembler.add(m, accept, broken);
        } else {
          broken.push_back("a delta that does not decode");
        }
      }
      for (const std::string& why : broken) {
        ++refused;
        std::cerr << "saegt: certificate refused, not drawn: " << why << "\n";
      }
    } else if (e.type == "saegt::msg::Frontier") {
      msg::Frontier f;
      if (transport::from_cdr(e.cdr, f) && f.agent_id() == o.scout) frontier = f;
    } else if (e.type == "saegt::msg::Subgoal") {
      msg::Subgoal s;
      if (transport::from_cdr(e.cdr, s) && s.agent_id() == o.scout) {
        pic.subgoal.reset();
        pic.planned_path.clear();
        if (s.valid()) {
          pic.subgoal = core::Vec2{s.target().x(), s.target().y()};
          for (const auto& q : s.path()) pic.planned_path.push_back({q.x(), q.y()});
        }
      }
    } else if (e.type == "saegt::msg::MissionGoal") {
      msg::MissionGoal g;
      if (transport::from_cdr(e.cdr, g) && g.has_goal())
        pic.goal = core::Vec2{g.goal().x(), g.goal().y()};
    } else if (e.type == "saegt::msg::AgentState") {
      msg::AgentState s;
      if (!transport::from_cdr(e.cdr, s)) continue;
      const core::Vec2 p{s.x(), s.y()};
      if (s.agent_id() == o.scout) {
        pic.scout = p;
        if (pic.driven_path.empty() || (pic.driven_path.back() - p).norm() > 0)
          pic.driven_path.push_back(p);
      } else {
        pic.rover = p;
        if (pic.rover_driven.empty() || (pic.rover_driven.back() - p).norm() > 0)
          pic.rover_driven.push_back(p);
      }
    } else if (e.type == "saegt::msg::RoverPlan") {
      msg::RoverPlan r;
      if (!transport::from_cdr(e.cdr, r)) continue;
      pic.rover_plan.clear();
      for (const auto& q : r.path()) pic.rover_plan.push_back({q.x(), q.y()});
    }
  }
  if (!grid) {
    std::cerr << "saegt: no verifiable certificate on " << region_topic << " in " << o.record_file
              << " (" << refused << " refused)\n";
    return 1;
  }
  if (truth && truth->rover) pic.rover_radius = truth->rover->radius;
  draw((fs::path(o.out_dir) / "final.png").string(),
       mission_id + "  final from the recording (certificate " + std::to_string(last_seq) + ")");
  std::cout << "rendered " << frames << " frames and final.png from " << certificates
            << " verified certificates (" << refused << " refused) into " << o.out_dir << "\n";
  return 0;
}

}  // namespace saegt::cli
