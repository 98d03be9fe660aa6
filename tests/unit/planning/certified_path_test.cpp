// planning::CertifiedPathPlanner: shortest paths over certified cells whose every segment the
// certified discs cover.
#include "saegt/planning/certified_path.hpp"

#include <gtest/gtest.h>

#include <random>

#include "test_util.hpp"

namespace saegt::planning {
namespace {

using core::CellIndex;
using core::Vec2;
using test::grid_of;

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

// With other agents, every segment keeps body + disc radius + margin from the disc's centre
// (and the path is longer than the blocked straight line); without them the path is that line
// (negative control). A goal inside a disc has no path; from a start inside one the path never
// comes closer to it than the start.
TEST(CertifiedPathPlanner, KeepsClearOfOtherAgents) {
  const core::Grid g = grid_of(30, 30, 0.5);
  safety::SafetyParams p;
  p.lipschitz = 1.0;
  p.h = 1.0;
  p.safe_update = safety::SafeUpdate::kClosure;
  safety::SafetyMap m(g, p, {g.index(15, 15)});
  for (int step = 0; step < 3; ++step) {
    m.begin_step();
    for (CellIndex k = 0; k < g.size(); ++k) m.intersect(k, 1.8, 2.8);
    m.update_safe_set();
  }
  const safety::Certificate cert = safety::Certificate::from_safety(m);
  CertifiedPathPlanner planner(g);
  const Vec2 from{4.25, 7.75}, to{11.25, 7.75}, c{7.75, 7.8};
  const auto straight = planner.plan(m, cert, from, to);
  ASSERT_TRUE(straight);
  EXPECT_EQ(straight->size(), 2u);
  const AgentClearance agents{{{c, 0.3, 0.5}}, 0.2, 0.1};
  const auto around = planner.plan(m, cert, from, to, &agents);
  ASSERT_TRUE(around);
  EXPECT_GT(around->size(), 2u);
  auto closest = [&](const std::vector<Vec2>& path) {
    double d = 1e9;
    for (std::size_t i = 1; i < path.size(); ++i) {
      for (int s = 0; s <= 400; ++s) {
        const Vec2 x = path[i - 1] + (path[i] - path[i - 1]) * (s / 400.0);
        d = std::min(d, (x - c).norm());
        EXPECT_TRUE(cert.contains(x));
      }
    }
    return d;
  };
  EXPECT_GE(closest(*around), 0.6 - 1e-9);
  EXPECT_LT(closest(*straight), 0.6);
  EXPECT_FALSE(planner.plan(m, cert, from, c + Vec2{0.3, 0.0}, &agents));
  const Vec2 near = c + Vec2{0.0, -0.45};
  const auto away = planner.plan(m, cert, near, to, &agents);
  ASSERT_TRUE(away);
  EXPECT_GE(closest(*away), 0.45 - 1e-9);
}

}  // namespace
}  // namespace saegt::planning
