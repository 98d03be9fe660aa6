#include "saegt/control/diffeomorphism.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "saegt/core/error.hpp"

namespace saegt::control {
namespace {

using core::Vec2;

// The design note's reference L obstacle: root pentagon plus a child square, p = 20,
// epsilon = collar = 0.4, mu1 = 0.8, mu2 = 0.05, mitred collars, W = [-2, 7] x [-2, 6].
Diffeomorphism l_shape() {
  DiffeoParams p;
  p.p = 20;
  p.epsilon = 0.4;
  p.collar = 0.4;
  p.mu1 = 0.8;
  p.mu2 = 0.05;
  Diffeomorphism h({}, p);
  h.add_interior_obstacle(
      {{{0, 0}, {4, 0}, {4, 1}, {1, 1}, {0, 1}}, {{0, 1}, {1, 1}, {1, 3}, {0, 3}}},
      geometry::Box{{-2, -2}, {7, 6}});
  return h;
}

bool in_l(Vec2 x) {
  return (x.x >= 0 && x.x <= 4 && x.y >= 0 && x.y <= 1) ||
         (x.x >= 0 && x.x <= 1 && x.y >= 1 && x.y <= 3);
}

TEST(Diffeomorphism, NodeGeometryMatchesTheReferenceVector) {
  const Diffeomorphism h = l_shape();
  ASSERT_EQ(h.nodes().size(), 2u);
  const DiffeoNode& child = h.nodes()[0];
  const DiffeoNode& root = h.nodes()[1];
  EXPECT_FALSE(child.root);
  EXPECT_NEAR(child.c.x, 0.375, 1e-12);
  EXPECT_NEAR(child.c.y, 0.5, 1e-12);
  EXPECT_TRUE(root.root);
  EXPECT_NEAR(root.c.x, 1.8, 1e-12);
  EXPECT_NEAR(root.c.y, 0.6, 1e-12);
  EXPECT_NEAR(root.rho, 0.32, 1e-12);
}

// D1: the identity, exactly, outside every support.
TEST(Diffeomorphism, D1IdentityFarAway) {
  const Diffeomorphism h = l_shape();
  for (Vec2 x : {Vec2{6, 5}, Vec2{-1.5, -1.5}, Vec2{3, 3}, Vec2{5.5, 0.5}}) {
    const DiffeoValue v = h.eval(x);
    EXPECT_EQ(v.y, x);
    EXPECT_EQ(v.j[0][0], 1.0);
    EXPECT_EQ(v.j[0][1], 0.0);
    EXPECT_EQ(v.j[1][0], 0.0);
    EXPECT_EQ(v.j[1][1], 1.0);
  }
}

// D2: the exposed boundary of the obstacle lands on the model circle.
TEST(Diffeomorphism, D2BoundaryMapsOntoTheModelDisk) {
  const Diffeomorphism h = l_shape();
  const DiffeoNode& root = h.nodes()[1];
  double worst = 0;
  auto check = [&](Vec2 x) {
    const DiffeoValue v = h.eval(x);
    worst = std::max(worst, std::abs((v.y - root.c).norm() - root.rho));
  };
  for (double t = 0.05; t < 0.96; t += 0.05) {
    check({4.0 * t, 0.0});        // bottom
    check({4.0, 1.0 * t});        // right end
    check({1.0 + 3.0 * t, 1.0});  // top of the arm
    check({1.0, 1.0 + 2.0 * t});  // child, right side
    check({1.0 * t, 3.0});        // child, top
    check({0.0, 3.0 * t});        // left side
  }
  RecordProperty("max_circle_error", std::to_string(worst));
  EXPECT_LT(worst, 1e-9);
}

// D3 and D4: the analytic Jacobian matches central differences away from corners, and its
// determinant is positive on free samples; D9: no NaN anywhere.
TEST(Diffeomorphism, D3D4D9JacobianAndDeterminant) {
  const Diffeomorphism h = l_shape();
  double worst = 0, min_det = 1e9;
  int samples = 0;
  for (double x = -1.0; x <= 5.0; x += 0.037) {
    for (double y = -1.0; y <= 4.0; y += 0.041) {
      const Vec2 p{x, y};
      if (in_l(p)) continue;
      const DiffeoValue v = h.eval(p);
      ASSERT_TRUE(v.finite()) << x << " " << y;
      min_det = std::min(min_det, v.det());
      const double e = 1e-6;
      const DiffeoValue ax = h.eval({x + e, y}), bx = h.eval({x - e, y});
      const DiffeoValue ay = h.eval({x, y + e}), by = h.eval({x, y - e});
      const double fd[2][2] = {{(ax.y.x - bx.y.x) / (2 * e), (ay.y.x - by.y.x) / (2 * e)},
                               {(ax.y.y - bx.y.y) / (2 * e), (ay.y.y - by.y.y) / (2 * e)}};
      double scale = 1.0;
      for (auto& row : v.j) {
        for (double c : row) scale = std::max(scale, std::abs(c));
      }
      for (int r = 0; r < 2; ++r) {
        for (int c = 0; c < 2; ++c) worst = std::max(worst, std::abs(fd[r][c] - v.j[r][c]) / scale);
      }
      ++samples;
    }
  }
  RecordProperty("max_relative_jacobian_error", std::to_string(worst));
  RecordProperty("min_det", std::to_string(min_det));
  EXPECT_GT(samples, 10000);
  EXPECT_LT(worst, 1e-4) << "analytic vs finite-difference Jacobian";
  EXPECT_GT(min_det, 0.0);
  // D9: the line through the child's centre parallel to its shared edge.
  const DiffeoNode& child = h.nodes()[0];
  for (double x = -2; x <= 7; x += 0.01) EXPECT_TRUE(h.eval({x, child.c.y}).finite());
}

TEST(DiffeoParams, Validation) {
  DiffeoParams p;
  p.p = 3;
  EXPECT_THROW(p.validate(), core::ConfigError);
  p = DiffeoParams{};
  p.epsilon = 0;
  EXPECT_THROW(p.validate(), core::ConfigError);
}

}  // namespace
}  // namespace saegt::control

