// saegt-gs commands (see commands.hpp).
#include "commands.hpp"

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <thread>

#include "codec.hpp"
#include "intake.hpp"
#include "msg_json.hpp"
#include "render.hpp"
#include "saegt/core/error.hpp"
#include "saegt/mission/certificate_acceptance.hpp"
#include "service.hpp"
#include "topics.hpp"
#include "transport.hpp"

namespace saegt::gs {

namespace {

using nlohmann::json;
using transport::Role;
namespace topics = transport::topics;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

bool before(Clock::time_point deadline) {
  return !transport::stop_requested() && Clock::now() < deadline;
}
Clock::time_point after(double seconds) {
  return Clock::now() +
         std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
}

}  // namespace

// The type of a project topic from its name's last segment (used before discovery has seen it).
std::string type_of_topic(const std::string& topic) {
  static const std::map<std::string, std::string> by_suffix = {
      {"state", "AgentState"},
      {"measurement", "Measurement"},
      {"cmd_vel", "VelocityCommand"},
      {"safe_region", "SafeRegion"},
      {"map", "TraversabilityMap"},
      {"frontier", "Frontier"},
      {"subgoal", "Subgoal"},
      {"goal", "MissionGoal"},
      {"plan", "RoverPlan"},
      {"status", "MissionStatus"},
      {"events", "MissionEvent"},
      {"history", "ScoutHistory"},
      {"safe_region_delta", "SafeRegionDelta"}};
  const auto slash = topic.rfind('/');
  const auto it = by_suffix.find(slash == std::string::npos ? topic : topic.substr(slash + 1));
  return it == by_suffix.end() ? std::string() : "saegt::msg::" + it->second;
}

int list(const transport::ParticipantOptions& participant, double wait_s) {
  transport::Participant p(participant);
  std::this_thread::sleep_for(std::chrono::duration<double>(wait_s));
  const auto topics_seen = p.discovered_topics();
  for (const auto& t : topics_seen) std::cout << t.topic << "  " << t.type << "\n";
  if (topics_seen.empty()) std::cerr << "saegt-gs: no topics seen in " << wait_s << " s\n";
  return 0;
}

int echo(const transport::ParticipantOptions& participant, const std::string& topic, long count,
         bool as_json, double timeout_s) {
  transport::Participant p(participant);
  std::string type = type_of_topic(topic);
  if (type.empty()) {
    // Not one of our names: wait for discovery to tell the type.
    const auto deadline = after(std::min(timeout_s, 5.0));
    while (type.empty() && before(deadline)) {
      for (const auto& t : p.discovered_topics()) {
        if (t.topic == topic) type = t.type;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }
  auto reader = transport::make_json_reader(p, topic, type);
  if (!reader) {
    std::cerr << "saegt-gs: TOPIC: got '" << topic << "' of type '" << type
              << "', expected a topic of one of the saegt::msg types\n";
    return 2;
  }
  transport::WaitSet ws;
  ws.attach(reader->base());
  long printed = 0;
  const auto deadline = after(timeout_s);
  std::vector<transport::JsonSample> samples;
  while ((count <= 0 || printed < count) && before(deadline)) {
    ws.wait(std::chrono::milliseconds(50));
    samples.clear();
    reader->take(samples);
    for (const auto& s : samples) {
      if (count > 0 && printed >= count) break;
      if (as_json) {
        std::cout << s.data.dump() << "\n";
      } else {
        std::cout << "--- " << topic << " (" << type << ")\n" << s.data.dump(2) << "\n";
      }
      ++printed;
    }
    std::cout.flush();
  }
  if (count > 0 && printed < count) {
    std::cerr << "saegt-gs: " << printed << " of " << count << " samples on " << topic << " within "
              << timeout_s << " s\n";
    return 1;
  }
  return 0;
}

int record(const transport::ParticipantOptions& participant, const std::string& file,
           double duration_s) {
  std::ofstream out(file, std::ios::trunc);
  if (!out) {
    std::cerr << "saegt-gs: FILE: got '" << file << "', expected a writable path\n";
    return 2;
  }
  transport::Participant p(participant);
  out << json{{"format", "saegt-record/1"},
              {"domain", p.domain()},
              {"started_wall_ns", transport::wall_ns()}}
             .dump()
      << "\n";
  std::map<std::string, std::unique_ptr<transport::JsonReader>> readers;
  transport::WaitSet ws;
  std::vector<transport::JsonSample> samples;
  long lines = 0;
  const auto deadline = duration_s > 0 ? after(duration_s) : Clock::time_point::max();
  auto next_scan = Clock::now();
  while (before(deadline)) {
    if (Clock::now() >= next_scan) {
      for (const auto& t : p.discovered_topics()) {
        if (readers.count(t.topic)) continue;
        auto r = transport::make_json_reader(p, t.topic, t.type);
        if (!r) continue;  // not one of ours
        ws.attach(r->base());
        readers.emplace(t.topic, std::move(r));
      }
      next_scan = after(0.2);
    }
    ws.wait(std::chrono::milliseconds(50));
    for (auto& [topic, r] : readers) {
      samples.clear();
      r->take(samples);
      for (const auto& s : samples) {
        out << json{{"t_wall_ns", s.receive_wall_ns},
                    {"t_mono_ns", s.receive_monotonic_ns},
                    {"topic", topic},
                    {"type", r->type_name()},
                    {"data", s.data}}
                   .dump()
            << "\n";
        ++lines;
      }
    }
    out.flush();
  }
  std::cerr << "saegt-gs: recorded " << lines << " samples of " << readers.size() << " topics to "
            << file << "\n";
  return out ? 0 : 1;
}

int render(const transport::ParticipantOptions& participant, const std::string& dir,
           const std::string& scout, double timeout_s, long long max_cells) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) {
    std::cerr << "saegt-gs: --out: got \"" << dir
              << "\", expected a directory that can be created (" << ec.message() << ")\n";
    return 2;
  }
  transport::Participant p(participant);
  // Keyframes and deltas (transport::CertificateFeed); the newest certificate is drawn.
  transport::CertificateFeed regions(p, scout, nullptr, max_cells);
  transport::Reader<msg::MissionGoal> goals(p, topics::kGoal, Role::kCertificate);
  transport::Reader<msg::AgentState> states(p, topics::state(scout), Role::kStream);
  transport::Reader<msg::Frontier> frontiers(p, topics::frontier(scout), Role::kStream);
  transport::Reader<msg::Subgoal> subgoals(p, topics::subgoal(scout), Role::kStream);
  transport::WaitSet ws;
  regions.attach(ws);
  // No mission grid is known here: the decoder refuses grids above --max-cells before it
  // allocates, and each certificate is verified against itself (rings, discs, polygons inside
  // the discs) so that a forged one is never drawn as if it were certified.
  std::optional<msg::SafeRegion> region;
  std::optional<mission::CertificateClaim> claim;
  mission::AcceptedCertificate verified;
  std::vector<std::string> refused;
  const transport::AcceptRegion accept = [&](const msg::SafeRegion& r) {
    std::string why;
    auto c = transport::decode_safe_region(r, nullptr, why, max_cells);
    if (!c) {
      refused.push_back(why);
      return false;
    }
    mission::AcceptedCertificate v;
    mission::AcceptanceParams self;
    self.mission_id = c->mission_id;
    self.grid = c->grid;
    if (const auto bad = mission::verify_certificate(*c, self, nullptr, &v)) {
      refused.push_back(bad->text());
      return false;
    }
    if (!region || r.header().seq() > region->header().seq()) {  // the newest is drawn
      region = r;
      claim = std::move(c);
      verified = v;
    }
    return true;
  };
  const auto deadline = after(timeout_s);
  while (!region && refused.empty() && before(deadline)) {
    ws.wait(std::chrono::milliseconds(50));
    regions.take(accept, refused);
  }
  if (!region && !refused.empty()) {
    std::cerr << "saegt-gs: certificate rejected: " << refused.front() << "\n";
    return 1;
  }
  if (!region) {
    std::cerr << "saegt-gs: no certificate on " << topics::safe_region(scout) << " within "
              << timeout_s << " s\n";
    return 1;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the other transient topics
  regions.take(accept, refused);  // a delta that came after its keyframe
  const mission::CertificateClaim* decoded = &*claim;
  std::vector<transport::Sample<msg::MissionGoal>> gs;
  goals.take(gs);
  std::vector<transport::Sample<msg::AgentState>> ss;
  states.take(ss);
  std::vector<transport::Sample<msg::Frontier>> fs_;
  frontiers.take(fs_);
  std::vector<transport::Sample<msg::Subgoal>> sg;
  subgoals.take(sg);

  const core::Grid grid(decoded->grid);
  render::MapPicture pic;
  pic.title = region->header().mission_id() + "  certificate seq " + std::to_string(decoded->seq) +
              ", iteration " + std::to_string(decoded->iteration);
  pic.safe = decoded->safe;
  if (!fs_.empty()) {
    pic.frontier.assign(pic.safe.size(), 0);
    for (std::uint32_t k : fs_.back().data.cells()) {
      if (k < pic.frontier.size()) pic.frontier[k] = 1;
    }
  }
  if (!gs.empty() && gs.back().data.has_goal()) {
    pic.goal = core::Vec2{gs.back().data.goal().x(), gs.back().data.goal().y()};
  }
  if (!ss.empty()) pic.scout = core::Vec2{ss.back().data.x(), ss.back().data.y()};
  if (!sg.empty() && sg.back().data.valid()) {
    pic.subgoal = core::Vec2{sg.back().data.target().x(), sg.back().data.target().y()};
    for (const auto& q : sg.back().data.path()) pic.planned_path.push_back({q.x(), q.y()});
  }
  const std::string png = (fs::path(dir) / "certificate.png").string();
  render::write_png(grid, pic, png);
  std::cout << png << "  (certificate seq " << decoded->seq << ", " << verified.safe_count
            << " certified cells, " << decoded->discs.size() << " discs, verified)\n";
  return 0;
}

}  // namespace saegt::gs
