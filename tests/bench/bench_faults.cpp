// bench_faults: how fast the system reacts to the faults of docs/reliability.md, on loopback
// (the project's profile, SAEGT_DDS_DOMAIN or 0), insecure. Each iteration starts real
// processes (saegt-rover, saegt-scout, saegt-sim, or saegt launch), injects one fault and
// times the reaction from the signal to the sample (or exit) that shows it; the iteration time
// is that latency (manual time), and the counters give the median and the worst.
//
//   ScoutKilledToScoutLost    rover --stay and a scout whose mission is done: SIGKILL the scout,
//                             time to the rover's scout_lost event (promised within 1.5 s: the
//                             writer liveliness lease is 1 s).
//   ScoutFrozenHoldAndResume  rover_escort paced at 10x, the rover driving: SIGSTOP the scout,
//                             time to the rover's HOLD "scout lost" (hold_s, promised 1.5 s);
//                             SIGCONT at once, time to DRIVE again (resume_s).
//   SimKilledAgentsStop       rover_escort paced at 10x, mid-mission: SIGKILL the simulator, time
//                             until the rover and the scout have both exited 4 (promised 2 s).
//   LaunchKilledChildrenGone  `saegt launch --rate 5`: SIGKILL it once its three children run,
//                             time until none of them runs (promised 1 s).
//   LockstepUnderLoss/secure:<0|1>  as root only (a network namespace of the bench's own, the
//                             UDP-only profile, nftables): rover_escort over `saegt launch`
//                             loss-free and under 20 % UDP loss in turn; counter ratio = lossy /
//                             loss-free lockstep wall time (median; promised at most 3), and
//                             the same for the whole run (whole_ratio). Run it last, or alone:
//                             the bench process stays in that namespace.
//
// Complexity is not the point here: each figure is a timeout or lease of the profiles plus the
// time the processes take to react.
#include <benchmark/benchmark.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "exit_codes.hpp"
#include "saegt_test/dds_wait.hpp"
#include "saegt_test/network.hpp"
#include "saegt_test/process.hpp"
#include "service.hpp"
#include "topics.hpp"
#include "transport.hpp"

