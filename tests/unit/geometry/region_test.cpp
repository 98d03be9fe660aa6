#include <gtest/gtest.h>

#include <random>

#include "saegt/geometry/cell_region.hpp"
#include "saegt/geometry/certified_region.hpp"
#include "test_util.hpp"

namespace saegt::geometry {
namespace {

using core::CellIndex;
using core::Vec2;

using test::grid_of;

CellMask mask_from(const core::Grid& g, const std::vector<const char*>& rows) {
  // rows[0] is the top row (highest y), like a picture.
  CellMask m(static_cast<std::size_t>(g.size()), 0);
  for (int r = 0; r < static_cast<int>(rows.size()); ++r) {
    for (int c = 0; rows[r][c]; ++c) {
      if (rows[r][c] == '#') m[g.index(c, g.ny() - 1 - r)] = 1;
    }
  }
  return m;
}

// G1: 4-connectivity; diagonal-only contact gives two components.
TEST(Geometry, G1FourConnectedLabels) {
  const core::Grid g = grid_of(4, 3, 1.0);
  int count = 0;
  const auto labels = label_components(g, mask_from(g, {"##..", "..#.", "...#"}), &count);
  EXPECT_EQ(count, 3);
  EXPECT_EQ(labels[g.index(0, 2)], labels[g.index(1, 2)]);
  EXPECT_NE(labels[g.index(1, 2)], labels[g.index(2, 1)]);
  EXPECT_EQ(labels[g.index(0, 0)], -1);
}

// G2: the exact union has area #cells * res^2, holes are the enclosed uncertified regions, every
// certified centre is strictly inside and every uncertified centre outside.
TEST(Geometry, G2ExactUnionWithHoles) {
  const core::Grid g = grid_of(8, 7, 0.5, {-1.0, 2.0});
  const CellMask m = mask_from(
      g, {"########", "#......#", "#.####.#", "#.#..#.#", "#.####.#", "#......#", "########"});
  const auto polys = trace_outline(g, m);
  ASSERT_EQ(polys.size(), 2u);  // the outer frame (with one hole) and the inner ring (with one)
  double area = 0;
  for (const auto& p : polys) {
    area += p.area();
    EXPECT_TRUE(is_valid(p));
    EXPECT_EQ(p.holes.size(), 1u);
  }
  EXPECT_DOUBLE_EQ(area, 36 * 0.25);
  for (CellIndex k = 0; k < g.size(); ++k) {
    bool inside = false;
    for (const auto& p : polys) inside = inside || p.strictly_contains(g.centre(k));
    EXPECT_EQ(inside, m[k] != 0) << k;
  }
  // Collinear vertices are merged: a rectangle has 4 vertices.
  const core::Grid g2 = grid_of(6, 3, 1.0);
  const auto rect = trace_outline(g2, mask_from(g2, {"......", ".####.", "......"}));
  ASSERT_EQ(rect.size(), 1u);
  EXPECT_EQ(rect[0].outer.size(), 4u);
}

TEST(Geometry, DiagonalPinchesAreRemovedConservatively) {
  const core::Grid g = grid_of(5, 5, 1.0);
  // A ring closed only by a diagonal contact at its top-right corner.
  CellMask m = mask_from(g, {"...#.", "###..", "#.#..", "###..", "....."});
  const CellMask before = m;
  EXPECT_EQ(remove_diagonal_pinches(g, m), 1u);
  for (CellIndex k = 0; k < g.size(); ++k) EXPECT_LE(m[k], before[k]);
  const auto polys = trace_outline(g, m);
  for (const auto& p : polys) EXPECT_TRUE(is_valid(p));
}

safety::Certificate random_certificate(const core::Grid& g, std::mt19937_64& rng, Vec2 centre) {
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::vector<safety::Disc> discs;
  // A blob of discs around the centre with random soft spots left out.
  for (CellIndex k = 0; k < g.size(); ++k) {
    const Vec2 c = g.centre(k);
    const double d = (c - centre).norm();
    if (d < 0.4 * (g.x_max() - g.origin().x) && u01(rng) < 0.8) {
      discs.push_back({c, g.resolution() * (0.75 + 1.5 * u01(rng))});
    }
  }
  discs.push_back({centre, 3 * g.resolution()});
  return safety::Certificate(g, discs);
}

// G3 and G7: for random certificates the polygon is valid, a subset of U (exactly), contains the
// robot strictly; every point of P is inside one certified disc; obstacles + P = W.
TEST(Geometry, G3G7RandomRegionsAreValidSubsetsAndPartitionTheWorkspace) {
  std::mt19937_64 rng(11);
  const core::Grid g = grid_of(40, 40, 0.25);
  for (int trial = 0; trial < 20; ++trial) {
    const Vec2 robot = g.centre(g.index(20, 20));
    const safety::Certificate cert = random_certificate(g, rng, robot);
    for (double tol : {0.0, 0.3}) {
      RegionParams params;
      params.simplify_tolerance = tol;
      const RegionResult r = build_certified_region(g, cert, robot, params);
      ASSERT_TRUE(r) << "trial " << trial;
      const CertifiedRegion& reg = *r.region;
      EXPECT_TRUE(is_valid(reg.polygon));
      EXPECT_TRUE(is_subset(reg.polygon, reg.exact));
      EXPECT_TRUE(reg.polygon.strictly_contains(robot));
      EXPECT_NEAR(reg.exact.area(), static_cast<double>(reg.certified_cells) * 0.0625, 1e-9);
      const double w =
          (reg.workspace.max.x - reg.workspace.min.x) * (reg.workspace.max.y - reg.workspace.min.y);
      EXPECT_NEAR(reg.obstacle_area + reg.polygon.area(), w, 1e-9);
      // Dense check against the continuous certificate: P lies inside the union of discs.
      std::uniform_real_distribution<double> ux(reg.workspace.min.x, reg.workspace.max.x);
      std::uniform_real_distribution<double> uy(reg.workspace.min.y, reg.workspace.max.y);
      for (int s = 0; s < 3000; ++s) {
        const Vec2 p{ux(rng), uy(rng)};
        ASSERT_TRUE(!reg.polygon.strictly_contains(p) || cert.contains(p)) << p.x << " " << p.y;
      }
    }
  }
}

TEST(Geometry, RobotOutsideStrictlyCertifiedSquaresIsReported) {
  const core::Grid g = grid_of(10, 10, 1.0);
  const safety::Certificate cert(g, {{{2.5, 2.5}, 0.6}});  // covers the centre, not the square
  const RegionResult r = build_certified_region(g, cert, {2.5, 2.5});
  EXPECT_FALSE(r);
  EXPECT_EQ(r.status, RegionStatus::kRobotNotCertified);
  const safety::Certificate cert2(g, {{{2.5, 2.5}, 0.71}});  // res / sqrt(2) = 0.7071
  EXPECT_TRUE(build_certified_region(g, cert2, {2.5, 2.5}));
}

}  // namespace
}  // namespace saegt::geometry

