// The exact shortest path of a disc footprint: a closed-form case with arcs, optimality against
// OMPL on random certified regions (never longer than InformedRRT* with 1 s), the certificate's
// discs checked densely along every path, and the bucketed point-in-polygon against CGAL's.
#include "saegt/planning/shortest_path.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "planning_cases.hpp"
#include "saegt/core/error.hpp"
#include "saegt/planning/global_planner.hpp"

namespace saegt::planning {
namespace {

using core::Vec2;

std::shared_ptr<const FootprintRegion> box_with_hole(double r) {
  geometry::PolygonWithHoles p;
  p.outer = {{0, 0}, {20, 0}, {20, 10}, {0, 10}};
  p.holes.push_back({{8, 3}, {8, 7}, {12, 7}, {12, 3}});
  FootprintParams fp;
  fp.radius = r;
  return std::make_shared<const FootprintRegion>(std::vector<geometry::PolygonWithHoles>{p}, fp);
}

// Start (2, 5) to goal (18, 5) around the 4 x 4 hole [8, 12] x [3, 7]: tangent from the start to
// the circle of radius r at the corner (8, 7), the arc up to the top, 4 m along the top, and the
// mirror image. d = |start - corner|, tangent sqrt(d² - r²), arc r (acos(r/d) - atan(6/2)... ).
double closed_form(double r) {
  const double d = std::sqrt(6.0 * 6.0 + 2.0 * 2.0);
  const double tangent = std::sqrt(d * d - r * r);
  // Direction from the corner to the tangent point: the start's direction turned by acos(r/d)
  // towards the top; the arc runs from there to straight up.
  const double to_start = std::atan2(-2.0, -6.0);
  const double tangent_dir = to_start - std::acos(r / d) + 2 * M_PI;
  const double arc = r * (tangent_dir - M_PI / 2);
  return 2 * tangent + 2 * arc + 4.0;
}

TEST(ShortestPath, MatchesTheClosedFormAroundAHole) {
  for (double r : {0.0, 0.25, 0.5, 1.0}) {
    SCOPED_TRACE(r);
    const auto region = box_with_hole(r);
    const ShortestPath sp = shortest_path(*region, {2, 5}, {18, 5});
    ASSERT_TRUE(sp.found);
    // The circumscribed arc pieces (0.1 rad) and the 1e-6 m clearance add a little.
    EXPECT_GE(sp.length, closed_form(r) - 1e-9);
    EXPECT_LE(sp.length, closed_form(r) * (1 + 2e-4) + 1e-5);
    EXPECT_NEAR(sp.length, core::polyline_length(sp.path), 1e-9);
    EXPECT_EQ(sp.path.front(), Vec2(2, 5));
    EXPECT_EQ(sp.path.back(), Vec2(18, 5));
    std::vector<Pose2> poses;
    for (const Vec2& p : sp.path) poses.push_back({p, 0.0});
    EXPECT_TRUE(path_inside(*region, poses));
    // Tight: the same path does not fit a footprint 1e-4 m wider (negative control of
    // optimality: a merely safe path would keep more room).
    if (r > 0.0) {
      const auto wider = box_with_hole(r + 1e-4);
      EXPECT_FALSE(path_inside(*wider, poses));
    }
  }
}

TEST(ShortestPath, StraightWhenVisibleAndNothingAcrossPolygons) {
  const auto region = box_with_hole(0.5);
  const ShortestPath straight = shortest_path(*region, {2, 1.5}, {18, 1.5});
  ASSERT_TRUE(straight.found);
  EXPECT_EQ(straight.path.size(), 2u);
  EXPECT_DOUBLE_EQ(straight.length, 16.0);
  EXPECT_FALSE(shortest_path(*region, {0.2, 5}, {18, 5}).found);  // start footprint pokes out
  EXPECT_FALSE(shortest_path(*region, {2, 5}, {10, 5}).found);    // goal in the hole
  ShortestPathParams bad;
  bad.clearance = 0.0;
  EXPECT_THROW(shortest_path(*region, {2, 5}, {18, 5}, bad), core::ConfigError);
}

// With a turning radius: forward only, G1, curvature <= 1 / radius (checked on the circumscribed
// pieces: consecutive turns of at most arc_step over pieces no shorter than the radius allows),
// leaving the start along its heading; longer than the R² optimum but not by much.
TEST(ShortestPath, TurningRadiusGivesACurvatureBoundedForwardPath) {
  const auto region = box_with_hole(0.25);
  const double r2 = shortest_path(*region, {2, 5}, {18, 5}).length;
  for (double heading : {0.0, M_PI / 2, M_PI}) {
    SCOPED_TRACE(heading);
    ShortestPathParams p;
    p.turning_radius = 0.6;
    p.start_heading = heading;
    const ShortestPath sp = shortest_path(*region, {2, 5}, {18, 5}, p);
    ASSERT_TRUE(sp.found);
    EXPECT_GT(sp.length, r2);
    EXPECT_LT(sp.length, r2 + 2 * M_PI * 0.6 + 0.1);  // at most a full turn more
    // The first piece leaves along the heading.
    const Vec2 d0 = sp.path[1] - sp.path[0];
    EXPECT_NEAR(std::atan2(d0.y, d0.x), std::remainder(heading, 2 * M_PI), 0.051);
    // Turning: each corner turns by at most arc_step, and the pieces around it are long enough
    // for a circle of the turning radius (2 R tan(turn / 2) <= the shorter piece, up to rounding).
    for (std::size_t i = 1; i + 1 < sp.path.size(); ++i) {
      const Vec2 a = sp.path[i] - sp.path[i - 1], b = sp.path[i + 1] - sp.path[i];
      const double turn = std::abs(std::atan2(a.x * b.y - a.y * b.x, a.x * b.x + a.y * b.y));
      EXPECT_LE(turn, 0.1 + 1e-9);
      const double need = 0.6 * std::tan(0.5 * turn);
      EXPECT_GE(std::min(a.norm(), b.norm()) + 1e-9, need) << i;
    }
    std::vector<Pose2> poses;
    for (const Vec2& q : sp.path) poses.push_back({q, 0.0});
    EXPECT_TRUE(path_inside(*region, poses));
  }
}

// Random certified regions and random feasible pairs: found whenever the flood-fill oracle says
// feasible, inside the certificate's discs (dense check), never longer than InformedRRT*.
TEST(ShortestPath, RandomPairsOptimalAndInsideTheCertificate) {
  PlannerParams pp;
  pp.planner = PlannerKind::kInformedRRTstar;
  pp.time_budget_s = 0.3;
  GlobalPlanner ompl(pp);
  std::mt19937_64 rng(99);
  int pairs = 0, found = 0, outside = 0, longer = 0, compared = 0;
  double worst_gain = 0.0;
  for (int seed = 1; pairs < 60; ++seed) {
    const double radius = seed % 2 ? 0.3 : 0.0;
    const test::Case c = test::random_case(static_cast<std::uint64_t>(seed), radius);
    for (int k = 0; k < 6 && pairs < 60; ++k) {
      const auto a = test::random_valid(*c.region, rng), b = test::random_valid(*c.region, rng);
      if (!a || !b || !test::feasible(*c.region, *a, *b)) continue;
      ++pairs;
      const ShortestPath sp = shortest_path(*c.region, *a, *b);
      if (!sp.found) continue;
      ++found;
      std::vector<Pose2> poses;
      for (const Vec2& p : sp.path) poses.push_back({p, 0.0});
      if (!path_inside(*c.region, poses) ||
          !test::inside_certificate(*c.certificate, poses, radius)) {
        ++outside;
      }
      if (k < 2) {  // OMPL is slow: compare on a third of the pairs
        const PlanResult o = ompl.plan(c.region, {{*a, 0.0}, {*b, 0.0}});
        if (o) {
          ++compared;
          if (sp.length > o.length + 1e-6) ++longer;
          worst_gain = std::max(worst_gain, o.length / sp.length);
        }
      }
    }
  }
  std::cout << "pairs " << pairs << ", found " << found << ", outside " << outside << ", compared "
            << compared << ", longer than OMPL " << longer << ", OMPL / exact at most "
            << worst_gain << "\n";
  EXPECT_EQ(found, pairs);
  EXPECT_EQ(outside, 0);
  EXPECT_GT(compared, 10);
  EXPECT_EQ(longer, 0);
}

// The bucketed crossing-number test equals CGAL's bounded_side_2 on every ring, also on
// vertices, edges and the horizontal and vertical lines through them (staircase polygons).
TEST(FootprintRegion, BucketedPointInPolygonEqualsTheRingTest) {
  int points = 0, on_lines = 0;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const test::Case c = test::random_case(seed, 0.0);
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 31.0);
    std::uniform_int_distribution<int> grid(-2, 124);
    for (int i = 0; i < 4000; ++i) {
      Vec2 p{u(rng), u(rng)};
      if (i % 2 == 0) {  // on the 0.25 m lattice of the cell corners and edge midpoints
        p = {grid(rng) * 0.25, grid(rng) * 0.25};
        ++on_lines;
      }
      ++points;
      ASSERT_EQ(c.region->polygon_of(p), c.region->polygon_of_reference(p)) << p.x << " " << p.y;
    }
  }
  EXPECT_EQ(points, 16000);
  EXPECT_EQ(on_lines, 8000);
}

}  // namespace
}  // namespace saegt::planning
