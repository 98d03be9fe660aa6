#include "saegt/safety/safe_set.hpp"

#include <gtest/gtest.h>

#include "saegt_test/grids.hpp"

#include <cmath>
#include <limits>
#include <random>

#include "saegt/core/error.hpp"

namespace saegt::safety {
namespace {

using core::CellIndex;
constexpr double kInf = std::numeric_limits<double>::infinity();

core::Grid grid_of(int nx, int ny, double res = 1.0) {
  return test::grid_of(nx, ny, res);
}

SafetyParams params(double L, double h, SafeUpdate mode = SafeUpdate::kOneHop) {
  SafetyParams p;
  p.lipschitz = L;
  p.h = h;
  p.safe_update = mode;
  return p;
}

TEST(Intervals, IntersectionAndClampFollowTheConvention) {
  SafetyMap m(grid_of(4, 1), params(1.0, 0.0), {0});
  m.begin_step();
  m.intersect(1, 0.2, 0.8);  // (-inf, inf) ∩ [0.2, 0.8]
  EXPECT_EQ(m.lower()[1], 0.2);
  EXPECT_EQ(m.upper()[1], 0.8);
  m.intersect(1, 0.5, 1.5);  // overlap
  EXPECT_EQ(m.lower()[1], 0.5);
  EXPECT_EQ(m.upper()[1], 0.8);
  EXPECT_EQ(m.empty_intersections(), 0u);
  m.intersect(1, 1.0, 2.0);  // above C: collapses to u
  EXPECT_EQ(m.lower()[1], 0.8);
  EXPECT_EQ(m.upper()[1], 0.8);
  EXPECT_EQ(m.empty_intersections(), 1u);
  m.intersect(1, 1.0, 2.0);  // the same c again is still empty (counted once per cell)
  EXPECT_EQ(m.empty_intersections(), 1u);
  m.intersect(2, -1.0, 1.0);
  m.intersect(2, -3.0, -2.0);  // below C: collapses to l
  EXPECT_EQ(m.lower()[2], -1.0);
  EXPECT_EQ(m.upper()[2], -1.0);
  EXPECT_EQ(m.empty_intersections(), 2u);
  m.intersect(1, 0.0, 0.9);  // non-empty again
  EXPECT_EQ(m.empty_intersections(), 1u);
  // S_0 starts at [h, inf).
  EXPECT_EQ(m.lower()[0], 0.0);
  EXPECT_EQ(m.upper()[0], kInf);
}

TEST(Intervals, NaiveModeAllowsCrossedBounds) {
  SafetyParams p = params(1.0, 0.0);
  p.empty_intersection = EmptyIntersection::kNaive;
  SafetyMap m(grid_of(2, 1), p, {0});
  m.begin_step();
  m.intersect(1, 0.2, 0.8);
  m.intersect(1, 1.0, 2.0);
  EXPECT_EQ(m.lower()[1], 1.0);
  EXPECT_EQ(m.upper()[1], 0.8);
  EXPECT_EQ(m.empty_intersections(), 1u);
}

TEST(SafeSet, OneHopPerStepAndClosureToFixpoint) {
  // A 1-D strip: l = 2 everywhere, L = 1, h = 1: each safe cell certifies its neighbours only.
  for (SafeUpdate mode : {SafeUpdate::kOneHop, SafeUpdate::kClosure}) {
    SafetyMap m(grid_of(10, 1), params(1.0, 1.0, mode), {0});
    m.begin_step();
    for (CellIndex k = 0; k < 10; ++k) m.intersect(k, 2.0, 3.0);
    m.update_safe_set();
    if (mode == SafeUpdate::kOneHop) {
      EXPECT_EQ(m.safe_count(), 2u);
      for (int step = 0; step < 3; ++step) {
        m.begin_step();
        m.update_safe_set();
      }
      EXPECT_EQ(m.safe_count(), 5u);
    } else {
      EXPECT_EQ(m.safe_count(), 10u);
    }
  }
}

TEST(SafeSet, CertifiedDiscIsNonStrictAndExact) {
  // l = 3, h = 1, L = 1, resolution 1: radius 2 exactly; distance sqrt(5) > 2 is excluded, 2 is in.
  SafetyMap m(grid_of(9, 9), params(1.0, 1.0), {40});
  m.begin_step();
  m.intersect(40, 3.0, 4.0);
  m.update_safe_set();
  const core::Grid g = grid_of(9, 9);
  for (CellIndex k = 0; k < 81; ++k) {
    EXPECT_EQ(m.is_safe(k), g.distance(40, k) <= 2.0) << k;
  }
  EXPECT_EQ(m.safe_count(), 13u);
}

TEST(SafeSet, ZeroLipschitzCertifiesTheWholeGrid) {
  SafetyMap m(grid_of(7, 5), params(0.0, 1.0), {3});
  m.begin_step();
  m.update_safe_set();
  EXPECT_EQ(m.safe_count(), 35u);
  m.update_frontier();
  EXPECT_EQ(m.frontier_count(), 0u);
}

// A tiny L makes the certified radius (l - h) / L far larger than any int: the whole grid, and no
// undefined double-to-int conversion on the way (found by fuzz_replay; the sanitizer job runs
// this test under UBSan, which reported the conversion before the fix).
TEST(SafeSet, TinyLipschitzConstantCertifiesTheWholeGridWithoutOverflow) {
  SafetyMap m(grid_of(7, 5), params(1e-300, 1.0), {17});
  m.begin_step();
  m.intersect(17, 2.0, 3.0);
  m.update_safe_set();
  EXPECT_EQ(m.safe_count(), 35u);
  m.update_frontier();
  EXPECT_EQ(m.frontier_count(), 0u);
}

// l = h exactly and a tiny L: the estimate (l - h) / L is 0, but l - L d rounds to l = h up to
// d of about 5e6, so pred holds far beyond it. The radius search stepped one q at a time, about
// 1e13 steps (found by fuzz_replay as a hang; a return to it fails this test by its ctest
// timeout). The painted cells are unchanged by the fix: rows within max_offset_cells (1 here),
// each as far as pred holds (the whole row): 2 rows of 6.
TEST(SafeSet, ZeroMarginOverATinyLipschitzConstantEndsAtOnce) {
  SafetyMap m(grid_of(6, 5, 1.5), params(5e-24, 0.3), {0});
  m.begin_step();
  m.intersect(0, 0.3, 1.0);
  m.update_safe_set();
  EXPECT_EQ(m.safe_count(), 12u);
}

TEST(SafeSet, SourceBelowThresholdCertifiesNothing) {
  SafetyMap m(grid_of(5, 5), params(1.0, 1.0), {12});
  m.begin_step();
  m.intersect(13, 5.0, 6.0);  // high l, but 13 is not in S
  m.update_safe_set();
  EXPECT_EQ(m.safe_count(), 1u);
}

// The incremental safe set and frontier against a brute force written from the definitions
// (Eq. 6-8), independent of the object's own queries: S_t from S_{t-1} and l_t, g_t counted
// over D \ S_t from u_t, G_t = {x in S_t : g_t(x) > 0}.
TEST(Frontier, IncrementalUpdatesMatchRecomputationOnRandomSequences) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  long frontier_cells = 0, new_safe = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const int nx = 5 + static_cast<int>(rng() % 25), ny = 5 + static_cast<int>(rng() % 25);
    const core::Grid g = grid_of(nx, ny, 0.5);
    const double L = trial % 7 == 0 ? 0.0 : 0.2 + u01(rng);
    const double h = 1.0;
    const SafeUpdate mode = trial % 2 ? SafeUpdate::kClosure : SafeUpdate::kOneHop;
    const CellIndex start = static_cast<CellIndex>(rng() % g.size());
    SafetyMap inc(g, params(L, h, mode), {start});
    // Intervals tighten over time around increasing "true" values.
    std::vector<double> truth(g.size());
    for (auto& v : truth) v = 0.5 + 1.5 * u01(rng);
    std::vector<bool> prev(static_cast<std::size_t>(g.size()), false);
    prev[start] = true;
    for (int step = 0; step < 25; ++step) {
      inc.begin_step();
      const int changes = step == 1 ? g.size() : static_cast<int>(rng() % 40);
      for (int i = 0; i < changes; ++i) {
        const CellIndex k = step == 1 ? i : static_cast<CellIndex>(rng() % g.size());
        const double half = 2.0 / (1 + step) + 0.1 * u01(rng);
        inc.intersect(k, truth[k] - half, truth[k] + half);
      }
      inc.update_safe_set();
      inc.update_frontier();
      const auto& l = inc.lower();
      const auto& u = inc.upper();
      // S_t: one hop from S_{t-1} (closure: repeated until nothing changes).
      std::vector<bool> expect = prev;
      for (bool grew = true; grew;) {
        grew = false;
        const std::vector<bool> sources = expect;
        for (CellIndex y = 0; y < g.size(); ++y) {
          if (expect[y]) continue;
          for (CellIndex x = 0; x < g.size(); ++x) {
            if (sources[x] && l[x] - L * g.distance(x, y) >= h) {
              expect[y] = true;
              grew = true;
              break;
            }
          }
        }
        if (mode == SafeUpdate::kOneHop) break;
      }
      for (CellIndex k = 0; k < g.size(); ++k) {
        ASSERT_EQ(inc.is_safe(k), expect[k]) << "S_t, trial " << trial << " step " << step;
        new_safe += expect[k] && !prev[k];
      }
      // g_t (every cell, one at a time and all at once) and G_t.
      const std::vector<std::int64_t> counts = inc.expansion_counts();
      for (CellIndex x = 0; x < g.size(); ++x) {
        std::int64_t count = 0;
        for (CellIndex y = 0; y < g.size(); ++y) {
          if (!expect[y] && u[x] - L * g.distance(x, y) >= h) ++count;
        }
        ASSERT_EQ(inc.expansion_count(x), count) << "g_t, trial " << trial << " step " << step;
        ASSERT_EQ(counts[x], count) << "g_t, trial " << trial << " step " << step;
        if (expect[x]) {
          ASSERT_EQ(inc.is_frontier(x), count > 0) << "G_t, trial " << trial << " step " << step;
          frontier_cells += count > 0;
        } else {
          ASSERT_FALSE(inc.is_frontier(x));
        }
      }
      prev = expect;
    }
  }
  // The cases exercise both growth and non-empty frontiers.
  EXPECT_GT(new_safe, 1000);
  EXPECT_GT(frontier_cells, 1000);
}

