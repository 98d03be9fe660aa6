// Integration tests with real processes over Fast DDS on loopback. Each test runs on its own
// domain id (SAEGT_DDS_DOMAIN, set per test by CTest) with the project's loopback profile, inside
// a `fastdds shm clean` fixture.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "codec.hpp"
#include "msg_json.hpp"
#include "process.hpp"
#include "record.hpp"
#include "saegt/control/path_tracker.hpp"
#include "saegt/geometry/cell_region.hpp"
#include "scenario.hpp"
#include "service.hpp"
#include "setup.hpp"
#include "topics.hpp"
#include "transport.hpp"

namespace saegt::test {
namespace {

namespace fs = std::filesystem;
using transport::Role;
namespace topics = transport::topics;
using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

const std::string kScenario = source("config/scenarios/default.yaml");

std::string work_path(const std::string& name) {
  return (fs::temp_directory_path() /
          ("saegt_it_" + std::to_string(transport::domain_from_env()) + "_" + name))
      .string();
}

std::string work_dir(const std::string& name) {
  const fs::path d = work_path(name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}

nlohmann::json read_json(const std::string& path) {
  std::ifstream f(path);
  return nlohmann::json::parse(f);
}

template <typename T, typename Pred>
std::optional<transport::Sample<T>> wait_sample(transport::Reader<T>& r, Pred&& pred,
                                                milliseconds timeout) {
  transport::WaitSet ws;
  ws.attach(r);
  const auto deadline = Clock::now() + timeout;
  std::vector<transport::Sample<T>> got;
  while (Clock::now() < deadline) {
    ws.wait(milliseconds(20));
    got.clear();
    r.take(got);
    for (const auto& s : got) {
      if (pred(s.data)) return s;
    }
  }
  return std::nullopt;
}

// The sim and a lingering scout finish the default mission; afterwards a late joiner must get the
// final certificate at once, both in this process and through `saegt-gs echo`.
TEST(Dds, LateJoinerGetsTheCurrentCertificate) {
  const std::string dir = work_dir("late");
  Process scout(bin("saegt-scout"), {"--scenario", kScenario, "--linger", "60"},
                dir + "/scout.log");
  Process sim(bin("saegt-sim"), {"--scenario", kScenario, "--out", dir}, dir + "/sim.log");
  const auto code = sim.wait(milliseconds(60000));
  ASSERT_TRUE(code.has_value()) << sim.log();
  ASSERT_EQ(*code, 0) << sim.log();
  const auto metrics = read_json(dir + "/metrics.json");
  const auto final_seq = metrics["time_steps"].get<std::uint64_t>();
  ASSERT_TRUE(scout.running()) << scout.log();

  const auto t0 = Clock::now();
  transport::Participant p(transport::ParticipantOptions::named("late-joiner"));
  transport::Reader<msg::SafeRegion> reader(p, topics::safe_region("scout"), Role::kCertificate);
  const auto s = wait_sample(
      reader, [](const msg::SafeRegion&) { return true; }, milliseconds(3000));
  ASSERT_TRUE(s.has_value()) << "no certificate for a late joiner within 3 s";
  const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  std::cout << "late joiner: certificate after " << ms << " ms (participant creation included)\n";
  EXPECT_LT(ms, 1000.0);
  EXPECT_EQ(s->data.epoch(), final_seq);  // the certificate of the last time step
  const scenario::Scenario sc = scenario::load_scenario(kScenario);
  std::string why;
  const auto decoded = transport::decode_safe_region(s->data, &sc.grid, why);
  ASSERT_TRUE(decoded.has_value()) << why;
  EXPECT_DOUBLE_EQ(static_cast<double>(std::count(decoded->safe.begin(), decoded->safe.end(), 1)) *
                       sc.grid.resolution * sc.grid.resolution,
                   metrics["certified_area_m2"].get<double>());

  // The same through the ground-station tool, as a user would.
  Process echo(bin("saegt-gs"),
               {"echo", topics::safe_region("scout"), "--count", "1", "--json", "--timeout", "5"},
               dir + "/echo.log");
  const auto echo_code = echo.wait(milliseconds(10000));
  ASSERT_TRUE(echo_code.has_value());
  ASSERT_EQ(*echo_code, 0) << echo.log();
  const auto line = nlohmann::json::parse(echo.log().substr(0, echo.log().find('\n')));
  EXPECT_EQ(line["agent_id"], "scout");
  EXPECT_EQ(line["header"]["seq"].get<std::uint64_t>(), s->data.header().seq());
  EXPECT_EQ(line["epoch"].get<std::uint64_t>(), final_seq);

  // And `saegt-gs render` draws it.
  Process render(bin("saegt-gs"), {"render", "--out", dir + "/gs", "--timeout", "5"},
                 dir + "/render.log");
  ASSERT_EQ(render.wait(milliseconds(10000)).value_or(-1), 0) << render.log();
  EXPECT_GT(fs::file_size(dir + "/gs/certificate.png"), 1000u);
}

// The polygon of a forger who claims the whole grid.
msg::PolygonWithHoles whole_grid_polygon(const core::Grid& grid) {
  return transport::to_msg(
      geometry::PolygonWithHoles{{{grid.line_x(0), grid.line_y(0)},
                                  {grid.line_x(grid.nx()), grid.line_y(0)},
                                  {grid.line_x(grid.nx()), grid.line_y(grid.ny())},
                                  {grid.line_x(0), grid.line_y(grid.ny())}},
                                 {}});
}

// A certificate a fake scout publishes: discs of 1.5 cells on the 3x3 block around the default
// start, the mission's h, L and beta, and as polygon the exact outline of the squares those discs
// cover (so it is valid and passes the rover's verification).
msg::SafeRegion fake_certificate(const scenario::Scenario& s, std::uint64_t seq) {
  const core::Grid grid(s.grid);
  std::vector<std::uint8_t> safe(static_cast<std::size_t>(grid.size()), 0);
  std::vector<safety::Disc> discs;
  const auto c = *grid.cell_of(s.scout_start);
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx) {
      const auto k = grid.index(grid.ix(c) + dx, grid.iy(c) + dy);
      safe[k] = 1;
      discs.push_back({grid.centre(k), 1.5 * grid.resolution()});
    }
  }
  const safety::Certificate cert(grid, discs);
  transport::CertificateContent content;
  content.grid = s.grid;
  content.safe = safe;
  content.certificate = &cert;
  content.polygons = geometry::trace_outline(grid, geometry::strictly_certified_cells(grid, cert));
  content.beta = s.scout.explorer.safety.beta;
  content.lipschitz = s.scout.explorer.safety.lipschitz;
  content.h = s.scout.explorer.safety.h;
  content.epoch = static_cast<std::uint32_t>(seq);
  msg::SafeRegion m = transport::encode_safe_region(content);
  m.agent_id("scout");
  m.header(transport::make_header(scenario::mission_id(s), seq, seq * 1000000));
  transport::seal(m);
  return m;
}

TEST(Dds, RoverRejectsMalformedCertificatesAndKeepsRunning) {
  const std::string dir = work_dir("malformed");
  const scenario::Scenario s = scenario::load_scenario(kScenario);
  Process rover(bin("saegt-rover"), {"--scenario", kScenario, "--stay"}, dir + "/rover.log");
  transport::Participant p(transport::ParticipantOptions::named("fake-scout"));
  transport::Writer<msg::SafeRegion> out(p, topics::safe_region("scout"), Role::kCertificate);
  transport::Reader<msg::MissionEvent> events(p, topics::events("rover"), Role::kEvent);
  transport::Reader<msg::MissionStatus> status(p, topics::status("rover"), Role::kStream);
  eventually([&] { return out.matched() > 0; }, milliseconds(5000));
  ASSERT_GT(out.matched(), 0) << "the rover's reader never matched";

  auto accepted_area = [&](double min_area) {
    return wait_sample(
        status,
        [&](const msg::MissionStatus& st) {
          return st.state() == msg::MODE_HOLD && st.certified_area_m2() >= min_area;
        },
        milliseconds(5000));
  };
  ASSERT_TRUE(out.write(fake_certificate(s, 10)));
  ASSERT_TRUE(accepted_area(1e-9).has_value()) << rover.log();

  struct Bad {
    std::string name, field;
    msg::SafeRegion m;
  };
  std::vector<Bad> bad;
  {
    msg::SafeRegion m = fake_certificate(s, 11);
    m.polygons()[0].outer().points()[2].x(std::numeric_limits<double>::quiet_NaN());
    transport::seal(m);  // a correct CRC over a NaN vertex
    bad.push_back({"NaN vertex", "polygons[0].outer.points[2]", m});
  }
  {
    msg::SafeRegion m = fake_certificate(s, 12);
    m.grid().resolution(m.grid().resolution() * 2.0);
    transport::seal(m);
    bad.push_back({"wrong grid geometry", "grid", m});
  }
  bad.push_back({"seq going backwards", "header.seq", fake_certificate(s, 9)});
  {
    msg::SafeRegion m = fake_certificate(s, 13);
    m.crc32(m.crc32() ^ 0x1u);
    bad.push_back({"bad CRC", "crc32", m});
  }
  {
    msg::SafeRegion m = fake_certificate(s, 14);
    m.safe_runs().push_back(5);  // runs no longer sum to the grid
    transport::seal(m);
    bad.push_back({"truncated mask", "safe_runs", m});
  }
  {
    // The attack: a polygon larger than its discs claim (here the whole grid), sealed with a
    // correct CRC and a newer seq.
    msg::SafeRegion m = fake_certificate(s, 15);
    const core::Grid grid(s.grid);
    m.polygons().clear();
    m.polygons().push_back(whole_grid_polygon(grid));
    transport::seal(m);
    bad.push_back({"polygon beyond its discs", "polygons[0]", m});
  }
  {
    // A polygon only one cell too large: the 3x3 block grown by one column.
    msg::SafeRegion m = fake_certificate(s, 16);
    for (auto& q : m.polygons()[0].outer().points()) {
      if (q.x() > s.scout_start.x) q.x(q.x() + s.grid.resolution);
    }
    transport::seal(m);
    bad.push_back({"polygon one cell beyond its discs", "polygons[0]", m});
  }
  {
    msg::SafeRegion m = fake_certificate(s, 17);
    auto& pts = m.polygons()[0].outer().points();
    std::reverse(pts.begin(), pts.end());  // clockwise outer ring
    transport::seal(m);
    bad.push_back({"clockwise outer ring", "polygons[0]", m});
  }
  {
    msg::SafeRegion m = fake_certificate(s, 18);
    m.h(m.h() - 1.0);
    transport::seal(m);
    bad.push_back({"another threshold h", "h", m});
  }
  {
    msg::SafeRegion m = fake_certificate(s, 19);
    m.header().mission_id("another/seed=1");
    transport::seal(m);
    bad.push_back({"another mission", "header.mission_id", m});
  }
  for (std::size_t i = 0; i < bad.size(); ++i) {
    SCOPED_TRACE(bad[i].name);
    ASSERT_TRUE(out.write(bad[i].m));
    const auto e = wait_sample(
        events,
        [&](const msg::MissionEvent& ev) {
          return ev.code() == msg::EVENT_CERTIFICATE_REJECTED && ev.count() == i + 1;
        },
        milliseconds(5000));
    ASSERT_TRUE(e.has_value()) << rover.log();
    EXPECT_EQ(e->data.severity(), msg::SEVERITY_WARN);
    EXPECT_EQ(e->data.text().rfind(bad[i].field, 0), 0u) << e->data.text();
    ASSERT_TRUE(rover.running()) << rover.log();
  }
  // A valid, newer certificate is still accepted, and the count is reported.
  ASSERT_TRUE(out.write(fake_certificate(s, 30)));
  const auto st = wait_sample(
      status, [&](const msg::MissionStatus& x) { return x.rejected_messages() == bad.size(); },
      milliseconds(5000));
  ASSERT_TRUE(st.has_value()) << rover.log();
  EXPECT_EQ(st->data.state(), msg::MODE_HOLD);
  EXPECT_TRUE(rover.running());
  rover.stop();
}

TEST(Dds, RoverNoticesAKilledScoutWithinTheLivelinessLease) {
  const std::string dir = work_dir("killed");
  Process rover(bin("saegt-rover"), {"--scenario", kScenario, "--stay"}, dir + "/rover.log");
  Process scout(bin("saegt-scout"), {"--scenario", kScenario, "--linger", "60"},
                dir + "/scout.log");
  Process sim(bin("saegt-sim"), {"--scenario", kScenario}, dir + "/sim.log");
  transport::Participant p(transport::ParticipantOptions::named("observer"));
  transport::Reader<msg::MissionEvent> events(p, topics::events("rover"), Role::kEvent);
  transport::Reader<msg::MissionStatus> status(p, topics::status("rover"), Role::kStream);
  ASSERT_EQ(sim.wait(milliseconds(60000)).value_or(-1), 0) << sim.log();
  // The rover holds a certificate from a live scout.
  ASSERT_TRUE(wait_sample(
                  status,
                  [](const msg::MissionStatus& st) {
                    return st.state() == msg::MODE_HOLD && st.error_code() == 0 &&
                           st.certified_area_m2() > 0.0;
                  },
                  milliseconds(5000))
                  .has_value())
      << rover.log();
  const auto t_kill = transport::monotonic_ns();
  scout.kill9();
  const auto e = wait_sample(
      events, [](const msg::MissionEvent& ev) { return ev.code() == msg::EVENT_SCOUT_LOST; },
      milliseconds(5000));
  ASSERT_TRUE(e.has_value()) << rover.log();
  const double latency_s = static_cast<double>(e->receive_monotonic_ns - t_kill) * 1e-9;
  std::cout << "scout SIGKILLed: rover reported scout_lost after " << latency_s << " s\n";
  EXPECT_LE(latency_s, 1.5);
  EXPECT_EQ(e->data.severity(), msg::SEVERITY_ERROR);
  const auto st = wait_sample(
      status, [](const msg::MissionStatus& x) { return x.error_code() == 1; }, milliseconds(2000));
  ASSERT_TRUE(st.has_value());
  EXPECT_EQ(st->data.state(), msg::MODE_HOLD);
  EXPECT_EQ(st->data.detail(), "scout lost");
  EXPECT_TRUE(rover.running());
}

void expect_same_mission(const std::string& scenario_file, const std::string& seed,
                         const std::string& name) {
  const std::string dir = work_dir(name);
  std::vector<std::string> seed_args;
  if (!seed.empty()) seed_args = {"--seed", seed};
  std::vector<std::string> args_a = {"mission", "--scenario",    scenario_file,
                                     "--out",   dir + "/inproc", "--quiet"};
  args_a.insert(args_a.end(), seed_args.begin(), seed_args.end());
  Process inproc(bin("saegt"), args_a, dir + "/inproc.log");
  ASSERT_EQ(inproc.wait(milliseconds(120000)).value_or(-1), 0) << inproc.log();
  std::vector<std::string> args_b = {"launch",     "--scenario", scenario_file, "--out",
                                     dir + "/dds", "--quiet",    "--timeout",   "600"};
  args_b.insert(args_b.end(), seed_args.begin(), seed_args.end());
  Process launch(bin("saegt"), args_b, dir + "/launch.log");
  ASSERT_EQ(launch.wait(milliseconds(620000)).value_or(-1), 0) << launch.log();
  const auto a = read_json(dir + "/inproc/metrics.json");
  const auto b = read_json(dir + "/dds/metrics.json");
  EXPECT_EQ(b["transport"], "dds");
  // The same harness runs both: metrics.json is the same less the wall times and the DDS fields.
  auto same_part = [](nlohmann::json m) {
    for (const char* k : {"wall_time_s", "iteration_compute_ms", "transport", "lockstep", "ticks",
                          "rejected_messages"}) {
      m.erase(k);
    }
    return m;
  };
  EXPECT_EQ(same_part(a), same_part(b));
  EXPECT_EQ(b["uncertified_steps"], 0);
  // Every certificate the scout published passed the simulator's verification.
  EXPECT_EQ(b["rejected_messages"], 0);
  for (const char* f : {"trace.csv", "final.png"}) {
    EXPECT_TRUE(fs::exists(dir + "/dds/" + f)) << f;
  }
  // The trace is the same file, row for row.
  std::ifstream ta(dir + "/inproc/trace.csv"), tb(dir + "/dds/trace.csv");
  std::stringstream sa, sb;
  sa << ta.rdbuf();
  sb << tb.rdbuf();
  EXPECT_EQ(sa.str(), sb.str());
  for (const char* log : {"saegt-sim.log", "saegt-scout.log", "saegt-rover.log"}) {
    EXPECT_TRUE(fs::exists(dir + "/dds/logs/" + log)) << log;
  }
}

TEST(Dds, MissionOverDdsEqualsInProcess) {
  expect_same_mission(kScenario, "5", "equal_default");
}

TEST(Dds, MissionOverDdsEqualsInProcessNavigationA) {
  expect_same_mission(source("config/scenarios/paper_navigation_a.yaml"), "", "equal_nav_a");
}

// SIGINT to `saegt launch` stops every process cleanly; the sim records the stopped mission.
TEST(Dds, LaunchStopsEverythingOnSigint) {
  const std::string dir = work_dir("sigint");
  // A private copy of a long scenario, so that its path identifies this test's processes.
  const std::string scenario = dir + "/nav_b.yaml";
  fs::copy_file(source("config/scenarios/paper_navigation_b.yaml"), scenario);
  Process launch(bin("saegt"), {"launch", "--scenario", scenario, "--out", dir + "/out"},
                 dir + "/launch.log");
  std::this_thread::sleep_for(milliseconds(1500));
  ASSERT_TRUE(launch.running()) << launch.log();
  ::kill(launch.pid(), SIGINT);
  const auto code = launch.wait(milliseconds(8000));
  ASSERT_TRUE(code.has_value()) << "launch did not stop";
  EXPECT_EQ(*code, 1);
  EXPECT_NE(launch.log().find("stopped by a signal"), std::string::npos) << launch.log();
  // No service of this launch is left.
  const std::string pattern = "saegt-(sim|scout|rover) --scenario " + scenario;
  EXPECT_NE(std::system(("pgrep -f '" + pattern + "' > /dev/null").c_str()), 0);
  // The sim finished its files: metrics.json is complete and says why it ended.
  const auto m = read_json(dir + "/out/metrics.json");
  EXPECT_EQ(m["outcome"], "stopped");
  EXPECT_EQ(m["passed"], false);
  EXPECT_EQ(m["unsafe_steps"], 0);
  for (const char* log : {"saegt-sim.log", "saegt-scout.log", "saegt-rover.log"}) {
    EXPECT_TRUE(fs::exists(dir + "/out/logs/" + log)) << log;
  }
}

TEST(Dds, LaunchRejectsABadScenarioBeforeStartingAnything) {
  const std::string dir = work_dir("bad");
  Process launch(bin("saegt"),
                 {"launch", "--scenario", dir + "/missing.yaml", "--out", dir + "/out"},
                 dir + "/launch.log");
  EXPECT_EQ(launch.wait(milliseconds(5000)).value_or(-1), 2);
  EXPECT_NE(launch.log().find("missing.yaml"), std::string::npos) << launch.log();
  EXPECT_FALSE(fs::exists(dir + "/out/logs"));
}

// The rover reaches its goal over DDS, only on certified ground (both agents 0 unsafe steps).
// The rover's tick names the scout's certificate in force, so the rover over DDS makes the same
// decisions as in process: the same trace, tick for tick.
TEST(Dds, RoverEscortOverDdsEqualsInProcess) {
  expect_same_mission(source("config/scenarios/rover_escort.yaml"), "", "escort");
  const auto m = read_json(work_path("escort") + "/dds/metrics.json");
  EXPECT_TRUE(m["reached_goal"].get<bool>());
  EXPECT_TRUE(m["rover_reached_goal"].get<bool>()) << m.dump(2);
  EXPECT_EQ(m["unsafe_steps"], 0);
  EXPECT_EQ(m["rover_unsafe_steps"], 0);
  EXPECT_EQ(m["rover_uncertified_steps"], 0);
  EXPECT_GT(m["rover_path_length_m"].get<double>(), 12.0);
}

// An adversary on the mission's domain (no project code needed for it: it only rewrites the
// genuine samples it reads) answers every genuine certificate with a CRC-valid forgery numbered
// one above it: a whole-grid polygon over 1 mm discs, or the genuine polygon grown by one cell.
// Both receivers (rover and simulator) refuse every forgery, and the mission is the clean one,
// trace.csv byte for byte.
TEST(Dds, ForgedCertificatesChangeNothing) {
  const std::string dir = work_dir("forged");
  const std::string scenario = source("config/scenarios/rover_escort.yaml");
  const scenario::Scenario sc = scenario::load_scenario(scenario);
  auto run = [&](const std::string& name) {
    Process launch(bin("saegt"),
                   {"launch", "--scenario", scenario, "--out", dir + "/" + name, "--quiet",
                    "--timeout", "300"},
                   dir + "/" + name + ".log");
    return launch.wait(milliseconds(320000)).value_or(-1);
  };
  ASSERT_EQ(run("clean"), 0);

  transport::Participant p(transport::ParticipantOptions::named("adversary"));
  transport::Reader<msg::SafeRegion> genuine(p, topics::safe_region("scout"), Role::kCertificate);
  transport::Writer<msg::SafeRegion> forged(p, topics::safe_region("scout"), Role::kCertificate);
  transport::Reader<msg::MissionEvent> rover_events(p, topics::events("rover"), Role::kEvent);
  std::atomic<bool> stop{false};
  std::atomic<int> written{0};
  std::set<std::uint32_t> mine;  // CRCs of our own forgeries (our reader sees them too)
  std::thread adversary([&] {
    const core::Grid grid(sc.grid);
    transport::WaitSet ws;
    ws.attach(genuine);
    std::vector<transport::Sample<msg::SafeRegion>> got;
    while (!stop) {
      ws.wait(milliseconds(5));
      got.clear();
      genuine.take(got);
      for (const auto& g : got) {
        if (mine.count(g.data.crc32()) > 0 || g.data.polygons().empty()) continue;
        msg::SafeRegion f = g.data;
        f.header().seq(g.data.header().seq() + 1);
        f.header().sim_time_ns(g.data.header().sim_time_ns() + 1);
        if (written % 2 == 0) {
          const auto mm = static_cast<std::uint16_t>(std::floor(1e-3 / f.radius_quantum_m()));
          for (auto& r : f.radii()) r = mm;
          f.polygons().clear();
          f.polygons().push_back(whole_grid_polygon(grid));
        } else {
          double xmax = -1e300;
          for (const auto& q : f.polygons()[0].outer().points()) xmax = std::max(xmax, q.x());
          for (auto& q : f.polygons()[0].outer().points()) {
            if (q.x() == xmax) q.x(xmax + grid.resolution());
          }
        }
        transport::seal(f);
        mine.insert(f.crc32());
        forged.write(f);
        ++written;
      }
    }
  });
  const int attacked = run("attacked");
  stop = true;
  adversary.join();
  ASSERT_EQ(attacked, 0);
  ASSERT_GT(written.load(), 20) << "the adversary did not get to forge";

  const auto a = read_json(dir + "/clean/metrics.json");
  const auto b = read_json(dir + "/attacked/metrics.json");
  for (const char* key :
       {"iterations", "certified_area_m2", "measurements", "outcome", "path_length_m",
        "unsafe_steps", "uncertified_steps", "false_safe_cells", "rover_reached_goal",
        "rover_path_length_m", "rover_time_s", "rover_unsafe_steps", "rover_uncertified_steps",
        "plans", "replans", "passed"}) {
    EXPECT_EQ(a[key], b[key]) << key;
  }
  std::ifstream ta(dir + "/clean/trace.csv"), tb(dir + "/attacked/trace.csv");
  std::stringstream sa, sb;
  sa << ta.rdbuf();
  sb << tb.rdbuf();
  EXPECT_EQ(sa.str(), sb.str()) << "the attacked mission moved differently";
  // The simulator refused forgeries (it counts them), and so did the rover (its events).
  EXPECT_EQ(a["rejected_messages"], 0);
  EXPECT_GT(b["rejected_messages"].get<long>(), 10);
  std::vector<transport::Sample<msg::MissionEvent>> events;
  rover_events.take(events);
  long refused = 0;
  for (const auto& e : events) {
    if (e.data.code() == msg::EVENT_CERTIFICATE_REJECTED &&
        e.data.text().rfind("polygons[0]: reaches outside", 0) == 0) {
      ++refused;
    }
  }
  EXPECT_GT(refused, 0);
  std::cout << "adversary: " << written << " forgeries, simulator refused "
            << b["rejected_messages"] << ", rover events seen " << refused << "\n";
}

// The rover's loop is guarded like the scout's: an internal error (injected at a tick) gives an
// event, an ERROR status and a final zero command, and the process exits 1; the simulator goes on
// without it and the rover never moved unsafely.
TEST(Dds, RoverStopsSafelyOnAnInternalError) {
  const std::string dir = work_dir("rover_fault");
  const std::string sc = source("config/scenarios/rover_escort.yaml");
  transport::Participant p(transport::ParticipantOptions::named("observer"));
  transport::Reader<msg::MissionEvent> events(p, topics::events("rover"), Role::kEvent);
  transport::Reader<msg::MissionStatus> status(p, topics::status("rover"), Role::kStream);
  transport::Reader<msg::VelocityCommand> cmds(p, topics::cmd_vel("rover"), Role::kStream);
  Process rover(bin("saegt-rover"), {"--scenario", sc, "--fault-at-tick", "300"},
                dir + "/rover.log");
  Process scout(bin("saegt-scout"), {"--scenario", sc}, dir + "/scout.log");
  Process sim(bin("saegt-sim"), {"--scenario", sc, "--out", dir + "/out"}, dir + "/sim.log");
  const auto e = wait_sample(
      events, [](const msg::MissionEvent& ev) { return ev.code() == msg::EVENT_INTERNAL_ERROR; },
      milliseconds(60000));
  ASSERT_TRUE(e.has_value()) << rover.log();
  EXPECT_EQ(e->data.severity(), msg::SEVERITY_ERROR);
  EXPECT_NE(e->data.text().find("injected fault at tick 300"), std::string::npos);
  EXPECT_EQ(rover.wait(milliseconds(10000)).value_or(-1), 1) << rover.log();
  EXPECT_NE(rover.log().find("internal error"), std::string::npos) << rover.log();
  const auto st = wait_sample(
      status, [](const msg::MissionStatus& x) { return x.state() == msg::MODE_ERROR; },
      milliseconds(5000));
  EXPECT_TRUE(st.has_value());
  const auto c = wait_sample(
      cmds, [](const msg::VelocityCommand& x) { return x.done(); }, milliseconds(5000));
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->data.vx(), 0.0);
  EXPECT_EQ(c->data.omega(), 0.0);
  sim.wait(milliseconds(120000));
  const auto m = read_json(dir + "/out/metrics.json");
  EXPECT_FALSE(m["rover_reached_goal"].get<bool>());
  EXPECT_EQ(m["rover_unsafe_steps"], 0);
  EXPECT_EQ(m["rover_uncertified_steps"], 0);
}