namespace saegt::geometry {
namespace {

// G6: the conservative simplification stays inside U, within the tolerance, keeps the robot and
// removes most vertices of a 45-degree staircase.
TEST(Geometry, G6ConservativeSimplificationOfAStaircase) {
  const core::Grid g = grid_of(30, 30, 0.2);
  CellMask m(static_cast<std::size_t>(g.size()), 0);
  for (int iy = 0; iy < 30; ++iy) {
    for (int ix = 0; ix < 30; ++ix) m[g.index(ix, iy)] = ix + iy < 30;  // a staircase hypotenuse
  }
  const auto outline = trace_outline(g, m);
  ASSERT_EQ(outline.size(), 1u);
  const PolygonWithHoles& exact = outline[0];
  const Vec2 robot{1.0, 1.0};
  for (double tol : {0.15, 0.3, 1.0}) {
    const PolygonWithHoles s = simplify_inward(exact, tol, robot);
    EXPECT_TRUE(is_valid(s));
    EXPECT_TRUE(is_subset(s, exact));
    EXPECT_TRUE(s.strictly_contains(robot));
    EXPECT_LT(s.vertex_count(), exact.vertex_count() / 2) << tol;
    // Hausdorff: every original vertex is within tol of the simplified boundary.
    for (const Vec2& p : exact.outer) {
      double best = 1e9;
      for (std::size_t i = 0; i < s.outer.size(); ++i) {
        const Vec2 a = s.outer[i], b = s.outer[(i + 1) % s.outer.size()];
        const Vec2 ab = b - a;
        const double t =
            std::clamp(((p.x - a.x) * ab.x + (p.y - a.y) * ab.y) / ab.squared_norm(), 0.0, 1.0);
        best = std::min(best, (p - (a + ab * t)).norm());
      }
      EXPECT_LE(best, tol + 1e-12);
    }
  }
}

}  // namespace
}  // namespace saegt::geometry

