// FootprintRegion against a brute-force reference (crossing number and distances to every edge).
#include "saegt/planning/footprint_region.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "saegt/core/error.hpp"

namespace saegt::planning {
namespace {

using core::Vec2;
using geometry::PolygonWithHoles;
using geometry::Ring;

// A 20 x 12 box with a notch and two holes (outer counter-clockwise, holes clockwise).
std::vector<PolygonWithHoles> test_region() {
  PolygonWithHoles p;
  p.outer = {{0, 0}, {20, 0}, {20, 12}, {11, 12}, {11, 5}, {9, 5}, {9, 12}, {0, 12}};
  p.holes.push_back({{3, 3}, {3, 7}, {6, 7}, {6, 3}});
  p.holes.push_back({{14, 6}, {14, 9}, {17, 9}, {17, 6}});
  PolygonWithHoles q;  // a separate island
  q.outer = {{25, 0}, {30, 0}, {30, 5}, {25, 5}};
  return {p, q};
}

double seg_dist(Vec2 p, Vec2 a, Vec2 b) {
  const Vec2 ab = b - a;
  const double t =
      std::clamp(((p - a).x * ab.x + (p - a).y * ab.y) / (ab.x * ab.x + ab.y * ab.y), 0.0, 1.0);
  return (p - (a + ab * t)).norm();
}

bool in_ring(const Ring& r, Vec2 p) {
  bool in = false;
  for (std::size_t i = 0, j = r.size() - 1; i < r.size(); j = i++) {
    if ((r[i].y > p.y) != (r[j].y > p.y) &&
        p.x < (r[j].x - r[i].x) * (p.y - r[i].y) / (r[j].y - r[i].y) + r[i].x) {
      in = !in;
    }
  }
  return in;
}

bool reference_disc(const std::vector<PolygonWithHoles>& polys, Vec2 c, double r) {
  bool inside = false;
  double d = 1e300;
  for (const auto& p : polys) {
    bool in = in_ring(p.outer, c);
    for (const auto& h : p.holes) in = in && !in_ring(h, c);
    inside = inside || in;
    auto ring_d = [&](const Ring& ring) {
      for (std::size_t i = 0; i < ring.size(); ++i) {
        d = std::min(d, seg_dist(c, ring[i], ring[(i + 1) % ring.size()]));
      }
    };
    ring_d(p.outer);
    for (const auto& h : p.holes) ring_d(h);
  }
  return inside && d >= r;
}

TEST(FootprintRegion, DiscMatchesBruteForceEverywhere) {
  const auto polys = test_region();
  for (double r : {0.0, 0.3, 1.1}) {
    FootprintParams fp;
    fp.radius = r;
    fp.raster_cell = 0.05;
    const FootprintRegion region(polys, fp);
    std::mt19937 rng(static_cast<unsigned>(r * 100) + 1);
    std::uniform_real_distribution<double> ux(-1.0, 31.0), uy(-1.0, 13.0);
    int valid = 0;
    for (int i = 0; i < 50000; ++i) {
      const Vec2 c{ux(rng), uy(rng)};
      const bool want = reference_disc(polys, c, r);
      ASSERT_EQ(region.contains_disc(c), want) << "r " << r << " at " << c.x << ", " << c.y;
      valid += want;
    }
    EXPECT_GT(valid, 10000);
  }
}

TEST(FootprintRegion, CapsuleAgreesWithDenseDiscs) {
  const auto polys = test_region();
  FootprintParams fp;
  fp.radius = 0.4;
  const FootprintRegion region(polys, fp);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> ux(0.0, 20.0), uy(0.0, 12.0), ul(0.2, 8.0), ua(0, 6.3);
  int accepted = 0, rejected = 0;
  for (int i = 0; i < 5000; ++i) {
    const Vec2 a{ux(rng), uy(rng)};
    const double len = ul(rng), ang = ua(rng);
    const Vec2 b = a + Vec2{len * std::cos(ang), len * std::sin(ang)};
    const bool exact = region.contains_capsule(a, b);
    // Discs every 5 mm along the segment, with radius r (exact => all inside) and r + 0.01
    // (all inside => exact).
    bool all_r = true, all_r_plus = true;
    const int n = static_cast<int>(len / 0.005) + 1;
    for (int k = 0; k <= n; ++k) {
      const Vec2 p = a + (b - a) * (static_cast<double>(k) / n);
      all_r = all_r && reference_disc(polys, p, 0.4);
      all_r_plus = all_r_plus && reference_disc(polys, p, 0.41);
    }
    if (exact) {
      EXPECT_TRUE(all_r) << a.x << "," << a.y << " -> " << b.x << "," << b.y;
      ++accepted;
    } else {
      EXPECT_FALSE(all_r_plus) << a.x << "," << a.y << " -> " << b.x << "," << b.y;
      ++rejected;
    }
  }
  EXPECT_GT(accepted, 500);
  EXPECT_GT(rejected, 500);
  // A segment whose end points are fine but which crosses the notch is refused.
  EXPECT_TRUE(region.contains_disc({8.0, 10.0}));
  EXPECT_TRUE(region.contains_disc({12.0, 10.0}));
  EXPECT_FALSE(region.contains_capsule({8.0, 10.0}, {12.0, 10.0}));
  EXPECT_EQ(region.polygon_of({27, 2}), 1);
  EXPECT_EQ(region.polygon_of({4, 5}), -1);  // in a hole
}

TEST(FootprintRegion, RejectsBadInput) {
  FootprintParams fp;
  fp.radius = -1.0;
  EXPECT_THROW(FootprintRegion(test_region(), fp), core::ConfigError);
  fp.radius = 0.2;
  std::vector<PolygonWithHoles> bad = {{{{0, 0}, {1, 0}}, {}}};
  EXPECT_THROW(FootprintRegion(bad, fp), core::ConfigError);
  const FootprintRegion empty({}, fp);
  EXPECT_FALSE(empty.contains_disc({0, 0}));
  EXPECT_FALSE(FootprintRegion(test_region(), fp).contains_disc({NAN, 1.0}));
}

}  // namespace
}  // namespace saegt::planning
