// bench_certificate: the certificate's size on the wire as keyframes and deltas
// (services/transport/region_delta.hpp), and the cost of writing and rebuilding it.
//
//   CertificateUpdates/<nx>/<t>/<lengthscale_cells>/<terrain>
//
// Setup (not timed): the walk of scout_walk.hpp for t measurements. Then 200 further iterations,
// each followed by what the scout publishes (the certificate with the exact polygon of the
// walker's component, as mission::published_polygons) and, timed, the writer's choice
// (RegionDeltaEncoder::encode) and a receiver's rebuild (RegionAssembler::add), which is checked
// to give back the whole SafeRegion bit for bit. Counters: the whole certificate's size, the
// deltas' median and largest size, the keyframes written, the certified cells, and the median
// encode and rebuild times.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <vector>

#include "codec.hpp"
#include "region_delta.hpp"
#include "saegt/geometry/certified_region.hpp"
#include "saegt/safety/certificate.hpp"
#include "scout_walk.hpp"

namespace {

namespace transport = saegt::transport;

double peak_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

saegt::msg::SafeRegion certificate(const saegt::bench::ScoutWalk& walk, std::uint64_t seq) {
  const auto& ex = walk.explorer();
  const saegt::safety::Certificate cert = saegt::safety::Certificate::from_safety(ex.safety());
  transport::CertificateContent c;
  c.grid = walk.grid().params();
  c.safe.assign(static_cast<std::size_t>(walk.grid().size()), 0);
  for (saegt::core::CellIndex k : ex.safety().safe_cells()) c.safe[k] = 1;
  c.certificate = &cert;
  if (auto e = saegt::geometry::exact_component(walk.grid(), saegt::safety::quantise_down(cert),
                                                walk.position())) {
    c.polygons.push_back(std::move(e->polygon));
  }
  c.beta = ex.safety().params().beta;
  c.lipschitz = ex.safety().params().lipschitz;
  c.h = ex.safety().params().h;
  c.epoch = static_cast<std::uint32_t>(ex.t());
  c.iteration = static_cast<std::uint32_t>(ex.t());
  c.measurement_count = static_cast<std::uint32_t>(ex.measurements());
  saegt::msg::SafeRegion m = transport::encode_safe_region(c);
  m.agent_id("scout");
  m.header().mission_id("bench");
  m.header().frame_id("map");
  m.header().seq(seq);
  transport::seal(m);
  return m;
}

void CertificateUpdates(benchmark::State& state) {
  const int nx = static_cast<int>(state.range(0));
  const int t = static_cast<int>(state.range(1));
  const double ell = static_cast<double>(state.range(2));
  const bool gentle = state.range(3) == 1;
  saegt::bench::ScoutWalk walk(nx, ell, gentle);
  for (int i = 0; i < t; ++i) walk.iteration();

  transport::RegionDeltaEncoder encoder;
  const saegt::core::GridParams grid = walk.grid().params();
  transport::RegionAssembler assembler(&grid);
  std::vector<double> delta_bytes, encode_ms, rebuild_ms;
  double whole_bytes = 0.0, largest_delta = 0.0, keyframes = 0.0;
  std::uint64_t seq = 0;
  for (auto _ : state) {
    walk.iteration();
    const saegt::msg::SafeRegion m = certificate(walk, ++seq);
    const auto t0 = std::chrono::steady_clock::now();
    const auto delta = encoder.encode(m);
    const auto t1 = std::chrono::steady_clock::now();
    std::vector<saegt::msg::SafeRegion> out;
    std::vector<std::string> rejected;
    const transport::AcceptRegion keep = [&out](const saegt::msg::SafeRegion& r) {
      out.push_back(r);
      return true;
    };
    if (delta) {
      assembler.add(*delta, keep, rejected);
    } else {
      assembler.add(m, keep, rejected);
    }
    const auto t2 = std::chrono::steady_clock::now();
    if (!rejected.empty() || out.size() != 1 || !(out[0] == m)) {
      state.SkipWithError("a rebuilt certificate differs from the one written");
      return;
    }
    state.SetIterationTime(std::chrono::duration<double>(t2 - t0).count());
    encode_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    rebuild_ms.push_back(std::chrono::duration<double, std::milli>(t2 - t1).count());
    whole_bytes = static_cast<double>(transport::cdr_size(m));
    if (delta) {
      const auto b = static_cast<double>(transport::cdr_size(*delta));
      delta_bytes.push_back(b);
      largest_delta = std::max(largest_delta, b);
    } else {
      keyframes += 1.0;
      if (std::getenv("SAEGT_BENCH_VERBOSE")) {
        std::fprintf(stderr, "keyframe %llu: %s\n", static_cast<unsigned long long>(seq),
                     encoder.last_keyframe_reason().c_str());
      }
    }
  }
  state.counters["certified_cells"] = static_cast<double>(walk.explorer().safety().safe_count());
  state.counters["whole_KB"] = whole_bytes / 1024.0;
  state.counters["delta_median_KB"] = median(delta_bytes) / 1024.0;
  state.counters["delta_max_KB"] = largest_delta / 1024.0;
  state.counters["keyframes"] = keyframes;
  state.counters["encode_ms"] = median(encode_ms);
  state.counters["rebuild_ms"] = median(rebuild_ms);
  state.counters["peak_rss_MB"] = peak_rss_mb();
}

}  // namespace

BENCHMARK(CertificateUpdates)
    ->Args({200, 1000, 5, 0})
    ->Args({1000, 5000, 5, 1})
    ->Args({2000, 20000, 5, 1})  // issue 17: about 10^6 certified cells
    ->Iterations(200)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
