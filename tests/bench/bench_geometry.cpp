// bench_geometry: GeometryRebuild/<certified cells>: the whole region construction from a
// certificate (strictly certified mask, robot component, pinch removal, exact outline, exact
// validation, workspace and obstacles) for an irregular certified blob of about that many cells
// with soft spots (holes) inside.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "saegt/geometry/certified_region.hpp"

namespace {

using saegt::core::Vec2;

void GeometryRebuild(benchmark::State& state) {
  const double cells = static_cast<double>(state.range(0));
  const bool simplify = state.range(1) != 0;
  // A blob of radius R cells inside a square grid twice as wide.
  const double R = std::sqrt(cells / M_PI);
  saegt::core::GridParams gp;
  gp.nx = gp.ny = static_cast<int>(2.4 * R) + 8;
  gp.resolution = 0.25;
  const saegt::core::Grid grid(gp);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const Vec2 c = grid.centre(grid.index(grid.nx() / 2, grid.ny() / 2));
  std::vector<saegt::safety::Disc> discs;
  for (saegt::core::CellIndex k = 0; k < grid.size(); ++k) {
    const Vec2 p = grid.centre(k);
    const double ang = std::atan2(p.y - c.y, p.x - c.x);
    const double edge =
        R * gp.resolution * (1.0 + 0.15 * std::sin(5 * ang) + 0.05 * std::sin(17 * ang));
    if ((p - c).norm() < edge && u01(rng) < 0.97) discs.push_back({p, 0.75 * gp.resolution});
  }
  const saegt::safety::Certificate cert(grid, discs);
  saegt::geometry::RegionParams params;
  params.simplify_tolerance = simplify ? 0.3 : 0.0;
  std::size_t vertices = 0, certified = 0, holes = 0, simplified = 0;
  for (auto _ : state) {
    const auto r = saegt::geometry::build_certified_region(grid, cert, c, params);
    vertices = r.region->polygon.vertex_count();
    certified = r.region->certified_cells;
    holes = r.region->polygon.holes.size();
    simplified = r.region->simplified;
    benchmark::DoNotOptimize(vertices);
  }
  state.counters["certified_cells"] = static_cast<double>(certified);
  state.counters["vertices"] = static_cast<double>(vertices);
  state.counters["holes"] = static_cast<double>(holes);
  state.counters["simplified"] = static_cast<double>(simplified);
}

}  // namespace

BENCHMARK(GeometryRebuild)
    ->ArgsProduct({{1000, 10000, 100000}, {0, 1}})
    ->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
