// PathTracker: turn in place, drive, reach every waypoint; the shield stops the rover at a wall.
#include "saegt/control/path_tracker.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "saegt/core/error.hpp"
#include "saegt/sim/terrain.hpp"
#include "saegt/sim/world.hpp"

namespace saegt::control {
namespace {

using core::Vec2;

TEST(PathTracker, FollowsAnLShapedPath) {
  TrackerParams p;
  PathTracker t(p);
  t.set_path({{0, 0}, {3, 0}, {3, 2}});
  Pose2 pose{{0, 0}, M_PI / 2};  // facing +y: must turn first
  const auto always = [](Vec2, Vec2, double) { return true; };
  double max_dev = 0.0;
  int steps = 0;
  for (; steps < 1000; ++steps) {
    const TrackerCommand c = t.step(pose, 0.1, always);
    if (c.done) break;
    max_dev = std::max(max_dev, t.deviation(pose.p));
    EXPECT_LE(std::abs(c.v), p.speed + 1e-12);
    EXPECT_LE(std::abs(c.omega), p.turn_rate + 1e-12);
    pose = predict_unicycle(pose, c.v, c.omega, 0.1);
  }
  EXPECT_LT(steps, 1000);
  EXPECT_LT((pose.p - Vec2{3, 2}).norm(), p.waypoint_tolerance + 1e-9);
  EXPECT_LT(max_dev, 0.01);
}

TEST(PathTracker, ShieldStopsBeforeAWall) {
  PathTracker t(TrackerParams{});
  t.set_path({{0, 0}, {5, 0}});
  // The certified region ends at x = 2 (for the footprint centre).
  const auto wall = [](Vec2 a, Vec2 b, double extra) { return std::max(a.x, b.x) + extra <= 2.0; };
  Pose2 pose{{0, 0}, 0.0};
  bool shielded = false;
  for (int i = 0; i < 200; ++i) {
    const TrackerCommand c = t.step(pose, 0.1, wall);
    shielded = shielded || c.shielded;
    const Pose2 next = predict_unicycle(pose, c.v, c.omega, 0.1);
    ASSERT_LE(next.p.x, 2.0 + 1e-12);
    pose = next;
  }
  EXPECT_TRUE(shielded);
  EXPECT_GT(pose.p.x, 1.9);  // it got close, then stopped
}

// A path of the exact planner's kind: straight, a quarter circle of radius 0.5 (circumscribed
// pieces of 0.1 rad), straight. The curvature tracker follows it without turning in place, within
// 1 cm, with |omega / v| <= 1 / turning_radius, and at full speed except on the arc where the turn
// rate limits it: the time is within 2 % of the ideal.
TEST(PathTracker, CurvatureModeFollowsTangentsAndArcsExactly) {
  TrackerParams p;
  p.turning_radius = 0.4;
  p.speed = 0.4;
  p.turn_rate = 1.0;
  PathTracker t(p);
  std::vector<Vec2> path{{0, 0}, {2, 0}};
  const double rho = 0.5, step = M_PI / 2 / 16;
  const Vec2 centre{2, rho};
  for (int i = 0; i < 16; ++i) {
    const double a = -M_PI / 2 + (i + 0.5) * step;
    const double r = rho / std::cos(step / 2);
    path.push_back(centre + Vec2{r * std::cos(a), r * std::sin(a)});
  }
  path.push_back({2 + rho, rho});
  path.push_back({2 + rho, rho + 2});
  const double length = core::polyline_length(path);
  t.set_path(path);
  Pose2 pose{{0, 0}, 0.0};
  const auto always = [](Vec2, Vec2, double) { return true; };
  double max_dev = 0.0, time = 0.0, ideal = 0.0;
  int steps = 0, in_place = 0;
  for (; steps < 2000; ++steps) {
    const TrackerCommand c = t.step(pose, 0.1, always);
    if (c.done) break;
    max_dev = std::max(max_dev, t.deviation(pose.p));
    if (c.v == 0.0 && c.omega != 0.0) ++in_place;
    if (c.v > 0) {
      EXPECT_LE(std::abs(c.omega / c.v), 1.0 / p.turning_radius + 1e-9);
    }
    EXPECT_LE(std::abs(c.omega), p.turn_rate + 1e-9);
    pose = predict_unicycle(pose, c.v, c.omega, 0.1);
    time += 0.1;
  }
  // Ideal: full speed on the straights, turn_rate x rho on the arc (0.5 m/s > 0.4: full speed).
  ideal = length / p.speed;
  EXPECT_LT(steps, 2000);
  EXPECT_EQ(in_place, 0);
  EXPECT_LT(max_dev, 0.01);
  EXPECT_LT((pose.p - path.back()).norm(), p.waypoint_tolerance + 1e-9);
  EXPECT_LT(time, 1.02 * ideal + 0.1);
}

// A rover that turns in place, on the same smooth path (set_path(..., true)): it rotates in place
// only at the start, where the path leaves 90 degrees from its heading (rotate-to-heading), then
// follows the tangents and the arc by curvature, within 1 cm and 2 % of the ideal time after the
// rotation; on a polyline with corners (smooth = false) it stops to turn at every corner.
TEST(PathTracker, SmoothPathsAreFollowedByCurvatureWithoutATurningRadius) {
  TrackerParams p;
  p.speed = 0.4;
  p.turn_rate = 1.0;
  std::vector<Vec2> path{{0, 0}, {2, 0}};
  const double rho = 0.5, step = M_PI / 2 / 16;
  const Vec2 centre{2, rho};
  for (int i = 0; i < 16; ++i) {
    const double a = -M_PI / 2 + (i + 0.5) * step;
    path.push_back(centre + Vec2{rho / std::cos(step / 2) * std::cos(a),
                                 rho / std::cos(step / 2) * std::sin(a)});
  }
  path.push_back({2 + rho, rho});
  path.push_back({2 + rho, rho + 2});
  const auto always = [](Vec2, Vec2, double) { return true; };
  for (bool smooth : {true, false}) {
    SCOPED_TRACE(smooth);
    PathTracker t(p);
    t.set_path(path, smooth);
    Pose2 pose{{0, 0}, M_PI / 2};  // facing +y: 90 degrees off the first piece
    double max_dev = 0.0, time_moving = 0.0;
    int in_place = 0, steps = 0;
    for (; steps < 3000; ++steps) {
      const TrackerCommand c = t.step(pose, 0.1, always);
      if (c.done) break;
      max_dev = std::max(max_dev, t.deviation(pose.p));
      if (c.v == 0.0 && c.omega != 0.0) {
        ++in_place;
      } else {
        time_moving += 0.1;
      }
      pose = predict_unicycle(pose, c.v, c.omega, 0.1);
    }
    EXPECT_LT(steps, 3000);
    EXPECT_LT((pose.p - path.back()).norm(), p.waypoint_tolerance + 1e-9);
    if (smooth) {
      EXPECT_LE(in_place, 16);  // the initial quarter turn, and nothing after it
      EXPECT_LT(max_dev, 0.01);
      EXPECT_LT(time_moving, 1.02 * core::polyline_length(path) / p.speed + 0.2);
    } else {
      EXPECT_GT(in_place, 16);  // it also stops at the arc's corners
    }
  }
}

// The curvature tracker's shield: it keeps the curvature and halves the speed, then stops; the
// rover never crosses the wall.
TEST(PathTracker, CurvatureModeShieldStopsBeforeAWall) {
  TrackerParams p;
  p.turning_radius = 0.5;
  PathTracker t(p);
  t.set_path({{0, 0}, {5, 0}});
  const auto wall = [](Vec2 a, Vec2 b, double extra) { return std::max(a.x, b.x) + extra <= 2.0; };
  Pose2 pose{{0, 0.05}, 0.1};
  bool shielded = false;
  for (int i = 0; i < 300; ++i) {
    const TrackerCommand c = t.step(pose, 0.1, wall);
    shielded = shielded || c.shielded;
    const Pose2 next = predict_unicycle(pose, c.v, c.omega, 0.1);
    ASSERT_LE(next.p.x, 2.0 + 1e-12);
    pose = next;
  }
  EXPECT_TRUE(shielded);
  EXPECT_GT(pose.p.x, 1.9);
  TrackerParams bad;
  bad.turning_radius = -1;
  EXPECT_THROW(PathTracker{bad}, core::ConfigError);
}

TEST(PathTracker, PredictMatchesStraightAndArc) {
  const Pose2 s = predict_unicycle({{1, 1}, 0.0}, 1.0, 0.0, 2.0);
  EXPECT_NEAR(s.p.x, 3.0, 1e-12);
  const Pose2 q = predict_unicycle({{0, 0}, 0.0}, M_PI / 2, M_PI / 2, 1.0);  // quarter turn, r = 1
  EXPECT_NEAR(q.p.x, 1.0, 1e-12);
  EXPECT_NEAR(q.p.y, 1.0, 1e-12);
  EXPECT_NEAR(q.theta, M_PI / 2, 1e-12);
}

// The tracker's prediction is the simulator's integration (sim/ may not depend on control/, so
// the formula lives in both; this keeps them equal).
TEST(PathTracker, PredictionMatchesTheSimulator) {
  auto field = std::make_shared<sim::FeatureField>(1.0, std::vector<sim::FeatureField::Bump>{},
                                                   std::vector<sim::FeatureField::Ridge>{},
                                                   sim::Rect{{-50, -50}, {50, 50}});
  sim::AgentSpec a;
  a.kind = sim::AgentKind::kUnicycle;
  a.start = {0.3, -0.2};
  a.heading = 0.4;
  a.max_speed = 2.0;
  a.max_turn_rate = 2.0;
  sim::World world(field, 0.0, {a});
  Pose2 pose{a.start, a.heading};
  const double cmds[][2] = {{0.5, 0.0}, {0.5, 0.7}, {1.2, -1.5}, {0.0, 1.0}, {0.3, 1e-13}};
  for (int i = 0; i < 50; ++i) {
    const auto& c = cmds[i % 5];
    world.command_unicycle(0, c[0], c[1]);
    world.step(0.1);
    pose = predict_unicycle(pose, c[0], c[1], 0.1);
    ASSERT_DOUBLE_EQ(pose.p.x, world.state(0).position.x) << i;
    ASSERT_DOUBLE_EQ(pose.p.y, world.state(0).position.y) << i;
    ASSERT_DOUBLE_EQ(std::remainder(pose.theta - world.state(0).heading, 2 * M_PI) + 1.0, 1.0);
  }
}

}  // namespace
}  // namespace saegt::control