// No participant can grow a receiver's buffers or make it read out of bounds: lockstep samples
// far ahead of the served tick are refused (rover, simulator) or dropped beyond a bound
// (scout), and a history claiming tick UINT64_MAX (whose n + 1 used to wrap to 0) is refused.
TEST(Dds, ReceiversBoundWhatTheyBuffer) {
  const std::string dir = work_dir("bounded");
  const std::string sc = source("config/scenarios/rover_escort.yaml");
  const scenario::Scenario s = scenario::load_scenario(sc);
  const std::string mission = scenario::mission_id(s);
  transport::Participant p(transport::ParticipantOptions::named("flooder"));
  transport::Writer<msg::AgentState> rover_state(p, topics::state("rover"), Role::kStream);
  transport::Writer<msg::AgentState> scout_state(p, topics::state("scout"), Role::kStream);
  transport::Writer<msg::ScoutHistory> history(p, topics::history("scout"), Role::kCertificate);
  transport::Reader<msg::MissionEvent> rover_events(p, topics::events("rover"), Role::kEvent);
  transport::Reader<msg::MissionEvent> scout_events(p, topics::events("scout"), Role::kEvent);
  Process rover(bin("saegt-rover"), {"--scenario", sc, "--stay"}, dir + "/rover.log");
  Process scout(bin("saegt-scout"), {"--scenario", sc}, dir + "/scout.log");
  auto state = [&](const std::string& agent, std::uint64_t seq) {
    msg::AgentState st;
    st.agent_id(agent);
    st.header(transport::make_header(mission, seq, 0));
    st.x(agent == "rover" ? s.rover->start.x : s.scout_start.x);
    st.y(agent == "rover" ? s.rover->start.y : s.scout_start.y);
    return st;
  };
  eventually(
      [&] {
        return rover_state.matched() > 0 && scout_state.matched() > 0 && history.matched() > 0;
      },
      milliseconds(5000));
  ASSERT_GT(rover_state.matched(), 0);
  ASSERT_GT(scout_state.matched(), 0);
  ASSERT_GT(history.matched(), 0);
  // The rover: states numbered far ahead of tick 0.
  for (const std::uint64_t seq : {std::uint64_t{5000000}, ~std::uint64_t{0}}) {
    ASSERT_TRUE(rover_state.write(state("rover", seq)));
  }
  int refused = 0;  // one take() may bring both events
  const auto refusals = wait_sample(
      rover_events,
      [&](const msg::MissionEvent& ev) {
        refused += ev.code() == msg::EVENT_INPUT_REJECTED &&
                   ev.text().find("ticks ahead of tick 0") != std::string::npos;
        return refused == 2;
      },
      milliseconds(5000));
  ASSERT_TRUE(refusals.has_value()) << refused << " refusals; " << rover.log();
  // The scout: it takes itself for a restarted scout (a state at tick 7 but none at 0) and is
  // offered a history for tick UINT64_MAX with one position.
  ASSERT_TRUE(scout_state.write(state("scout", 7)));
  msg::ScoutHistory h;
  h.agent_id("scout");
  h.header(transport::make_header(mission, ~std::uint64_t{0}, 0));
  msg::Point2 q;
  q.x(s.scout_start.x);
  q.y(s.scout_start.y);
  h.positions().push_back(q);
  ASSERT_TRUE(history.write(h));
  const auto e = wait_sample(
      scout_events,
      [](const msg::MissionEvent& ev) {
        return ev.code() == msg::EVENT_INPUT_REJECTED && ev.text().rfind("history:", 0) == 0;
      },
      milliseconds(5000));
  ASSERT_TRUE(e.has_value()) << scout.log();
  EXPECT_NE(e->data.text().find("18446744073709551615"), std::string::npos) << e->data.text();
  // A flood of states ahead changes nothing (the reader keeps 8 per writer; behind it the
  // scout's buffer is capped at kLockstepWindow samples, for profiles with deeper readers).
  for (std::uint64_t k = 0; k < transport::kLockstepWindow + 50; ++k) {
    scout_state.write(state("scout", 1000 + k));
  }
  ASSERT_TRUE(rover_state.write(state("rover", 1u << 30)));
  int more = 0;
  EXPECT_TRUE(wait_sample(
                  rover_events,
                  [&](const msg::MissionEvent& ev) {
                    more += ev.code() == msg::EVENT_INPUT_REJECTED;
                    return more == 1;
                  },
                  milliseconds(5000))
                  .has_value());
  EXPECT_TRUE(rover.running()) << rover.log();
  EXPECT_TRUE(scout.running()) << scout.log();
  rover.stop();
  scout.stop();
  // The simulator: a scout command numbered far ahead of the tick it waits for.
  transport::Writer<msg::VelocityCommand> cmd(p, topics::cmd_vel("scout"), Role::kStream);
  transport::Reader<msg::MissionEvent> sim_events(p, topics::events("sim"), Role::kEvent);
  Process sim(bin("saegt-sim"), {"--scenario", sc, "--agent-timeout", "20"}, dir + "/sim.log");
  eventually([&] { return cmd.matched() > 0; }, milliseconds(5000));
  ASSERT_GT(cmd.matched(), 0);
  msg::VelocityCommand far;
  far.agent_id("scout");
  far.header(transport::make_header(mission, std::uint64_t{1} << 40, 0));
  ASSERT_TRUE(cmd.write(far));
  const auto sim_refused = wait_sample(
      sim_events,
      [](const msg::MissionEvent& ev) {
        return ev.code() == msg::EVENT_COMMAND_REJECTED &&
               ev.text().find("ticks ahead") != std::string::npos;
      },
      milliseconds(5000));
  EXPECT_TRUE(sim_refused.has_value()) << sim.log();
  EXPECT_TRUE(sim.running()) << sim.log();
}

