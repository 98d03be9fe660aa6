// bench_safety: VerifyCertificate/<n>: what a receiver spends before it trusts one certificate
// (mission::verify_certificate: every rule, including the strictly certified squares of the
// decoded discs and the exact check that the published polygon lies inside them) on an n x n
// grid whose certified region is an irregular blob over most of it, with soft spots (holes),
// discs of 0.75 to 3 cells and the exact outline of the blob as its polygon, as the scout
// publishes it. Targets (issue): <= 2 ms at 200 x 200, <= 20 ms at 1000 x 1000.
// AcceptCertificate/<n>: verification plus the accepted certificate's disc index (what
// CertificateAcceptor::offer costs); PolygonCover/<n>: the exact polygon-in-squares check with a
// prebuilt mask; StrictCells/<n>: the whole strictly certified mask (not needed by verification).
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "saegt/geometry/cell_region.hpp"
#include "saegt/geometry/certified_region.hpp"
#include "saegt/geometry/polygon_check.hpp"
#include "saegt/mission/certificate_acceptance.hpp"

namespace {

using saegt::core::Vec2;
namespace mission = saegt::mission;

struct Case {
  saegt::core::GridParams grid;
  mission::CertificateClaim claim;
  std::size_t vertices = 0;
};

Case make_case(int n) {
  Case c;
  c.grid.nx = c.grid.ny = n;
  c.grid.resolution = 0.1;
  c.grid.origin = {-3.7, 12.3};
  const saegt::core::Grid grid(c.grid);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const Vec2 centre = grid.centre(grid.index(n / 2, n / 2));
  const double R = 0.45 * n * c.grid.resolution;
  std::vector<saegt::safety::Disc> discs;
  for (saegt::core::CellIndex k = 0; k < grid.size(); ++k) {
    const Vec2 p = grid.centre(k);
    const double ang = std::atan2(p.y - centre.y, p.x - centre.x);
    const double edge = R * (1.0 + 0.1 * std::sin(5 * ang) + 0.04 * std::sin(17 * ang));
    if ((p - centre).norm() < edge && u01(rng) < 0.98) {
      discs.push_back({p, (0.75 + 2.25 * u01(rng)) * c.grid.resolution});
    }
  }
  const saegt::safety::Certificate q =
      saegt::safety::quantise_down(saegt::safety::Certificate(grid, discs));
  c.claim.mission_id = "bench/seed=1";
  c.claim.seq = 2;
  c.claim.grid = c.grid;
  c.claim.h = 1000.0;
  c.claim.lipschitz = 50.0;
  c.claim.beta = 9.0;
  c.claim.safe.assign(static_cast<std::size_t>(grid.size()), 0);
  c.claim.disc_cells = c.claim.safe;
  for (const auto& d : q.discs()) {  // already in row-major order
    const auto k = *grid.cell_of(d.centre);
    c.claim.safe[k] = c.claim.disc_cells[k] = 1;
    c.claim.discs.push_back(d);
  }
  saegt::geometry::RegionParams rp;
  rp.validate = false;
  const auto region = saegt::geometry::build_certified_region(grid, q, centre, rp);
  if (region) {
    c.claim.polygons.push_back(region.region->exact);
    c.vertices = region.region->exact.vertex_count();
  }
  return c;
}

mission::AcceptanceParams params_of(const Case& c) {
  mission::AcceptanceParams p;
  p.mission_id = c.claim.mission_id;
  p.grid = c.grid;
  p.h = 1000.0;
  p.lipschitz = 50.0;
  p.beta = 9.0;
  return p;
}

void VerifyCertificate(benchmark::State& state) {
  const Case c = make_case(static_cast<int>(state.range(0)));
  const auto p = params_of(c);
  bool ok = true;
  for (auto _ : state) {
    mission::AcceptedCertificate out;
    ok = !mission::verify_certificate(c.claim, p, nullptr, &out).has_value() && ok;
    benchmark::DoNotOptimize(out.safe_count);
  }
  if (!ok || c.claim.polygons.empty()) state.SkipWithError("the genuine certificate was refused");
  state.counters["discs"] = static_cast<double>(c.claim.discs.size());
  state.counters["polygon_vertices"] = static_cast<double>(c.vertices);
}

// What CertificateAcceptor::offer costs in all: verification plus the disc index of the
// accepted certificate (used for segment queries).
void AcceptCertificate(benchmark::State& state) {
  const Case c = make_case(static_cast<int>(state.range(0)));
  const auto p = params_of(c);
  bool ok = true;
  for (auto _ : state) {
    mission::CertificateAcceptor a(p);
    ok = static_cast<bool>(a.offer(c.claim, 0.0)) && ok;
    benchmark::DoNotOptimize(a.current());
  }
  if (!ok) state.SkipWithError("the genuine certificate was refused");
}

void PolygonCover(benchmark::State& state) {
  const Case c = make_case(static_cast<int>(state.range(0)));
  const saegt::core::Grid grid(c.grid);
  const auto mask = saegt::geometry::strictly_certified_cells(
      grid, saegt::safety::Certificate(grid, c.claim.discs));
  for (auto _ : state) {
    auto why = saegt::geometry::find_uncovered_cell(grid, mask, c.claim.polygons.front());
    benchmark::DoNotOptimize(why);
  }
}

void StrictCells(benchmark::State& state) {
  const Case c = make_case(static_cast<int>(state.range(0)));
  const saegt::core::Grid grid(c.grid);
  const saegt::safety::Certificate cert(grid, c.claim.discs);
  for (auto _ : state) {
    auto mask = saegt::geometry::strictly_certified_cells(grid, cert);
    benchmark::DoNotOptimize(mask.data());
  }
}

BENCHMARK(VerifyCertificate)->Arg(200)->Arg(1000)->Unit(benchmark::kMillisecond);
BENCHMARK(AcceptCertificate)->Arg(200)->Arg(1000)->Unit(benchmark::kMillisecond);
BENCHMARK(PolygonCover)->Arg(200)->Arg(1000)->Unit(benchmark::kMillisecond);
BENCHMARK(StrictCells)->Arg(200)->Arg(1000)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