namespace saegt::geometry {
namespace {

// The diffeomorphic controller's model polygon: the staircase region smoothed inward by 1.5
// cells is a valid subset of P with far fewer obstacle pieces, keeps the points asked for inside
// (negative control: a staircase corner point is cut off when not kept), and leaves `exact` and
// the component as they were; a tolerance of 0 gives none.
TEST(Geometry, SmoothedRegionIsASubsetWithFewerPiecesKeepingItsPoints) {
  const core::Grid g = grid_of(30, 30, 0.2);
  std::vector<safety::Disc> discs;
  for (int iy = 0; iy < 30; ++iy) {
    for (int ix = 0; ix < 30; ++ix) {
      if (ix + iy < 30 && ix > 0 && iy > 0) discs.push_back({g.centre(g.index(ix, iy)), 0.145});
    }
  }
  const safety::Certificate cert(g, discs);
  const Vec2 robot = g.centre(g.index(3, 3));
  const RegionResult r = build_certified_region(g, cert, robot);
  ASSERT_TRUE(r);
  const CertifiedRegion& reg = *r.region;
  const Vec2 corner = g.centre(g.index(14, 15));  // a cell on the staircase
  ASSERT_TRUE(reg.polygon.strictly_contains(corner));
  const auto cut = smoothed_region(reg, 1.5 * 0.2, {robot});
  ASSERT_TRUE(cut);
  EXPECT_FALSE(cut->polygon.strictly_contains(corner)) << "the corner was not cut";
  const auto m = smoothed_region(reg, 1.5 * 0.2, {robot, corner});
  ASSERT_TRUE(m);
  EXPECT_TRUE(is_valid(m->polygon));
  EXPECT_TRUE(is_subset(m->polygon, reg.polygon));
  EXPECT_TRUE(m->polygon.strictly_contains(robot));
  EXPECT_TRUE(m->polygon.strictly_contains(corner));
  std::size_t pieces = 0, exact_pieces = 0;
  for (const auto& o : m->obstacle_pieces) pieces += o.size();
  for (const auto& o : reg.obstacle_pieces) exact_pieces += o.size();
  EXPECT_LT(pieces, exact_pieces / 2) << pieces << " of " << exact_pieces;
  EXPECT_EQ(m->exact.vertex_count(), reg.exact.vertex_count());
  EXPECT_EQ(m->component, reg.component);
  EXPECT_FALSE(smoothed_region(reg, 0.0, {robot}));
}

// G7 classification: an L-shaped certified region with one interior soft spot has boundary
// pockets (touching the workspace border) and exactly one interior obstacle.
TEST(Geometry, G7PocketsAndInteriorObstacles) {
  const core::Grid g = grid_of(12, 12, 0.5);
  std::vector<safety::Disc> discs;
  const CellMask want =
      mask_from(g, {"............", ".######.....", ".######.....", ".##.###.....", ".######.....",
                    ".##########.", ".##########.", ".##########.", "............", "............",
                    "............", "............"});
  for (CellIndex k = 0; k < g.size(); ++k) {
    if (want[k]) discs.push_back({g.centre(k), 0.36});  // just covers its own square
  }
  const safety::Certificate cert(g, discs);
  const Vec2 robot = g.centre(g.index(2, 5));
  const RegionResult r = build_certified_region(g, cert, robot);
  ASSERT_TRUE(r);
  const CertifiedRegion& reg = *r.region;
  EXPECT_EQ(reg.certified_cells, 53u);
  EXPECT_EQ(reg.interior.size(), 1u);
  EXPECT_GE(reg.pockets.size(), 1u);
  for (const Ring& pocket : reg.pockets) {
    EXPECT_GT(signed_area(pocket), 0.0);
    bool touches = false;
    for (const Vec2& p : pocket) {
      touches = touches || p.x == reg.workspace.min.x || p.x == reg.workspace.max.x ||
                p.y == reg.workspace.min.y || p.y == reg.workspace.max.y;
    }
    EXPECT_TRUE(touches) << "pockets touch the workspace border";
  }
  EXPECT_NEAR(signed_area(reg.interior[0]), 0.25, 1e-12);
  EXPECT_NEAR(
      reg.obstacle_area + reg.polygon.area(),
      (reg.workspace.max.x - reg.workspace.min.x) * (reg.workspace.max.y - reg.workspace.min.y),
      1e-12);
}

}  // namespace
}  // namespace saegt::geometry

