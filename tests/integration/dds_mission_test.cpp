// Whole missions over DDS: the same harness as in process, so the same metrics and trace; launch,
// shutdown and loopback-only sockets.
#include "dds_support.hpp"

namespace saegt::test {
namespace {

TEST(Dds, MissionOverDdsEqualsInProcess) {
  expect_same_mission(kScenario, "5", "equal_default");
}

TEST(Dds, MissionOverDdsEqualsInProcessNavigationA) {
  expect_same_mission(source("config/scenarios/paper_navigation_a.yaml"), "", "equal_nav_a");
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

// corridor_yield over DDS equals it in process, in the seed where the rover backs out of the neck
// to let the scout pass: the other agents travel in every AgentState, the counters of waiting and
// giving way in MissionStatus.
TEST(Dds, CorridorYieldOverDdsEqualsInProcess) {
  expect_same_mission(source("config/scenarios/corridor_yield.yaml"), "8", "corridor");
  const auto m = read_json(work_path("corridor") + "/dds/metrics.json");
  EXPECT_TRUE(m["rover_reached_goal"].get<bool>()) << m.dump(2);
  EXPECT_EQ(m["contacts"], 0);
  EXPECT_GE(m["rover_give_ways"].get<long>(), 1) << m.dump(2);
  EXPECT_GT(m["rover_agent_waits"].get<long>(), 0) << m.dump(2);
}

// A fleet over DDS (docs/fleets.md), one process per agent with DDS Security: three scouts
// sharing their measurements and two rovers, the same mission as in process, tick for tick, with
// every agent safe, certified and clear of the others.
TEST(Dds, FleetOverDdsEqualsInProcess) {
  expect_same_mission(source("config/scenarios/fleet_survey.yaml"), "", "fleet", {},
                      {"saegt-sim.log", "saegt-scout-scout_north.log",
                       "saegt-scout-scout_centre.log", "saegt-scout-scout_south.log",
                       "saegt-rover-rover_north.log", "saegt-rover-rover_south.log"});
  const auto m = read_json(work_path("fleet") + "/dds/metrics.json");
  EXPECT_TRUE(m["passed"].get<bool>()) << m.dump(2);
  EXPECT_EQ(m["contacts"], 0);
  ASSERT_EQ(m["scouts"].size(), 3u);
  ASSERT_EQ(m["rovers"].size(), 2u);
  for (const auto& a : m["scouts"]) {
    EXPECT_TRUE(a["reached_goal"].get<bool>()) << a.dump();
    EXPECT_EQ(a["unsafe_steps"], 0) << a.dump();
    EXPECT_EQ(a["uncertified_steps"], 0) << a.dump();
  }
  for (const auto& a : m["rovers"]) {
    EXPECT_TRUE(a["reached_goal"].get<bool>()) << a.dump();
    EXPECT_EQ(a["unsafe_steps"], 0) << a.dump();
    EXPECT_EQ(a["uncertified_steps"], 0) << a.dump();
  }
}

// SIGINT to `saegt launch` stops every process cleanly; the sim records the stopped mission.
TEST(Dds, LaunchStopsEverythingOnSigint) {
  const std::string dir = work_dir("sigint");
  // A private copy of a long scenario, so that its path identifies this test's processes.
  const std::string scenario = dir + "/nav_b.yaml";
  fs::copy_file(source("config/scenarios/paper_navigation_b.yaml"), scenario);
  Process launch(bin("saegt"), {"launch", "--scenario", scenario, "--out", dir + "/out"},
                 dir + "/launch.log");
  // Interrupt it once the mission runs: the simulator has written trace rows.
  const auto ticking = [&] {
    std::ifstream t(dir + "/out/trace.csv");
    std::string line;
    int rows = 0;
    while (rows < 10 && std::getline(t, line)) ++rows;
    return rows >= 10;
  };
  ASSERT_TRUE(eventually(ticking, milliseconds(20000))) << launch.log();
  ASSERT_TRUE(launch.running()) << launch.log();
  ::kill(launch.pid(), SIGINT);
  const auto code = launch.wait(milliseconds(8000));
  ASSERT_TRUE(code.has_value()) << "launch did not stop";
  EXPECT_EQ(*code, 128 + SIGINT);  // the shell's convention for a process signal N stopped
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

// Every socket of every process is bound to 127.0.0.1: nothing can leave loopback.
TEST(Dds, ProcessesBindOnlyLoopback) {
  const std::string dir = work_dir("loopback");
  // A secure mission: the ground station records it with its read-only identity.
  const std::string sec = make_credentials(dir);
  Process rover(bin("saegt-rover"), {"--scenario", kScenario, "--stay", "--security", sec},
                dir + "/rover.log");
  Process scout(bin("saegt-scout"), {"--scenario", kScenario, "--linger", "30", "--security", sec},
                dir + "/scout.log");
  Process sim(bin("saegt-sim"), {"--scenario", kScenario, "--security", sec}, dir + "/sim.log");
  Process gs(bin("saegt-gs"),
             {"record", "--out", dir + "/rec.jsonl", "--duration", "30", "--security", sec},
             dir + "/gs.log");
  int sockets = 0;
  // The sim's participant is up once it has its sockets (or it already finished).
  eventually([&] { return !sim.running() || socket_addresses(sim.pid()).size() >= 2; },
             milliseconds(10000));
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
  // The recording holds the mission's topics, one JSON object per line. These writers are
  // TRANSIENT_LOCAL and stay up, so the recorder gets them once its secure handshakes with the
  // scout and the rover are done; under load those may finish after the short mission did. The
  // recorder flushes every second: wait for the topics to appear, then stop it.
  const auto topics_seen = [&] {
    std::ifstream rec(dir + "/rec.jsonl");
    std::string line;
    std::set<std::string> seen;
    if (std::getline(rec, line)) {
      EXPECT_EQ(nlohmann::json::parse(line)["format"], "saegt-record/1");
    }
    while (std::getline(rec, line)) {
      const auto j = nlohmann::json::parse(line, nullptr, false);  // the last line may be partial
      if (!j.is_discarded()) seen.insert(j["topic"].get<std::string>());
    }
    return seen;
  };
  // Topics of the processes that stay up (the scout lingers, the rover stays). The simulator's
  // own topics (e.g. saegt/scout/state) are not required: it exits when the mission ends, and a
  // short mission can end before the recorder's secure handshake with it is done.
  const std::vector<std::string> wanted = {"saegt/scout/safe_region", "saegt/scout/subgoal",
                                           "saegt/rover/status"};
  const auto all_seen = [&] {
    const auto seen = topics_seen();
    return std::all_of(wanted.begin(), wanted.end(), [&](const auto& t) { return seen.count(t); });
  };
  eventually(all_seen, milliseconds(30000));
  gs.stop();
  const auto seen = topics_seen();
  for (const auto& t : wanted) EXPECT_TRUE(seen.count(t)) << t;
}

}  // namespace
}  // namespace saegt::test
