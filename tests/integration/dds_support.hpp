#pragma once
// What the DDS integration tests share: work directories, JSON, waiting for a sample, and the
// certificates a fake scout publishes. Each test runs on its own domain id (SAEGT_DDS_DOMAIN, set
// per test by CTest) with the project's loopback profile, inside a `fastdds shm clean` fixture.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "codec.hpp"
#include "intake.hpp"
#include "msg_json.hpp"
#include "record.hpp"
#include "saegt/control/path_tracker.hpp"
#include "saegt/geometry/cell_region.hpp"
#include "saegt_test/dds_wait.hpp"
#include "saegt_test/process.hpp"
#include "scenario.hpp"
#include "service.hpp"
#include "setup.hpp"
#include "topics.hpp"
#include "transport.hpp"

namespace saegt::test {

namespace fs = std::filesystem;
using transport::Role;
namespace topics = transport::topics;
using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

inline const std::string kScenario = source("config/scenarios/default.yaml");

inline std::string work_path(const std::string& name) {
  return (fs::temp_directory_path() /
          ("saegt_it_" + std::to_string(transport::domain_from_env()) + "_" + name))
      .string();
}

inline std::string work_dir(const std::string& name) {
  const fs::path d = work_path(name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}

inline nlohmann::json read_json(const std::string& path) {
  std::ifstream f(path);
  return nlohmann::json::parse(f);
}

// The whole file as bytes ("" when it cannot be read).
inline std::string file_bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// Fresh DDS Security credentials for a test's processes in DIR/security (`saegt security init`).
inline std::string make_credentials(const std::string& dir,
                                    const std::vector<std::string>& extra = {}) {
  const std::string sec = dir + "/security";
  std::vector<std::string> args = {"security", "init", sec, "--force"};
  args.insert(args.end(), extra.begin(), extra.end());
  const CommandResult r = run_command(bin("saegt"), args);
  EXPECT_EQ(r.status, 0) << r.err;
  return sec;
}

// The polygon of a forger who claims the whole grid.
inline msg::PolygonWithHoles whole_grid_polygon(const core::Grid& grid) {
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
inline msg::SafeRegion fake_certificate(const scenario::Scenario& s, std::uint64_t seq) {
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

// metrics.json less what differs between equal missions: wall and compute times, and the fields
// only a DDS mission has.
inline nlohmann::json comparable_metrics(nlohmann::json m) {
  for (const char* k :
       {"wall_time_s", "iteration_compute_ms", "transport", "lockstep", "ticks",
        "rejected_messages", "lockstep_wall_s", "startup_wall_s", "lockstep_profile"}) {
    m.erase(k);
  }
  return m;
}

// Runs `scenario_file` in process (`saegt mission`) and over DDS (`saegt launch`, secure unless
// `launch_extra` says --insecure, on the profile in SAEGT_DDS_PROFILE) and expects the same
// metrics (less wall times and DDS fields), the same trace.csv byte for byte, and every
// certificate accepted.
inline void expect_same_mission(const std::string& scenario_file, const std::string& seed,
                                const std::string& name,
                                const std::vector<std::string>& launch_extra = {},
                                const std::vector<std::string>& logs = {
                                    "saegt-sim.log", "saegt-scout.log", "saegt-rover.log"}) {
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
  args_b.insert(args_b.end(), launch_extra.begin(), launch_extra.end());
  Process launch(bin("saegt"), args_b, dir + "/launch.log");
  ASSERT_EQ(launch.wait(milliseconds(620000)).value_or(-1), 0) << launch.log();
  const auto a = read_json(dir + "/inproc/metrics.json");
  const auto b = read_json(dir + "/dds/metrics.json");
  EXPECT_EQ(b["transport"], "dds");
  // The same harness runs both: metrics.json is the same less the wall times and the DDS fields.
  EXPECT_EQ(comparable_metrics(a), comparable_metrics(b));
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
  for (const std::string& log : logs) {
    EXPECT_TRUE(fs::exists(dir + "/dds/logs/" + log)) << log;
  }
}

// deploy/dds/loopback-udp.xml without its 127.0.0.1 pinning, discovering `addresses` (unicast
// peers): the profile of the tests whose hosts are network namespaces.
inline std::string unicast_profile(const std::vector<std::string>& addresses) {
  std::string xml = file_bytes(source("deploy/dds/loopback-udp.xml"));
  const auto cut = [&](const std::string& open, const std::string& close) {
    const auto a = xml.find(open);
    const auto b = xml.find(close, a);
    if (a == std::string::npos || b == std::string::npos) {
      ADD_FAILURE() << "loopback-udp.xml has no " << open;
      return;
    }
    xml.erase(a, b + close.size() - a);
  };
  cut("<interfaceWhiteList>", "</interfaceWhiteList>");
  cut("<metatrafficUnicastLocatorList>", "</metatrafficUnicastLocatorList>");
  cut("<defaultUnicastLocatorList>", "</defaultUnicastLocatorList>");
  const std::string peers = "<initialPeersList>";
  const auto at = xml.find(peers);
  const auto end = xml.find("</initialPeersList>", at);
  if (at == std::string::npos || end == std::string::npos) {
    ADD_FAILURE() << "loopback-udp.xml has no initialPeersList";
    return xml;
  }
  std::string list;
  for (const std::string& a : addresses) {
    list += "<locator><udpv4><address>" + a + "</address></udpv4></locator>";
  }
  xml.replace(at + peers.size(), end - at - peers.size(), list);
  return xml;
}

// Every occurrence of `from` in `text` replaced by `to`; returns how many.
inline std::size_t replace_all(std::string& text, const std::string& from, const std::string& to) {
  std::size_t n = 0;
  for (auto at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size())) {
    text.replace(at, from.size(), to);
    ++n;
  }
  return n;
}

// Hosts of one machine joined by a network: a bridge `br0` at `subnet`.1 in the test's own
// namespace (the simulator's host) and, per name, a network namespace <prefix>_<name> whose
// eth0 (`subnet`.2, .3, ... in order) is one end of a veth pair whose other end, v<name>, is on
// the bridge. The namespaces go when the object does.
class BridgedHosts {
 public:
  BridgedHosts(const std::string& subnet, std::vector<std::string> names)
      : prefix_("saegt" + std::to_string(::getpid())), names_(std::move(names)) {
    ip({"link", "add", "br0", "type", "bridge"});
    ip({"addr", "add", subnet + "1/24", "dev", "br0"});
    ip({"link", "set", "br0", "up"});
    int host = 2;
    for (const std::string& name : names_) {
      const std::string ns = netns(name), here = "v" + name;
      ip({"netns", "add", ns});
      ip({"link", "add", here, "type", "veth", "peer", "name", "eth0", "netns", ns});
      ip({"link", "set", here, "master", "br0"});
      ip({"link", "set", here, "up"});
      ip({"-n", ns, "addr", "add", subnet + std::to_string(host++) + "/24", "dev", "eth0"});
      ip({"-n", ns, "link", "set", "eth0", "up"});
      ip({"-n", ns, "link", "set", "lo", "up"});
    }
  }
  ~BridgedHosts() {
    for (const std::string& name : names_) {
      run_command("/usr/sbin/ip", {"netns", "del", netns(name)}, milliseconds(10000));
    }
  }
  BridgedHosts(const BridgedHosts&) = delete;
  BridgedHosts& operator=(const BridgedHosts&) = delete;

  std::string netns(const std::string& host) const { return prefix_ + "_" + host; }
  // `exe args...` on `host`, as a Process.
  std::unique_ptr<Process> start(const std::string& host, const std::string& exe,
                                 std::vector<std::string> args, const std::string& log) const {
    args.insert(args.begin(), {"netns", "exec", netns(host), exe});
    return std::make_unique<Process>("/usr/sbin/ip", args, log);
  }
  // Bytes received on this side of a host's veth pair (what that host sent over the network).
  static long long sent_by(const std::string& host) {
    // `ip -s -j`, not /sys/class/net: sysfs there belongs to the namespace the test started in.
    const auto r = run_command("/usr/sbin/ip", {"-s", "-j", "link", "show", "dev", "v" + host},
                               milliseconds(10000));
    const auto j = nlohmann::json::parse(r.out, nullptr, false);
    if (j.is_discarded() || !j.is_array() || j.empty()) return -1;
    return j[0]["stats64"]["rx"].value("bytes", -1LL);
  }

 private:
  static void ip(const std::vector<std::string>& args) {
    const auto r = run_command("/usr/sbin/ip", args, milliseconds(10000));
    EXPECT_EQ(r.status, 0) << "ip " << ::testing::PrintToString(args) << ": " << r.err;
  }
  std::string prefix_;
  std::vector<std::string> names_;
};

// How a test starts one of a mission's processes: `exe args` logging to `log`, for `agent`
// ("rover", "scout" or "sim"). By default here; ThreeHosts starts each on its own host.
using Starter =
    std::function<std::unique_ptr<Process>(const std::string& agent, const std::string& exe,
                                           std::vector<std::string> args, const std::string& log)>;

inline std::unique_ptr<Process> start_here(const std::string&, const std::string& exe,
                                           std::vector<std::string> args, const std::string& log) {
  return std::make_unique<Process>(exe, std::move(args), log);
}

// What the three processes of a DDS mission run on.
struct MissionSetup {
  std::string scenario = kScenario;
  std::string dir;       ///< logs go here (<agent>.log, <agent>2.log after a restart, ...)
  std::string security;  ///< credentials directory (make_credentials); "" runs --insecure
  bool paced = false;    ///< the simulator at 10x real time, agent timeout 30 s, out DIR/out
  std::vector<std::string> rover_args, scout_args, sim_args;  ///< more arguments for each
  Starter start = start_here;
};

// The rover, the scout and the simulator of one DDS mission, started in this order (the
// simulator waits for the agents). Paced missions run at 10x real time: the liveliness leases are
// wall time, and an unpaced lockstep runs a few hundred times faster than real time.
class MissionProcesses {
 public:
  explicit MissionProcesses(MissionSetup setup) : s_(std::move(setup)) {
    rover_ = start("rover");
    scout_ = start("scout");
    sim_ = start("sim");
  }
  Process& rover() { return *rover_; }
  Process& scout() { return *scout_; }
  Process& sim() { return *sim_; }
  // Starts `agent` ("rover" or "scout") again, after it was killed.
  void restart(const std::string& agent) { (agent == "rover" ? rover_ : scout_) = start(agent); }
  // The finished mission's metrics (paced missions).
  nlohmann::json metrics() const { return read_json(s_.dir + "/out/metrics.json"); }

 private:
  std::unique_ptr<Process> start(const std::string& agent) {
    std::vector<std::string> args = {"--scenario", s_.scenario};
    if (s_.security.empty()) {
      args.push_back("--insecure");
    } else {
      args.insert(args.end(), {"--security", s_.security});
    }
    const auto& extra = agent == "rover"   ? s_.rover_args
                        : agent == "scout" ? s_.scout_args
                                           : s_.sim_args;
    if (agent == "sim" && s_.paced) {
      args.insert(args.end(), {"--agent-timeout", "30", "--rate", "10", "--out", s_.dir + "/out"});
    }
    args.insert(args.end(), extra.begin(), extra.end());
    const int n = ++started_[agent];
    const std::string log =
        s_.dir + "/" + agent + (n == 1 ? std::string() : std::to_string(n)) + ".log";
    return s_.start(agent, bin("saegt-" + agent), std::move(args), log);
  }

  MissionSetup s_;
  std::map<std::string, int> started_;
  std::unique_ptr<Process> rover_, scout_, sim_;
};

// A rover mission that ended at the goal and never left safe or certified ground.
inline void expect_safe_at_goal(const nlohmann::json& m) {
  EXPECT_TRUE(m["rover_reached_goal"].get<bool>()) << m.dump(2);
  EXPECT_EQ(m["rover_unsafe_steps"], 0);
  EXPECT_EQ(m["rover_uncertified_steps"], 0);
  EXPECT_EQ(m["unsafe_steps"], 0);
}

// Seconds from `since` (monotonic ns) to when `sample` was received.
template <typename T>
double seconds_after(std::uint64_t since, const transport::Sample<T>& sample) {
  return static_cast<double>(sample.receive_monotonic_ns - since) * 1e-9;
}

inline bool driving(const msg::MissionStatus& st) {
  return st.state() == msg::MODE_DRIVE;
}
inline bool holding_scout_lost(const msg::MissionStatus& st) {
  return st.state() == msg::MODE_HOLD && st.detail() == "scout lost";
}

// The rover stands still from a state a few ticks after now (older ones may still be queued)
// until `until`: the simulator ticks on, and every later state has the same position. Returns
// the number of ticks seen (0 when the simulator stopped ticking it).
inline std::uint64_t rover_stands_still(transport::Reader<msg::AgentState>& states,
                                        Clock::time_point until) {
  std::vector<transport::Sample<msg::AgentState>> backlog;
  states.take(backlog);
  std::uint64_t seen = 0;
  for (const auto& st : backlog) seen = std::max(seen, st.data.header().seq());
  const auto a = wait_sample(
      states, [&](const msg::AgentState& st) { return st.header().seq() >= seen + 3; },
      milliseconds(5000));
  if (!a) return 0;
  std::uint64_t ticks = 0;
  while (Clock::now() < until) {
    const auto b = wait_sample(
        states, [](const msg::AgentState&) { return true; }, milliseconds(5000));
    if (!b) return 0;
    EXPECT_EQ(a->data.x(), b->data.x()) << "tick " << b->data.header().seq();
    EXPECT_EQ(a->data.y(), b->data.y()) << "tick " << b->data.header().seq();
    ++ticks;
  }
  return ticks;
}

}  // namespace saegt::test
