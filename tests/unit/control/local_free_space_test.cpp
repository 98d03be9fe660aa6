#include "saegt/control/local_free_space.hpp"

#include <gtest/gtest.h>

#include "saegt_test/grids.hpp"

#include <random>

#include "saegt/geometry/polygon_check.hpp"

namespace saegt::control {
namespace {

using core::Vec2;

const geometry::Box kW{{0, 0}, {10, 8}};

std::vector<ConvexPolygon> sample_pieces() {
  return {{{2, 2}, {4, 2}, {4, 3}, {2, 3}},   // a box
          {{6, 1}, {8, 1}, {7, 3}},           // a triangle
          {{0, 6}, {3, 6}, {3, 8}, {0, 8}}};  // a pocket on the border
}

bool inside_any(const std::vector<ConvexPolygon>& pieces, Vec2 p) {
  for (const auto& k : pieces) {
    // strictly inside (boundary contact allowed for LF's boundary)
    bool in = true;
    for (std::size_t i = 0; i < k.size() && in; ++i) {
      const Vec2 a = k[i], b = k[(i + 1) % k.size()];
      in = (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x) > 1e-12;
    }
    if (in) return true;
  }
  return false;
}

// C1: LF is convex, contains x, lies in W and misses every piece (sampled).
TEST(Control, C1LocalFreeSpaceIsConvexContainsTheRobotAndMissesObstacles) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> ux(0.0, 10.0), uy(0.0, 8.0), u01(0.0, 1.0);
  const auto pieces = sample_pieces();
  int tested = 0;
  for (int i = 0; i < 500; ++i) {
    const Vec2 x{ux(rng), uy(rng)};
    if (inside_any(pieces, x)) continue;
    const ConvexPolygon lf = local_free_space(x, kW, pieces);
    ASSERT_GE(lf.size(), 3u);
    EXPECT_TRUE(contains(lf, x));
    for (std::size_t k = 0; k < lf.size(); ++k) {
      const Vec2 a = lf[k], b = lf[(k + 1) % lf.size()], c = lf[(k + 2) % lf.size()];
      EXPECT_GE((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x), -1e-9) << "convex";
      EXPECT_TRUE(a.x >= -1e-12 && a.x <= 10 + 1e-12 && a.y >= -1e-12 && a.y <= 8 + 1e-12);
    }
    for (int s = 0; s < 50; ++s) {  // random convex combinations of LF's vertices
      Vec2 q{0, 0};
      double wsum = 0;
      for (const Vec2& v : lf) {
        const double w = u01(rng);
        q = q + v * w;
        wsum += w;
      }
      q = q * (1.0 / wsum);
      EXPECT_FALSE(inside_any(pieces, q));
    }
    ++tested;
  }
  EXPECT_GT(tested, 300);
}

// C2: the projection is optimal (against sampling), idempotent inside, and lands in the polygon.
TEST(Control, C2ProjectionIsOptimalAndIdempotent) {
  const ConvexPolygon k{{1, 1}, {4, 1}, {5, 3}, {2, 4}};
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(-2.0, 8.0), u01(0.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    const Vec2 x{u(rng), u(rng)};
    const Vec2 p = closest_point(k, x);
    // The projection lands in the polygon (to rounding: distance to it at most 1e-12).
    EXPECT_LE((closest_point(k, p) - p).norm(), 1e-12);
    if (contains(k, x)) {
      EXPECT_EQ(p, x);
    }
    EXPECT_EQ(closest_point(k, closest_point(k, p)), closest_point(k, p));  // idempotent
    for (int s = 0; s < 100; ++s) {
      const double a = u01(rng), b = u01(rng) * (1 - a), c = u01(rng) * (1 - a - b);
      const Vec2 q = k[0] * a + k[1] * b + k[2] * c + k[3] * (1 - a - b - c);
      EXPECT_LE((p - x).norm(), (q - x).norm() + 1e-12);
    }
  }
}

// C3 and C6: with k dt <= 1 the next position lies in LF; saturation keeps the direction; a goal
// at the robot gives zero.
TEST(Control, C3C6StepsStayInTheLocalFreeSpaceAndSaturate) {
  const auto pieces = sample_pieces();
  geometry::PolygonWithHoles safe;
  safe.outer = {kW.min, {kW.max.x, kW.min.y}, kW.max, {kW.min.x, kW.max.y}};
  FallbackParams p;
  p.gain = 1.0;
  p.max_speed = 100.0;
  const Vec2 x{1.0, 1.0}, goal{9.0, 7.0};
  const StepResult r = fallback_step(x, goal, 0.5, kW, pieces, safe, p);
  EXPECT_TRUE(contains(r.local_free_space, x + r.velocity * 0.5));
  p.max_speed = 0.2;
  const StepResult s = fallback_step(x, goal, 0.5, kW, pieces, safe, p);
  EXPECT_NEAR(s.velocity.norm(), 0.2, 1e-12);
  EXPECT_NEAR(s.velocity.x * r.velocity.y - s.velocity.y * r.velocity.x, 0.0, 1e-12);
  const StepResult z = fallback_step(x, x, 0.5, kW, pieces, safe, p);
  EXPECT_EQ(z.velocity, (Vec2{0, 0}));
  EXPECT_FALSE(z.refused);
}

// C8 on certified regions: closed-loop runs never leave P; the shield counts its activations.
TEST(Control, C8FallbackNeverLeavesTheCertifiedPolygon) {
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const core::Grid g = test::grid_of(40, 40, 0.25);
  int runs = 0, converged = 0;
  long steps_total = 0, shield_total = 0;
  for (int trial = 0; trial < 12; ++trial) {
    std::vector<safety::Disc> discs;
    const Vec2 c = g.centre(g.index(20, 20));
    for (core::CellIndex k = 0; k < g.size(); ++k) {
      const Vec2 q = g.centre(k);
      if ((q - c).norm() < 4.0 && u01(rng) < 0.9) discs.push_back({q, 0.25 * (0.75 + u01(rng))});
    }
    discs.push_back({c, 0.8});
    const safety::Certificate cert(g, discs);
    const auto region = geometry::build_certified_region(g, cert, c);
    ASSERT_TRUE(region);
    const auto& reg = *region.region;
    std::vector<ConvexPolygon> pieces;
    for (const auto& obstacle : reg.obstacle_pieces) {
      pieces.insert(pieces.end(), obstacle.begin(), obstacle.end());
    }
    // Goals: random certified cell centres of the component.
    for (int q = 0; q < 3; ++q) {
      Vec2 goal;
      do {
        goal = g.centre(static_cast<core::CellIndex>(rng() % static_cast<unsigned>(g.size())));
      } while (!reg.polygon.strictly_contains(goal));
      Vec2 x = c;
      FallbackParams p;
      p.gain = 1.0;
      p.max_speed = 0.5;
      ++runs;
      for (int step = 0; step < 2000; ++step) {
        const StepResult r = fallback_step(x, goal, 0.05, reg.workspace, pieces, reg.polygon, p);
        shield_total += r.shield_halvings;
        if (r.refused || r.velocity.norm() < 1e-9) break;
        const Vec2 next = x + r.velocity * 0.05;
        ++steps_total;
        // Whole steps: the segment, not only its end.
        ASSERT_TRUE(geometry::segment_strictly_inside(reg.polygon, x, next))
            << "left P at step " << step;
        ASSERT_TRUE(cert.covers_segment(x, next)) << "left the certificate";
        x = next;
      }
      converged += (x - goal).norm() < 1e-3;
    }
  }
  RecordProperty("runs", runs);
  RecordProperty("converged", converged);
  RecordProperty("shield_halvings", static_cast<int>(shield_total));
  EXPECT_GT(steps_total, 1000);
  // The fallback is only locally optimal (it may stop at a reflex corner of a non-convex P), but
  // in these blobs most runs reach their goal.
  EXPECT_GE(converged, runs * 2 / 3) << converged << " of " << runs << " runs converged";
}

// The shield judges the whole step: a step whose end point is inside P but which cuts the
// reflex corner of an L-shaped P is refused, and a shorter one along the same direction that
// stays inside is taken.
TEST(Control, ShieldRefusesAStepThatCutsACorner) {
  geometry::PolygonWithHoles l_shape;
  l_shape.outer = {{0, 0}, {4, 0}, {4, 1}, {1, 1}, {1, 4}, {0, 4}};
  const Vec2 x{2.0, 0.5};
  const Vec2 v{-1.5, 1.5};  // ends at (0.5, 2.0), inside; passes (1.25, 1.25), outside
  ASSERT_TRUE(l_shape.strictly_contains(x + v));
  ASSERT_FALSE(l_shape.strictly_contains(x + v * 0.5));
  Vec2 refused = v;
  EXPECT_EQ(shield(x, 1.0, l_shape, 0, refused), -1);
  EXPECT_EQ(refused, (Vec2{0, 0}));
  Vec2 halved = v;
  // v/2 ends outside, v/4 = (-0.375, 0.375) ends at (1.625, 0.875): the segment stays inside.
  EXPECT_EQ(shield(x, 1.0, l_shape, 6, halved), 2);
  EXPECT_EQ(halved, v * 0.25);
  EXPECT_TRUE(geometry::segment_strictly_inside(l_shape, x, x + halved));
}

}  // namespace
}  // namespace saegt::control
