// bench_core: one full SAEGT iteration (add a measurement, update the GP, intervals, S, G,
// subgoal) on an nx-by-nx grid after t measurements taken along a random walk.
//
//   ScoutIteration/<nx>/<t>/<lengthscale_cells>/<terrain>
//
// Setup (not timed): the walk of scout_walk.hpp (its terrain 0 "rough" or 1 "gentle"), running
// Algorithm 1 step by step for t measurements. Timed: the next 200 iterations of the same
// walk (observe + advance), each timed alone; counters give the median and p95 per iteration, the
// work done (cells changed, retained weights) and the process's peak resident memory.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <vector>

#include "scout_walk.hpp"

namespace {

double peak_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

void ScoutIteration(benchmark::State& state) {
  const int nx = static_cast<int>(state.range(0));
  const int t = static_cast<int>(state.range(1));
  const double ell = static_cast<double>(state.range(2));  // resolution 1 m: cells = metres
  const bool gentle = state.range(3) == 1;

  saegt::bench::ScoutWalk walk(nx, ell, gentle);
  const saegt::explore::Explorer& ex = walk.explorer();
  auto iteration = [&]() { walk.iteration(); };
  for (int i = 0; i < t; ++i) iteration();

  std::vector<double> times;
  double cells = 0, weights = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    iteration();
    const auto t1 = std::chrono::steady_clock::now();
    const double dt = std::chrono::duration<double>(t1 - t0).count();
    state.SetIterationTime(dt);
    times.push_back(dt);
    cells += static_cast<double>(ex.gp().last_update().cells_changed);
    weights += static_cast<double>(ex.gp().last_update().weights);
  }
  std::sort(times.begin(), times.end());
  const auto n = static_cast<double>(times.size());
  state.counters["median_ms"] = 1e3 * times[times.size() / 2];
  state.counters["p95_ms"] =
      1e3 * times[std::min(times.size() - 1, static_cast<std::size_t>(0.95 * n))];
  state.counters["cells_changed"] = cells / n;
  state.counters["weights"] = weights / n;
  state.counters["safe_cells"] = static_cast<double>(ex.safety().safe_count());
  state.counters["frontier"] = static_cast<double>(ex.safety().frontier_count());
  state.counters["L_nnz"] = static_cast<double>(ex.gp().factor_nonzeros());
  state.counters["peak_rss_MB"] = peak_rss_mb();
}

}  // namespace

BENCHMARK(ScoutIteration)
    ->Args({100, 200, 5, 0})
    ->Args({200, 1000, 5, 0})
    ->Args({500, 2000, 5, 0})
    ->Args({1000, 5000, 5, 0})
    ->Args({200, 1000, 30, 0})
    ->Args({1000, 5000, 30, 0})
    ->Args({2000, 20000, 5, 0})  // issue 17: 4 x 10^6 cells, 20 000 measurements
    ->Args({2000, 20000, 5, 1})  // issue 17: the same, about 10^6 certified cells
    ->Iterations(200)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