// `saegt-gs render` refuses a certificate for a grid above --max-cells before it allocates, and
// one whose polygon its own discs do not cover.
TEST(Dds, GsRenderRefusesHugeAndForgedCertificates) {
  const std::string dir = work_dir("gs_refuses");
  const scenario::Scenario s = scenario::load_scenario(kScenario);
  transport::Participant p(transport::ParticipantOptions::named("forger"));
  transport::Writer<msg::SafeRegion> out(p, topics::safe_region("scout"), Role::kCertificate);
  msg::SafeRegion huge = fake_certificate(s, 1);
  huge.grid().nx(30000);
  huge.grid().ny(30000);
  huge.safe_runs({900000000u});
  huge.disc_runs({900000000u});
  huge.radii({});
  transport::seal(huge);
  ASSERT_TRUE(out.write(huge));
  Process render(bin("saegt-gs"), {"render", "--out", dir + "/gs", "--timeout", "10"},
                 dir + "/render.log");
  EXPECT_EQ(render.wait(milliseconds(20000)).value_or(-1), 1) << render.log();
  EXPECT_NE(render.log().find("grid.nx, grid.ny: got 30000 x 30000"), std::string::npos)
      << render.log();
  msg::SafeRegion forged = fake_certificate(s, 2);
  for (auto& r : forged.radii()) r = 1;
  transport::seal(forged);
  ASSERT_TRUE(out.write(forged));
  Process render2(bin("saegt-gs"), {"render", "--out", dir + "/gs2", "--timeout", "10"},
                  dir + "/render2.log");
  EXPECT_EQ(render2.wait(milliseconds(20000)).value_or(-1), 1) << render2.log();
  EXPECT_NE(render2.log().find("polygons[0]: reaches outside"), std::string::npos) << render2.log();
  EXPECT_FALSE(fs::exists(dir + "/gs2/certificate.png"));
}

