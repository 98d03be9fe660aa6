// Faults: killed, restarted and failing processes; HOLD and resume.
#include <fcntl.h>
#include <sched.h>
#include <sys/file.h>
#include <sys/mount.h>

#include <map>
#include <memory>

#include "dds_support.hpp"
#include "exit_codes.hpp"

namespace saegt::test {
namespace {

const std::string kEscort = source("config/scenarios/rover_escort.yaml");

// rover_escort paced at 10x real time, insecure, logging to `dir`.
MissionSetup paced_escort(const std::string& dir) {
  MissionSetup setup;
  setup.scenario = kEscort;
  setup.dir = dir;
  setup.paced = true;
  return setup;
}

TEST(Dds, RoverNoticesAKilledScoutWithinTheLivelinessLease) {
  MissionSetup setup;
  setup.dir = work_dir("killed");
  setup.rover_args = {"--stay"};
  setup.scout_args = {"--linger", "60"};
  MissionProcesses mission(setup);
  Process &rover = mission.rover(), &scout = mission.scout(), &sim = mission.sim();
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
  // Promised within 1.5 s (lease 1 s); the wall time is reported, not asserted (a loaded
  // machine stretches it; docs/reliability.md has the figures).
  std::cout << "scout SIGKILLed: rover reported scout_lost after " << latency_s << " s\n";
  EXPECT_EQ(e->data.severity(), msg::SEVERITY_ERROR);
  const auto st = wait_sample(
      status, [](const msg::MissionStatus& x) { return x.error_code() == 1; }, milliseconds(2000));
  ASSERT_TRUE(st.has_value());
  EXPECT_EQ(st->data.state(), msg::MODE_HOLD);
  EXPECT_EQ(st->data.detail(), "scout lost");
  EXPECT_TRUE(rover.running());
}

// The rover's loop is guarded like the scout's: an internal error (injected at a tick) gives an
// event, an ERROR status and a final zero command, and the process exits 3; the simulator goes on
// without it and the rover never moved unsafely. Paced (tick 300 comes 3 s after the start): at
// full speed the rover reached it 0.3 s after starting, and under ctest -j2 once exited before
// this observer had matched its event writer.
TEST(Dds, RoverStopsSafelyOnAnInternalError) {
  const std::string dir = work_dir("rover_fault");
  transport::Participant p(transport::ParticipantOptions::named("observer"));
  transport::Reader<msg::MissionEvent> events(p, topics::events("rover"), Role::kEvent);
  transport::Reader<msg::MissionStatus> status(p, topics::status("rover"), Role::kStream);
  transport::Reader<msg::VelocityCommand> cmds(p, topics::cmd_vel("rover"), Role::kStream);
  MissionSetup setup = paced_escort(dir);  // (its simulator writes dir/out)
  setup.rover_args = {"--fault-at-tick", "300"};
  MissionProcesses mission(setup);
  Process &rover = mission.rover(), &sim = mission.sim();
  const auto e = wait_sample(
      events, [](const msg::MissionEvent& ev) { return ev.code() == msg::EVENT_INTERNAL_ERROR; },
      milliseconds(60000));
  ASSERT_TRUE(e.has_value()) << rover.log();
  EXPECT_EQ(e->data.severity(), msg::SEVERITY_ERROR);
  EXPECT_NE(e->data.text().find("injected fault at tick 300"), std::string::npos);
  EXPECT_EQ(rover.wait(milliseconds(10000)).value_or(-1), service_cli::exit_code::kInternal)
      << rover.log();
  EXPECT_NE(rover.log().find("error: event internal_error #1"), std::string::npos) << rover.log();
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

// Kills the scout process with SIGKILL once `ready` holds for a rover status, checks that the
// rover holds (and, when it was driving, stands still), restarts the scout, and returns the
// finished mission's metrics.
nlohmann::json kill_and_restart_scout(const std::string& name,
                                      const std::function<bool(const msg::MissionStatus&)>& ready,
                                      bool check_still) {
  MissionProcesses mission(paced_escort(work_dir(name)));
  Process &rover = mission.rover(), &sim = mission.sim();
  transport::Participant p(transport::ParticipantOptions::named("observer"));
  transport::Reader<msg::MissionStatus> status(p, topics::status("rover"), Role::kStream);
  transport::Reader<msg::AgentState> states(p, topics::state("rover"), Role::kStream);
  transport::Reader<msg::MissionEvent> scout_events(p, topics::events("scout"), Role::kEvent);
  EXPECT_TRUE(wait_sample(status, ready, milliseconds(120000)).has_value()) << rover.log();
  const auto t_kill = transport::monotonic_ns();
  mission.scout().kill9();
  const auto hold = wait_sample(status, holding_scout_lost, milliseconds(5000));
  EXPECT_TRUE(hold.has_value()) << rover.log();
  if (hold) {
    std::cout << name << ": rover HOLD " << seconds_after(t_kill, *hold)
              << " s after the scout was killed\n";
  }
  if (check_still) {  // while holding, the rover stands still although the sim ticks on
    EXPECT_GT(rover_stands_still(states, Clock::now() + std::chrono::seconds(2)), 0u)
        << "the simulator stopped ticking the rover";
  }
  // Restart: the new scout replays the simulator's history and rejoins; the rover resumes.
  mission.restart("scout");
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
      << rover.log() << "restarted scout ("
      << (mission.scout().running()
              ? std::string("running")
              : "exited " + std::to_string(mission.scout().wait(milliseconds(0)).value_or(-1)))
      << "):\n"
      << mission.scout().log();
  EXPECT_EQ(sim.wait(milliseconds(120000)).value_or(-1), 0) << sim.log();
  return mission.metrics();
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

// A fleet scout SIGKILLed in the middle of the fleet's exploration rejoins: the simulator
// notices its loss and publishes its history (its ticks, the fleet's shared readings, time steps
// and claims); the restarted process replays it, answers the tick it was lost at, and the fleet
// finishes: every scout and rover at its goal, no unsafe or uncertified step, no contact.
TEST(Dds, FleetScoutKilledMidMissionRejoinsAndTheFleetFinishesSafely) {
  const std::string dir = work_dir("fleet_rejoin");
  const std::string scenario = source("config/scenarios/fleet_survey.yaml");
  const std::vector<std::string> scouts = {"scout_north", "scout_centre", "scout_south"};
  const std::vector<std::string> rovers = {"rover_north", "rover_south"};
  std::map<std::string, std::unique_ptr<Process>> agents;
  std::map<std::string, int> started;
  const auto start = [&](const std::string& kind, const std::string& id) {
    const int n = ++started[id];
    agents[id] = std::make_unique<Process>(
        bin("saegt-" + kind),
        std::vector<std::string>{"--scenario", scenario, "--insecure", "--agent", id},
        dir + "/" + id + (n == 1 ? std::string() : std::to_string(n)) + ".log");
  };
  for (const auto& id : rovers) start("rover", id);
  for (const auto& id : scouts) start("scout", id);
  Process sim(bin("saegt-sim"),
              {"--scenario", scenario, "--insecure", "--agent-timeout", "30", "--rate", "10",
               "--out", dir + "/out"},
              dir + "/sim.log");
  transport::Participant p(transport::ParticipantOptions::named("observer"));
  transport::Reader<msg::MissionStatus> status(p, topics::status("scout_centre"), Role::kStream);
  transport::Reader<msg::MissionEvent> sim_events(p, topics::events("sim"), Role::kEvent);
  // Kill the centre scout a few iterations into its exploration.
  ASSERT_TRUE(wait_sample(
                  status, [](const msg::MissionStatus& st) { return st.iteration() >= 4; },
                  milliseconds(120000))
                  .has_value())
      << sim.log();
  agents["scout_centre"]->kill9();
  const auto event_is = [](std::uint32_t code, const std::string& who) {
    return [code, who](const msg::MissionEvent& e) {
      return e.code() == code && e.text().find(who) != std::string::npos;
    };
  };
  const auto lost =
      wait_sample(sim_events, event_is(msg::EVENT_AGENT_LOST, "scout_centre"), milliseconds(10000));
  ASSERT_TRUE(lost.has_value()) << sim.log();
  std::cout << "fleet_rejoin: " << lost->data.text() << "\n";
  start("scout", "scout_centre");
  const auto back =
      wait_sample(sim_events, event_is(msg::EVENT_AGENT_BACK, "scout_centre"), milliseconds(20000));
  ASSERT_TRUE(back.has_value()) << sim.log() << agents["scout_centre"]->log();
  std::cout << "fleet_rejoin: " << back->data.text() << "\n";
  ASSERT_EQ(sim.wait(milliseconds(240000)).value_or(-1), 0) << sim.log();
  const auto m = read_json(dir + "/out/metrics.json");
  EXPECT_TRUE(m["passed"].get<bool>()) << m.dump(2);
  EXPECT_EQ(m["contacts"], 0);
  ASSERT_EQ(m["scouts"].size(), 3u);
  ASSERT_EQ(m["rovers"].size(), 2u);
  for (const auto* list : {&m["scouts"], &m["rovers"]}) {
    for (const auto& a : *list) {
      EXPECT_TRUE(a["reached_goal"].get<bool>()) << a.dump();
      EXPECT_EQ(a["unsafe_steps"], 0) << a.dump();
      EXPECT_EQ(a["uncertified_steps"], 0) << a.dump();
    }
  }
  for (auto& [id, proc] : agents) {
    EXPECT_EQ(proc->wait(milliseconds(20000)).value_or(-1), 0) << id << ": " << proc->log();
  }
}

// HOLD and resume over DDS with the real rover process: this test plays the simulator (rover
// states, tick by tick) and the scout (certificates). The scout's writer disappears and comes
// back with a newer certificate; the rover holds, then drives on.
TEST(Dds, RoverResumesWhenTheScoutReturns) {
  const std::string dir = work_dir("rover_resume");
  const std::string sc = source("config/scenarios/rover_escort.yaml");
  const scenario::Scenario s = scenario::load_scenario(sc);
  Process rover(bin("saegt-rover"), {"--insecure", "--scenario", sc, "--stay"}, dir + "/rover.log");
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
  // Tick until the rover reports DRIVE (waiting up to 20 ms for it after each tick): discovery
  // and the first certificate can take a moment on a loaded machine.
  auto tick_until_drive = [&]() {
    const auto drive = [](const msg::MissionStatus& st) { return st.state() == msg::MODE_DRIVE; };
    for (int i = 0; i < 250; ++i) {
      if (!play(1, moved)) return false;
      if (wait_sample(status, drive, milliseconds(20))) return true;
    }
    return false;
  };
  ASSERT_TRUE(tick_until_drive()) << rover.log();
  ASSERT_TRUE(play(40, moved)) << rover.log();
  EXPECT_GT(moved, 0.3) << "the rover did not drive on a certified corridor";
  // The scout goes away: the rover must hold within the liveliness lease.
  region_out.reset();
  scout.reset();
  // Keep ticking (waiting up to 50 ms for it after each tick) until the rover reports HOLD.
  const auto lost = [](const msg::MissionStatus& st) {
    return st.state() == msg::MODE_HOLD && st.detail() == "scout lost";
  };
  bool held = false;
  for (int i = 0; i < 100 && !held; ++i) {
    ASSERT_TRUE(play(1, moved));
    held = wait_sample(status, lost, milliseconds(50)).has_value();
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

// A scout frozen with SIGSTOP for 5 s while the rover drives: its liveliness lapses, the rover
// holds and stands still while the simulator ticks on; after SIGCONT the scout answers again
// and the rover drives on to its goal, never on uncertified ground.
TEST(Dds, ScoutFrozenForFiveSecondsRoverHoldsThenDrivesOn) {
  transport::Participant p(transport::ParticipantOptions::named("observer"));
  transport::Reader<msg::MissionStatus> status(p, topics::status("rover"), Role::kStream);
  transport::Reader<msg::AgentState> states(p, topics::state("rover"), Role::kStream);
  MissionProcesses mission(paced_escort(work_dir("scout_frozen")));
  Process &rover = mission.rover(), &scout = mission.scout(), &sim = mission.sim();
  ASSERT_TRUE(wait_sample(status, driving, milliseconds(120000)).has_value()) << rover.log();
  const auto t_stop = transport::monotonic_ns();
  const auto thaw_at = Clock::now() + std::chrono::seconds(5);
  ASSERT_EQ(::kill(scout.pid(), SIGSTOP), 0);
  const auto hold = wait_sample(status, holding_scout_lost, milliseconds(5000));
  ASSERT_TRUE(hold.has_value()) << rover.log();
  std::cout << "scout SIGSTOPped: rover HOLD after " << seconds_after(t_stop, *hold) << " s\n";
  // Frozen for 5 s in all: the rover stands still for the rest of it.
  EXPECT_GT(rover_stands_still(states, thaw_at), 0u) << "the simulator stopped ticking the rover";
  const auto t_cont = transport::monotonic_ns();
  ASSERT_EQ(::kill(scout.pid(), SIGCONT), 0);
  const auto drive = wait_sample(status, driving, milliseconds(10000));
  ASSERT_TRUE(drive.has_value()) << rover.log();
  std::cout << "scout SIGCONTinued: rover DRIVE again after " << seconds_after(t_cont, *drive)
            << " s\n";
  ASSERT_EQ(sim.wait(milliseconds(120000)).value_or(-1), 0) << sim.log();
  const auto m = mission.metrics();
  expect_safe_at_goal(m);
  EXPECT_GE(m["holds"].get<int>(), 1);
}

// The rover SIGKILLed while it drives, and started again: the simulator waits for it (agent
// timeout 30 s), the new rover rejoins at the tick the simulator waits for, plans from the pose
// the simulator reports and reaches the goal.
TEST(Dds, RoverKilledWhileDrivingRestartsFromItsPoseAndReachesTheGoal) {
  const std::string dir = work_dir("rover_restart");
  transport::Participant p(transport::ParticipantOptions::named("observer"));
  transport::Reader<msg::MissionStatus> status(p, topics::status("rover"), Role::kStream);
  transport::Reader<msg::AgentState> states(p, topics::state("rover"), Role::kStream);
  transport::Reader<msg::MissionEvent> events(p, topics::events("rover"), Role::kEvent);
  MissionProcesses mission(paced_escort(dir));
  Process& sim = mission.sim();
  ASSERT_TRUE(wait_sample(status, driving, milliseconds(120000)).has_value())
      << mission.rover().log();
  // Some way along its path: 1 m from the start.
  const scenario::Scenario s = scenario::load_scenario(kEscort);
  const auto along = wait_sample(
      states,
      [&](const msg::AgentState& st) {
        return std::hypot(st.x() - s.rover->start.x, st.y() - s.rover->start.y) > 1.0;
      },
      milliseconds(60000));
  ASSERT_TRUE(along.has_value());
  mission.rover().kill9();
  EXPECT_EQ(mission.rover().wait(milliseconds(1000)).value_or(-1), 128 + SIGKILL);
  // Where the simulator holds it: the newest state it sent. (The killed rover's statuses are
  // dropped too: the DRIVE awaited below is the new rover's.)
  std::vector<transport::Sample<msg::AgentState>> backlog;
  states.take(backlog);
  std::vector<transport::Sample<msg::MissionStatus>> old_status;
  status.take(old_status);
  mission.restart("rover");
  Process& rover = mission.rover();
  const auto rejoined = wait_sample(
      events, [](const msg::MissionEvent& e) { return e.code() == msg::EVENT_REJOINED; },
      milliseconds(10000));
  ASSERT_TRUE(rejoined.has_value()) << rover.log();
  std::cout << "restarted rover: " << rejoined->data.text() << "\n";
  // It drives on from where it was killed (within a few ticks at 0.4 m/s), not from its start.
  const auto drive = wait_sample(status, driving, milliseconds(20000));
  ASSERT_TRUE(drive.has_value()) << rover.log();
  const msg::AgentState& last = backlog.empty() ? along->data : backlog.back().data;
  const msg::MissionStatus& at = drive->data;
  EXPECT_LT(std::hypot(at.x() - last.x(), at.y() - last.y()), 0.5)
      << "drives from (" << at.x() << ", " << at.y() << "), was killed at (" << last.x() << ", "
      << last.y() << ")";
  ASSERT_EQ(sim.wait(milliseconds(120000)).value_or(-1), 0)
      << sim.log() << file_bytes(dir + "/out/metrics.json") << rover.log();
  EXPECT_EQ(rover.wait(milliseconds(5000)).value_or(-1), 0) << rover.log();
  expect_safe_at_goal(mission.metrics());
}

// The simulator SIGKILLed mid-mission: scout and rover notice (liveliness lease 1 s), report a
// sim_lost event and a STOPPED status, send a final zero command and exit 4.
TEST(Dds, SimulatorKilledAgentsStopSafely) {
  transport::Participant p(transport::ParticipantOptions::named("observer"));
  transport::Reader<msg::MissionStatus> status(p, topics::status("rover"), Role::kStream);
  transport::Reader<msg::MissionEvent> rover_events(p, topics::events("rover"), Role::kEvent);
  transport::Reader<msg::MissionEvent> scout_events(p, topics::events("scout"), Role::kEvent);
  transport::Reader<msg::VelocityCommand> cmds(p, topics::cmd_vel("rover"), Role::kStream);
  MissionSetup setup;
  setup.scenario = kEscort;
  setup.dir = work_dir("sim_killed");
  setup.sim_args = {"--rate", "10"};
  MissionProcesses mission(setup);
  Process &rover = mission.rover(), &scout = mission.scout(), &sim = mission.sim();
  // Mid-mission: the scout has certified ground and the rover heard it.
  ASSERT_TRUE(wait_sample(
                  status, [](const msg::MissionStatus& st) { return st.certified_area_m2() > 0; },
                  milliseconds(60000))
                  .has_value())
      << rover.log();
  const auto t_kill = transport::monotonic_ns();
  sim.kill9();
  const auto lost = [](const msg::MissionEvent& e) { return e.code() == msg::EVENT_SIM_LOST; };
  const auto re = wait_sample(rover_events, lost, milliseconds(5000));
  const auto se = wait_sample(scout_events, lost, milliseconds(5000));
  ASSERT_TRUE(re.has_value()) << rover.log();
  ASSERT_TRUE(se.has_value()) << scout.log();
  EXPECT_EQ(re->data.severity(), msg::SEVERITY_ERROR);
  EXPECT_EQ(rover.wait(milliseconds(5000)).value_or(-1), service_cli::exit_code::kPeerLost)
      << rover.log();
  EXPECT_EQ(scout.wait(milliseconds(5000)).value_or(-1), service_cli::exit_code::kPeerLost)
      << scout.log();
  std::cout << "simulator SIGKILLed: rover sim_lost after " << seconds_after(t_kill, *re)
            << " s, scout after " << seconds_after(t_kill, *se) << " s; both exited 4 within "
            << static_cast<double>(transport::monotonic_ns() - t_kill) * 1e-9 << " s\n";
  const auto st = wait_sample(
      status, [](const msg::MissionStatus& x) { return x.state() == msg::MODE_STOPPED; },
      milliseconds(2000));
  ASSERT_TRUE(st.has_value());
  EXPECT_EQ(st->data.detail(), "simulator lost; stopped with a zero command");
  const auto c = wait_sample(
      cmds, [](const msg::VelocityCommand& x) { return x.done(); }, milliseconds(2000));
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->data.vx(), 0.0);
  EXPECT_EQ(c->data.omega(), 0.0);
}

// The writer liveliness lease (1 s), not the participant lease (20 s), tells the rover that the
// scout froze: a SIGSTOPped scout is reported lost within 5 s. Negative control: with AUTOMATIC
// writer liveliness (the profiles before) Fast DDS 2.9.1 keeps the frozen scout's writer alive
// while the simulator's participant lives, and nothing is reported within those 5 s.
std::optional<double> frozen_scout_reported_after(const std::string& name,
                                                  const std::string& liveliness_kind) {
  const std::string dir = work_dir(name);
  std::string xml = file_bytes(source("deploy/dds/loopback.xml"));
  // (The profiles' participant lease is 20 s: only the writers' 1 s lease can notice in time.)
  EXPECT_NE(xml.find("<leaseDuration><sec>20</sec></leaseDuration>"), std::string::npos);
  // (AUTOMATIC as the profiles had it: asserted by the participant every 250 ms.)
  const std::string announce =
      liveliness_kind == "AUTOMATIC"
          ? "<announcement_period><sec>0</sec><nanosec>250000000</nanosec></announcement_period>"
          : "";
  EXPECT_EQ(replace_all(xml, "<kind>MANUAL_BY_TOPIC</kind>",
                        "<kind>" + liveliness_kind + "</kind>" + announce),
            4u);
  const std::string profile = dir + "/profile.xml";
  std::ofstream(profile) << xml;
  ::setenv("SAEGT_DDS_PROFILE", profile.c_str(), 1);  // the children's and this test's
  transport::Participant p(transport::ParticipantOptions::named("observer"));
  transport::Reader<msg::MissionEvent> events(p, topics::events("rover"), Role::kEvent);
  transport::Reader<msg::MissionStatus> status(p, topics::status("rover"), Role::kStream);
  MissionSetup setup;
  setup.dir = dir;
  setup.rover_args = {"--stay"};
  setup.sim_args = {"--rate", "5"};
  MissionProcesses mission(setup);
  Process &rover = mission.rover(), &scout = mission.scout();
  EXPECT_TRUE(wait_sample(
                  status, [](const msg::MissionStatus& st) { return st.certified_area_m2() > 0; },
                  milliseconds(60000))
                  .has_value())
      << rover.log();
  const auto t_stop = transport::monotonic_ns();
  EXPECT_EQ(::kill(scout.pid(), SIGSTOP), 0);
  const auto e = wait_sample(
      events, [](const msg::MissionEvent& ev) { return ev.code() == msg::EVENT_SCOUT_LOST; },
      milliseconds(5000));
  ::kill(scout.pid(), SIGCONT);
  if (!e) return std::nullopt;
  return seconds_after(t_stop, *e);
}

TEST(Dds, WriterLivelinessNoticesAFrozenScoutBeforeTheParticipantLease) {
  const auto manual = frozen_scout_reported_after("live_manual", "MANUAL_BY_TOPIC");
  ASSERT_TRUE(manual.has_value()) << "MANUAL_BY_TOPIC: no scout_lost within 5 s";
  std::cout << "MANUAL_BY_TOPIC, participant lease 20 s: scout_lost after " << *manual << " s\n";
}

// The negative control, in a process of its own (Fast DDS loads a profile file once).
TEST(Dds, AutomaticWriterLivelinessMissesAFrozenScout) {
  const auto automatic = frozen_scout_reported_after("live_automatic", "AUTOMATIC");
  EXPECT_FALSE(automatic.has_value())
      << "AUTOMATIC reported the frozen scout after " << *automatic
      << " s: Fast DDS no longer masks it, and the profiles could go back to AUTOMATIC";
}

// The children of a process, from /proc (pid, with its parent pid in field 4 of /proc/PID/stat).
std::vector<pid_t> children_of(pid_t parent) {
  std::vector<pid_t> out;
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.empty() || !std::all_of(name.begin(), name.end(), ::isdigit)) continue;
    std::ifstream f(e.path() / "stat");
    std::string stat;
    std::getline(f, stat);
    const auto close = stat.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream rest(stat.substr(close + 2));
    char state = 0;
    pid_t ppid = 0;
    rest >> state >> ppid;
    if (ppid == parent) out.push_back(static_cast<pid_t>(std::stol(name)));
  }
  return out;
}

bool alive(pid_t pid) {
  return ::kill(pid, 0) == 0;
}

// Whether none of `pids` runs any more (an exited child re-parented to init is gone or a zombie).
bool all_gone(const std::vector<pid_t>& pids) {
  return std::none_of(pids.begin(), pids.end(), [](pid_t p) {
    if (!alive(p)) return false;
    std::ifstream f("/proc/" + std::to_string(p) + "/stat");
    std::string stat;
    std::getline(f, stat);
    const auto close = stat.rfind(')');
    return close == std::string::npos || stat[close + 2] != 'Z';
  });
}

// The children of a `saegt launch` once all three (simulator, scout, rover) run; fewer when
// they do not within 20 s.
std::vector<pid_t> launched_children(Process& launch) {
  std::vector<pid_t> kids;
  eventually(
      [&] {
        kids = children_of(launch.pid());
        return kids.size() == 3;
      },
      milliseconds(20000));
  return kids;
}

// A private /dev/shm for this test process and what it starts (a mount namespace of its own, as
// root), so that the segments counted are this test's alone.
std::optional<std::string> private_dev_shm() {
  if (::geteuid() != 0) return "needs root (a mount namespace)";
  if (::unshare(CLONE_NEWNS) != 0) return std::string("unshare: ") + std::strerror(errno);
  if (::mount("none", "/", nullptr, MS_REC | MS_PRIVATE, nullptr) != 0 ||
      ::mount("tmpfs", "/dev/shm", "tmpfs", 0, "size=512m") != 0) {
    return std::string("mount: ") + std::strerror(errno);
  }
  return std::nullopt;
}

// The entries of /dev/shm that no live process holds: a segment or port whose lock file
// ("<name>_el", flock) is free, with its files.
std::set<std::string> dev_shm_orphans() {
  std::set<std::string> out;
  for (const auto& e : fs::directory_iterator("/dev/shm")) {
    std::string name = e.path().filename();
    std::string lock = name;
    if (lock.rfind("sem.", 0) == 0 && lock.size() > 10) lock = lock.substr(4, lock.size() - 10);
    if (lock.size() < 3 || lock.compare(lock.size() - 3, 3, "_el") != 0) lock += "_el";
    const int fd = ::open(("/dev/shm/" + lock).c_str(), O_RDWR);
    const bool free = fd < 0 || ::flock(fd, LOCK_EX | LOCK_NB) == 0;
    if (fd >= 0) ::close(fd);
    if (free) out.insert(name);
  }
  return out;
}

// Every entry of /dev/shm.
std::vector<std::string> dev_shm_entries() {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator("/dev/shm")) out.push_back(e.path().filename());
  return out;
}

// The UDP ports of this test's DDS domain (RTPS: 7400 + 250 * domain and the 250 after) that a
// process other than this one has open.
std::vector<std::string> domain_sockets_of_others() {
  const int base = 7400 + 250 * transport::domain_from_env();
  std::set<std::string> mine;
  for (const auto& a : socket_addresses(::getpid())) mine.insert(a);
  std::vector<std::string> out;
  for (const char* table : {"/proc/net/udp", "/proc/net/udp6"}) {
    std::ifstream f(table);
    std::string line;
    std::getline(f, line);  // header
    while (std::getline(f, line)) {
      std::istringstream ls(line);
      std::string slot, local;
      ls >> slot >> local;
      const auto colon = local.rfind(':');
      if (colon == std::string::npos) continue;
      const int port = std::stoi(local.substr(colon + 1), nullptr, 16);
      if (port >= base && port < base + 250 && mine.count(local) == 0) out.push_back(local);
    }
  }
  return out;
}

// `saegt launch` killed with SIGKILL cannot stop its children itself: the kernel kills them
// (PR_SET_PDEATHSIG). Negative control: before the fix they kept running.
TEST(Dds, LaunchKilledWithSigkillTakesItsChildrenAlong) {
  if (const auto why = private_dev_shm()) GTEST_FAIL() << *why;
  const std::string dir = work_dir("launch_kill9");
  Process launch(bin("saegt"),
                 {"launch", "--scenario", kScenario, "--out", dir + "/run", "--insecure", "--rate",
                  "5", "--quiet"},
                 dir + "/launch.log");
  const std::vector<pid_t> kids = launched_children(launch);
  ASSERT_EQ(kids.size(), 3u) << "launch started " << kids.size() << " children";
  // Their participants are up: three segments in the (private) /dev/shm, held.
  const auto segments = [] {
    int n = 0;
    for (const auto& e : fs::directory_iterator("/dev/shm")) {
      const std::string name = e.path().filename();
      n += name.rfind("fastrtps_", 0) == 0 && name.rfind("fastrtps_port", 0) != 0 &&
           name.size() == 28 && name.compare(25, 3, "_el") == 0;
    }
    return n;
  };
  EXPECT_TRUE(eventually([&] { return segments() >= 3; }, milliseconds(20000)));
  const auto t0 = Clock::now();
  ::kill(launch.pid(), SIGKILL);
  ASSERT_TRUE(launch.wait(milliseconds(5000)).has_value());
  const bool gone = eventually([&] { return all_gone(kids); }, milliseconds(10000));
  const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  EXPECT_TRUE(gone) << "children of a SIGKILLed launch still run";
  std::cout << "children of a SIGKILLed launch gone after " << ms << " ms\n";
  for (pid_t p : kids) {
    if (alive(p)) ::kill(p, SIGKILL);  // never leave them behind, whatever the result
  }
  // SIGKILLed, they could not remove their segments (the negative control); the next participant
  // to start reclaims them (here a ground station's, started until they are 0.5 s old). A
  // process counts as gone once its main thread is a zombie; its locks are released when the
  // kernel has torn the whole process down (its other threads, its mappings: over a hundred
  // libraries with GDAL), which can be later.
  EXPECT_TRUE(eventually([] { return dev_shm_orphans().size() >= 6; }, milliseconds(10000)))
      << "the killed children left no segment: " << ::testing::PrintToString(dev_shm_orphans())
      << " of " << ::testing::PrintToString(dev_shm_entries());
  const bool reclaimed = eventually(
      [&] {
        run_command(bin("saegt-gs"), {"list", "--insecure", "--wait", "0.1"});
        return dev_shm_orphans().empty();
      },
      milliseconds(10000));
  EXPECT_TRUE(reclaimed) << ::testing::PrintToString(dev_shm_orphans());
}

// 100 launch/stop cycles, by SIGINT, SIGTERM and SIGKILL in turn, half of them as soon as the
// three children run and half once the mission runs: SIGINT and SIGTERM stop the mission cleanly
// (exit 128 + N, "stopped by a signal", and no half-written metrics); SIGKILL takes the children
// along.
// No process is left behind, no socket on the test's domain, and no /dev/shm segment once the
// next launch has started (it reclaims what SIGKILLed processes left; a private /dev/shm counts
// them exactly).
TEST(Dds, HundredLaunchStopCyclesLeaveNoProcessBehind) {
  if (const auto why = private_dev_shm()) GTEST_FAIL() << *why;
  const std::string dir = work_dir("cycles");
  std::map<std::string, int> first_seen;  // orphan in /dev/shm -> the cycle it appeared in
  std::vector<pid_t> all;
  int clean = 0, killed = 0, with_metrics = 0;
  // The scout's status tells when a mission runs (iteration 1 done).
  transport::Participant observer(transport::ParticipantOptions::named("observer"));
  transport::Reader<msg::MissionStatus> scout_status(observer, topics::status("scout"),
                                                     Role::kStream);
  for (int i = 0; i < 100; ++i) {
    const int sig = i % 3 == 0 ? SIGINT : i % 3 == 1 ? SIGTERM : SIGKILL;
    const std::string out = dir + "/run" + std::to_string(i);
    std::vector<transport::Sample<msg::MissionStatus>> earlier;
    scout_status.take(earlier);  // the previous cycle's
    Process launch(
        bin("saegt"),
        {"launch", "--scenario", kScenario, "--out", out, "--insecure", "--rate", "5", "--quiet"},
        out + ".log");
    const std::vector<pid_t> kids = launched_children(launch);
    ASSERT_EQ(kids.size(), 3u) << "cycle " << i << ": launch started " << kids.size()
                               << " children";
    all.insert(all.end(), kids.begin(), kids.end());
    // Every other cycle, once the mission runs (the simulator has written trace rows); the rest
    // as soon as the children exist, while they start up.
    const bool running = (i / 3) % 2 == 1;
    if (running) {
      ASSERT_TRUE(wait_sample(
                      scout_status,
                      [](const msg::MissionStatus& st) { return st.iteration() >= 1; },
                      milliseconds(30000))
                      .has_value())
          << "cycle " << i << ": the mission did not start";
    }
    ::kill(launch.pid(), sig);
    const auto code = launch.wait(milliseconds(15000));
    ASSERT_TRUE(code.has_value()) << "cycle " << i << ": launch did not exit";
    EXPECT_TRUE(eventually([&] { return all_gone(kids); }, milliseconds(10000)))
        << "cycle " << i << " (signal " << sig << "): a child still runs";
    if (sig == SIGKILL) {
      EXPECT_EQ(*code, 128 + SIGKILL);
      ++killed;
    } else {
      EXPECT_EQ(*code, 128 + sig) << launch.log();
      EXPECT_NE(launch.log().find("stopped by a signal"), std::string::npos) << launch.log();
      // Stopped as soon as the children run, the simulator may not have started its mission:
      // then there is no metrics.json; if there is one, it is whole and says "stopped".
      EXPECT_TRUE(!running || fs::exists(out + "/metrics.json")) << "cycle " << i;
      if (fs::exists(out + "/metrics.json")) {
        std::ifstream f(out + "/metrics.json");
        const auto m = nlohmann::json::parse(f, nullptr, false);
        EXPECT_FALSE(m.is_discarded()) << "cycle " << i << ": metrics.json is not whole";
        if (!m.is_discarded()) {
          EXPECT_EQ(m["outcome"], "stopped") << "cycle " << i;
        }
        ++with_metrics;
      }
      ++clean;
    }
    for (pid_t p : kids) {
      if (alive(p)) ::kill(p, SIGKILL);  // never leave them behind, whatever the result
    }
    EXPECT_TRUE(eventually([] { return domain_sockets_of_others().empty(); }, milliseconds(5000)))
        << "cycle " << i
        << ": sockets left on the domain: " << ::testing::PrintToString(domain_sockets_of_others());
    // Left in /dev/shm: only what this cycle's or the previous cycle's SIGKILLed processes left
    // (a launch reclaims the segments of processes that are gone, once they are 0.5 s old).
    for (const std::string& e : dev_shm_orphans()) {
      const int born = first_seen.emplace(e, i).first->second;
      EXPECT_GE(born, i - 1) << "cycle " << i << ": " << e << " of cycle " << born << " is left";
    }
    fs::remove_all(out);
  }
  // One more mission, run to its end, reclaims the last cycles' segments: nothing is left.
  const std::string last = dir + "/last";
  const auto r = run_command(
      bin("saegt"), {"launch", "--scenario", kScenario, "--out", last, "--insecure", "--quiet"},
      milliseconds(120000));
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(dev_shm_orphans(), std::set<std::string>{});
  // The negative control: SIGKILLed processes did leave segments, which were reclaimed.
  EXPECT_GT(first_seen.size(), 0u) << "no SIGKILLed process left a segment to reclaim";
  std::cout << first_seen.size()
            << " /dev/shm files of SIGKILLed processes seen between cycles, none left at the end\n";
  EXPECT_TRUE(all_gone(all));
  std::cout << clean << " clean stops (" << with_metrics << " with the stopped mission's metrics), "
            << killed << " SIGKILLs, " << all.size() << " children, none left\n";
}

}  // namespace
}  // namespace saegt::test
