#include "saegt/mission/scout_mission.hpp"

#include <gtest/gtest.h>

#include "flat_world.hpp"

#include "saegt_test/grids.hpp"

#include <random>

#include "saegt/core/error.hpp"

namespace saegt::mission {
namespace {

using core::CellIndex;
using core::Vec2;

using test::grid_of;

TEST(ScoutParams, ValidationNamesTheKey) {
  ScoutParams p;
  p.speed = 0;
  try {
    p.validate();
    FAIL();
  } catch (const core::ConfigError& e) {
    EXPECT_EQ(e.key(), "scout.speed");
  }
  p = ScoutParams{};
  p.max_iterations = 0;
  EXPECT_THROW(p.validate(), core::ConfigError);
  p = ScoutParams{};
  p.agent_wait_rounds = 0;
  try {
    p.validate();
    FAIL();
  } catch (const core::ConfigError& e) {
    EXPECT_EQ(e.key(), "scout.agent_wait_rounds");
  }
}

// A flat, safe world: the scout must reach a goal 4 m away, moving only inside the certificate.
TEST(ScoutMission, ReachesAGoalOnSafeTerrainStayingCertified) {
  const test::FlatWorld w;
  const core::Grid& g = w.grid;
  const ScoutParams& p = w.params;
  const Vec2 start = w.start;
  ScoutMission m(g, p, {w.start_cell}, start);
  std::mt19937_64 rng(1);
  std::normal_distribution<double> noise(0.0, 10.0);
  Vec2 pos = start;
  std::vector<gp::Measurement> readings;
  int ticks = 0;
  double dt = 0.1;
  while (!m.done() && ticks < 100000) {
    const ScoutCommand cmd = m.tick(pos, dt, readings);
    readings.clear();
    if (m.done()) break;
    ASSERT_LE(cmd.velocity.norm(), p.speed + 1e-9);
    const Vec2 next = pos + cmd.velocity * dt;
    // The straight motion of this period lies inside the certificate valid now.
    ASSERT_TRUE(m.certificate().covers_segment(pos, next)) << "tick " << ticks;
    pos = next;
    if (cmd.measure) readings.push_back({pos, 1500.0 + noise(rng)});
    ++ticks;
  }
  EXPECT_EQ(m.outcome(), Outcome::kReachedGoal) << to_string(m.outcome());
  EXPECT_LE((pos - *p.explorer.goal).norm(), p.goal_tolerance);
  EXPECT_GT(m.iterations(), 1);
}

// Drives `m` on the flat world to its end; returns the walked path length. Every period's motion
// lies in the certificate valid for it.
double walk_flat_world(ScoutMission& m, Vec2 pos) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 10.0);
  std::vector<gp::Measurement> readings;
  double walked = 0.0;
  for (int ticks = 0; !m.done() && ticks < 100000; ++ticks) {
    const ScoutCommand cmd = m.tick(pos, 0.1, readings);
    readings.clear();
    const Vec2 next = pos + cmd.velocity * 0.1;
    EXPECT_TRUE(m.certificate().covers_segment(pos, next)) << "tick " << ticks;
    walked += (next - pos).norm();
    pos = next;
    if (cmd.measure) readings.push_back({pos, 1500.0 + noise(rng)});
  }
  EXPECT_EQ(m.outcome(), Outcome::kReachedGoal) << to_string(m.outcome());
  return walked;
}

// The reference of a mission is the certified shortest path of each leg: the grid controller walks
// exactly it; the diffeomorphic controller walks the legs in plain view straight, so on flat
// ground it never walks more than the reference, and more without straight legs (the negative
// control: the model's flow is not a straight line).
TEST(ScoutMission, ReferencePathAndStraightLegs) {
  const test::FlatWorld w;
  ScoutParams p = w.params;
  p.controller = Controller::kGrid;
  ScoutMission grid(w.grid, p, {w.start_cell}, w.start);
  const double grid_walked = walk_flat_world(grid, w.start);
  EXPECT_NEAR(grid_walked, grid.reference_path_m(), 1e-9);
  EXPECT_EQ(grid.straight_legs(), 0);

  p.controller = Controller::kDiffeomorphic;
  ScoutMission straight(w.grid, p, {w.start_cell}, w.start);
  const double walked = walk_flat_world(straight, w.start);
  EXPECT_GT(straight.straight_legs(), 0);
  EXPECT_GT(straight.reference_path_m(), 0.0);
  EXPECT_LE(walked, straight.reference_path_m() + 1e-9);

  p.straight_legs = false;
  ScoutMission model(w.grid, p, {w.start_cell}, w.start);
  const double model_walked = walk_flat_world(model, w.start);
  EXPECT_EQ(model.straight_legs(), 0);
  EXPECT_GT(model_walked, model.reference_path_m() + 1e-6);
}

TEST(ScoutMission, EndsWithNoFrontierWhenNothingCanBeCertified) {
  const core::Grid g = grid_of(8, 8, 0.5);
  ScoutParams p;
  p.explorer.gp.kernel = {300.0, 0.8, 10.0, 1500.0, 0.0};
  p.explorer.safety.lipschitz = 100.0;
  p.explorer.safety.h = 1000.0;
  p.explorer.goal = Vec2{3.7, 3.7};
  ScoutMission m(g, p, {g.index(1, 1)}, g.centre(g.index(1, 1)));
  Vec2 pos = g.centre(g.index(1, 1));
  std::vector<gp::Measurement> readings;
  for (int i = 0; i < 1000 && !m.done(); ++i) {
    const ScoutCommand cmd = m.tick(pos, 0.1, readings);
    readings.clear();
    pos = pos + cmd.velocity * 0.1;
    if (cmd.measure) readings.push_back({pos, 500.0});  // everything reads as dangerous
  }
  EXPECT_TRUE(m.done());
  EXPECT_EQ(m.outcome(), Outcome::kNoFrontier);
  EXPECT_EQ(pos, g.centre(g.index(1, 1)));  // it never left S_0's centre
}

}  // namespace
}  // namespace saegt::mission
