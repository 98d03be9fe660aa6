// Missions over a lossy network. Each test process enters a network namespace of its own
// (unshare(CLONE_NEWNET), as root) that holds only `lo`; it and every process it starts use the
// UDP-only profile deploy/dds/loopback-udp.xml (shared memory would bypass the kernel), and
// nftables in that namespace drops a share of the UDP datagrams. Nothing leaves the namespace.
#include "dds_support.hpp"
#include "saegt_test/network.hpp"

namespace saegt::test {
namespace {

// Two more hosts beside this test's namespace: the rover's and the scout's, each a named network
// namespace joined to this one by a veth pair on a bridge, on the documentation subnet
// 192.0.2.0/24 (this namespace 192.0.2.1, the rover 192.0.2.2, the scout 192.0.2.3). Their
// processes run under `ip netns exec`. A profile made from loopback-udp.xml discovers the three
// addresses. The namespaces go when the object does.
class ThreeHosts : public BridgedHosts {
 public:
  explicit ThreeHosts(const std::string& dir) : BridgedHosts("192.0.2.", {"rover", "scout"}) {
    profile_ = dir + "/three-hosts.xml";
    std::ofstream(profile_) << three_host_profile();
    ::setenv("SAEGT_DDS_PROFILE", profile_.c_str(), 1);
  }

  // loopback-udp.xml without its 127.0.0.1 pinning, discovering the three hosts' addresses.
  static std::string three_host_profile() {
    return unicast_profile({"192.0.2.1", "192.0.2.2", "192.0.2.3"});
  }
  // Cuts the rover's host off from the scout's (both directions, in the rover's namespace), or
  // heals the cut.
  void partition_rover_from_scout(bool cut, const std::string& dir) const {
    const std::string rules = dir + "/partition.nft";
    std::ofstream f(rules);
    f << "table inet saegt_partition\ndelete table inet saegt_partition\n";
    if (cut) {
      f << "table inet saegt_partition {\n"
        << "  chain in { type filter hook input priority 0; ip saddr 192.0.2.3 drop; }\n"
        << "  chain out { type filter hook output priority 0; ip daddr 192.0.2.3 drop; }\n}\n";
    }
    f.close();
    const auto r =
        run_command("/usr/sbin/ip", {"netns", "exec", netns("rover"), "/usr/sbin/nft", "-f", rules},
                    milliseconds(10000));
    ASSERT_EQ(r.status, 0) << r.err;
  }

