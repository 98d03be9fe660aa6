// bench_dds: Fast DDS figures on loopback (the project's XML profile, SAEGT_DDS_DOMAIN or 0).
//
// Every figure secure (DDS Security with fresh credentials from security::init: the project's
// governance, RTPS SIGN, payloads ENCRYPT) and insecure (the plain profile): the last argument.
//
//   CertificateLatency/<n>/<secure>  publish-to-receipt latency of a typical n-by-n certificate
//   between two
//                           processes (this one and a receiver child it starts, `--receiver`): the
//                           writer stamps CLOCK_MONOTONIC into header.stamp_ns, the receiver
//                           subtracts it on take() and acknowledges on a small topic; one sample
//                           in flight at a time. Counters: p50_ms, p99_ms, max_ms (one way),
//                           bytes (serialized size), discs, safe_cells.
//   LockstepMission/<scenario>  the default scenario as a lockstep DDS mission (`saegt launch`,
//                           three processes) against the same mission in process (`saegt
//                           mission`): counters ticks_per_s_dds, ticks_per_s_inproc, ratio.
//   LateJoinerHandshake/<secure>  a new participant (the ground station's identity when secure)
//                           joins a domain where a certificate writer runs: time from creating
//                           its participant to taking the current certificate (discovery, the
//                           PKI-DH handshake and key exchange included). Counters p50_ms, max_ms.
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

msg::SafeRegion typical_certificate(int n) {
  core::GridParams gp;
  gp.nx = gp.ny = n;
  gp.resolution = 1.0;
  const core::Grid grid(gp);
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> upos(0.0, n), uamp(-1.2, 0.5), uwid(20.0, 60.0);
  std::vector<sim::FeatureField::Bump> bumps;
  for (int i = 0; i < std::max(4, n * n / 20000); ++i) {
    bumps.push_back({{upos(rng), upos(rng)}, uamp(rng), uwid(rng)});
  }
  const sim::FeatureField f(1.0, bumps, {}, sim::Rect{{0, 0}, {double(n), double(n)}});
  explore::ExplorerParams p;
  p.gp.kernel.sigma_f = 1.0;
  p.gp.kernel.lengthscale = 5.0;
  p.gp.kernel.sigma_noise = 0.05;
  p.gp.kernel.prior_mean = 1.0;
  p.safety.beta = 9.0;
  p.safety.lipschitz = 1.5 * f.lipschitz_bound();
  p.safety.h = 0.3;
  p.n_frontier = 10;
  core::Vec2 start{n / 2.0, n / 2.0};
  for (int r = 0; r < n / 2 && f.value(start) < 0.9; ++r) start = {n / 2.0 + r, n / 2.0};
  std::vector<core::CellIndex> s0;
  for (core::CellIndex k = 0; k < grid.size(); ++k) {
    if ((grid.centre(k) - start).norm() <= 3.0) s0.push_back(k);
  }
  explore::Explorer ex(grid, p, s0);
  std::normal_distribution<double> noise(0.0, 0.05);
  ex.observe({{start, f.value(start) + noise(rng)}});
  for (int it = 0; it < 300; ++it) {
    const auto& sg = ex.advance();
    if (!sg) break;
    ex.observe({{sg->position, f.value(sg->position) + noise(rng)}});
  }
  ex.advance();
  const auto cert = safety::Certificate::from_safety(ex.safety());
  transport::CertificateContent c;
  c.grid = gp;
  c.safe.assign(static_cast<std::size_t>(grid.size()), 0);
  for (core::CellIndex k : ex.safety().safe_cells()) c.safe[k] = 1;
  c.certificate = &cert;
  if (auto r = geometry::build_certified_region(grid, cert, start); r.region) {
    c.polygons.push_back(r.region->exact);
  }
  c.beta = 9.0;
  c.lipschitz = p.safety.lipschitz;
  c.h = 0.3;
  c.epoch = static_cast<std::uint32_t>(ex.t());
  c.measurement_count = static_cast<std::uint32_t>(ex.measurements());
  msg::SafeRegion m = transport::encode_safe_region(c);
  m.agent_id("scout");
  return m;
}

