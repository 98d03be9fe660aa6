#include "bench_safety.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <random>

#include "mission_run.hpp"
#include "saegt/core/error.hpp"

namespace saegt::cli {

using core::CellIndex;
using core::Vec2;
using nlohmann::json;

scenario::Scenario random_safety_scenario(std::uint64_t seed, double lipschitz_scale, int scouts) {
  SAEGT_THROW_UNLESS(scouts >= 1 && scouts <= 8, "--scouts", std::to_string(scouts),
                     "an integer in [1, 8]");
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
  // A fleet: further starts near the first, drawn after everything one scout uses (the same
  // terrain, start and goal for the same seed).
  std::mt19937_64 fleet_rng(seed ^ 0x5bd1e995ULL);
  std::vector<Vec2> fleet_starts{s.scout_start};
  for (int i = 1; i < scouts; ++i) {
    std::vector<CellIndex> near;
    for (CellIndex k : starts) {
      const Vec2 c = grid.centre(k);
      bool ok = (c - s.scout_start).norm() <= 3.0 && seen[k];
      for (const Vec2& o : fleet_starts) ok = ok && (c - o).norm() >= 0.75;
      if (ok) near.push_back(k);
    }
    if (near.empty()) break;
    scenario::FleetScout f;
    f.id = "scout" + std::to_string(i + 1);
    f.start = grid.centre(near[fleet_rng() % near.size()]);
    if (!far.empty()) f.params.explorer.goal = grid.centre(far[fleet_rng() % far.size()]);
    fleet_starts.push_back(f.start);
    s.more_scouts.push_back(std::move(f));
  }
  if (!s.more_scouts.empty()) {
    s.scout_id = "scout1";
    s.landing_sites = fleet_starts;
  }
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
    for (const Vec2& c : fleet_starts) {
      if ((grid.centre(k) - c).norm() <= s.initial_safe_radius) {
        s.initial_safe.push_back(k);
        break;
      }
    }
  }
  s.bootstrap_measurements = 8;
  s.scout.speed = 0.5;
  s.scout.max_iterations = 300;
  s.scout.goal_tolerance = 0.05;
  s.control_dt = 0.1;
  s.pass.reached_goal = ep.goal.has_value();
  for (scenario::FleetScout& f : s.more_scouts) {  // every parameter but start and goal shared
    scenario::FleetScout g = f;
    g.params = s.scout;
    g.params.explorer.goal = f.params.explorer.goal;
    f = std::move(g);
  }
  return s;
}

json run_safety_bench(const SafetyBenchOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  json runs = json::array();
  long reached = 0, with_unsafe = 0, unsafe_total = 0, false_safe_total = 0, uncert_total = 0;
  long contacts_total = 0, scouts_total = 0, scout_goals = 0, scout_goals_reached = 0;
  long with_goal = 0;
  std::vector<double> iterations;
  for (int i = 0; i < o.trials; ++i) {
    const scenario::Scenario s =
        random_safety_scenario(o.seed + static_cast<std::uint64_t>(i), o.lipschitz_scale, o.scouts);
    scouts_total += static_cast<long>(s.scout_count());
    MissionOptions mo;
    if (!o.keep_dir.empty()) {
      mo.out_dir =
          (std::filesystem::path(o.keep_dir) / ("seed_" + std::to_string(s.seed))).string();
    }
    const MissionResult r = run_mission(s, mo);
    const json& m = r.metrics;
    const long unsafe = m["unsafe_steps"].get<long>();
    reached += m["reached_goal"].get<bool>();
    with_goal += s.scout.explorer.goal.has_value();
    with_unsafe += unsafe > 0;
    unsafe_total += unsafe;
    false_safe_total += m["false_safe_cells"].get<long>();
    uncert_total += m["uncertified_steps"].get<long>();
    contacts_total += m["contacts"].get<long>();
    long run_goals = 0, run_reached = 0;
    for (const json& sc : m["scouts"]) {
      run_goals += sc["has_goal"].get<bool>();
      run_reached += sc["has_goal"].get<bool>() && sc["reached_goal"].get<bool>();
    }
    scout_goals += run_goals;
    scout_goals_reached += run_reached;
    iterations.push_back(m["iterations"].get<double>());
    runs.push_back({{"seed", s.seed},
                    {"outcome", m["outcome"]},
                    {"iterations", m["iterations"]},
                    {"scouts", s.scout_count()},
                    {"scout_goals_reached", run_reached},
                    {"unsafe_steps", unsafe},
                    {"uncertified_steps", m["uncertified_steps"]},
                    {"contacts", m["contacts"]},
                    {"false_safe_cells", m["false_safe_cells"]},
                    {"certified_fraction", m["certified_fraction"]}});
  }
  std::sort(iterations.begin(), iterations.end());
  const double median = iterations.empty() ? 0.0 : iterations[iterations.size() / 2];
  return {
      {"trials", o.trials},
      {"scouts", o.scouts},
      {"scouts_total", scouts_total},
      {"contacts_total", contacts_total},
      {"scout_goals", scout_goals},
      {"scout_goals_reached", scout_goals_reached},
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
