// bench_dds: Fast DDS figures on loopback (the project's XML profile, SAEGT_DDS_DOMAIN or 0).
//
// Secure means DDS Security with fresh credentials from security::init (the project's governance:
// RTPS ENCRYPT, certificate payloads ENCRYPT); insecure, the plain profile. Secure and insecure
// runs alternate inside one benchmark wherever a ratio is the figure, so that the load of the
// machine affects both alike.
//
//   CertificateLatency/n:<n>  publish-to-receipt latency of a typical n-by-n certificate between
//                           two processes (this one and a receiver child, `--receiver`), insecure
//                           on one domain and secure on the next, round trips alternating: the
//                           writer stamps CLOCK_MONOTONIC into header.stamp_ns, the receiver
//                           subtracts it on take(), verifies the certificate and acknowledges on
//                           a small topic; one sample in flight at a time. Counters p50_ms,
//                           p99_ms, max_ms (insecure), secure_p50_ms, secure_p99_ms,
//                           secure_max_ms, p99_ratio (secure / insecure), bytes, discs,
//                           safe_cells, mask_runs.
//   LockstepMission          the default scenario in process (`saegt mission`) and as a lockstep
//                           DDS mission (`saegt launch`, three processes) insecure and secure:
//                           medians of ticks_per_s_inproc, ticks_per_s_dds, ticks_per_s_secure
//                           (DDS: the ticks after the first over metrics' lockstep_wall_s),
//                           secure_ratio (secure rate / insecure rate), startup_s_dds/_secure
//                           (until the first tick: discovery, handshakes), command_s_dds/_secure
//                           (the whole `saegt launch`).
//   LockstepFleet            issue 17's fleet rate: tests/data/bench/fleet_8x4_lockstep.yaml (8
//                           scouts, 4 rovers, 1500 ticks; 13 processes) over DDS in lockstep,
//                           secure and insecure alternating: medians of ticks_per_s_secure and
//                           ticks_per_s_dds, and from metrics' lockstep_profile (secure) the
//                           median tick_ms, time_step_tick_ms and time_step_share (the time-step
//                           ticks' part of the lockstep wall time). Fails when a run is unsafe.
//   LateJoinerHandshake/secure:<0|1>  a new process (`--joiner`, the ground station's identity
//                           when secure) joins a domain where a certificate writer runs: time
//                           from creating its participant to taking the current certificate
//                           (discovery, the PKI-DH handshake and key exchange included).
//                           Counters p50_ms, p99_ms, max_ms, over_1s (joins slower than 1 s).
//
// A typical certificate: Algorithm 1 for 300 iterations on an n-by-n grid of 1 m cells (smooth
// random terrain, lengthscale 5 cells, beta 9, L = 1.5 x the terrain's bound, measurements at the
// subgoals), encoded as the scout publishes it (run-length masks, 16-bit radii, the certified
// polygon).
#include <benchmark/benchmark.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>

#include "codec.hpp"
#include "credentials.hpp"
#include "saegt/explore/explorer.hpp"
#include "saegt/geometry/certified_region.hpp"
#include "saegt/sim/terrain.hpp"
#include "service.hpp"
#include "transport.hpp"
#include "typical_certificate.hpp"

