#pragma once
// A network namespace of the calling process's own (unshare(CLONE_NEWNET), as root) that holds
// only `lo`, on the UDP-only profile deploy/dds/loopback-udp.xml (shared memory would bypass the
// kernel), with nftables rules that drop a share of its UDP datagrams. Nothing leaves it. Used by
// the network tests and bench_faults.
#include <sched.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <optional>
#include <string>

#include "process.hpp"

namespace saegt::test {

struct PrivateNetwork {
  // Enters it; the reason when this process may not (not root, no namespaces). Call it before
  // the process has threads or participants.
  static std::optional<std::string> enter() {
    if (::geteuid() != 0) return "needs root (unshare(CLONE_NEWNET), nftables)";
    if (::unshare(CLONE_NEWNET) != 0) return std::string("unshare: ") + std::strerror(errno);
    const auto up =
        run_command("/usr/sbin/ip", {"link", "set", "lo", "up"}, std::chrono::milliseconds(10000));
    if (up.status != 0) return "ip link set lo up: " + up.err;
    ::setenv("SAEGT_DDS_PROFILE", source("deploy/dds/loopback-udp.xml").c_str(), 1);
    return std::nullopt;
  }
  // Drops `percent` % of the UDP datagrams sent in this namespace (each one once, on output:
  // every datagram between two processes here crosses lo once), replacing any earlier rule;
  // 0 removes it. The rules file goes to `dir`. The reason when nft refuses.
  static std::optional<std::string> drop_udp(int percent, const std::string& dir) {
    const std::string rules = dir + "/loss.nft";
    std::ofstream f(rules);
    f << "table inet saegt_loss\ndelete table inet saegt_loss\n";
    if (percent > 0) {
      f << "table inet saegt_loss {\n  chain out {\n"
        << "    type filter hook output priority 0; policy accept;\n"
        << "    meta l4proto udp numgen random mod 100 < " << percent << " counter drop\n  }\n}\n";
    }
    f.close();
    const auto r = run_command("/usr/sbin/nft", {"-f", rules}, std::chrono::milliseconds(10000));
    if (r.status != 0) return "nft -f " + rules + ": " + r.err;
    return std::nullopt;
  }
  // The datagrams the rule dropped so far (-1: no rule).
  static long dropped() {
    const auto r = run_command("/usr/sbin/nft", {"list", "table", "inet", "saegt_loss"},
                               std::chrono::milliseconds(10000));
    const auto at = r.out.find("packets ");
    return at == std::string::npos ? -1 : std::stol(r.out.substr(at + 8));
  }
};

}  // namespace saegt::test