// Kills the scout process with SIGKILL once `ready` holds for a rover status, checks that the
// rover holds (and, when it was driving, stands still), restarts the scout, and returns the
// finished mission's metrics.
nlohmann::json kill_and_restart_scout(const std::string& name,
                                      const std::function<bool(const msg::MissionStatus&)>& ready,
                                      bool check_still) {
  const std::string dir = work_dir(name);
  const std::string sc = source("config/scenarios/rover_escort.yaml");
  Process rover(bin("saegt-rover"), {"--scenario", sc}, dir + "/rover.log");
  auto scout = std::make_unique<Process>(
      bin("saegt-scout"), std::vector<std::string>{"--scenario", sc}, dir + "/scout.log");
  // Paced at 10x real time: the liveliness lease is wall time, and an unpaced lockstep runs a
  // few hundred times faster than real time.
  Process sim(bin("saegt-sim"),
              {"--scenario", sc, "--agent-timeout", "30", "--rate", "10", "--out", dir + "/out"},
              dir + "/sim.log");
  transport::Participant p(transport::ParticipantOptions::named("observer"));
  transport::Reader<msg::MissionStatus> status(p, topics::status("rover"), Role::kStream);
  transport::Reader<msg::AgentState> states(p, topics::state("rover"), Role::kStream);
  transport::Reader<msg::MissionEvent> scout_events(p, topics::events("scout"), Role::kEvent);
  EXPECT_TRUE(wait_sample(status, ready, milliseconds(120000)).has_value()) << rover.log();
  const auto t_kill = transport::monotonic_ns();
  scout->kill9();
  const auto hold = wait_sample(
      status,
      [](const msg::MissionStatus& st) {
        return st.state() == msg::MODE_HOLD && st.detail() == "scout lost";
      },
      milliseconds(5000));
  EXPECT_TRUE(hold.has_value()) << rover.log();
  if (hold) {
    const double latency = static_cast<double>(hold->receive_monotonic_ns - t_kill) * 1e-9;
    std::cout << name << ": rover HOLD " << latency << " s after the scout was killed\n";
    EXPECT_LE(latency, 1.5);
  }
  if (check_still) {  // while holding, the rover stands still although the sim ticks on
    std::vector<transport::Sample<msg::AgentState>> got;
    std::this_thread::sleep_for(milliseconds(300));
    states.take(got);
    EXPECT_FALSE(got.empty());
    if (!got.empty()) {
      const auto a = got.back().data;
      std::this_thread::sleep_for(milliseconds(500));
      got.clear();
      states.take(got);
      EXPECT_FALSE(got.empty());
      if (!got.empty()) {
        EXPECT_GT(got.back().data.header().seq(), a.header().seq());
        EXPECT_EQ(a.x(), got.back().data.x());
        EXPECT_EQ(a.y(), got.back().data.y());
      }
    }
  }
  // Restart: the new scout replays the simulator's history and rejoins; the rover resumes.
  scout = std::make_unique<Process>(bin("saegt-scout"), std::vector<std::string>{"--scenario", sc},
                                    dir + "/scout2.log");
  // (Its `rejoined` event is informative only; the proof is below: the mission can only end
  // with exit status 0 once the scout answers again.)
  if (const auto e = wait_sample(
          scout_events,
          [](const msg::MissionEvent& ev) { return ev.code() == msg::EVENT_REJOINED; },
          milliseconds(10000))) {
    std::cout << name << ": " << e->data.text() << "\n";
  }
  EXPECT_TRUE(wait_sample(
                  status, [](const msg::MissionStatus& st) { return st.state() != msg::MODE_HOLD; },
                  milliseconds(10000))
                  .has_value())
      << rover.log();
  EXPECT_EQ(sim.wait(milliseconds(120000)).value_or(-1), 0) << sim.log();
  return read_json(dir + "/out/metrics.json");
}

