#include "saegt/explore/explorer.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <random>
#include <set>

#include "reference_saegt.hpp"
#include "saegt/core/error.hpp"
#include "test_util.hpp"

namespace saegt::explore {
namespace {

using core::CellIndex;
using core::Vec2;

// A random small case: terrain of Gaussian bumps, L from its largest gradient, S_0 a few cells
// around a comfortably safe start, measurements along a walk (some steps are batches, some sit
// exactly on cell centres, some steps are empty).
test::ReferenceCase random_case(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> side(6, 22);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  test::ReferenceCase c;
  c.grid.nx = side(rng);
  c.grid.ny = side(rng);
  const double res_choices[] = {0.25, 0.5, 1.0, 0.3};
  c.grid.resolution = res_choices[rng() % 4];
  c.grid.origin = {(u01(rng) - 0.5) * 10, (u01(rng) - 0.5) * 10};
  const core::Grid grid(c.grid);
  const test::BumpTerrain terrain = test::BumpTerrain::random(rng, grid, 3);
  c.sigma_f = 0.5 + u01(rng);
  c.lengthscale = c.grid.resolution * (0.8 + 4 * u01(rng));
  c.sigma_noise = 0.01 + 0.2 * u01(rng);
  c.prior_mean = u01(rng) < 0.5 ? 0.0 : 1.0;
  c.jitter = u01(rng) < 0.2 ? 1e-6 : 0.0;
  const double betas[] = {1.0, 2.0, 3.0, 4.0, 9.0};
  c.beta = betas[rng() % 5];
  c.h = 0.2 + 0.2 * u01(rng);
  double gmax = 0.0;
  for (CellIndex k = 0; k < grid.size(); ++k) {
    const Vec2 p = grid.centre(k);
    const double e = 1e-4;
    gmax = std::max(gmax, std::hypot(terrain({p.x + e, p.y}) - terrain({p.x - e, p.y}),
                                     terrain({p.x, p.y + e}) - terrain({p.x, p.y - e})) /
                              (2 * e));
  }
  c.L = (1.1 + u01(rng)) * std::max(gmax, 0.05);
  c.n_frontier = 1 + static_cast<int>(rng() % 8);
  if (u01(rng) < 0.7) {
    c.goal = Vec2{grid.origin().x + u01(rng) * (grid.x_max() - grid.origin().x),
                  grid.origin().y + u01(rng) * (grid.y_max() - grid.origin().y)};
  }
  // Start: the safest cell.
  CellIndex start = 0;
  for (CellIndex k = 0; k < grid.size(); ++k) {
    if (terrain(grid.centre(k)) > terrain(grid.centre(start))) start = k;
  }
  c.initial_safe.push_back(start);
  for (int d : {-1, 1}) {
    const int ix = grid.ix(start) + d, iy = grid.iy(start) + d;
    if (grid.in_bounds(ix, grid.iy(start)))
      c.initial_safe.push_back(grid.index(ix, grid.iy(start)));
    if (grid.in_bounds(grid.ix(start), iy))
      c.initial_safe.push_back(grid.index(grid.ix(start), iy));
  }
  c.initial_safe.push_back(start);  // a duplicate is allowed
  const int T = 5 + static_cast<int>(rng() % 30);
  const auto walk =
      test::random_walk(rng, grid, grid.centre(start), 3 * T, c.grid.resolution * 0.8);
  std::normal_distribution<double> noise(0.0, c.sigma_noise);
  std::size_t w = 0;
  for (int t = 0; t < T; ++t) {
    const double kind = u01(rng);
    std::vector<gp::Measurement> batch;
    const int count = kind < 0.05 ? 0 : (kind < 0.25 ? 2 + static_cast<int>(rng() % 2) : 1);
    for (int i = 0; i < count; ++i) {
      Vec2 p = walk[w++ % walk.size()];
      if (u01(rng) < 0.2) p = grid.centre(*grid.cell_of(p));  // exactly on a cell centre
      batch.push_back({p, terrain(p) + noise(rng)});
    }
    c.steps.push_back(batch);
  }
  return c;
}

ExplorerParams params_of(const test::ReferenceCase& c) {
  ExplorerParams p;
  p.gp.kernel = {c.sigma_f, c.lengthscale, c.sigma_noise, c.prior_mean, c.jitter};
  p.safety.beta = c.beta;
  p.safety.beta_convention =
      c.sqrt_beta ? safety::BetaConvention::kSqrt : safety::BetaConvention::kLinear;
  p.safety.lipschitz = c.L;
  p.safety.h = c.h;
  p.safety.safe_update = c.closure ? safety::SafeUpdate::kClosure : safety::SafeUpdate::kOneHop;
  p.goal = c.goal;
  p.n_frontier = c.n_frontier;
  return p;
}

struct Mode {
  bool closure;
  bool sqrt_beta;
};

class AgreesWithBruteForce : public ::testing::TestWithParam<Mode> {};

TEST_P(AgreesWithBruteForce, OnSixtyRandomCases) {
  const Mode mode = GetParam();
  int ties = 0, grew = 0;
  for (std::uint64_t seed = 1; seed <= 60; ++seed) {
    test::ReferenceCase c = random_case(seed * 7919 + (mode.closure ? 1 : 0));
    c.closure = mode.closure;
    c.sqrt_beta = mode.sqrt_beta;
    SCOPED_TRACE("seed " + std::to_string(seed));
    const test::ReferenceResult ref = test::reference_replay(c);
    const core::Grid grid(c.grid);
    Explorer ex(grid, params_of(c), c.initial_safe);
    std::vector<StepSummary> steps;
    for (const auto& batch : c.steps) {
      ex.advance();
      steps.push_back(ex.last_step());
      ASSERT_TRUE(ex.observe(batch));
    }
    ex.advance();
    steps.push_back(ex.last_step());

    ASSERT_EQ(steps.size(), ref.history.size());
    for (std::size_t t = 0; t < steps.size(); ++t) {
      EXPECT_EQ(steps[t].n_safe, ref.history[t].n_safe) << "t=" << t + 1;
      EXPECT_EQ(steps[t].n_frontier, ref.history[t].n_frontier) << "t=" << t + 1;
      EXPECT_EQ(steps[t].n_empty_intersections, ref.history[t].n_empty) << "t=" << t + 1;
      ASSERT_EQ(steps[t].subgoal_index.has_value(), ref.history[t].subgoal.has_value());
      if (steps[t].subgoal_index) {
        const auto& acc = ref.history[t].acceptable;
        EXPECT_NE(std::find(acc.begin(), acc.end(), *steps[t].subgoal_index), acc.end())
            << "t=" << t + 1 << " got " << *steps[t].subgoal_index << " reference "
            << *ref.history[t].subgoal;
        ties += *steps[t].subgoal_index != *ref.history[t].subgoal;
      }
    }
    const double scale = std::max(1.0, c.sigma_f);
    for (CellIndex k = 0; k < grid.size(); ++k) {
      EXPECT_TRUE(test::close_rel(ex.gp().mean()[k], ref.mu[k], 1e-9, scale)) << "mu " << k;
      EXPECT_TRUE(test::close_rel(ex.gp().stddev(k), ref.sigma[k], 1e-9, scale)) << "sigma " << k;
      EXPECT_TRUE(test::close_rel(ex.safety().lower()[k], ref.lower[k], 1e-9, scale)) << k;
      EXPECT_TRUE(test::close_rel(ex.safety().upper()[k], ref.upper[k], 1e-9, scale)) << k;
      EXPECT_EQ(ex.safety().is_safe(k), ref.safe[k] != 0) << "safe " << k;
      EXPECT_EQ(ex.safety().is_frontier(k), ref.frontier[k] != 0) << "frontier " << k;
      EXPECT_EQ(ex.safety().expansion_count(k), ref.g[k]) << "g " << k;
    }
    grew += ref.history.back().n_safe > ref.history.front().n_safe;
  }
  // Most cases must exercise growth of S (else the comparison is weak); with beta used linearly
  // (a = beta up to 9) fewer cases grow.
  EXPECT_GE(grew, 30);
  RecordProperty("exact_width_ties", ties);
}

INSTANTIATE_TEST_SUITE_P(Modes, AgreesWithBruteForce,
                         ::testing::Values(Mode{false, true}, Mode{true, true}, Mode{false, false},
                                           Mode{true, false}),
                         [](const ::testing::TestParamInfo<Mode>& param_info) {
                           const Mode m = param_info.param;
                           return std::string(m.closure ? "closure" : "one_hop") + "_" +
                                  (m.sqrt_beta ? "sqrt" : "linear");
                         });

// Invariants of Algorithm 1 along random runs.
TEST(Explorer, InvariantsHoldAtEveryStep) {
  for (std::uint64_t seed = 100; seed < 130; ++seed) {
    test::ReferenceCase c = random_case(seed);
    c.closure = seed % 2 == 0;
    const core::Grid grid(c.grid);
    Explorer ex(grid, params_of(c), c.initial_safe);
    const double inf = std::numeric_limits<double>::infinity();
    std::vector<double> lo_prev(grid.size(), -inf), hi_prev(grid.size(), inf);
    std::vector<char> safe_prev(grid.size(), 0);
    auto check = [&]() {
      const auto& s = ex.safety();
      for (CellIndex k = 0; k < grid.size(); ++k) {
        ASSERT_GE(s.lower()[k], lo_prev[k]) << "l decreased at " << k;
        ASSERT_LE(s.upper()[k], hi_prev[k]) << "u increased at " << k;
        ASSERT_LE(s.lower()[k], s.upper()[k]) << "clamp keeps l <= u";
        ASSERT_TRUE(!safe_prev[k] || s.is_safe(k)) << "S shrank at " << k;
        ASSERT_TRUE(!s.in_initial_safe_set(k) || s.is_safe(k)) << "S_0 not in S_t at " << k;
        ASSERT_TRUE(!s.is_frontier(k) || s.is_safe(k)) << "G not in S at " << k;
        lo_prev[k] = s.lower()[k];
        hi_prev[k] = s.upper()[k];
        safe_prev[k] = s.is_safe(k);
      }
      ASSERT_TRUE(!ex.subgoal() || s.is_frontier(ex.subgoal()->index));
    };
    for (const auto& batch : c.steps) {
      ex.advance();
      check();
      ex.observe(batch);
    }
    ex.advance();
    check();
  }
}

TEST(Explorer, FirstStepKeepsS0AndUsesInfiniteUpperBounds) {
  const core::Grid grid = test::grid_of(5, 5, 1.0);
  ExplorerParams p;
  p.safety.h = 0.5;
  p.safety.lipschitz = 1.0;
  p.goal = Vec2{4.5, 4.5};
  p.n_frontier = 1;
  Explorer ex(grid, p, {12});
  const auto& sg = ex.advance();
  EXPECT_EQ(ex.safety().safe_count(), 1u);      // S_1 = S_0 (c_0 = R, l = h on S_0)
  EXPECT_EQ(ex.safety().frontier_count(), 1u);  // u = inf: S_0 can expand
  ASSERT_TRUE(sg.has_value());
  EXPECT_EQ(sg->index, 12);
  EXPECT_EQ(ex.safety().expansion_count(12), 24);
}

TEST(Explorer, NoFrontierMeansNoSubgoal) {
  const core::Grid grid = test::grid_of(3, 1, 1.0);
  ExplorerParams p;
  p.safety.h = 0.0;
  Explorer ex(grid, p, {0, 1, 2});  // S_0 = D: nothing to expand into
  EXPECT_FALSE(ex.advance().has_value());
  EXPECT_EQ(ex.safety().frontier_count(), 0u);
}

TEST(Explorer, SkipsAndCountsDegenerateMeasurements) {
  core::GridParams gp;
  gp.nx = 4;
  gp.ny = 4;
  const core::Grid grid(gp);
  ExplorerParams p;
  p.gp.kernel.sigma_noise = 0.0;
  Explorer ex(grid, p, {0});
  ex.advance();
  const ObserveResult r = ex.observe({{{0.5, 0.5}, 1.0}, {{0.5, 0.5}, 1.1}});
  EXPECT_FALSE(r);
  EXPECT_EQ(r.added, 1u);
  EXPECT_EQ(*r.degenerate_index, 1u);
  EXPECT_EQ(ex.skipped_measurements(), 1u);
}

TEST(Explorer, InitialSafePointsOutsideTheGridAreRejected) {
  core::GridParams gp;
  gp.nx = 4;
  gp.ny = 4;
  gp.origin = {1.0, 1.0};
  const core::Grid grid(gp);
  EXPECT_EQ(Explorer::cells_of_points(grid, {{1.5, 2.5}}), std::vector<CellIndex>{4});
  try {
    Explorer::cells_of_points(grid, {{1.5, 2.5}, {0.5, 2.5}});
    FAIL();
  } catch (const core::ConfigError& e) {
    EXPECT_EQ(e.key(), "initial_safe[1]");
  }
}

}  // namespace
}  // namespace saegt::explore