namespace saegt::geometry {
namespace {

bool is_convex_ccw(const Ring& r) {
  for (std::size_t i = 0; i < r.size(); ++i) {
    const Vec2 a = r[i], b = r[(i + 1) % r.size()], c = r[(i + 2) % r.size()];
    if ((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x) < -1e-12) return false;
  }
  return true;
}

// Obstacles split into convex pieces whose areas add up to the obstacle's (random regions).
TEST(Geometry, ObstaclesSplitIntoConvexPieces) {
  std::mt19937_64 rng(21);
  const core::Grid g = grid_of(40, 40, 0.25);
  for (int trial = 0; trial < 10; ++trial) {
    const Vec2 robot = g.centre(g.index(20, 20));
    const RegionResult r = build_certified_region(g, random_certificate(g, rng, robot), robot);
    ASSERT_TRUE(r);
    const CertifiedRegion& reg = *r.region;
    ASSERT_EQ(reg.obstacle_pieces.size(), reg.pockets.size() + reg.interior.size());
    double pieces_area = 0.0;
    for (const auto& pieces : reg.obstacle_pieces) {
      ASSERT_FALSE(pieces.empty());
      for (const Ring& piece : pieces) {
        EXPECT_TRUE(is_convex_ccw(piece));
        EXPECT_GE(piece.size(), 3u);
        pieces_area += signed_area(piece);
      }
    }
    EXPECT_NEAR(pieces_area, reg.obstacle_area, 1e-9);
  }
}

}  // namespace
}  // namespace saegt::geometry

namespace saegt::geometry {
namespace {

// G8: a subgoal in another component is not a target of the robot's component: it is replaced
// by a point inside the robot's polygon, at least the margin away from its boundary.
TEST(Geometry, G8SubgoalsOutsideTheComponentAreProjectedInside) {
  const core::Grid g = grid_of(12, 6, 0.5);
  std::vector<safety::Disc> discs;
  const CellMask want = mask_from(g, {"............", ".####...###.", ".####...###.",
                                      ".####...###.", ".####.......", "............"});
  for (CellIndex k = 0; k < g.size(); ++k) {
    if (want[k]) discs.push_back({g.centre(k), 0.36});
  }
  const safety::Certificate cert(g, discs);
  const RegionResult r = build_certified_region(g, cert, g.centre(g.index(2, 2)));
  ASSERT_TRUE(r);
  const Vec2 other = g.centre(g.index(9, 3));  // in the right-hand component
  EXPECT_FALSE(r.region->exact.strictly_contains(other));
  for (double margin : {0.01, 0.1, 0.25}) {
    const auto p = project_inside(r.region->exact, other, margin);
    ASSERT_TRUE(p.has_value());
    EXPECT_TRUE(r.region->exact.strictly_contains(*p));
    EXPECT_NEAR(p->x, 2.5 - margin, 1e-9);  // the right edge of the left block, moved inside
  }
  const Vec2 inside = g.centre(g.index(2, 2));
  EXPECT_EQ(*project_inside(r.region->exact, inside, 0.1), inside);
}

}  // namespace
}  // namespace saegt::geometry