// The rover holds when the scout is SIGKILLed while it drives, and drives on when a restarted
// scout rejoins.
TEST(Dds, RoverHoldsWhenTheScoutIsKilledAndResumesWhenItRestarts) {
  const auto m = kill_and_restart_scout(
      "rover_hold", [](const msg::MissionStatus& st) { return st.state() == msg::MODE_DRIVE; },
      true);
  EXPECT_TRUE(m["rover_reached_goal"].get<bool>()) << m.dump(2);
  EXPECT_EQ(m["rover_unsafe_steps"], 0);
  EXPECT_EQ(m["rover_uncertified_steps"], 0);
  EXPECT_GE(m["holds"].get<int>(), 1);
}

// A scout killed in the middle of its exploration rejoins by replay and makes the same decisions
// as an uninterrupted one: the same iterations and certified area as in process.
TEST(Dds, ScoutKilledMidExplorationRejoinsWithTheSameDecisions) {
  const auto m = kill_and_restart_scout(
      "scout_rejoin",
      [](const msg::MissionStatus& st) { return st.detail() == "goal not certified yet"; }, false);
  const std::string dir = work_dir("scout_rejoin_inproc");
  Process inproc(bin("saegt"),
                 {"mission", "--scenario", source("config/scenarios/rover_escort.yaml"), "--out",
                  dir, "--quiet"},
                 dir + ".log");
  ASSERT_EQ(inproc.wait(milliseconds(120000)).value_or(-1), 0);
  const auto a = read_json(dir + "/metrics.json");
  EXPECT_EQ(m["iterations"], a["iterations"]);
  EXPECT_EQ(m["certified_area_m2"], a["certified_area_m2"]);
  EXPECT_EQ(m["measurements"], a["measurements"]);
  EXPECT_EQ(m["unsafe_steps"], 0);
  EXPECT_TRUE(m["rover_reached_goal"].get<bool>()) << m.dump(2);
}

