// bench_control: ControlStep/<obstacle pieces>: one period of the reactive fallback controller
// (local free space from every convex piece, projection of the goal, saturated command and the
// shield's point-in-polygon test) with that many convex pieces (random triangles) in a 20 m box.
// The diffeomorphic controller of issue #4 will be measured here too once it exists.
#include <benchmark/benchmark.h>

#include <random>

#include "saegt/control/local_free_space.hpp"

namespace {

using saegt::core::Vec2;

void ControlStep(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 20.0), s(0.1, 0.4);
  std::vector<saegt::control::ConvexPolygon> pieces;
  for (int i = 0; i < n; ++i) {
    const Vec2 c{u(rng), u(rng)};
    const double r = s(rng);
    pieces.push_back({c + Vec2{r, 0}, c + Vec2{-0.5 * r, 0.87 * r}, c + Vec2{-0.5 * r, -0.87 * r}});
  }
  const saegt::geometry::Box w{{0, 0}, {20, 20}};
  saegt::geometry::PolygonWithHoles safe;
  safe.outer = {w.min, {20, 0}, w.max, {0, 20}};
  for (const auto& p : pieces) safe.holes.push_back({p[2], p[1], p[0]});  // clockwise holes
  // Free query points.
  std::vector<Vec2> xs;
  while (xs.size() < 64) {
    const Vec2 x{u(rng), u(rng)};
    if (safe.strictly_contains(x)) xs.push_back(x);
  }
  saegt::control::FallbackParams params;
  std::size_t i = 0, lf_vertices = 0;
  for (auto _ : state) {
    const auto r =
        saegt::control::fallback_step(xs[i % xs.size()], {10, 10}, 0.05, w, pieces, safe, params);
    lf_vertices += r.local_free_space.size();
    benchmark::DoNotOptimize(r.velocity);
    ++i;
  }
  state.counters["lf_vertices"] = static_cast<double>(lf_vertices) / static_cast<double>(i);
}

}  // namespace

BENCHMARK(ControlStep)->Arg(30)->Arg(100)->Arg(300)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