namespace saegt::control {
namespace {

// D2 for a boundary pocket: [3, 5] x [0, 2] on the bottom of [0, 10]^2 is squeezed onto the
// border: its exposed boundary maps to y = 0; the map stays finite with a positive determinant.
TEST(Diffeomorphism, D2BoundaryPocketIsSqueezedOntoTheBorder) {
  Diffeomorphism h({}, DiffeoParams{});
  const geometry::Box w{{0, 0}, {10, 10}};
  h.add_boundary_obstacle({{{3, 0}, {5, 0}, {5, 2}, {3, 2}}}, w);
  h.separate_collars();
  ASSERT_EQ(h.nodes().size(), 1u);
  EXPECT_TRUE(h.nodes()[0].boundary);
  EXPECT_LT(h.nodes()[0].c.y, 0.0);
  double worst = 0;
  for (double t = 0.02; t < 0.99; t += 0.02) {
    for (Vec2 x : {Vec2{3, 2 * t}, Vec2{5, 2 * t}, Vec2{3 + 2 * t, 2}}) {
      const DiffeoValue v = h.eval(x);
      ASSERT_TRUE(v.finite());
      worst = std::max(worst, std::abs(v.y.y));
    }
  }
  RecordProperty("max_border_error", std::to_string(worst));
  EXPECT_LT(worst, 1e-9);
  for (double x = 2.0; x <= 6.0; x += 0.05) {
    for (double y = 0.01; y <= 3.0; y += 0.05) {
      if (x > 3 && x < 5 && y < 2) continue;
      const DiffeoValue v = h.eval({x, y});
      ASSERT_TRUE(v.finite());
      EXPECT_GT(v.det(), 0.0) << x << " " << y;
      EXPECT_GE(v.y.y, -1e-12) << "free space maps into W";
    }
  }
}

// D8 (part): after separation no collar overlaps another obstacle's piece.
TEST(Diffeomorphism, D8CollarsMissOtherObstacles) {
  DiffeoParams p;
  p.collar = 1.0;
  p.epsilon = 1.0;
  Diffeomorphism h({}, p);
  const geometry::Box w{{-5, -5}, {10, 10}};
  h.add_interior_obstacle({{{0, 0}, {1, 0}, {1, 1}, {0, 1}}}, w);
  h.add_interior_obstacle({{{1.5, 0}, {2.5, 0}, {2.5, 1}, {1.5, 1}}}, w);  // 0.5 m away
  h.separate_collars();
  for (const DiffeoNode& n : h.nodes()) EXPECT_LE(n.collar_width, 0.5 + 1e-12);
  // The model disks stay disjoint and the map stays finite between the obstacles.
  const auto disks = h.model_disks();
  ASSERT_EQ(disks.size(), 2u);
  EXPECT_GT((disks[0].first - disks[1].first).norm(), disks[0].second + disks[1].second);
  for (double y = -0.4; y <= 1.4; y += 0.05) EXPECT_TRUE(h.eval({1.25, y}).finite());
}

}  // namespace
}  // namespace saegt::control