namespace {

using namespace saegt;
using saegt::test::bin;
using saegt::test::eventually;
using saegt::test::Process;
using saegt::test::source;
using saegt::test::wait_sample;
using std::chrono::milliseconds;
using transport::Role;
namespace topics = transport::topics;
namespace fs = std::filesystem;

std::string scratch(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("saegt_bench_faults_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}

double seconds_since(std::uint64_t t0_ns, std::uint64_t t1_ns) {
  return static_cast<double>(t1_ns - t0_ns) * 1e-9;
}

// Median and maximum of `xs` as counters `name`_p50 and `name`_max.
void report(benchmark::State& state, const std::string& name, std::vector<double> xs) {
  if (xs.empty()) return;
  std::sort(xs.begin(), xs.end());
  state.counters[name + "_p50"] = xs[xs.size() / 2];
  state.counters[name + "_max"] = xs.back();
}

bool driving(const msg::MissionStatus& st) {
  return st.state() == msg::MODE_DRIVE;
}
bool holding_scout_lost(const msg::MissionStatus& st) {
  return st.state() == msg::MODE_HOLD && st.detail() == "scout lost";
}

const std::string kEscort = source("config/scenarios/rover_escort.yaml");
const std::string kDefault = source("config/scenarios/default.yaml");

std::vector<std::string> paced_sim(const std::string& scenario, const std::string& dir) {
  return {"--insecure", "--scenario", scenario, "--agent-timeout", "30",
          "--rate",     "10",         "--out",  dir + "/out"};
}

void ScoutKilledToScoutLost(benchmark::State& state) {
  std::vector<double> lat;
  for (auto _ : state) {
    const std::string dir = scratch("scout_killed");
    transport::Participant p(transport::ParticipantOptions::named("bench-observer"));
    transport::Reader<msg::MissionEvent> events(p, topics::events("rover"), Role::kEvent);
    transport::Reader<msg::MissionStatus> status(p, topics::status("rover"), Role::kStream);
    Process rover(bin("saegt-rover"), {"--insecure", "--scenario", kDefault, "--stay"},
                  dir + "/rover.log");
    Process scout(bin("saegt-scout"), {"--insecure", "--scenario", kDefault, "--linger", "60"},
                  dir + "/scout.log");
    Process sim(bin("saegt-sim"), {"--insecure", "--scenario", kDefault}, dir + "/sim.log");
    const bool ready = sim.wait(milliseconds(60000)).value_or(-1) == 0 &&
                       wait_sample(
                           status,
                           [](const msg::MissionStatus& st) {
                             return st.state() == msg::MODE_HOLD && st.certified_area_m2() > 0.0;
                           },
                           milliseconds(5000))
                           .has_value();
    if (!ready) {
      state.SkipWithError("the mission did not reach a held certificate");
      break;
    }
    const auto t0 = transport::monotonic_ns();
    scout.kill9();
    const auto e = wait_sample(
        events, [](const msg::MissionEvent& ev) { return ev.code() == msg::EVENT_SCOUT_LOST; },
        milliseconds(10000));
    if (!e) {
      state.SkipWithError("no scout_lost within 10 s");
      break;
    }
    lat.push_back(seconds_since(t0, e->receive_monotonic_ns));
    state.SetIterationTime(lat.back());
  }
  report(state, "scout_lost_s", lat);
}
BENCHMARK(ScoutKilledToScoutLost)->Iterations(5)->UseManualTime()->Unit(benchmark::kMillisecond);

void ScoutFrozenHoldAndResume(benchmark::State& state) {
  std::vector<double> hold, resume;
  for (auto _ : state) {
    const std::string dir = scratch("scout_frozen");
    transport::Participant p(transport::ParticipantOptions::named("bench-observer"));
    transport::Reader<msg::MissionStatus> status(p, topics::status("rover"), Role::kStream);
    Process rover(bin("saegt-rover"), {"--insecure", "--scenario", kEscort}, dir + "/rover.log");
    Process scout(bin("saegt-scout"), {"--insecure", "--scenario", kEscort}, dir + "/scout.log");
    Process sim(bin("saegt-sim"), paced_sim(kEscort, dir), dir + "/sim.log");
    if (!wait_sample(status, driving, milliseconds(120000))) {
      state.SkipWithError("the rover never drove");
      break;
    }
    const auto t_stop = transport::monotonic_ns();
    ::kill(scout.pid(), SIGSTOP);
    const auto h = wait_sample(status, holding_scout_lost, milliseconds(10000));
    const auto t_cont = transport::monotonic_ns();
    ::kill(scout.pid(), SIGCONT);
    const auto d = h ? wait_sample(status, driving, milliseconds(10000)) : std::nullopt;
    if (!h || !d) {
      state.SkipWithError(!h ? "no HOLD within 10 s" : "no DRIVE within 10 s of SIGCONT");
      break;
    }
    hold.push_back(seconds_since(t_stop, h->receive_monotonic_ns));
    resume.push_back(seconds_since(t_cont, d->receive_monotonic_ns));
    state.SetIterationTime(hold.back());
  }
  report(state, "hold_s", hold);
  report(state, "resume_s", resume);
}
BENCHMARK(ScoutFrozenHoldAndResume)->Iterations(5)->UseManualTime()->Unit(benchmark::kMillisecond);

void SimKilledAgentsStop(benchmark::State& state) {
  std::vector<double> stop;
  for (auto _ : state) {
    const std::string dir = scratch("sim_killed");
    transport::Participant p(transport::ParticipantOptions::named("bench-observer"));
    transport::Reader<msg::MissionStatus> status(p, topics::status("rover"), Role::kStream);
    Process rover(bin("saegt-rover"), {"--insecure", "--scenario", kEscort}, dir + "/rover.log");
    Process scout(bin("saegt-scout"), {"--insecure", "--scenario", kEscort}, dir + "/scout.log");
    Process sim(bin("saegt-sim"), paced_sim(kEscort, dir), dir + "/sim.log");
    if (!wait_sample(
            status, [](const msg::MissionStatus& st) { return st.certified_area_m2() > 0; },
            milliseconds(60000))) {
      state.SkipWithError("the rover never heard a certificate");
      break;
    }
    const auto t0 = transport::monotonic_ns();
    sim.kill9();
    const bool stopped =
        eventually([&] { return !rover.running() && !scout.running(); }, milliseconds(10000));
    const auto t1 = transport::monotonic_ns();
    if (!stopped || rover.wait(milliseconds(0)).value_or(-1) != service_cli::exit_code::kPeerLost) {
      state.SkipWithError("the agents did not exit 4 within 10 s");
      break;
    }
    stop.push_back(seconds_since(t0, t1));
    state.SetIterationTime(stop.back());
  }
  report(state, "agents_stopped_s", stop);
}
BENCHMARK(SimKilledAgentsStop)->Iterations(5)->UseManualTime()->Unit(benchmark::kMillisecond);

// The children of `parent` (field 4 of /proc/PID/stat).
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
    char st = 0;
    pid_t ppid = 0;
    rest >> st >> ppid;
    if (ppid == parent) out.push_back(static_cast<pid_t>(std::stol(name)));
  }
  return out;
}

void LaunchKilledChildrenGone(benchmark::State& state) {
  std::vector<double> gone;
  for (auto _ : state) {
    const std::string dir = scratch("launch_killed");
    Process launch(bin("saegt"),
                   {"launch", "--scenario", kDefault, "--out", dir + "/run", "--insecure", "--rate",
                    "5", "--quiet"},
                   dir + "/launch.log");
    std::vector<pid_t> kids;
    if (!eventually(
            [&] {
              kids = children_of(launch.pid());
              return kids.size() == 3;
            },
            milliseconds(20000))) {
      state.SkipWithError("launch did not start three children");
      break;
    }
    const auto t0 = transport::monotonic_ns();
    ::kill(launch.pid(), SIGKILL);
    launch.wait(milliseconds(5000));
    // Gone: no such process, or a zombie re-parented to init.
    const auto all_gone = [&] {
      return std::none_of(kids.begin(), kids.end(), [](pid_t k) {
        std::ifstream f("/proc/" + std::to_string(k) + "/stat");
        std::string stat;
        if (!std::getline(f, stat)) return false;
        const auto close = stat.rfind(')');
        return close == std::string::npos || stat[close + 2] != 'Z';
      });
    };
    const bool ok = eventually(all_gone, milliseconds(10000));
    const auto t1 = transport::monotonic_ns();
    for (pid_t k : kids) ::kill(k, SIGKILL);
    if (!ok) {
      state.SkipWithError("children still ran 10 s after launch was SIGKILLed");
      break;
    }
    gone.push_back(seconds_since(t0, t1));
    state.SetIterationTime(gone.back());
  }
  report(state, "children_gone_s", gone);
}
BENCHMARK(LaunchKilledChildrenGone)->Iterations(5)->UseManualTime()->Unit(benchmark::kMillisecond);

void LockstepUnderLoss(benchmark::State& state) {
  static const std::optional<std::string> why = test::PrivateNetwork::enter();
  if (why) {
    state.SkipWithError(why->c_str());
    return;
  }
  const bool secure = state.range(0) != 0;
  std::vector<double> ratio, whole;
  for (auto _ : state) {
    const std::string dir = scratch("loss");
    double wall[2][2] = {};
    for (int lossy = 0; lossy < 2; ++lossy) {
      if (const auto e = test::PrivateNetwork::drop_udp(lossy ? 20 : 0, dir)) {
        state.SkipWithError(e->c_str());
        return;
      }
      std::vector<std::string> args = {
          "launch", "--scenario", kEscort, "--out", dir + "/run" + std::to_string(lossy),
          "--quiet"};
      if (!secure) args.push_back("--insecure");
      const auto r = test::run_command(bin("saegt"), args, milliseconds(600000));
      if (r.status != 0) {
        state.SkipWithError(("saegt launch failed: " + r.err).c_str());
        return;
      }
      std::ifstream f(dir + "/run" + std::to_string(lossy) + "/metrics.json");
      const auto m = nlohmann::json::parse(f);
      wall[lossy][0] = m["lockstep_wall_s"].get<double>();
      wall[lossy][1] = m["wall_time_s"].get<double>();
    }
    (void)test::PrivateNetwork::drop_udp(0, dir);
    ratio.push_back(wall[1][0] / wall[0][0]);
    whole.push_back(wall[1][1] / wall[0][1]);
    state.SetIterationTime(wall[1][0]);
  }
  std::sort(ratio.begin(), ratio.end());
  std::sort(whole.begin(), whole.end());
  if (!ratio.empty()) {
    state.counters["ratio"] = ratio[ratio.size() / 2];
    state.counters["ratio_max"] = ratio.back();
    state.counters["whole_ratio"] = whole[whole.size() / 2];
  }
}
BENCHMARK(LockstepUnderLoss)
    ->ArgName("secure")
    ->Arg(0)
    ->Arg(1)
    ->Iterations(5)
    ->UseManualTime()
    ->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
