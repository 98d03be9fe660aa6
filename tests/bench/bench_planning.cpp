// bench_planning: the rover's global planner on certified-looking regions of 100, 500 and 2000
// vertices (R², point footprint).
//
//   Planning/<planner>/<vertices>   one plan per iteration within the planner's budget (0.5 s);
//                                   `default` is the planner the rover uses by default.
//   ShortestPath/<vertices>         the exact planner alone; counters expanded, checks.
//   ReedsShepp/rover_escort/<planner>/<radius_cm>  a plan with a turning radius (in cm; the exact
//                                   planner's forward-only tangent path, or BIT* with Reeds-Shepp
//                                   curves, 0.2 s budget) for the rover of
//                                   config/scenarios/rover_escort.yaml on the certified polygon of
//                                   that mission's final certificate (run in process first);
//                                   counters: success, solve_s, length_m and r2_ratio = length /
//                                   the R² optimum (the exact planner, same region and footprint).
//
// Counters: length_ratio (mean path length / exact shortest path), worst_ratio, success (share
// of exact solutions), solve_s (mean wall time).
//
// Region (setup, not timed): a star-shaped outer ring around (50, 50) (radius 40 + 8 sin 5θ with
// jitter; 60 % of the vertices) and six round holes (radius 4-5 with jitter; the other 40 %), one
// in the middle and two more on the straight line from start (22, 50) to goal (78, 50), so the
// path must weave between holes. The footprint
// radius is 0 so that the exact optimum is a visibility-graph path: Dijkstra over start, goal and
// the region's vertices (each nudged 1e-6 m into the free space), an edge wherever the segment
// keeps 1e-9 m from the boundary (checked with FootprintRegion). The planners' footprint is 0 too.
#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <memory>
#include <queue>
#include <random>

#include "mission_run.hpp"
#include "saegt/planning/global_planner.hpp"
#include "saegt/planning/shortest_path.hpp"
#include "scenario.hpp"

namespace {

using saegt::core::Vec2;
using saegt::geometry::PolygonWithHoles;
using saegt::geometry::Ring;
namespace planning = saegt::planning;

struct Problem {
  std::shared_ptr<const planning::FootprintRegion> region;
  Vec2 start{22.0, 50.0}, goal{78.0, 50.0};
  double optimum = 0.0;
};

PolygonWithHoles make_region(int vertices) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> jitter(-1.0, 1.0);
  PolygonWithHoles p;
  const int n_outer = static_cast<int>(0.6 * vertices);
  for (int i = 0; i < n_outer; ++i) {
    const double a = 2 * M_PI * i / n_outer;
    const double r = 40.0 + 8.0 * std::sin(5 * a) + 1.5 * jitter(rng);
    p.outer.push_back({50.0 + r * std::cos(a), 50.0 + r * std::sin(a)});
  }
  const int n_hole = (vertices - n_outer) / 6;
  const std::vector<std::pair<Vec2, double>> holes = {{{50, 50}, 5.0}, {{36, 47}, 4.0},
                                                      {{64, 53}, 4.0}, {{50, 65}, 4.0},
                                                      {{50, 35}, 4.0}, {{30, 60}, 4.0}};
  for (const auto& [centre, radius] : holes) {
    Ring ring;
    for (int i = 0; i < n_hole; ++i) {  // clockwise
      const double a = -2 * M_PI * i / n_hole;
      const double r = radius + 0.3 * jitter(rng);
      ring.push_back({centre.x + r * std::cos(a), centre.y + r * std::sin(a)});
    }
    p.holes.push_back(ring);
  }
  return p;
}

// Nudges a ring vertex 1e-6 m along the inward bisector of the free space.
Vec2 nudge(const Ring& r, std::size_t i, const planning::FootprintRegion& region) {
  const Vec2 prev = r[(i + r.size() - 1) % r.size()], v = r[i], next = r[(i + 1) % r.size()];
  Vec2 d = (prev - v) * (1.0 / (prev - v).norm()) + (next - v) * (1.0 / (next - v).norm());
  if (d.norm() < 1e-12) d = {-(next - v).y, (next - v).x};
  d = d * (1e-6 / d.norm());
  return region.polygon_of(v + d) >= 0 ? v + d : v - d;
}

