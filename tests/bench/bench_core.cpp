// bench_core: one full SAEGT iteration (add a measurement, update the GP, intervals, S, G,
// subgoal) on an nx-by-nx grid after t measurements taken along a random walk.
//
//   ScoutIteration/<nx>/<t>/<lengthscale_cells>/<terrain>
//
// Setup (not timed): a smooth random terrain (values around 1, one Gaussian bump per 20000 cells,
// at least 4; terrain 0 "rough": amplitude -1.2..0.5, width 4-12 lengthscales (lengthscale capped
// at 10 cells), with unsafe hollows the walk crosses, which stop the certificate from following
// it; terrain 1 "gentle": amplitude -0.15..0.15, width 8-24 lengthscales, safe everywhere, so the
// certificate follows the whole walk: the case with about 10^6 certified cells);
// h = 0.3; L = 1.5 x the terrain's largest gradient; sigma_f 1, sigma_noise 0.05, prior mean 1,
// beta 9, n_frontier 10, goal near the far corner), S_0 a disc of radius 3 cells around the
// cell nearest the centre with f >= 0.9, where the scout starts a persistent random walk (1.5 cells
// per step, heading noise N(0, 0.3 rad), reflected at the border), measuring at every footstep and
// running Algorithm 1 step by step for t measurements. Timed: the next 200 iterations of the same
// walk (observe + advance), each timed alone; counters give the median and p95 per iteration, the
// work done (cells changed, retained weights) and the process's peak resident memory.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <random>
#include <vector>

#include "saegt/core/grid.hpp"
#include "saegt/explore/explorer.hpp"

namespace {

using saegt::core::CellIndex;
using saegt::core::Grid;
using saegt::core::GridParams;
using saegt::core::Vec2;

struct Terrain {
  std::vector<std::array<double, 4>> bumps;  // x, y, amplitude, width
  /// max |grad f| over the cell centres of an n-by-n grid (central differences).
  double max_gradient(int n) const {
    double g = 0.0;
    const double e = 1e-3;
    for (int iy = 0; iy < n; ++iy) {
      for (int ix = 0; ix < n; ++ix) {
        const Vec2 c{ix + 0.5, iy + 0.5};
        const double gx = ((*this)({c.x + e, c.y}) - (*this)({c.x - e, c.y})) / (2 * e);
        const double gy = ((*this)({c.x, c.y + e}) - (*this)({c.x, c.y - e})) / (2 * e);
        g = std::max(g, std::hypot(gx, gy));
      }
    }
    return g;
  }
  double operator()(Vec2 p) const {
    double v = 1.0;
    for (const auto& b : bumps) {
      const double d2 = (p.x - b[0]) * (p.x - b[0]) + (p.y - b[1]) * (p.y - b[1]);
      v += b[2] * std::exp(-d2 / (2 * b[3] * b[3]));
    }
    return v;
  }
};

class Walker {
 public:
  Walker(double size, Vec2 start, std::uint64_t seed) : size_(size), rng_(seed), p_(start) {}
  /// Next footstep of a persistent random walk: 1.5 cells, heading noise N(0, 0.3 rad).
  Vec2 next() {
    heading_ += turn_(rng_);
    Vec2 q{p_.x + 1.5 * std::cos(heading_), p_.y + 1.5 * std::sin(heading_)};
    if (q.x < 0.01 || q.x > size_ - 0.01) {
      heading_ = M_PI - heading_;
      q.x = std::clamp(q.x < 0.01 ? -q.x : 2 * size_ - q.x, 0.01, size_ - 0.01);
    }
    if (q.y < 0.01 || q.y > size_ - 0.01) {
      heading_ = -heading_;
      q.y = std::clamp(q.y < 0.01 ? -q.y : 2 * size_ - q.y, 0.01, size_ - 0.01);
    }
    p_ = q;
    return p_;
  }

 private:
  double size_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> turn_{0.0, 0.3};
  Vec2 p_;
  double heading_ = 0.7;
};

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

  GridParams gp;
  gp.nx = gp.ny = nx;
  gp.resolution = 1.0;
  const Grid grid(gp);
  std::mt19937_64 rng(42);
  Terrain terrain;
  std::uniform_real_distribution<double> upos(0.0, nx);
  std::uniform_real_distribution<double> uamp(gentle ? -0.15 : -1.2, gentle ? 0.15 : 0.5);
  std::uniform_real_distribution<double> uwid(gentle ? 8.0 : 4.0, gentle ? 24.0 : 12.0);
  const int n_bumps = std::max(4, nx * nx / 20000);
  for (int i = 0; i < n_bumps; ++i) {
    terrain.bumps.push_back({upos(rng), upos(rng), uamp(rng), uwid(rng) * std::min(ell, 10.0)});
  }

  saegt::explore::ExplorerParams p;
  p.gp.kernel.sigma_f = 1.0;
  p.gp.kernel.lengthscale = ell;
  p.gp.kernel.sigma_noise = 0.05;
  p.gp.kernel.prior_mean = 1.0;
  p.safety.beta = 9.0;
  p.safety.lipschitz = 1.5 * terrain.max_gradient(nx);  // a margin of 1.5 on the true bound
  p.safety.h = 0.3;
  p.goal = Vec2{0.9 * nx, 0.9 * nx};
  p.n_frontier = 10;
  // Start at the cell nearest the centre whose terrain is comfortably safe (f >= 0.9).
  Vec2 start{nx / 2.0, nx / 2.0};
  double best = 1e300;
  for (CellIndex k = 0; k < grid.size(); ++k) {
    const double d = (grid.centre(k) - Vec2{nx / 2.0, nx / 2.0}).norm();
    if (d < best && terrain(grid.centre(k)) >= 0.9) {
      best = d;
      start = grid.centre(k);
    }
  }
  std::vector<CellIndex> s0;
  for (CellIndex k = 0; k < grid.size(); ++k) {
    if ((grid.centre(k) - start).norm() <= 3.0) s0.push_back(k);
  }
  saegt::explore::Explorer ex(grid, p, s0);
  Walker walker(nx, start, 7);
  std::normal_distribution<double> noise(0.0, 0.05);
  auto iteration = [&]() {
    const Vec2 x = walker.next();
    ex.observe({{x, terrain(x) + noise(rng)}});
    ex.advance();
  };
  ex.advance();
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
