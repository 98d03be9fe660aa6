// bench_control: ControlStep/<obstacle pieces>: one period of the reactive fallback controller
// (local free space from every convex piece, projection of the goal, saturated command and the
// shield's point-in-polygon test) with that many convex pieces (random triangles) in a 20 m box.
// The diffeomorphic controller of issue #4 will be measured here too once it exists.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "saegt/control/diffeomorphism.hpp"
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

// The diffeomorphic controller: pieces/2 L-shaped interior obstacles (2 convex pieces each) on a
// lattice; one period = h(x), Dh(x), the model-space local free space, the projection of the
// model goal, the pull-back through Dh^-1 and the shield's point-in-polygon test.
void ControlStepDiffeomorphic(benchmark::State& state) {
  const int obstacles = static_cast<int>(state.range(0)) / 2;
  const int side = static_cast<int>(std::ceil(std::sqrt(obstacles)));
  saegt::control::DiffeoParams p;
  p.epsilon = p.collar = 0.3;
  p.mu1 = 0.3;
  saegt::control::Diffeomorphism h({}, p);
  const double pitch = 3.0;
  const saegt::geometry::Box w{{-1, -1}, {side * pitch + 1, side * pitch + 1}};
  saegt::geometry::PolygonWithHoles safe;
  safe.outer = {w.min, {w.max.x, w.min.y}, w.max, {w.min.x, w.max.y}};
  for (int i = 0; i < obstacles; ++i) {
    const Vec2 o{(i % side) * pitch, (i / side) * pitch};
    h.add_interior_obstacle(
        {{o, o + Vec2{1.6, 0}, o + Vec2{1.6, 0.5}, o + Vec2{0.5, 0.5}, o + Vec2{0, 0.5}},
         {o + Vec2{0, 0.5}, o + Vec2{0.5, 0.5}, o + Vec2{0.5, 1.5}, o + Vec2{0, 1.5}}},
        w);
    safe.holes.push_back({o, o + Vec2{0, 1.5}, o + Vec2{0.5, 1.5}, o + Vec2{0.5, 0.5},
                          o + Vec2{1.6, 0.5}, o + Vec2{1.6, 0}});
  }
  h.separate_collars();
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> ux(w.min.x, w.max.x), uy(w.min.y, w.max.y);
  std::vector<Vec2> xs;
  while (xs.size() < 64) {
    const Vec2 x{ux(rng), uy(rng)};
    if (safe.strictly_contains(x)) xs.push_back(x);
  }
  const Vec2 goal = h.eval({w.max.x - 0.5, w.max.y - 0.5}).y;
  saegt::control::DiffeoControlParams cp;
  std::size_t i = 0, faults = 0;
  for (auto _ : state) {
    const auto r = saegt::control::diffeo_step(h, xs[i % xs.size()], goal, 0.05, w, safe, cp);
    faults += r.fault;
    benchmark::DoNotOptimize(r.velocity);
    ++i;
  }
  state.counters["nodes"] = static_cast<double>(h.nodes().size());
  state.counters["fault_rate"] = static_cast<double>(faults) / static_cast<double>(i);
}

}  // namespace

BENCHMARK(ControlStep)->Arg(30)->Arg(100)->Arg(300)->Unit(benchmark::kMicrosecond);
BENCHMARK(ControlStepDiffeomorphic)->Arg(30)->Arg(100)->Arg(300)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