namespace {

using namespace saegt;
using transport::Role;
using Clock = std::chrono::steady_clock;
const char* kTopic = "saegt/bench/safe_region";  // granted to the scout identity "bench"
const char* kAck = "saegt/benchrx/events";       // granted to the rover identity "benchrx"

// Credentials for the bench's identities (made once per process, in a temporary directory).
const std::string& bench_credentials() {
  static const std::string dir = [] {
    // SAEGT_BENCH_SECURITY: credentials made elsewhere (identities bench, benchrx, gs), to
    // compare governance variants.
    if (const char* v = std::getenv("SAEGT_BENCH_SECURITY"); v != nullptr && *v != '\0') {
      return std::string(v);
    }
    const std::string d = (std::filesystem::temp_directory_path() /
                           ("saegt_bench_security_" + std::to_string(::getpid())))
                              .string();
    security::InitOptions o;
    o.scouts = {"bench"};
    o.rovers = {"benchrx"};
    o.force = true;
    security::init(d, o);
    return d;
  }();
  return dir;
}

transport::ParticipantOptions options(const std::string& name, const std::string& credentials,
                                      const std::string& identity) {
  transport::ParticipantOptions o = transport::ParticipantOptions::named(name);
  if (!credentials.empty()) o.security = security::credentials_of(credentials, identity);
  return o;
}

// The child: acknowledges every certificate with its one-way latency (ns) in `count`.
int run_receiver(const std::string& credentials, int domain) {
  transport::install_stop_handlers();
  transport::ParticipantOptions o = options("bench-receiver", credentials, "benchrx");
  o.domain = domain;
  transport::Participant p(o);
  transport::Reader<msg::SafeRegion> in(p, kTopic, Role::kCertificate);
  transport::Writer<msg::MissionEvent> ack(p, kAck, Role::kEvent);
  transport::WaitSet ws;
  ws.attach(in);
  std::vector<transport::Sample<msg::SafeRegion>> got;
  while (!transport::stop_requested()) {
    ws.wait(std::chrono::milliseconds(100));
    got.clear();
    in.take(got);
    for (const auto& s : got) {
      msg::MissionEvent e;
      e.agent_id("bench");
      e.header(s.data.header());
      e.count(s.receive_monotonic_ns - s.data.header().stamp_ns());
      std::string why;
      // The echo's verdict: the text is empty when the certificate decoded.
      if (!transport::decode_safe_region(s.data, nullptr, why)) e.text(why.empty() ? "?" : why);
      ack.write(e);
    }
  }
  return 0;
}

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0
                   : v[std::min(v.size() - 1,
                                static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

// One writer with its receiver child (insecure or secure, each on a domain of its own).
class LatencyPair {
 public:
  LatencyPair(const std::string& credentials, int domain) {
    child_ = fork();
    if (child_ == 0) {
      const std::string d = std::to_string(domain);
      execl("/proc/self/exe", "bench_dds", "--receiver", credentials.c_str(), d.c_str(),
            static_cast<char*>(nullptr));
      _exit(127);
    }
    transport::ParticipantOptions o = options("bench-writer", credentials, "bench");
    o.domain = domain;
    participant_.emplace(o);
    out_.emplace(*participant_, kTopic, Role::kCertificate);
    acks_.emplace(*participant_, kAck, Role::kEvent);
    ws_.attach(*acks_);
  }
  ~LatencyPair() {
    acks_.reset();
    out_.reset();
    participant_.reset();
    kill(child_, SIGTERM);
    waitpid(child_, nullptr, 0);
  }
  bool matched(Clock::time_point deadline) {
    while ((out_->matched() == 0 || acks_->writers().matched == 0) && Clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return out_->matched() > 0 && acks_->writers().matched > 0;
  }
  // Sends `cert` as number `seq` and waits for its acknowledgement: "" or what went wrong.
  std::string round_trip(msg::SafeRegion& cert, std::uint64_t seq) {
    cert.header(transport::make_header("bench", seq, 0));
    transport::seal(cert);
    cert.header().stamp_ns(transport::monotonic_ns());  // not covered by the CRC
    out_->write(cert);
    const auto until = Clock::now() + std::chrono::seconds(5);
    while (Clock::now() < until) {
      ws_.wait(std::chrono::milliseconds(50));
      got_.clear();
      acks_->take(got_);
      for (const auto& a : got_) {
        if (a.data.header().seq() != seq) continue;
        if (!a.data.text().empty()) return "the receiver rejected a certificate";
        latencies.push_back(static_cast<double>(a.data.count()) * 1e-6);
        return "";
      }
    }
    return "no acknowledgement within 5 s";
  }
  std::vector<double> latencies;

 private:
  pid_t child_ = -1;
  std::optional<transport::Participant> participant_;
  std::optional<transport::Writer<msg::SafeRegion>> out_;
  std::optional<transport::Reader<msg::MissionEvent>> acks_;
  transport::WaitSet ws_;
  std::vector<transport::Sample<msg::MissionEvent>> got_;
};

// Insecure and secure round trips alternate (the order flips every iteration), so that the
// machine's load affects both alike and the ratio compares like with like.
void CertificateLatency(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  msg::SafeRegion cert = bench::typical_certificate(n);
  const int domain = transport::domain_from_env();
  LatencyPair plain("", domain);
  LatencyPair secure(bench_credentials(), (domain + 1) % 233);
  const auto deadline = Clock::now() + std::chrono::seconds(10);
  if (!plain.matched(deadline) || !secure.matched(deadline)) {
    state.SkipWithError("the receivers did not match within 10 s");
    return;
  }
  std::uint64_t seq = 0;
  for (auto _ : state) {
    ++seq;
    LatencyPair* order[2] = {&plain, &secure};
    if (seq % 2 == 0) std::swap(order[0], order[1]);
    for (LatencyPair* pair : order) {
      if (const std::string why = pair->round_trip(cert, seq); !why.empty()) {
        state.SkipWithError(why.c_str());
        return;
      }
    }
  }
  std::size_t safe = 0, runs = 0;
  for (std::size_t i = 1; i < cert.safe_runs().size(); i += 2) safe += cert.safe_runs()[i];
  runs = cert.safe_runs().size() + cert.disc_runs().size();
  state.counters["p50_ms"] = quantile(plain.latencies, 0.5);
  state.counters["p99_ms"] = quantile(plain.latencies, 0.99);
  state.counters["max_ms"] = quantile(plain.latencies, 1.0);
  state.counters["secure_p50_ms"] = quantile(secure.latencies, 0.5);
  state.counters["secure_p99_ms"] = quantile(secure.latencies, 0.99);
  state.counters["secure_max_ms"] = quantile(secure.latencies, 1.0);
  state.counters["p99_ratio"] = quantile(secure.latencies, 0.99) / quantile(plain.latencies, 0.99);
  state.counters["bytes"] = static_cast<double>(transport::serialized_size(cert));
  state.counters["discs"] = static_cast<double>(cert.radii().size());
  state.counters["safe_cells"] = static_cast<double>(safe);
  state.counters["mask_runs"] = static_cast<double>(runs);
}
BENCHMARK(CertificateLatency)
    ->Arg(200)
    ->Arg(1000)
    ->ArgName("n")
    ->Iterations(1000)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

std::string self_dir() {
  return std::filesystem::read_symlink("/proc/self/exe").parent_path();
}

int run_saegt(const std::vector<std::string>& args) {
  std::string cmd = self_dir() + "/saegt";
  for (const auto& a : args) cmd += " '" + a + "'";
  cmd += " > /dev/null 2>&1";
  return std::system(cmd.c_str());
}

// Per iteration: the mission in process, then over DDS insecure and secure (the order of the two
// flips every iteration, so that the machine's load affects both alike). Rates are medians over
// the iterations of the mission loop's own wall time (metrics' wall_time_s).
void LockstepMission(benchmark::State& state) {
  const std::string scenario = std::string(SAEGT_SOURCE_DIR) + "/config/scenarios/default.yaml";
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("saegt_bench_dds_" + std::to_string(::getpid())))
          .string();
  std::vector<double> inproc, plain, secure, command_plain, command_secure;
  double ticks = 0;
  // The mission loop's wall time in process; for a DDS run, the lockstep's after its first tick
  // (discovery and handshakes excluded: startup_s reports them), and its ticks.
  std::vector<double> startup_plain, startup_secure;
  const auto wall = [](const std::string& metrics, double* ticks_out, double* startup_out) {
    std::ifstream f(metrics);
    const auto m = nlohmann::json::parse(f);
    if (ticks_out == nullptr) return m.at("wall_time_s").get<double>();
    *ticks_out = m.at("ticks").get<double>() - 1.0;
    *startup_out = m.at("startup_wall_s").get<double>();
    return m.at("lockstep_wall_s").get<double>();
  };
  int iteration = 0;
  for (auto _ : state) {
    if (run_saegt({"mission", "--scenario", scenario, "--out", dir + "/inproc", "--quiet"}) != 0) {
      state.SkipWithError("saegt mission failed");
      return;
    }
    inproc.push_back(wall(dir + "/inproc/metrics.json", nullptr, nullptr));
    for (int k = 0; k < 2; ++k) {
      const bool is_secure = (k == 0) == (iteration % 2 == 0);
      std::vector<std::string> launch = {"launch", "--scenario", scenario,
                                         "--out",  dir + "/dds", "--quiet"};
      if (!is_secure) launch.push_back("--insecure");
      const auto t0 = Clock::now();
      if (run_saegt(launch) != 0) {
        state.SkipWithError("saegt launch failed");
        return;
      }
      const double command_s = std::chrono::duration<double>(Clock::now() - t0).count();
      double startup = 0;
      const double w = wall(dir + "/dds/metrics.json", &ticks, &startup);
      (is_secure ? secure : plain).push_back(w);
      (is_secure ? startup_secure : startup_plain).push_back(startup);
      (is_secure ? command_secure : command_plain).push_back(command_s);
    }
    ++iteration;
  }
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  const double wi = quantile(inproc, 0.5), wp = quantile(plain, 0.5), ws = quantile(secure, 0.5);
  state.counters["ticks"] = ticks;
  state.counters["ticks_per_s_inproc"] = (ticks + 1.0) / wi;
  state.counters["ticks_per_s_dds"] = ticks / wp;
  state.counters["ticks_per_s_secure"] = ticks / ws;
  state.counters["secure_ratio"] = wp / ws;
  state.counters["command_s_dds"] = quantile(command_plain, 0.5);
  state.counters["command_s_secure"] = quantile(command_secure, 0.5);
  state.counters["startup_s_dds"] = quantile(startup_plain, 0.5);
  state.counters["startup_s_secure"] = quantile(startup_secure, 0.5);
}
BENCHMARK(LockstepMission)->Iterations(7)->Unit(benchmark::kSecond)->UseRealTime();

// Per iteration: the 8 + 4 fleet over DDS secure and insecure, the order flipping every iteration.
void LockstepFleet(benchmark::State& state) {
  const std::string scenario =
      std::string(SAEGT_SOURCE_DIR) + "/tests/data/bench/fleet_8x4_lockstep.yaml";
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("saegt_bench_fleet_" + std::to_string(::getpid())))
          .string();
  std::vector<double> plain, secure, tick_ms, step_tick_ms, step_share;
  int iteration = 0;
  for (auto _ : state) {
    for (int k = 0; k < 2; ++k) {
      const bool is_secure = (k == 0) == (iteration % 2 == 0);
      std::vector<std::string> launch = {"launch", "--scenario", scenario,
                                         "--out",  dir + "/dds", "--quiet"};
      if (!is_secure) launch.push_back("--insecure");
      if (run_saegt(launch) != 0) {
        state.SkipWithError("saegt launch failed or was unsafe (see its metrics.json)");
        return;
      }
      std::ifstream f(dir + "/dds/metrics.json");
      const auto m = nlohmann::json::parse(f);
      const double wall = m.at("lockstep_wall_s").get<double>();
      const double rate = (m.at("ticks").get<double>() - 1.0) / wall;
      (is_secure ? secure : plain).push_back(rate);
      if (is_secure) {
        const auto& p = m.at("lockstep_profile");
        tick_ms.push_back(p.at("tick_ms_median").get<double>());
        step_tick_ms.push_back(p.at("time_step_tick_ms_median").get<double>());
        step_share.push_back(p.at("time_step_wall_s").get<double>() / wall);
      }
    }
    ++iteration;
  }
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  state.counters["ticks_per_s_secure"] = quantile(secure, 0.5);
  state.counters["ticks_per_s_dds"] = quantile(plain, 0.5);
  state.counters["tick_ms"] = quantile(tick_ms, 0.5);
  state.counters["time_step_tick_ms"] = quantile(step_tick_ms, 0.5);
  state.counters["time_step_share"] = quantile(step_share, 0.5);
}
BENCHMARK(LockstepFleet)->Iterations(3)->Unit(benchmark::kSecond)->UseRealTime();

// The child of LateJoinerHandshake: joins as the ground station, prints the milliseconds from
// creating its participant to taking the current certificate (or -1 after 10 s).
int run_joiner(const std::string& credentials) {
  const auto t0 = Clock::now();
  transport::Participant gs(options("bench-gs", credentials, "gs"));
  transport::Reader<msg::SafeRegion> in(gs, kTopic, Role::kCertificate);
  transport::WaitSet ws;
  ws.attach(in);
  std::vector<transport::Sample<msg::SafeRegion>> got;
  while (got.empty() && Clock::now() - t0 < std::chrono::seconds(10)) {
    ws.wait(std::chrono::milliseconds(5));
    in.take(got);
  }
  std::cout << (got.empty() ? -1.0
                            : std::chrono::duration<double, std::milli>(Clock::now() - t0).count())
            << std::endl;
  return 0;
}

// Each join is a fresh process (as `saegt-gs` is), so participant ids are reused as on a real host.
void LateJoinerHandshake(benchmark::State& state) {
  const std::string credentials = state.range(0) ? bench_credentials() : std::string();
  msg::SafeRegion cert = bench::typical_certificate(200);
  cert.header(transport::make_header("bench", 1, 0));
  transport::seal(cert);
  transport::Participant p(options("bench-writer", credentials, "bench"));
  transport::Writer<msg::SafeRegion> out(p, kTopic, Role::kCertificate);
  out.write(cert);
  const std::string cmd = "'" + std::filesystem::read_symlink("/proc/self/exe").string() +
                          "' --joiner '" + credentials + "'";
  std::vector<double> ms;
  for (auto _ : state) {
    FILE* f = popen(cmd.c_str(), "r");
    double v = -1;
    if (f == nullptr || std::fscanf(f, "%lf", &v) != 1) v = -1;
    if (f != nullptr) pclose(f);
    if (v < 0) {
      state.SkipWithError("the late joiner got no certificate within 10 s");
      return;
    }
    ms.push_back(v);
  }
  state.counters["p50_ms"] = quantile(ms, 0.5);
  state.counters["p99_ms"] = quantile(ms, 0.99);
  state.counters["max_ms"] = quantile(ms, 1.0);
  state.counters["over_1s"] =
      static_cast<double>(std::count_if(ms.begin(), ms.end(), [](double v) { return v > 1000.0; }));
}
BENCHMARK(LateJoinerHandshake)
    ->Arg(0)
    ->Arg(1)
    ->ArgName("secure")
    ->Iterations(100)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && std::strcmp(argv[1], "--joiner") == 0) {
    return run_joiner(argc > 2 ? argv[2] : "");
  }
  if (argc > 1 && std::strcmp(argv[1], "--receiver") == 0) {
    return run_receiver(argc > 2 ? argv[2] : "", argc > 3 ? std::atoi(argv[3]) : 0);
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  std::error_code ec;
  std::filesystem::remove_all(std::filesystem::temp_directory_path() /
                                  ("saegt_bench_security_" + std::to_string(::getpid())),
                              ec);
  return 0;
}
