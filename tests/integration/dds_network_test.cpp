// Missions over a lossy network. Each test process enters a network namespace of its own
// (unshare(CLONE_NEWNET), as root) that holds only `lo`; it and every process it starts use the
// UDP-only profile deploy/dds/loopback-udp.xml (shared memory would bypass the kernel), and
// nftables in that namespace drops a share of the UDP datagrams. Nothing leaves the namespace.
#include <sched.h>

#include "dds_support.hpp"

namespace saegt::test {
namespace {

// The namespace of this test process: entered once, with lo up and the UDP-only profile.
class PrivateNetwork {
 public:
  // Enters it; the reason when this process may not (not root, no namespaces).
  static std::optional<std::string> enter() {
    if (::geteuid() != 0) return "needs root (unshare(CLONE_NEWNET), nftables)";
    if (::unshare(CLONE_NEWNET) != 0) return std::string("unshare: ") + std::strerror(errno);
    const auto up = run_command("/usr/sbin/ip", {"link", "set", "lo", "up"}, milliseconds(10000));
    if (up.status != 0) return "ip link set lo up: " + up.err;
    ::setenv("SAEGT_DDS_PROFILE", source("deploy/dds/loopback-udp.xml").c_str(), 1);
    return std::nullopt;
  }
  // Drops `percent` % of the UDP datagrams sent in this namespace (each one once, on output:
  // every datagram between two processes here crosses lo once), replacing any earlier rule.
  static void drop_udp(int percent, const std::string& dir) {
    const std::string rules = dir + "/loss.nft";
    std::ofstream(rules) << "table inet saegt_loss\ndelete table inet saegt_loss\n"
                         << "table inet saegt_loss {\n  chain out {\n"
                         << "    type filter hook output priority 0; policy accept;\n"
                         << "    meta l4proto udp numgen random mod 100 < " << percent
                         << " counter drop\n  }\n}\n";
    const auto r = run_command("/usr/sbin/nft", {"-f", rules}, milliseconds(10000));
    ASSERT_EQ(r.status, 0) << r.err;
  }
  // The datagrams the rule dropped so far.
  static long dropped() {
    const auto r =
        run_command("/usr/sbin/nft", {"list", "table", "inet", "saegt_loss"}, milliseconds(10000));
    const auto at = r.out.find("packets ");
    return at == std::string::npos ? -1 : std::stol(r.out.substr(at + 8));
  }
};

double lockstep_wall_s(const std::string& name) {
  return read_json(work_path(name) + "/dds/metrics.json")["lockstep_wall_s"].get<double>();
}

// Under 20 % UDP loss a lockstep mission over reliable QoS gives the in-process result exactly:
// the same metrics and trace, byte for byte. The wall times (loss-free and lossy, in the same
// namespace) are reported; docs/reliability.md has the figures. Negative control: the loss rule
// really drops datagrams (its counter).
void expect_exact_under_loss(const std::string& scenario, const std::string& name) {
  if (const auto why = PrivateNetwork::enter()) GTEST_FAIL() << *why;
  const std::string dir = work_dir(name);
  expect_same_mission(scenario, "", name + "_clean");
  PrivateNetwork::drop_udp(20, dir);
  expect_same_mission(scenario, "", name + "_lossy");
  const long dropped = PrivateNetwork::dropped();
  EXPECT_GT(dropped, 100) << "the loss rule dropped nothing";
  const double clean = lockstep_wall_s(name + "_clean"), lossy = lockstep_wall_s(name + "_lossy");
  std::cout << name << ": lockstep wall " << clean << " s loss-free, " << lossy
            << " s under 20 % UDP loss (" << lossy / clean << "x), " << dropped
            << " datagrams dropped\n";
}

TEST(Dds, RoverEscortIsExactUnderTwentyPercentLoss) {
  expect_exact_under_loss(source("config/scenarios/rover_escort.yaml"), "loss_escort");
}

TEST(Dds, PaperNavigationAIsExactUnderTwentyPercentLoss) {
  expect_exact_under_loss(source("config/scenarios/paper_navigation_a.yaml"), "loss_nav_a");
}

}  // namespace
}  // namespace saegt::test