namespace saegt::control {
namespace {

// C4/C5: closed loop on the L obstacle, 3 starts x 3 goals, k = 1, dt = 0.05, v_max = 0.5: every
// run stays in the free space at every step and converges; the shield is counted.
TEST(DiffeoController, C4C5ConvergesAroundTheLShapeSafely) {
  const Diffeomorphism h = l_shape();
  const geometry::Box w{{-2, -2}, {7, 6}};
  geometry::PolygonWithHoles free_space;
  free_space.outer = {w.min, {w.max.x, w.min.y}, w.max, {w.min.x, w.max.y}};
  free_space.holes = {{{0, 0}, {0, 3}, {1, 3}, {1, 1}, {4, 1}, {4, 0}}};  // clockwise
  DiffeoControlParams p;
  p.gain = 1.0;
  p.max_speed = 0.5;
  int converged = 0;
  long halvings = 0, steps = 0;
  for (Vec2 start : {Vec2{2.0, 2.5}, Vec2{-1.0, 4.0}, Vec2{5.5, 3.0}}) {
    for (Vec2 goal : {Vec2{2.0, -1.0}, Vec2{0.5, -1.5}, Vec2{5.0, -0.5}}) {
      const Vec2 model_goal = h.eval(goal).y;
      Vec2 x = start;
      for (int k = 0; k < 4000 && (x - goal).norm() > 1e-3; ++k) {
        const DiffeoStep s = diffeo_step(h, x, model_goal, 0.05, w, free_space, p);
        ASSERT_FALSE(s.fault) << s.reason << " at " << x.x << " " << x.y;
        halvings += s.shield_halvings;
        x = x + s.velocity * 0.05;
        ++steps;
        ASSERT_TRUE(free_space.strictly_contains(x));
      }
      converged += (x - goal).norm() <= 1e-3;
    }
  }
  RecordProperty("converged", converged);
  RecordProperty("shield_halvings", static_cast<int>(halvings));
  RecordProperty("steps", static_cast<int>(steps));
  EXPECT_EQ(converged, 9);
}

// C7: a forced singular Jacobian (det_min above any det) is reported as a fault.
TEST(DiffeoController, C7DeterminantGuardRaisesAFault) {
  const Diffeomorphism h = l_shape();
  const geometry::Box w{{-2, -2}, {7, 6}};
  geometry::PolygonWithHoles free_space;
  free_space.outer = {w.min, {w.max.x, w.min.y}, w.max, {w.min.x, w.max.y}};
  DiffeoControlParams p;
  p.det_min = 1e9;
  const DiffeoStep s = diffeo_step(h, {2.0, 2.0}, {0, 0}, 0.05, w, free_space, p);
  EXPECT_TRUE(s.fault);
  EXPECT_EQ(s.velocity, (Vec2{0, 0}));
}

}  // namespace
}  // namespace saegt::control

