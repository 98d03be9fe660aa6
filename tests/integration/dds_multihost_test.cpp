// A fleet over several hosts (docs/multihost.md, docs/fleets.md). This test process enters a
// network namespace of its own; the simulator's host is that namespace, and the scouts and the
// rovers each get a host of their own: named network namespaces joined to it by veth pairs on a
// bridge, on the documentation subnet 198.51.100.0/24 (sim 198.51.100.1, scouts .2, rovers .3).
// Two ways to find each other, as docs/multihost.md describes them:
// - Fast DDS's discovery server on the simulator's host, with the shipped deploy/dds/multihost.xml
//   (its server address set, shared memory taken out: the namespaces share /dev/shm, which would
//   bypass the network). Without DDS Security: Fast DDS 2.9.1 cannot run its discovery server
//   with our governance (docs/multihost.md, "Security and the discovery server").
// - Unicast discovery to the three hosts' addresses (deploy/dds/loopback-udp.xml without its
//   127.0.0.1 pinning), with DDS Security on and credentials for every agent id.
// Nothing leaves the test's namespaces.
#include "dds_support.hpp"
#include "saegt_test/network.hpp"

namespace saegt::test {
namespace {

// The scouts' host and the rovers' host, the simulator's being the test's own (198.51.100.1).
class FleetHosts : public BridgedHosts {
 public:
  FleetHosts() : BridgedHosts("198.51.100.", {"scouts", "rovers"}) {}
};

// deploy/dds/multihost.xml as a user sets it up (docs/multihost.md step 2): the server's address,
// and (the namespaces being one machine) no shared-memory transport.
std::string multihost_profile(const std::string& server) {
  std::string xml = file_bytes(source("deploy/dds/multihost.xml"));
  EXPECT_GE(replace_all(xml, "<address>192.0.2.10</address>", "<address>" + server + "</address>"),
            1u);
  // The shared-memory transport: its descriptor, then its use.
  const auto shm = xml.find("<type>SHM</type>");
  const auto open = xml.rfind("<transport_descriptor>", shm);
  const auto close = xml.find("</transport_descriptor>", shm);
  if (shm == std::string::npos || open == std::string::npos || close == std::string::npos) {
    ADD_FAILURE() << "multihost.xml has no shared-memory transport descriptor";
    return xml;
  }
  xml.erase(open, close + std::string("</transport_descriptor>").size() - open);
  EXPECT_EQ(replace_all(xml, "<transport_id>saegt_shm</transport_id>", ""), 1u);
  return xml;
}

// fleet_survey with its simulator, three scout processes and two rover processes on three hosts
// gives the in-process mission: the same metrics and trace.csv, byte for byte; every agent safe,
// certified and clear of the others; the scouts' and rovers' traffic crossed their veth pairs.
void fleet_over_three_hosts(const std::string& name, bool discovery_server) {
  if (const auto why = PrivateNetwork::enter()) GTEST_FAIL() << *why;
  const std::string dir = work_dir(name);
  const std::string scenario = source("config/scenarios/fleet_survey.yaml");
  const scenario::Scenario s = scenario::load_scenario(scenario);
  FleetHosts hosts;
  const std::string profile = dir + "/profile.xml";
  std::ofstream(profile) << (discovery_server ? multihost_profile("198.51.100.1")
                                              : unicast_profile({"198.51.100.1", "198.51.100.2",
                                                                 "198.51.100.3"}));
  ::setenv("SAEGT_DDS_PROFILE", profile.c_str(), 1);
  std::vector<std::string> common = {"--scenario", scenario};
  if (discovery_server) {
    common.push_back("--insecure");
  } else {
    std::vector<std::string> ids;
    for (std::size_t i = 0; i < s.scout_count(); ++i) {
      ids.insert(ids.end(), {"--scout", s.scout_name(i)});
    }
    for (std::size_t j = 0; j < s.rover_count(); ++j) {
      ids.insert(ids.end(), {"--rover", s.rover_name(j)});
    }
    common.insert(common.end(), {"--security", make_credentials(dir, ids)});
  }

  Process inproc(bin("saegt"),
                 {"mission", "--scenario", scenario, "--out", dir + "/inproc", "--quiet"},
                 dir + "/inproc.log");
  ASSERT_EQ(inproc.wait(milliseconds(120000)).value_or(-1), 0) << inproc.log();

  std::unique_ptr<Process> server;
  if (discovery_server) {
    server = std::make_unique<Process>(
        "/usr/bin/fast-discovery-server",
        std::vector<std::string>{"-i", "0", "-l", "198.51.100.1", "-p", "11811"},
        dir + "/discovery-server.log");
  }
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> a = common;
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  Process sim(bin("saegt-sim"), with({"--out", dir + "/dds"}), dir + "/sim.log");
  std::vector<std::unique_ptr<Process>> agents;
  for (std::size_t i = 0; i < s.scout_count(); ++i) {
    agents.push_back(hosts.start("scouts", bin("saegt-scout"), with({"--agent", s.scout_name(i)}),
                                 dir + "/" + s.scout_name(i) + ".log"));
  }
  for (std::size_t j = 0; j < s.rover_count(); ++j) {
    agents.push_back(hosts.start("rovers", bin("saegt-rover"), with({"--agent", s.rover_name(j)}),
                                 dir + "/" + s.rover_name(j) + ".log"));
  }
  ASSERT_EQ(sim.wait(milliseconds(240000)).value_or(-1), 0) << sim.log();
  for (auto& a : agents) EXPECT_EQ(a->wait(milliseconds(20000)).value_or(-1), 0) << a->log();

  const auto a = read_json(dir + "/inproc/metrics.json");
  const auto b = read_json(dir + "/dds/metrics.json");
  EXPECT_EQ(b["transport"], "dds");
  EXPECT_EQ(comparable_metrics(a), comparable_metrics(b));
  EXPECT_EQ(b["rejected_messages"], 0);
  EXPECT_TRUE(b["passed"].get<bool>()) << b.dump(2);
  EXPECT_EQ(b["contacts"], 0);
  for (const auto& m : b["scouts"]) EXPECT_EQ(m["uncertified_steps"], 0) << m.dump();
  for (const auto& m : b["rovers"]) EXPECT_EQ(m["uncertified_steps"], 0) << m.dump();
  EXPECT_EQ(file_bytes(dir + "/inproc/trace.csv"), file_bytes(dir + "/dds/trace.csv"));
  // The agents' hosts talked over the network (answers, certificates, statuses, handshakes).
  const long long scouts = FleetHosts::sent_by("scouts"), rovers = FleetHosts::sent_by("rovers");
  std::cout << name << ": the scouts' host sent " << scouts << " bytes over its veth pair, the "
            << "rovers' " << rovers << "; lockstep " << b["lockstep_wall_s"] << " s, startup "
            << b["startup_wall_s"] << " s\n";
  EXPECT_GT(scouts, 100000);
  EXPECT_GT(rovers, 10000);
}

TEST(Dds, FleetOverThreeHostsWithADiscoveryServerEqualsInProcess) {
  fleet_over_three_hosts("multihost_fleet_server", true);
}

TEST(Dds, SecureFleetOverThreeHostsEqualsInProcess) {
  fleet_over_three_hosts("multihost_fleet_secure", false);
}

}  // namespace
}  // namespace saegt::test