double exact_shortest(const PolygonWithHoles& poly, Vec2 s, Vec2 g) {
  planning::FootprintParams fp;
  fp.radius = 1e-9;
  const planning::FootprintRegion vis({poly}, fp);
  std::vector<Vec2> nodes{s, g};
  auto add_ring = [&](const Ring& r) {
    for (std::size_t i = 0; i < r.size(); ++i) nodes.push_back(nudge(r, i, vis));
  };
  add_ring(poly.outer);
  for (const auto& h : poly.holes) add_ring(h);
  const std::size_t n = nodes.size();
  std::vector<double> dist(n, std::numeric_limits<double>::infinity());
  std::vector<char> done(n, 0);
  dist[0] = 0.0;
  for (std::size_t it = 0; it < n; ++it) {  // dense Dijkstra, edges checked lazily
    std::size_t u = n;
    for (std::size_t k = 0; k < n; ++k) {
      if (!done[k] && (u == n || dist[k] < dist[u])) u = k;
    }
    if (u == n || !std::isfinite(dist[u])) break;
    if (u == 1) return dist[1];
    done[u] = 1;
    for (std::size_t v = 0; v < n; ++v) {
      if (done[v]) continue;
      const double w = (nodes[v] - nodes[u]).norm();
      if (dist[u] + w >= dist[v]) continue;
      if (vis.contains_capsule(nodes[u], nodes[v])) dist[v] = dist[u] + w;
    }
  }
  return dist[1];
}

const Problem& problem(int vertices) {
  static std::map<int, Problem> cache;
  auto it = cache.find(vertices);
  if (it != cache.end()) return it->second;
  Problem p;
  const PolygonWithHoles poly = make_region(vertices);
  planning::FootprintParams fp;
  fp.radius = 0.0;
  p.region = std::make_shared<const planning::FootprintRegion>(std::vector{poly}, fp);
  p.optimum = exact_shortest(poly, p.start, p.goal);
  return cache.emplace(vertices, std::move(p)).first->second;
}

void Planning(benchmark::State& state, planning::PlannerKind kind) {
  const Problem& pr = problem(static_cast<int>(state.range(0)));
  planning::PlannerParams pp;
  pp.planner = kind;
  pp.time_budget_s = 0.5;
  planning::GlobalPlanner planner(pp);
  double sum_ratio = 0.0, worst = 0.0, solve = 0.0;
  int ok = 0, runs = 0;
  for (auto _ : state) {
    const auto r = planner.plan(pr.region, {{pr.start, 0.0}, {pr.goal, 0.0}});
    ++runs;
    solve += r.solve_time_s;
    if (!r) continue;
    ++ok;
    const double ratio = r.length / pr.optimum;
    sum_ratio += ratio;
    worst = std::max(worst, ratio);
  }
  state.counters["length_ratio"] = ok > 0 ? sum_ratio / ok : 0.0;
  state.counters["worst_ratio"] = worst;
  state.counters["success"] = runs > 0 ? static_cast<double>(ok) / runs : 0.0;
  state.counters["solve_s"] = runs > 0 ? solve / runs : 0.0;
  state.counters["optimum_m"] = pr.optimum;
  state.counters["edges"] = static_cast<double>(pr.region->edge_count());
}

// The exact planner alone, with its search counters.
void ShortestPathBench(benchmark::State& state) {
  const Problem& pr = problem(static_cast<int>(state.range(0)));
  planning::ShortestPath sp;
  for (auto _ : state) {
    sp = planning::shortest_path(*pr.region, pr.start, pr.goal);
    benchmark::DoNotOptimize(sp.length);
  }
  state.counters["length_ratio"] = sp.found ? sp.length / pr.optimum : 0.0;
  state.counters["expanded"] = static_cast<double>(sp.expanded);
  state.counters["checks"] = static_cast<double>(sp.checks);
}
BENCHMARK(ShortestPathBench)
    ->Name("ShortestPath")
    ->Arg(100)
    ->Arg(500)
    ->Arg(2000)
    ->Unit(benchmark::kMillisecond);