namespace saegt::explore {
namespace {

// A fleet scout's subgoal away from the others' claims, against a brute force over G_t: with a
// goal, the n nearest unclaimed frontier cells and the widest of them (earlier on ties);
// goal-free, the widest unclaimed cell (lowest index on ties). No claims: the exact subgoal.
TEST(Explorer, SubgoalAwayFromClaimsAgreesWithBruteForce) {
  long compared = 0, differed = 0;
  for (std::uint64_t seed = 200; seed < 240; ++seed) {
    test::ReferenceCase c = random_case(seed);
    const core::Grid grid(c.grid);
    ExplorerParams p = params_of(c);
    if (seed % 3 == 0) p.goal.reset();
    Explorer ex(grid, p, c.initial_safe);
    std::mt19937_64 rng(seed);
    for (const auto& batch : c.steps) {
      ex.advance();
      ex.observe(batch);
    }
    ex.advance();
    const auto& s = ex.safety();
    const std::vector<CellIndex> g = s.frontier_cells();
    if (g.empty()) continue;
    EXPECT_EQ(ex.subgoal_unclaimed({}, 1.0)->index, ex.subgoal()->index);
    std::vector<Vec2> claimed;
    for (int i = 0; i < 3; ++i) claimed.push_back(grid.centre(g[rng() % g.size()]));
    const double spacing = static_cast<double>(seed % 4) * 0.5 * grid.resolution();
    const auto is_claimed = [&](CellIndex k) {
      for (const Vec2& q : claimed) {
        if ((grid.centre(k) - q).norm() <= spacing) return true;
      }
      return false;
    };
    std::vector<std::pair<double, CellIndex>> order;
    for (CellIndex k : g) {
      if (is_claimed(k)) continue;
      const Vec2 x = grid.centre(k);
      order.push_back({p.goal ? std::hypot(x.x - p.goal->x, x.y - p.goal->y) : 0.0, k});
    }
    std::sort(order.begin(), order.end());
    const auto got = ex.subgoal_unclaimed(claimed, spacing);
    ASSERT_TRUE(got.has_value());
    if (order.empty()) {  // everything claimed: the exact subgoal
      EXPECT_EQ(got->index, ex.subgoal()->index);
      continue;
    }
    const std::size_t n =
        p.goal ? std::min<std::size_t>(static_cast<std::size_t>(p.n_frontier), order.size())
               : order.size();
    std::size_t best = 0;
    for (std::size_t i = 1; i < n; ++i) {
      if (s.width(order[i].second) > s.width(order[best].second)) best = i;
    }
    EXPECT_EQ(got->index, order[best].second) << "seed " << seed;
    EXPECT_FALSE(is_claimed(got->index));
    ++compared;
    differed += got->index != ex.subgoal()->index;
  }
  EXPECT_GT(compared, 20);
  EXPECT_GT(differed, 5);  // the claims did change the choice in many cases
}

}  // namespace
}  // namespace saegt::explore