// HOLD and resume over DDS with the real rover process: this test plays the simulator (rover
// states, tick by tick) and the scout (certificates). The scout's writer disappears and comes
// back with a newer certificate; the rover holds, then drives on.
TEST(Dds, RoverResumesWhenTheScoutReturns) {
  const std::string dir = work_dir("rover_resume");
  const std::string sc = source("config/scenarios/rover_escort.yaml");
  const scenario::Scenario s = scenario::load_scenario(sc);
  Process rover(bin("saegt-rover"), {"--scenario", sc, "--stay"}, dir + "/rover.log");
  transport::Participant sim(transport::ParticipantOptions::named("fake-sim"));
  transport::Writer<msg::AgentState> state_out(sim, topics::state("rover"), Role::kStream);
  transport::Reader<msg::VelocityCommand> cmd_in(sim, topics::cmd_vel("rover"), Role::kStream);
  transport::Reader<msg::MissionStatus> status(sim, topics::status("rover"), Role::kStream);
  // A certificate: a corridor from the rover's start to its goal.
  auto certificate = [&](std::uint64_t seq) {
    const core::Grid grid(s.grid);
    std::vector<std::uint8_t> safe(static_cast<std::size_t>(grid.size()), 0);
    std::vector<safety::Disc> discs;
    for (core::CellIndex k = 0; k < grid.size(); ++k) {
      const core::Vec2 c = grid.centre(k);
      if (c.y > 4.0 && c.y < 7.0 && c.x > 0.5 && c.x < 14.5) {
        safe[k] = 1;
        discs.push_back({c, 0.5});
      }
    }
    const safety::Certificate cert(grid, discs);
    transport::CertificateContent content;
    content.grid = s.grid;
    content.safe = safe;
    content.certificate = &cert;
    content.polygons =
        geometry::trace_outline(grid, geometry::strictly_certified_cells(grid, cert));
    content.beta = s.scout.explorer.safety.beta;
    content.lipschitz = s.scout.explorer.safety.lipschitz;
    content.h = s.scout.explorer.safety.h;
    msg::SafeRegion m = transport::encode_safe_region(content);
    m.agent_id("scout");
    m.header(transport::make_header(scenario::mission_id(s), seq, 0));
    transport::seal(m);
    return m;
  };
  auto scout =
      std::make_unique<transport::Participant>(transport::ParticipantOptions::named("fake-scout"));
  auto region_out = std::make_unique<transport::Writer<msg::SafeRegion>>(
      *scout, topics::safe_region("scout"), Role::kCertificate);
  ASSERT_TRUE(region_out->write(certificate(1)));
  // Play ticks: integrate the rover's commands like the World does.
  core::Pose2 pose{s.rover->start, s.rover->start_heading};
  std::uint64_t tick = 0;
  auto play = [&](int ticks, double& moved) {
    moved = 0.0;
    for (int i = 0; i < ticks; ++i) {
      msg::AgentState st;
      st.agent_id("rover");
      st.header(transport::make_header(scenario::mission_id(s), tick, tick * 100000000ULL));
      st.x(pose.p.x);
      st.y(pose.p.y);
      st.heading(pose.theta);
      st.scout_alive(true);  // this simulator hears the scout; the rover judges that itself
      state_out.write(st);
      const auto c = wait_sample(
          cmd_in, [&](const msg::VelocityCommand& v) { return v.header().seq() == tick; },
          milliseconds(5000));
      if (!c) return false;
      const auto next = control::predict_unicycle(pose, c->data.vx(), c->data.omega(), 0.1);
      moved += (next.p - pose.p).norm();
      pose = next;
      ++tick;
    }
    return true;
  };
  double moved = 0.0;
  // Tick (every 20 ms) until the rover reports DRIVE: discovery and the first certificate can
  // take a moment on a loaded machine.
  auto tick_until_drive = [&]() {
    std::vector<transport::Sample<msg::MissionStatus>> sts;
    for (int i = 0; i < 250; ++i) {
      if (!play(1, moved)) return false;
      std::this_thread::sleep_for(milliseconds(20));
      sts.clear();
      status.take(sts);
      for (const auto& st : sts) {
        if (st.data.state() == msg::MODE_DRIVE) return true;
      }
    }
    return false;
  };
  ASSERT_TRUE(tick_until_drive()) << rover.log();
  ASSERT_TRUE(play(40, moved)) << rover.log();
  EXPECT_GT(moved, 0.3) << "the rover did not drive on a certified corridor";
  // The scout goes away: the rover must hold within the liveliness lease.
  region_out.reset();
  scout.reset();
  // Keep ticking (one tick every 50 ms) until the rover reports HOLD.
  bool held = false;
  std::vector<transport::Sample<msg::MissionStatus>> sts;
  for (int i = 0; i < 100 && !held; ++i) {
    ASSERT_TRUE(play(1, moved));
    std::this_thread::sleep_for(milliseconds(50));
    sts.clear();
    status.take(sts);
    for (const auto& st : sts) {
      held = held || (st.data.state() == msg::MODE_HOLD && st.data.detail() == "scout lost");
    }
  }
  ASSERT_TRUE(held) << rover.log();
  ASSERT_TRUE(play(20, moved));
  EXPECT_EQ(moved, 0.0) << "the rover moved while the scout was lost";
  // The scout returns with a newer certificate: the rover drives on.
  scout = std::make_unique<transport::Participant>(
      transport::ParticipantOptions::named("fake-scout-2"));
  region_out = std::make_unique<transport::Writer<msg::SafeRegion>>(
      *scout, topics::safe_region("scout"), Role::kCertificate);
  ASSERT_TRUE(region_out->write(certificate(2)));
  ASSERT_TRUE(tick_until_drive()) << rover.log();
  ASSERT_TRUE(play(40, moved));
  EXPECT_GT(moved, 0.3) << rover.log();
}