namespace saegt::control {
namespace {

// D5: free points map into the model free space (inside W, outside the model disk).
// D6: images of small free grid cells keep a positive orientation (discrete injectivity).
TEST(Diffeomorphism, D5D6FreeSpaceMapsIntoTheModelAndKeepsOrientation) {
  const Diffeomorphism h = l_shape();
  const auto disks = h.model_disks();
  ASSERT_EQ(disks.size(), 1u);
  double clearance = 1e9;
  for (double x = -1.9; x <= 6.9; x += 0.05) {
    for (double y = -1.9; y <= 5.9; y += 0.05) {
      const Vec2 p{x, y};
      if (in_l(p) || in_l({x + 0.05, y}) || in_l({x, y + 0.05}) || in_l({x + 0.05, y + 0.05}))
        continue;
      // Away from the obstacle's vertices, where the R-functions are not smooth.
      bool near_vertex = false;
      for (Vec2 v : {Vec2{0, 0}, Vec2{4, 0}, Vec2{4, 1}, Vec2{1, 1}, Vec2{1, 3}, Vec2{0, 3}}) {
        near_vertex = near_vertex || (p - v).norm() < 0.12;
      }
      if (near_vertex) continue;
      const Vec2 a = h.eval(p).y, b = h.eval({x + 0.05, y}).y, c = h.eval({x, y + 0.05}).y;
      clearance = std::min(clearance, (a - disks[0].first).norm() - disks[0].second);
      EXPECT_GE(a.x, -2 - 1e-12);
      EXPECT_LE(a.x, 7 + 1e-12);
      EXPECT_GT((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x), 0.0) << x << " " << y;
    }
  }
  RecordProperty("min_model_clearance", std::to_string(clearance));
  EXPECT_GT(clearance, 0.0);
}

// D7: each node keeps rays from its centre and is monotone along them.
TEST(Diffeomorphism, D7NodeMapsKeepRaysAndOrder) {
  const Diffeomorphism h = l_shape();
  for (const DiffeoNode& node : h.nodes()) {
    Diffeomorphism single({node}, h.params());
    for (double ang = 0.05; ang < 2 * M_PI; ang += 0.1) {
      const Vec2 dir{std::cos(ang), std::sin(ang)};
      double last = -1.0;
      for (double t = 0.6; t < 4.0; t += 0.05) {
        const Vec2 x = node.c + dir * t;
        if (in_l(x)) continue;
        const Vec2 y = single.eval(x).y - node.c;
        EXPECT_NEAR(y.x * dir.y - y.y * dir.x, 0.0, 1e-9) << "ray kept";
        const double r = y.x * dir.x + y.y * dir.y;
        EXPECT_GT(r, last - 1e-12) << "monotone along the ray";
        last = r;
      }
    }
  }
}

// D10: no Jacobian jump across the extension of the root's collinear top edge (y = 1).
TEST(Diffeomorphism, D10NoJumpAcrossCollinearEdgeExtensions) {
  const Diffeomorphism h = l_shape();
  for (double x = 4.05; x < 4.4; x += 0.05) {
    const DiffeoValue a = h.eval({x, 1.0 - 1e-7}), b = h.eval({x, 1.0 + 1e-7});
    for (int r = 0; r < 2; ++r) {
      for (int c = 0; c < 2; ++c) EXPECT_NEAR(a.j[r][c], b.j[r][c], 1e-4) << x;
    }
  }
}

// D11: two separated obstacles give the same map whatever their order.
TEST(Diffeomorphism, D11ObstacleOrderDoesNotMatter) {
  const geometry::Box w{{-5, -5}, {12, 10}};
  const std::vector<ConvexPolygon> a{{{0, 0}, {1, 0}, {1, 1}, {0, 1}}};
  const std::vector<ConvexPolygon> b{{{4, 0}, {5, 0}, {5, 1}, {4, 1}},
                                     {{4, 1}, {5, 1}, {5, 2}, {4, 2}}};
  Diffeomorphism ab({}, DiffeoParams{}), ba({}, DiffeoParams{});
  ab.add_interior_obstacle(a, w);
  ab.add_interior_obstacle(b, w);
  ab.separate_collars();
  ba.add_interior_obstacle(b, w);
  ba.add_interior_obstacle(a, w);
  ba.separate_collars();
  for (double x = -1; x < 7; x += 0.13) {
    for (double y = -1; y < 3; y += 0.11) {
      const DiffeoValue u = ab.eval({x, y}), v = ba.eval({x, y});
      EXPECT_NEAR(u.y.x, v.y.x, 1e-12);
      EXPECT_NEAR(u.y.y, v.y.y, 1e-12);
    }
  }
}

// C9: after the certified region grows (a new, larger map), the robot is still in the free space
// and the controller keeps moving it towards the goal.
TEST(DiffeoController, C9MotionContinuesAfterAMapUpdate) {
  const geometry::Box w0{{-2, -2}, {5, 5}}, w1{{-2, -2}, {7, 6}};
  Diffeomorphism before({}, DiffeoParams{});
  before.add_interior_obstacle({{{0, 0}, {4, 0}, {4, 1}, {0, 1}}}, w0);
  const Diffeomorphism after = l_shape();
  auto free_of = [](const geometry::Box& w, std::vector<geometry::Ring> holes) {
    geometry::PolygonWithHoles p;
    p.outer = {w.min, {w.max.x, w.min.y}, w.max, {w.min.x, w.max.y}};
    p.holes = std::move(holes);
    return p;
  };
  const auto f0 = free_of(w0, {{{0, 0}, {0, 1}, {4, 1}, {4, 0}}});
  const auto f1 = free_of(w1, {{{0, 0}, {0, 3}, {1, 3}, {1, 1}, {4, 1}, {4, 0}}});
  const Vec2 goal{2.0, -1.0};
  Vec2 x{3.0, 3.0};
  DiffeoControlParams p;
  for (int k = 0; k < 20; ++k) {
    const DiffeoStep s = diffeo_step(before, x, before.eval(goal).y, 0.05, w0, f0, p);
    ASSERT_FALSE(s.fault);
    x = x + s.velocity * 0.05;
  }
  ASSERT_TRUE(f1.strictly_contains(x)) << "inside the new free space";
  const double d0 = (x - goal).norm();
  for (int k = 0; k < 400 && (x - goal).norm() > 1e-3; ++k) {
    const DiffeoStep s = diffeo_step(after, x, after.eval(goal).y, 0.05, w1, f1, p);
    ASSERT_FALSE(s.fault) << s.reason;
    x = x + s.velocity * 0.05;
    ASSERT_TRUE(f1.strictly_contains(x));
  }
  EXPECT_LT((x - goal).norm(), d0);
}

}  // namespace
}  // namespace saegt::control
