#include "bench_safety.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>

#include "mission_run.hpp"

namespace saegt::cli {

using core::CellIndex;
using core::Vec2;
using nlohmann::json;

scenario::Scenario random_safety_scenario(std::uint64_t seed, double lipschitz_scale) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  scenario::Scenario s;
  s.name = "safety_trial_" + std::to_string(seed);
  s.seed = seed;
  s.grid.nx = s.grid.ny = 40;
  s.grid.resolution = 0.25;
  const core::Grid grid(s.grid);
  const double h = 1000.0;
  std::vector<sim::FeatureField::Bump> bumps;
  auto U = [&](double a, double b) { return a + (b - a) * u01(rng); };
  for (int i = 0; i < 5; ++i) bumps.push_back({{U(0, 10), U(0, 10)}, U(-1100, -500), U(0.8, 1.6)});
  for (int i = 0; i < 3; ++i) bumps.push_back({{U(0, 10), U(0, 10)}, U(0, 300), U(0.8, 1.6)});
  auto field = std::make_shared<sim::FeatureField>(
      1500.0, bumps, std::vector<sim::FeatureField::Ridge>{}, sim::Rect{{0, 0}, {10, 10}});
  s.terrain = field;
  // Start: a random cell whose surroundings (0.5 m) are comfortably safe.
  std::vector<CellIndex> starts;
  for (CellIndex k = 0; k < grid.size(); ++k) {
    bool ok = true;
    for (int dy = -2; dy <= 2 && ok; ++dy) {
      for (int dx = -2; dx <= 2 && ok; ++dx) {
        ok = field->value(grid.centre(k) + Vec2{dx * 0.25, dy * 0.25}) >= h + 300;
      }
    }
    if (ok) starts.push_back(k);
  }
  const CellIndex start = starts.empty() ? 0 : starts[rng() % starts.size()];
  s.scout_start = grid.centre(start);
  // Goal: a cell of the start's truly safe 4-connected component, >= 5 m away, f >= h + 100.
  std::vector<std::uint8_t> seen(static_cast<std::size_t>(grid.size()), 0);
  std::vector<CellIndex> stack{start}, far;
  seen[start] = 1;
  while (!stack.empty()) {
    const CellIndex k = stack.back();
    stack.pop_back();
    if ((grid.centre(k) - s.scout_start).norm() >= 5.0 && field->value(grid.centre(k)) >= h + 100) {
      far.push_back(k);
    }
    const int nb[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
    for (const auto& d : nb) {
      const int jx = grid.ix(k) + d[0], jy = grid.iy(k) + d[1];
      if (!grid.in_bounds(jx, jy)) continue;
      const CellIndex j = grid.index(jx, jy);
      if (!seen[j] && field->value(grid.centre(j)) >= h) {
        seen[j] = 1;
        stack.push_back(j);
      }
    }
  }
  explore::ExplorerParams& ep = s.scout.explorer;
  if (!far.empty()) ep.goal = grid.centre(far[rng() % far.size()]);
  ep.safety.beta = 9.0;
  ep.safety.h = h;
  ep.safety.lipschitz = lipschitz_scale * field->lipschitz_bound();
  ep.n_frontier = 10;
  ep.gp.kernel.sigma_f = 500.0;
  ep.gp.kernel.lengthscale = 1.0;
  ep.gp.kernel.sigma_noise = 20.0;
  ep.gp.kernel.prior_mean = 1500.0;
  s.sensor_noise = 20.0;
  s.initial_safe_radius = 0.3;
  for (CellIndex k = 0; k < grid.size(); ++k) {
    if ((grid.centre(k) - s.scout_start).norm() <= s.initial_safe_radius)
      s.initial_safe.push_back(k);
  }
  s.bootstrap_measurements = 8;
  s.scout.speed = 0.5;
  s.scout.max_iterations = 300;
  s.scout.goal_tolerance = 0.05;
  s.control_dt = 0.1;
  s.pass.reached_goal = ep.goal.has_value();
  return s;
}

json run_safety_bench(const SafetyBenchOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  json runs = json::array();
  long reached = 0, with_unsafe = 0, unsafe_total = 0, false_safe_total = 0, uncert_total = 0;
  long with_goal = 0;
  std::vector<double> iterations;
  for (int i = 0; i < o.trials; ++i) {
    const scenario::Scenario s =
        random_safety_scenario(o.seed + static_cast<std::uint64_t>(i), o.lipschitz_scale);
    MissionOptions mo;
    const MissionResult r = run_mission(s, mo);
    const json& m = r.metrics;
    const long unsafe = m["unsafe_steps"].get<long>();
    reached += m["reached_goal"].get<bool>();
    with_goal += s.scout.explorer.goal.has_value();
    with_unsafe += unsafe > 0;
    unsafe_total += unsafe;
    false_safe_total += m["false_safe_cells"].get<long>();
    uncert_total += m["uncertified_steps"].get<long>();
    iterations.push_back(m["iterations"].get<double>());
    runs.push_back({{"seed", s.seed},
                    {"outcome", m["outcome"]},
                    {"iterations", m["iterations"]},
                    {"unsafe_steps", unsafe},
                    {"false_safe_cells", m["false_safe_cells"]},
                    {"certified_fraction", m["certified_fraction"]}});
  }
  std::sort(iterations.begin(), iterations.end());
  const double median = iterations.empty() ? 0.0 : iterations[iterations.size() / 2];
  return {
      {"trials", o.trials},
      {"trials_with_goal", with_goal},
      {"reached", reached},
      {"runs_with_unsafe", with_unsafe},
      {"unsafe_steps_total", unsafe_total},
      {"false_safe_cells_total", false_safe_total},
      {"uncertified_steps_total", uncert_total},
      {"iterations", {{"median", median}, {"max", iterations.empty() ? 0.0 : iterations.back()}}},
      {"lipschitz_scale", o.lipschitz_scale},
      {"beta", 9.0},
      {"seed", o.seed},
      {"wall_time_s", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()},
      {"runs", std::move(runs)}};
}

}  // namespace saegt::cli