// Every socket of every process is bound to 127.0.0.1: nothing can leave loopback.
TEST(Dds, ProcessesBindOnlyLoopback) {
  const std::string dir = work_dir("loopback");
  Process rover(bin("saegt-rover"), {"--scenario", kScenario, "--stay"}, dir + "/rover.log");
  Process scout(bin("saegt-scout"), {"--scenario", kScenario, "--linger", "30"},
                dir + "/scout.log");
  Process sim(bin("saegt-sim"), {"--scenario", kScenario}, dir + "/sim.log");
  Process gs(bin("saegt-gs"), {"record", dir + "/rec.jsonl", "--duration", "30"}, dir + "/gs.log");
  int sockets = 0;
  std::this_thread::sleep_for(milliseconds(500));
  if (sim.running()) {
    for (const std::string& a : socket_addresses(sim.pid())) {
      ++sockets;
      EXPECT_EQ(a.rfind("0100007F:", 0), 0u) << "sim socket bound to " << a;
    }
  }
  ASSERT_EQ(sim.wait(milliseconds(60000)).value_or(-1), 0) << sim.log();
  for (Process* proc : {&rover, &scout, &gs}) {
    ASSERT_TRUE(proc->running());
    for (const std::string& a : socket_addresses(proc->pid())) {
      ++sockets;
      EXPECT_EQ(a.rfind("0100007F:", 0), 0u) << "socket bound to " << a;
    }
  }
  EXPECT_GE(sockets, 6);
  gs.stop();
  // The recording holds the mission's topics, one JSON object per line.
  std::ifstream rec(dir + "/rec.jsonl");
  std::string line;
  std::set<std::string> seen;
  std::getline(rec, line);
  EXPECT_EQ(nlohmann::json::parse(line)["format"], "saegt-record/1");
  while (std::getline(rec, line)) seen.insert(nlohmann::json::parse(line)["topic"]);
  for (const char* t : {"saegt/scout/safe_region", "saegt/scout/state", "saegt/rover/status"}) {
    EXPECT_TRUE(seen.count(t)) << t;
  }
}

}  // namespace
}  // namespace saegt::test
