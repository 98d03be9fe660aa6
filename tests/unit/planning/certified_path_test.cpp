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

}  // namespace
}  // namespace saegt::planning
