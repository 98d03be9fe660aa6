#include "saegt/mission/scout_mission.hpp"

#include <gtest/gtest.h>

#include <random>

#include "saegt/core/error.hpp"
#include "saegt/mission/certified_path.hpp"

namespace saegt::mission {
namespace {

using core::CellIndex;
using core::Vec2;

core::Grid grid_of(int nx, int ny, double res) {
  core::GridParams p;
  p.nx = nx;
  p.ny = ny;
  p.resolution = res;
  return core::Grid(p);
}

// Every segment of a planned path lies in the certificate (checked densely), on random safe sets.
TEST(CertifiedPathPlanner, PathsStayInsideTheCertificate) {
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const core::Grid g = grid_of(30, 30, 0.5);
  int planned = 0, refused = 0;
  for (int trial = 0; trial < 40; ++trial) {
    safety::SafetyParams p;
    p.lipschitz = 1.0;
    p.h = 1.0;
    p.safe_update = safety::SafeUpdate::kClosure;
    const CellIndex start = g.index(15, 15);
    safety::SafetyMap m(g, p, {start});
    m.begin_step();
    for (CellIndex k = 0; k < g.size(); ++k) {
      const double l = 1.0 + 0.8 * u01(rng) * (u01(rng) < 0.7 ? 1.0 : 0.0);
      m.intersect(k, l, l + 1.0);
    }
    m.update_safe_set();
    m.begin_step();
    m.update_safe_set();  // the certificate now holds the discs of the grown set
    const safety::Certificate cert = safety::Certificate::from_safety(m);
    CertifiedPathPlanner planner(g);
    for (int q = 0; q < 10; ++q) {
      const auto& cells = m.safe_cells();
      const Vec2 to = g.centre(cells[rng() % cells.size()]);
      const auto path = planner.plan(m, cert, g.centre(start), to);
      if (!path) {
        ++refused;
        continue;
      }
      ++planned;
      ASSERT_GE(path->size(), 2u);
      EXPECT_EQ(path->front(), g.centre(start));
      EXPECT_EQ(path->back(), to);
      for (std::size_t i = 1; i < path->size(); ++i) {
        for (int s = 0; s <= 200; ++s) {
          const Vec2 x = (*path)[i - 1] + ((*path)[i] - (*path)[i - 1]) * (s / 200.0);
          ASSERT_TRUE(cert.contains(x)) << "trial " << trial << " segment " << i;
        }
      }
    }
  }
  EXPECT_GT(planned, 200);
  RecordProperty("refused", refused);
}

TEST(CertifiedPathPlanner, RefusesTargetsOutsideTheCertificate) {
  const core::Grid g = grid_of(10, 10, 1.0);
  safety::SafetyParams p;
  p.lipschitz = 1.0;
  p.h = 0.0;
  safety::SafetyMap m(g, p, {g.index(2, 2)});
  m.begin_step();
  m.update_safe_set();
  const safety::Certificate cert = safety::Certificate::from_safety(m);
  CertifiedPathPlanner planner(g);
  EXPECT_FALSE(planner.plan(m, cert, g.centre(g.index(2, 2)), {8.5, 8.5}).has_value());
  EXPECT_TRUE(planner.plan(m, cert, g.centre(g.index(2, 2)), g.centre(g.index(2, 2))));
}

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
}

// A flat, safe world: the scout must reach a goal 4 m away, moving only inside the certificate.
TEST(ScoutMission, ReachesAGoalOnSafeTerrainStayingCertified) {
  const core::Grid g = grid_of(24, 12, 0.25);
  ScoutParams p;
  p.explorer.gp.kernel = {300.0, 0.8, 10.0, 1500.0, 0.0};
  p.explorer.safety.beta = 9.0;
  p.explorer.safety.lipschitz = 100.0;
  p.explorer.safety.h = 1000.0;
  p.explorer.goal = Vec2{5.1, 1.6};
  p.speed = 0.5;
  p.max_iterations = 200;
  const Vec2 start = g.centre(g.index(2, 6));
  ScoutMission m(g, p, {g.index(2, 6)}, start);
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
