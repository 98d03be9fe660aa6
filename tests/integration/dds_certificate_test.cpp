// Certificates across the wire: late joiners, malformed and forged certificates, bounded buffers.
#include "dds_support.hpp"

namespace saegt::test {
namespace {

// The sim and a lingering scout finish the default mission; afterwards a late joiner must get the
// final certificate, both in this process and through `saegt-gs echo`. The scout writes nothing
// after the end, so what arrives is the transient-local history; the time to it is printed, and
// measured in bench_dds (LateJoinerHandshake), not asserted here.
TEST(Dds, LateJoinerGetsTheCurrentCertificate) {
  const std::string dir = work_dir("late");
  Process scout(bin("saegt-scout"), {"--insecure", "--scenario", kScenario, "--linger", "60"},
                dir + "/scout.log");
  Process sim(bin("saegt-sim"), {"--insecure", "--scenario", kScenario, "--out", dir},
              dir + "/sim.log");
  const auto code = sim.wait(milliseconds(60000));
  ASSERT_TRUE(code.has_value()) << sim.log();
  ASSERT_EQ(*code, 0) << sim.log();
  const auto metrics = read_json(dir + "/metrics.json");
  const auto final_seq = metrics["time_steps"].get<std::uint64_t>();
  ASSERT_TRUE(scout.running()) << scout.log();

  // The final certificate is the last keyframe or a delta against it: a late joiner reads both
  // topics (transport::CertificateFeed) and verifies what it rebuilds.
  const auto t0 = Clock::now();
  transport::Participant p(transport::ParticipantOptions::named("late-joiner"));
  const scenario::Scenario sc = scenario::load_scenario(kScenario);
  transport::CertificateFeed feed(p, "scout", &sc.grid);
  transport::CertificateIntake intake(scenario::acceptance_params(sc));
  std::shared_ptr<const mission::AcceptedCertificate> latest;
  std::optional<msg::SafeRegion> latest_region;
  std::vector<std::string> refused;
  int accepted = 0;
  const transport::AcceptRegion accept = [&](const msg::SafeRegion& m) {
    std::string why;
    auto a = intake.offer(m, 0.0, why);
    EXPECT_TRUE(a) << why;
    if (!a) return false;
    ++accepted;
    latest = std::move(a);
    latest_region = m;
    return true;
  };
  eventually(
      [&] {
        feed.take(accept, refused);
        return latest && latest->claim.epoch == final_seq;
      },
      milliseconds(30000));
  ASSERT_TRUE(latest) << "no certificate for a late joiner within 30 s";
  EXPECT_TRUE(refused.empty());
  const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  std::cout << "late joiner: certificate after " << ms << " ms (participant creation included), "
            << accepted << " certificate(s) (the keyframe and the deltas kept) accepted\n";
  EXPECT_EQ(latest->claim.epoch, final_seq);  // the certificate of the last time step
  EXPECT_LE(accepted, 9);  // the keyframe and at most the last 8 deltas (stream QoS)
  EXPECT_DOUBLE_EQ(
      static_cast<double>(latest->safe_count) * sc.grid.resolution * sc.grid.resolution,
      metrics["certified_area_m2"].get<double>());
  const bool final_is_delta = feed.assembler().base_seq() != latest->claim.seq;

  // The same through the ground-station tool, as a user would: the final update is on the
  // delta topic unless it was a keyframe; that topic keeps the last 8, oldest first.
  Process echo(bin("saegt-gs"),
               {"echo", "--insecure",
                final_is_delta ? topics::safe_region_delta("scout") : topics::safe_region("scout"),
                "--count", final_is_delta ? "8" : "1", "--json", "--timeout", "5"},
               dir + "/echo.log");
  const auto echo_code = echo.wait(milliseconds(10000));
  ASSERT_TRUE(echo_code.has_value());
  ASSERT_EQ(*echo_code, 0) << echo.log();
  nlohmann::json newest;
  std::istringstream lines(echo.log());
  for (std::string l; std::getline(lines, l);) {
    const auto j = nlohmann::json::parse(l, nullptr, false);
    if (j.is_object() && (newest.is_null() || j["header"]["seq"] > newest["header"]["seq"])) {
      newest = j;
    }
  }
  ASSERT_TRUE(newest.is_object()) << echo.log();
  EXPECT_EQ(newest["agent_id"], "scout");
  EXPECT_EQ(newest["header"]["seq"].get<std::uint64_t>(), latest->claim.seq);
  EXPECT_EQ(newest["epoch"].get<std::uint64_t>(), final_seq);

  // And `saegt-gs render` draws it.
  Process render(bin("saegt-gs"), {"render", "--insecure", "--out", dir + "/gs", "--timeout", "5"},
                 dir + "/render.log");
  ASSERT_EQ(render.wait(milliseconds(10000)).value_or(-1), 0) << render.log();
  EXPECT_GT(fs::file_size(dir + "/gs/certificate.png"), 1000u);
}

TEST(Dds, RoverRejectsMalformedCertificatesAndKeepsRunning) {
  const std::string dir = work_dir("malformed");
  const scenario::Scenario s = scenario::load_scenario(kScenario);
  Process rover(bin("saegt-rover"), {"--insecure", "--scenario", kScenario, "--stay"},
                dir + "/rover.log");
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

// An adversary on the mission's domain (it only rewrites the genuine samples it reads) answers
// every genuine certificate with a CRC-valid forged keyframe numbered one above it (a whole-grid
// polygon over 1 mm discs, or the genuine polygon grown by one cell) and every genuine delta with
// a forged one (a radius grown, its CRC recomputed: it does not rebuild to the scout's CRC).
// Both receivers (rover and simulator) refuse every forgery, and the mission is the clean one,
// trace.csv byte for byte.
TEST(Dds, ForgedCertificatesChangeNothing) {
  const std::string dir = work_dir("forged");
  const std::string scenario = source("config/scenarios/rover_escort.yaml");
  const scenario::Scenario sc = scenario::load_scenario(scenario);
  auto run = [&](const std::string& name) {
    Process launch(bin("saegt"),
                   {"launch", "--insecure", "--scenario", scenario, "--out", dir + "/" + name,
                    "--quiet", "--timeout", "300"},
                   dir + "/" + name + ".log");
    return launch.wait(milliseconds(320000)).value_or(-1);
  };
  ASSERT_EQ(run("clean"), 0);

  // The adversary reads the genuine certificates (keyframes and deltas, rebuilt) and answers
  // each with a CRC-valid forged keyframe numbered one above it, and each genuine delta with a
  // forged delta (a radius changed, its own CRC recomputed).
  transport::Participant p(transport::ParticipantOptions::named("adversary"));
  transport::CertificateFeed genuine(p, "scout", &sc.grid);
  transport::Reader<msg::SafeRegionDelta> genuine_deltas(p, topics::safe_region_delta("scout"),
                                                         Role::kStream);
  transport::Writer<msg::SafeRegion> forged(p, topics::safe_region("scout"), Role::kCertificate);
  transport::Writer<msg::SafeRegionDelta> forged_deltas(p, topics::safe_region_delta("scout"),
                                                        Role::kStream);
  transport::Reader<msg::MissionEvent> rover_events(p, topics::events("rover"), Role::kEvent);
  std::atomic<bool> stop{false};
  std::atomic<int> written{0}, written_deltas{0};
  std::set<std::uint32_t> mine;  // CRCs of our own forgeries (our readers see them too)
  std::thread adversary([&] {
    const core::Grid grid(sc.grid);
    transport::WaitSet ws;
    genuine.attach(ws);
    ws.attach(genuine_deltas);
    std::vector<std::string> ignored;
    const transport::AcceptRegion forge = [&](const msg::SafeRegion& g) {
      if (mine.count(g.crc32()) > 0 || g.polygons().empty()) return false;
      msg::SafeRegion f = g;
      f.header().seq(g.header().seq() + 1);
      f.header().sim_time_ns(g.header().sim_time_ns() + 1);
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
      return true;
    };
    std::vector<transport::Sample<msg::SafeRegionDelta>> deltas;
    while (!stop) {
      ws.wait(milliseconds(5));
      genuine.take(forge, ignored);
      deltas.clear();
      genuine_deltas.take(deltas);
      for (const auto& g : deltas) {
        if (mine.count(g.data.crc32()) > 0 || g.data.radii().empty()) continue;
        msg::SafeRegionDelta f = g.data;
        f.header().seq(g.data.header().seq() + 1);
        f.radii()[0] = static_cast<std::uint16_t>(f.radii()[0] + 1000);
        transport::seal(f);
        mine.insert(f.crc32());
        forged_deltas.write(f);
        ++written_deltas;
      }
    }
  });
  const int attacked = run("attacked");
  stop = true;
  adversary.join();
  ASSERT_EQ(attacked, 0);
  ASSERT_GT(written.load(), 5) << "the adversary did not get to forge keyframes";
  ASSERT_GT(written_deltas.load(), 10) << "the adversary did not get to forge deltas";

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
  std::cout << "adversary: " << written << " forged keyframes and " << written_deltas
            << " forged deltas, simulator refused " << b["rejected_messages"]
            << ", rover events seen " << refused << "\n";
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
  Process rover(bin("saegt-rover"), {"--insecure", "--scenario", sc, "--stay"}, dir + "/rover.log");
  Process scout(bin("saegt-scout"), {"--insecure", "--scenario", sc}, dir + "/scout.log");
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
  Process sim(bin("saegt-sim"), {"--insecure", "--scenario", sc, "--agent-timeout", "20"},
              dir + "/sim.log");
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
  Process render(bin("saegt-gs"), {"render", "--insecure", "--out", dir + "/gs", "--timeout", "10"},
                 dir + "/render.log");
  EXPECT_EQ(render.wait(milliseconds(20000)).value_or(-1), 1) << render.log();
  EXPECT_NE(render.log().find("grid.nx, grid.ny: got 30000 x 30000"), std::string::npos)
      << render.log();
  msg::SafeRegion forged = fake_certificate(s, 2);
  for (auto& r : forged.radii()) r = 1;
  transport::seal(forged);
  ASSERT_TRUE(out.write(forged));
  Process render2(bin("saegt-gs"),
                  {"render", "--insecure", "--out", dir + "/gs2", "--timeout", "10"},
                  dir + "/render2.log");
  EXPECT_EQ(render2.wait(milliseconds(20000)).value_or(-1), 1) << render2.log();
  EXPECT_NE(render2.log().find("polygons[0]: reaches outside"), std::string::npos) << render2.log();
  EXPECT_FALSE(fs::exists(dir + "/gs2/certificate.png"));
}

}  // namespace
}  // namespace saegt::test