TEST(ExpansionCount, CountsOnlyCellsOutsideS) {
  SafetyMap m(grid_of(5, 5), params(1.0, 0.0), {12});
  m.begin_step();
  m.intersect(12, 0.0, 1.0);  // u = 1, L = 1: radius 1 -> 4 neighbours, all outside S
  EXPECT_EQ(m.expansion_count(12), 4);
  m.intersect(0, -5.0, -1.0);  // u < h: nothing
  EXPECT_EQ(m.expansion_count(0), 0);
  EXPECT_EQ(m.expansion_count(24), 24);  // u = inf: every cell outside S
  const std::vector<std::int64_t> all = m.expansion_counts();
  for (CellIndex k = 0; k < 25; ++k) EXPECT_EQ(all[k], m.expansion_count(k)) << k;
}

TEST(SafetyParams, RejectsBadValues) {
  auto key_of = [](SafetyParams p) {
    try {
      p.validate();
    } catch (const core::ConfigError& e) {
      return e.key();
    }
    return std::string("none");
  };
  SafetyParams p;
  p.beta = -1;
  EXPECT_EQ(key_of(p), "beta");
  p = SafetyParams{};
  p.lipschitz = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(key_of(p), "L");
  p = SafetyParams{};
  p.h = kInf;
  EXPECT_EQ(key_of(p), "h");
  EXPECT_THROW(SafetyMap(grid_of(2, 2), SafetyParams{}, {}), core::ConfigError);
  EXPECT_THROW(SafetyMap(grid_of(2, 2), SafetyParams{}, {4}), core::ConfigError);
}

}  // namespace
}  // namespace saegt::safety