namespace saegt::geometry {
namespace {

// The design note's regression block: 12 x 12 certified cells with a 2 x 2 hole, a 1 x 4 inlet, a
// 2 x 3 inlet and a 4 x 3 side notch (26 uncertified cells).
CellMask regression_block(const core::Grid& g) {
  CellMask m(static_cast<std::size_t>(g.size()), 0);
  for (int iy = 0; iy < 12; ++iy) {
    for (int ix = 0; ix < 12; ++ix) {
      const bool hole = ix >= 5 && ix <= 6 && iy >= 5 && iy <= 6;
      const bool inlet1 = ix == 2 && iy >= 8;
      const bool inlet2 = iy >= 2 && iy <= 3 && ix >= 9;
      const bool notch = ix >= 5 && ix <= 8 && iy <= 2;
      m[g.index(ix, iy)] = !(hole || inlet1 || inlet2 || notch);
    }
  }
  return m;
}

// G4: the raw concave hull (N = 1) of the certified centres covers uncertified cell centres; the
// `hull ∩ U` mode passes the G3 invariants.
TEST(Geometry, G4RawConcaveHullCoversUncertifiedCellsAndTheClippedModeIsSafe) {
  const core::Grid g = grid_of(12, 12, 1.0);
  const CellMask m = regression_block(g);
  EXPECT_EQ(std::count(m.begin(), m.end(), 0), 26);
  std::vector<Vec2> centres;
  for (CellIndex k = 0; k < g.size(); ++k) {
    if (m[k]) centres.push_back(g.centre(k));
  }
  const PolygonWithHoles hull{concave_hull(centres, 1.0), {}};
  int uncertified_inside = 0;
  for (CellIndex k = 0; k < g.size(); ++k) {
    if (!m[k] && hull.strictly_contains(g.centre(k))) ++uncertified_inside;
  }
  RecordProperty("uncertified_centres_inside_raw_hull", uncertified_inside);
  EXPECT_GT(uncertified_inside, 0) << "the raw hull covers uncertified terrain";
  const PolygonWithHoles u = trace_outline(g, m).front();
  EXPECT_FALSE(is_subset(hull, u));
  // Mode kConcaveHull clips it to U.
  std::vector<safety::Disc> discs;
  for (CellIndex k = 0; k < g.size(); ++k) {
    if (m[k]) discs.push_back({g.centre(k), 0.75});
  }
  RegionParams params;
  params.mode = RegionParams::Mode::kConcaveHull;
  const Vec2 robot = g.centre(g.index(1, 1));
  const RegionResult r = build_certified_region(g, safety::Certificate(g, discs), robot, params);
  ASSERT_TRUE(r);
  EXPECT_TRUE(r.region->simplified) << "the clipped hull was used";
  EXPECT_TRUE(is_valid(r.region->polygon));
  EXPECT_TRUE(is_subset(r.region->polygon, r.region->exact));
  EXPECT_TRUE(r.region->polygon.strictly_contains(robot));
}

// G5: N -> infinity gives the convex hull; every point is inside or on the result; it is simple.
TEST(Geometry, G5ParkAndOhLimits) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 10.0);
  std::vector<Vec2> pts;
  for (int i = 0; i < 200; ++i) pts.push_back({u(rng), u(rng)});
  const Ring convex = concave_hull(pts, 1e9);
  for (std::size_t i = 0; i < convex.size(); ++i) {
    const Vec2 a = convex[i], b = convex[(i + 1) % convex.size()],
               c = convex[(i + 2) % convex.size()];
    EXPECT_GT((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x), 0.0) << "convex";
  }
  const Ring large_lambda = concave_hull(pts, 1.0, 1e9);
  EXPECT_EQ(large_lambda.size(), convex.size());
  for (double n : {1.0, 2.0, 3.0}) {
    const Ring hull = concave_hull(pts, n);
    const PolygonWithHoles poly{hull, {}};
    EXPECT_TRUE(is_valid(poly)) << n;
    EXPECT_LE(std::abs(poly.area()), std::abs(signed_area(convex)) + 1e-9);
    auto on_edge = [&](Vec2 p) {
      for (std::size_t i = 0; i < hull.size(); ++i) {
        const Vec2 a = hull[i], b = hull[(i + 1) % hull.size()];
        const double c = (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x);
        if (std::abs(c) < 1e-9 && std::min(a.x, b.x) <= p.x && p.x <= std::max(a.x, b.x))
          return true;
      }
      return false;
    };
    for (const Vec2& p : pts) {
      const bool vertex = std::find(hull.begin(), hull.end(), p) != hull.end();
      EXPECT_TRUE(vertex || poly.strictly_contains(p) || on_edge(p));
    }
  }
}

}  // namespace
}  // namespace saegt::geometry