 private:
  std::string profile_;
};

double wall_s(const std::string& name, const char* key) {
  return read_json(work_path(name) + "/dds/metrics.json")[key].get<double>();
}

// Under 20 % UDP loss a lockstep mission over reliable QoS gives the in-process result exactly:
// the same metrics and trace, byte for byte, secure (saegt launch's default) or insecure. The
// wall times (loss-free and lossy, in the same namespace) are reported; docs/reliability.md has
// the figures. Negative control: the loss rule really drops datagrams (its counter).
void expect_exact_under_loss(const std::string& scenario, const std::string& name, bool secure) {
  if (const auto why = PrivateNetwork::enter()) GTEST_FAIL() << *why;
  const std::string dir = work_dir(name);
  const std::vector<std::string> mode =
      secure ? std::vector<std::string>{} : std::vector<std::string>{"--insecure"};
  expect_same_mission(scenario, "", name + "_clean", mode);
  if (const auto why = PrivateNetwork::drop_udp(20, dir)) GTEST_FAIL() << *why;
  expect_same_mission(scenario, "", name + "_lossy", mode);
  const long dropped = PrivateNetwork::dropped();
  EXPECT_GT(dropped, 100) << "the loss rule dropped nothing";
  // The lockstep (ticks only) and the whole run (with discovery and handshakes).
  for (const char* key : {"lockstep_wall_s", "wall_time_s"}) {
    const double clean = wall_s(name + "_clean", key), lossy = wall_s(name + "_lossy", key);
    std::cout << name << (secure ? " (secure) " : " (insecure) ") << key << ": " << clean
              << " s loss-free, " << lossy << " s under 20 % UDP loss (" << lossy / clean << "x)\n";
  }
  std::cout << name << ": " << dropped << " datagrams dropped\n";
}

const std::string kEscort = source("config/scenarios/rover_escort.yaml");
const std::string kNavA = source("config/scenarios/paper_navigation_a.yaml");

TEST(Dds, RoverEscortIsExactUnderTwentyPercentLoss) {
  expect_exact_under_loss(kEscort, "loss_escort", true);
}

TEST(Dds, InsecureRoverEscortIsExactUnderTwentyPercentLoss) {
  expect_exact_under_loss(kEscort, "loss_escort_insecure", false);
}

TEST(Dds, PaperNavigationAIsExactUnderTwentyPercentLoss) {
  expect_exact_under_loss(kNavA, "loss_nav_a", true);
}

TEST(Dds, InsecurePaperNavigationAIsExactUnderTwentyPercentLoss) {
  expect_exact_under_loss(kNavA, "loss_nav_a_insecure", false);
}

// The rover cut off from the scout for 10 s while it drives (three hosts, nftables in the
// rover's namespace): it HOLDs (the scout's writer liveliness lapses), stands still, and drives
// again once the cut heals; the mission ends at the goal with 0 unsafe and 0 uncertified steps.
// Secure (credentials made for the test: the handshakes must survive the cut) or insecure.
void partition_rover_from_scout(bool secure) {
  if (const auto why = PrivateNetwork::enter()) GTEST_FAIL() << *why;
  const std::string dir = work_dir(secure ? "partition_secure" : "partition");
  ThreeHosts hosts(dir);
  MissionSetup setup;
  setup.scenario = source("config/scenarios/rover_escort.yaml");
  setup.dir = dir;
  setup.paced = true;
  if (secure) setup.security = make_credentials(dir);
  setup.start = [&](const std::string& agent, const std::string& exe, std::vector<std::string> args,
                    const std::string& log) {
    // The simulator on this test's host, the agents on theirs.
    return agent == "sim" ? start_here(agent, exe, std::move(args), log)
                          : hosts.start(agent, exe, std::move(args), log);
  };
  transport::ParticipantOptions watcher = transport::ParticipantOptions::named("observer");
  if (secure) watcher.security = security::credentials_of(setup.security, "gs");
  transport::Participant p(watcher);
  transport::Reader<msg::MissionStatus> status(p, topics::status("rover"), Role::kStream);
  transport::Reader<msg::AgentState> states(p, topics::state("rover"), Role::kStream);
  MissionProcesses mission(setup);
  Process &rover = mission.rover(), &sim = mission.sim();
  ASSERT_TRUE(wait_sample(status, driving, milliseconds(120000)).has_value()) << rover.log();
  const auto t_cut = transport::monotonic_ns();
  const auto heal_at = Clock::now() + std::chrono::seconds(10);
  hosts.partition_rover_from_scout(true, dir);
  const auto hold = wait_sample(status, holding_scout_lost, milliseconds(5000));
  ASSERT_TRUE(hold.has_value()) << rover.log();
  std::cout << (secure ? "secure" : "insecure") << ", partitioned: rover HOLD after "
            << seconds_after(t_cut, *hold) << " s\n";
  // Cut for 10 s in all: the rover stands still while the simulator ticks it.
  EXPECT_GT(rover_stands_still(states, heal_at), 0u) << "the simulator stopped ticking the rover";
  const auto t_heal = transport::monotonic_ns();
  hosts.partition_rover_from_scout(false, dir);
  const auto drive = wait_sample(status, driving, milliseconds(10000));
  ASSERT_TRUE(drive.has_value()) << rover.log();
  std::cout << (secure ? "secure" : "insecure") << ", healed: rover DRIVE again after "
            << seconds_after(t_heal, *drive) << " s\n";
  ASSERT_EQ(sim.wait(milliseconds(180000)).value_or(-1), 0) << sim.log();
  const auto m = mission.metrics();
  expect_safe_at_goal(m);
  EXPECT_GE(m["holds"].get<int>(), 1);
}

TEST(Dds, RoverPartitionedFromTheScoutHoldsAndDrivesAgainAfterHealing) {
  partition_rover_from_scout(false);
}

TEST(Dds, SecureRoverPartitionedFromTheScoutHoldsAndDrivesAgainAfterHealing) {
  partition_rover_from_scout(true);
}

// The same seed gives the same mission, byte for byte: five runs in process, five over DDS and
// five over DDS under 20 % UDP loss, secure, and five more under that loss insecure give one
// trace.csv and one metrics.json (less wall times).
TEST(Dds, SameSeedGivesTheSameMissionInProcessOverDdsAndUnderLoss) {
  if (const auto why = PrivateNetwork::enter()) GTEST_FAIL() << *why;
  const std::string dir = work_dir("determinism");
  std::optional<std::string> trace;
  std::optional<nlohmann::json> metrics;
  int runs = 0;
  const auto run = [&](const std::string& command, const std::string& name) {
    const std::string out = dir + "/" + name;
    // (`saegt launch` with its default: a secure mission with credentials made for it.)
    std::vector<std::string> args = {command, "--scenario", kScenario, "--seed",
                                     "5",     "--out",      out,       "--quiet"};
    if (command == "launch --insecure") {
      args[0] = "launch";
      args.push_back("--insecure");
    }
    const auto r = run_command(bin("saegt"), args, milliseconds(300000));
    ASSERT_EQ(r.status, 0) << name << ": " << r.err;
    const std::string t = file_bytes(out + "/trace.csv");
    const nlohmann::json m = comparable_metrics(read_json(out + "/metrics.json"));
    ASSERT_FALSE(t.empty()) << name;
    if (!trace) {
      trace = t;
      metrics = m;
    }
    EXPECT_EQ(t, *trace) << name << ": trace.csv differs from the first run's";
    EXPECT_EQ(m, *metrics) << name << ": metrics.json differs from the first run's";
    ++runs;
  };
  for (int i = 0; i < 5; ++i) run("mission", "inproc_" + std::to_string(i));
  for (int i = 0; i < 5; ++i) run("launch", "dds_" + std::to_string(i));
  if (const auto why = PrivateNetwork::drop_udp(20, dir)) GTEST_FAIL() << *why;
  for (int i = 0; i < 5; ++i) run("launch", "lossy_" + std::to_string(i));
  for (int i = 0; i < 5; ++i) run("launch --insecure", "lossy_insecure_" + std::to_string(i));
  EXPECT_EQ(runs, 20);
  EXPECT_GT(PrivateNetwork::dropped(), 100) << "the loss rule dropped nothing";
}

}  // namespace
}  // namespace saegt::test