// The child: acknowledges every certificate with its one-way latency (ns) in `count`.
int run_receiver(const std::string& credentials) {
  transport::install_stop_handlers();
  transport::Participant p(options("bench-receiver", credentials, "benchrx"));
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

void CertificateLatency(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const std::string credentials = state.range(1) ? bench_credentials() : std::string();
  msg::SafeRegion cert = typical_certificate(n);
  const pid_t child = fork();
  if (child == 0) {
    execl("/proc/self/exe", "bench_dds", "--receiver", credentials.c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  std::vector<double> latencies;
  {
    transport::Participant p(options("bench-writer", credentials, "bench"));
    transport::Writer<msg::SafeRegion> out(p, kTopic, Role::kCertificate);
    transport::Reader<msg::MissionEvent> acks(p, kAck, Role::kEvent);
    transport::WaitSet ws;
    ws.attach(acks);
    const auto deadline = Clock::now() + std::chrono::seconds(10);
    while ((out.matched() == 0 || acks.writers().matched == 0) && Clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    std::vector<transport::Sample<msg::MissionEvent>> got;
    std::uint64_t seq = 0;
    bool failed = false;
    for (auto _ : state) {
      cert.header(transport::make_header("bench", ++seq, 0));
      transport::seal(cert);
      cert.header().stamp_ns(transport::monotonic_ns());  // not covered by the CRC
      out.write(cert);
      bool acked = false;
      const auto until = Clock::now() + std::chrono::seconds(5);
      while (!acked && Clock::now() < until) {
        ws.wait(std::chrono::milliseconds(50));
        got.clear();
        acks.take(got);
        for (const auto& a : got) {
          if (a.data.header().seq() != seq) continue;
          acked = true;
          if (!a.data.text().empty()) failed = true;
          latencies.push_back(static_cast<double>(a.data.count()) * 1e-6);
        }
      }
      if (!acked) {
        state.SkipWithError("no acknowledgement within 5 s");
        break;
      }
    }
    if (failed) state.SkipWithError("the receiver rejected a certificate");
  }
  kill(child, SIGTERM);
  waitpid(child, nullptr, 0);
  std::size_t safe = 0, runs = 0;
  for (std::size_t i = 1; i < cert.safe_runs().size(); i += 2) safe += cert.safe_runs()[i];
  runs = cert.safe_runs().size() + cert.disc_runs().size();
  state.counters["p50_ms"] = quantile(latencies, 0.5);
  state.counters["p99_ms"] = quantile(latencies, 0.99);
  state.counters["max_ms"] = quantile(latencies, 1.0);
  state.counters["bytes"] = static_cast<double>(transport::serialized_size(cert));
  state.counters["discs"] = static_cast<double>(cert.radii().size());
  state.counters["safe_cells"] = static_cast<double>(safe);
  state.counters["mask_runs"] = static_cast<double>(runs);
}
BENCHMARK(CertificateLatency)
    ->ArgsProduct({{200, 1000}, {0, 1}})
    ->ArgNames({"n", "secure"})
    ->Iterations(500)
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

void LockstepMission(benchmark::State& state) {
  const std::string scenario = std::string(SAEGT_SOURCE_DIR) + "/config/scenarios/default.yaml";
  const std::string dir = (std::filesystem::temp_directory_path() / "saegt_bench_dds").string();
  double dds_s = 0, inproc_s = 0, ticks = 0;
  int runs = 0;
  for (auto _ : state) {
    auto t0 = Clock::now();
    if (run_saegt({"mission", "--scenario", scenario, "--out", dir + "/inproc", "--quiet"}) != 0) {
      state.SkipWithError("saegt mission failed");
      break;
    }
    auto t1 = Clock::now();
    std::vector<std::string> launch = {"launch", "--scenario", scenario,
                                       "--out",  dir + "/dds", "--quiet"};
    if (state.range(0) == 0) launch.push_back("--insecure");
    if (run_saegt(launch) != 0) {
      state.SkipWithError("saegt launch failed");
      break;
    }
    auto t2 = Clock::now();
    inproc_s += std::chrono::duration<double>(t1 - t0).count();
    dds_s += std::chrono::duration<double>(t2 - t1).count();
    std::ifstream f(dir + "/dds/metrics.json");
    ticks = nlohmann::json::parse(f)["ticks"].get<double>();
    ++runs;
  }
  if (runs == 0) return;
  // Wall time of the mission loop itself (metrics' wall_time_s) and of the whole command.
  std::ifstream fi(dir + "/inproc/metrics.json"), fd(dir + "/dds/metrics.json");
  const auto mi = nlohmann::json::parse(fi), md = nlohmann::json::parse(fd);
  state.counters["ticks"] = ticks;
  state.counters["ticks_per_s_dds"] = ticks / md["wall_time_s"].get<double>();
  state.counters["ticks_per_s_inproc"] = ticks / mi["wall_time_s"].get<double>();
  state.counters["ratio"] = md["wall_time_s"].get<double>() / mi["wall_time_s"].get<double>();
  state.counters["command_s_dds"] = dds_s / runs;
  state.counters["command_s_inproc"] = inproc_s / runs;
}
BENCHMARK(LockstepMission)
    ->Arg(0)
    ->Arg(1)
    ->ArgName("secure")
    ->Iterations(3)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

void LateJoinerHandshake(benchmark::State& state) {
  const std::string credentials = state.range(0) ? bench_credentials() : std::string();
  msg::SafeRegion cert = typical_certificate(200);
  cert.header(transport::make_header("bench", 1, 0));
  transport::seal(cert);
  transport::Participant p(options("bench-writer", credentials, "bench"));
  transport::Writer<msg::SafeRegion> out(p, kTopic, Role::kCertificate);
  out.write(cert);
  std::vector<double> ms;
  for (auto _ : state) {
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
    if (got.empty()) {
      state.SkipWithError("the late joiner got no certificate within 10 s");
      break;
    }
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  state.counters["p50_ms"] = quantile(ms, 0.5);
  state.counters["max_ms"] = quantile(ms, 1.0);
}
BENCHMARK(LateJoinerHandshake)
    ->Arg(0)
    ->Arg(1)
    ->ArgName("secure")
    ->Iterations(20)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && std::strcmp(argv[1], "--receiver") == 0) {
    return run_receiver(argc > 2 ? argv[2] : "");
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
