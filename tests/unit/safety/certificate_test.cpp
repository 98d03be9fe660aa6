#include "saegt/safety/certificate.hpp"

#include <gtest/gtest.h>

#include "saegt_test/grids.hpp"

#include <algorithm>
#include <atomic>
#include <limits>
#include <memory>
#include <random>
#include <thread>

#include "saegt/geometry/cell_region.hpp"

namespace saegt::safety {
namespace {

using core::Vec2;

core::Grid grid_of(int n, double res) {
  return test::grid_of(n, n, res);
}

bool brute_contains(const std::vector<Disc>& discs, Vec2 p) {
  for (const Disc& d : discs) {
    if ((p - d.centre).norm() <= d.radius) return true;
  }
  return false;
}

TEST(Certificate, PointAndSegmentQueriesAgreeWithDenseSampling) {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(0.0, 10.0), ur(0.0, 0.8);
  const core::Grid g = grid_of(40, 0.25);
  for (int trial = 0; trial < 30; ++trial) {
    std::vector<Disc> discs;
    for (int i = 0; i < 60; ++i) discs.push_back({{u(rng), u(rng)}, ur(rng)});
    const Certificate c(g, discs);
    for (int i = 0; i < 500; ++i) {
      const Vec2 p{u(rng), u(rng)};
      ASSERT_EQ(c.contains(p), brute_contains(discs, p));
    }
    int covered = 0;
    for (int i = 0; i < 300; ++i) {
      const Vec2 a{u(rng), u(rng)};
      const Vec2 b = a + Vec2{ur(rng) - 0.4, ur(rng) - 0.4} * 2.0;
      bool dense = true;
      for (int s = 0; s <= 2000 && dense; ++s)
        dense = brute_contains(discs, a + (b - a) * (s / 2000.0));
      const bool exact = c.covers_segment(a, b);
      if (exact) {
        ASSERT_TRUE(dense) << "a covered segment must be inside at every sample";
        ++covered;
      }
      // Dense sampling may miss a tiny gap, so only the one direction is exact.
    }
    EXPECT_GT(covered, 0);
  }
}

TEST(Certificate, NegativeControlDetectsAGap) {
  const core::Grid g = grid_of(20, 0.5);
  const Certificate c(g, {{{2, 5}, 1.0}, {{4.1, 5}, 1.0}});  // a 0.1 m gap at x = 3..3.1
  EXPECT_FALSE(c.covers_segment({1.5, 5}, {4.5, 5}));
  EXPECT_TRUE(c.covers_segment({1.5, 5}, {2.9, 5}));
  const Certificate joined(g, {{{2, 5}, 1.0}, {{3.9, 5}, 1.0}});
  EXPECT_TRUE(joined.covers_segment({1.5, 5}, {4.5, 5}));
  EXPECT_FALSE(Certificate(g).contains({1, 1}));
}

TEST(Certificate, ZeroLipschitzMeansTheWholePlane) {
  const core::Grid g = grid_of(4, 1.0);
  const Certificate c(g, {{{0.5, 0.5}, std::numeric_limits<double>::infinity()}});
  EXPECT_TRUE(c.contains({3.9, 3.9}));
  EXPECT_TRUE(c.covers_segment({0, 0}, {4, 4}));
}

TEST(Certificate, FromSafetyUsesThePreviousSafeSetAndCurrentLowerBounds) {
  const core::Grid g = grid_of(9, 1.0);
  SafetyParams p;
  p.lipschitz = 1.0;
  p.h = 1.0;
  SafetyMap m(g, p, {40});
  m.begin_step();
  m.intersect(40, 3.0, 4.0);
  m.update_safe_set();  // S grows by the disc of radius 2 around 40
  const Certificate c = Certificate::from_safety(m);
  ASSERT_EQ(c.discs().size(), 1u);  // only S_{t-1} = {40} certifies
  EXPECT_DOUBLE_EQ(c.discs()[0].radius, 2.0);
  EXPECT_TRUE(c.contains({4.5 + 2.0, 4.5}));
  EXPECT_FALSE(c.contains({4.5 + 2.01, 4.5}));
}

// Huge finite radii (a tiny L, or a hostile message) are indexed without overflowing an int
// (undefined behaviour before): the certificate and its strictly certified squares cover all.
TEST(Certificate, HugeFiniteRadiiAreSafe) {
  const core::Grid g = grid_of(30, 0.1);
  for (const double r : {1e6, 1e12, 1e300, std::numeric_limits<double>::max()}) {
    SCOPED_TRACE(r);
    const Certificate c(g, {{g.centre(g.index(3, 4)), r}});
    EXPECT_TRUE(c.contains({0.0, 0.0}));
    EXPECT_TRUE(c.contains({2.99, 2.99}));
    EXPECT_TRUE(c.covers_segment({0.0, 0.0}, {3.0, 3.0}));
    const auto mask = geometry::strictly_certified_cells(g, c);
    EXPECT_EQ(std::count(mask.begin(), mask.end(), 1), g.size());
  }
}

// Queries keep no state: one certificate shared by several threads answers as it does alone.
TEST(Certificate, ConcurrentQueriesAgreeWithSequentialOnes) {
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> u(0.0, 10.0), ur(0.0, 0.8);
  const core::Grid g = grid_of(40, 0.25);
  std::vector<Disc> discs;
  for (int i = 0; i < 300; ++i) {
    discs.push_back({g.centre(static_cast<core::CellIndex>(rng() % 1600)), ur(rng)});
  }
  const auto shared = std::make_shared<const Certificate>(g, discs);
  std::vector<std::pair<Vec2, Vec2>> queries;
  for (int i = 0; i < 4000; ++i) queries.push_back({{u(rng), u(rng)}, {u(rng), u(rng)}});
  std::vector<char> expected;
  for (const auto& [a, b] : queries) {
    expected.push_back(static_cast<char>(shared->contains(a) * 2 + shared->covers_segment(a, b)));
  }
  std::vector<std::thread> threads;
  std::atomic<int> mismatches{0};
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (int round = 0; round < 5; ++round) {
        for (std::size_t i = static_cast<std::size_t>(t); i < queries.size(); ++i) {
          const auto& [a, b] = queries[i];
          const char got =
              static_cast<char>(shared->contains(a) * 2 + shared->covers_segment(a, b));
          if (got != expected[i]) ++mismatches;
        }
      }
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(mismatches.load(), 0);
}

}  // namespace
}  // namespace saegt::safety