struct Escort {
  std::shared_ptr<const planning::FootprintRegion> region;
  saegt::core::Pose2 start, goal;
  double r2_length = 0.0;
};

const Escort& escort() {
  static const Escort e = [] {
    Escort x;
    const auto s = saegt::scenario::load_scenario(std::string(SAEGT_SOURCE_DIR) +
                                                  "/config/scenarios/rover_escort.yaml");
    saegt::cli::MissionOptions o;
    const auto r = saegt::cli::run_mission(s, o);
    planning::FootprintParams fp;
    fp.radius = s.rover->radius + s.rover->margin;
    x.region = std::make_shared<const planning::FootprintRegion>(r.final_polygons, fp);
    x.start = {s.rover->start, s.rover->start_heading};
    x.goal = {s.rover->goal, 0.0};
    planning::PlannerParams pp;  // the exact planner: the R² optimum
    const auto best = planning::GlobalPlanner(pp).plan(x.region, {x.start, x.goal});
    x.r2_length = best ? best.length : 0.0;
    return x;
  }();
  return e;
}

void ReedsShepp(benchmark::State& state, planning::PlannerKind kind) {
  const Escort& e = escort();
  planning::PlannerParams pp;
  pp.planner = kind;
  pp.turning_radius = static_cast<double>(state.range(0)) / 100.0;
  pp.time_budget_s = 0.2;
  planning::GlobalPlanner planner(pp);
  int ok = 0, runs = 0;
  double len = 0.0, solve = 0.0;
  for (auto _ : state) {
    const auto r = planner.plan(e.region, {e.start, e.goal});
    ++runs;
    solve += r.solve_time_s;
    if (!r) continue;
    ++ok;
    len += r.length;
  }
  state.counters["success"] = runs > 0 ? static_cast<double>(ok) / runs : 0.0;
  state.counters["solve_s"] = runs > 0 ? solve / runs : 0.0;
  state.counters["length_m"] = ok > 0 ? len / ok : 0.0;
  state.counters["r2_length_m"] = e.r2_length;
  state.counters["r2_ratio"] = ok > 0 && e.r2_length > 0 ? len / ok / e.r2_length : 0.0;
}
BENCHMARK_CAPTURE(ReedsShepp, exact, planning::PlannerKind::kExact)
    ->Name("ReedsShepp/rover_escort/exact")
    ->Arg(30)
    ->Arg(60)
    ->Iterations(5)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(ReedsShepp, bit_star, planning::PlannerKind::kBITstar)
    ->Name("ReedsShepp/rover_escort/bit_star")
    ->Arg(30)
    ->Arg(60)
    ->Iterations(5)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void register_all() {
  const planning::PlannerParams defaults;
  std::vector<std::pair<std::string, planning::PlannerKind>> kinds = {
      {"default", defaults.planner},
      {"rrt_connect", planning::PlannerKind::kRRTConnect},
      {"rrt_star", planning::PlannerKind::kRRTstar},
      {"informed_rrt_star", planning::PlannerKind::kInformedRRTstar},
      {"prm_star", planning::PlannerKind::kPRMstar},
      {"bit_star", planning::PlannerKind::kBITstar},
      {"exact", planning::PlannerKind::kExact}};
  for (const auto& [name, kind] : kinds) {
    benchmark::RegisterBenchmark(("Planning/" + name).c_str(), Planning, kind)
        ->Arg(100)
        ->Arg(500)
        ->Arg(2000)
        ->Iterations(5)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
  }
}

}  // namespace

int main(int argc, char** argv) {
  register_all();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
