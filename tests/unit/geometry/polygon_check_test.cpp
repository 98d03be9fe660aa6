// Exact polygon checks: containment in certified squares against an independent reference (CGAL's
// exact Boolean difference), whole segments, rings, discs.
#include "saegt/geometry/polygon_check.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "saegt/geometry/cell_region.hpp"
#include "saegt/geometry/certified_region.hpp"
#include "test_util.hpp"

namespace saegt::geometry {
namespace {

using core::Vec2;

using test::grid_of;

// A random blob: one 4-connected component of a union of random discs of cells, without
// diagonal pinches, so that its outline is one simple polygon (possibly with holes).
CellMask blob(const core::Grid& g, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  CellMask m(static_cast<std::size_t>(g.size()), 0);
  const int discs = 3 + static_cast<int>(rng() % 6);
  for (int d = 0; d < discs; ++d) {
    const double cx = g.nx() * (0.2 + 0.6 * u01(rng)), cy = g.ny() * (0.2 + 0.6 * u01(rng));
    const double r = 2.0 + 0.25 * g.nx() * u01(rng);
    for (int iy = 0; iy < g.ny(); ++iy) {
      for (int ix = 0; ix < g.nx(); ++ix) {
        if (std::hypot(ix + 0.5 - cx, iy + 0.5 - cy) < r) m[g.index(ix, iy)] = 1;
      }
    }
  }
  // Random holes.
  for (int k = 0; k < g.size() / 40; ++k) m[rng() % static_cast<unsigned>(g.size())] = 0;
  remove_diagonal_pinches(g, m);
  int count = 0;
  const auto labels = label_components(g, m, &count);
  std::vector<int> size(static_cast<std::size_t>(count), 0);
  for (int l : labels) {
    if (l >= 0) ++size[static_cast<std::size_t>(l)];
  }
  const int best = static_cast<int>(std::max_element(size.begin(), size.end()) - size.begin());
  CellMask one = component_mask(labels, best);
  remove_diagonal_pinches(g, one);
  return one;
}

// A random simple (star-shaped) polygon around `c` with vertices at doubles off the lattice.
PolygonWithHoles star(Vec2 c, double rmin, double rmax, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const int n = 3 + static_cast<int>(rng() % 12);
  std::vector<double> angles(static_cast<std::size_t>(n));
  for (auto& a : angles) a = 2 * M_PI * u01(rng);
  std::sort(angles.begin(), angles.end());
  PolygonWithHoles p;
  for (double a : angles) {
    const double r = rmin + (rmax - rmin) * u01(rng);
    p.outer.push_back(c + Vec2{r * std::cos(a), r * std::sin(a)});
  }
  return p;
}

// The reference: P inside the union of the mask's squares iff CGAL's exact difference P \ U has
// zero area (a different algorithm on exact rationals).
bool reference_inside(const core::Grid& g, const CellMask& mask, const PolygonWithHoles& p) {
  const auto outline = trace_outline(g, mask);
  if (outline.size() != 1) ADD_FAILURE() << "the blob is not one polygon";
  return is_subset(p, outline.front());
}

TEST(PolygonCheck, AgreesWithExactBooleanDifferenceOnRandomPolygons) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  int inside = 0, outside = 0;
  for (int trial = 0; trial < 60; ++trial) {
    // Origins and resolutions whose lattice lines are not exact decimals.
    const core::Grid g =
        grid_of(20 + static_cast<int>(rng() % 30), 20 + static_cast<int>(rng() % 30),
                trial % 2 ? 0.1 : 0.3, {-3.3 + u01(rng), 1.7 - u01(rng)});
    const CellMask m = blob(g, rng);
    std::vector<core::CellIndex> cells;
    for (core::CellIndex k = 0; k < g.size(); ++k) {
      if (m[k]) cells.push_back(k);
    }
    ASSERT_FALSE(cells.empty());
    for (int q = 0; q < 20; ++q) {
      const Vec2 c = g.centre(cells[rng() % cells.size()]);
      const double res = g.resolution();
      const PolygonWithHoles p = star(c, 0.2 * res, (0.5 + 4.0 * u01(rng)) * res, rng);
      if (!rings_valid(p)) continue;
      const bool expect = reference_inside(g, m, p);
      const auto got = find_uncovered_cell(g, m, p);
      ASSERT_EQ(!got.has_value(), expect)
          << "trial " << trial << " polygon " << q << ": " << got.value_or("covered");
      (expect ? inside : outside)++;
    }
  }
  // Both answers occur often enough to mean something.
  EXPECT_GT(inside, 100);
  EXPECT_GT(outside, 100);
}

// Lattice-aligned polygons, the scout's: the blob's own outline (holes included) is covered; a
// sub-blob is covered; the blob grown by any one cell is not; the outer ring without its holes
// is not.
TEST(PolygonCheck, LatticeOutlinesAreDecidedExactly) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  int with_holes = 0, grown_checked = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const core::Grid g = grid_of(30, 25, 0.1 + 0.05 * (trial % 3), {-1.1 * trial, 0.3 * trial});
    const CellMask m = blob(g, rng);
    const auto outline = trace_outline(g, m);
    ASSERT_EQ(outline.size(), 1u);
    EXPECT_FALSE(find_uncovered_cell(g, m, outline.front()).has_value());
    if (!outline.front().holes.empty()) {
      ++with_holes;
      PolygonWithHoles filled = outline.front();
      filled.holes.clear();
      EXPECT_TRUE(find_uncovered_cell(g, m, filled).has_value());
    }
    // One extra cell next to the blob.
    for (int tries = 0; tries < 200; ++tries) {
      const auto k = static_cast<core::CellIndex>(rng() % static_cast<unsigned>(g.size()));
      const int ix = g.ix(k), iy = g.iy(k);
      if (m[k] || ix == 0 || iy == 0 || ix == g.nx() - 1 || iy == g.ny() - 1) continue;
      if (!m[g.index(ix + 1, iy)] && !m[g.index(ix - 1, iy)]) continue;
      CellMask grown = m;
      grown[k] = 1;
      remove_diagonal_pinches(g, grown);
      if (!grown[k]) continue;
      const auto bigger = trace_outline(g, grown);
      if (bigger.size() != 1) continue;
      const auto why = find_uncovered_cell(g, m, bigger.front());
      ASSERT_TRUE(why.has_value());
      EXPECT_NE(why->find("cell (" + std::to_string(ix) + ", " + std::to_string(iy) + ")"),
                std::string::npos)
          << *why;
      ++grown_checked;
      break;
    }
  }
  EXPECT_GT(with_holes, 3);
  EXPECT_GT(grown_checked, 30);
}

TEST(PolygonCheck, VerticesOutsideTheGridAreUncovered) {
  const core::Grid g = grid_of(4, 4, 1.0, {0, 0});
  const CellMask all(16, 1);
  PolygonWithHoles p;
  p.outer = {{0, 0}, {4, 0}, {4, 4}, {0, 4}};
  EXPECT_FALSE(find_uncovered_cell(g, all, p).has_value());
  p.outer[2] = {4.0000001, 4};
  const auto why = find_uncovered_cell(g, all, p);
  ASSERT_TRUE(why.has_value());
  EXPECT_NE(why->find("outside the grid"), std::string::npos);
}

// A segment whose end points are inside an L-shaped polygon but which cuts its reflex corner is
// not inside; touching the boundary is not strictly inside; holes count.
TEST(PolygonCheck, SegmentsAreCheckedWhole) {
  PolygonWithHoles l;
  l.outer = {{0, 0}, {4, 0}, {4, 1}, {1, 1}, {1, 4}, {0, 4}};
  EXPECT_TRUE(segment_strictly_inside(l, {0.5, 0.5}, {3.5, 0.5}));
  EXPECT_TRUE(segment_strictly_inside(l, {0.5, 0.5}, {0.5, 3.5}));
  EXPECT_FALSE(segment_strictly_inside(l, {2.0, 0.5}, {0.5, 2.0}));  // cuts the corner (1, 1)
  EXPECT_TRUE(l.strictly_contains({2.0, 0.5}) && l.strictly_contains({0.5, 2.0}));
  EXPECT_FALSE(segment_strictly_inside(l, {0.5, 0.5}, {1.0, 0.5 + 0.5}));  // ends on the corner
  EXPECT_FALSE(segment_strictly_inside(l, {0.5, 1.0}, {3.0, 1.0}));        // along the edge y = 1
  EXPECT_TRUE(segment_strictly_inside(l, {0.5, 0.5}, {0.5, 0.5}));
  EXPECT_FALSE(segment_strictly_inside(l, {2, 2}, {2, 2}));
  PolygonWithHoles holed;
  holed.outer = {{0, 0}, {10, 0}, {10, 10}, {0, 10}};
  holed.holes = {{{4, 4}, {4, 6}, {6, 6}, {6, 4}}};
  EXPECT_FALSE(segment_strictly_inside(holed, {1, 5}, {9, 5}));  // through the hole
  EXPECT_TRUE(segment_strictly_inside(holed, {1, 1}, {9, 1}));
}

TEST(PolygonCheck, RingsAreSimpleAndOriented) {
  PolygonWithHoles p;
  p.outer = {{0, 0}, {2, 0}, {2, 2}, {0, 2}};
  std::string why;
  EXPECT_TRUE(rings_valid(p, &why)) << why;
  PolygonWithHoles cw = p;
  std::reverse(cw.outer.begin(), cw.outer.end());
  EXPECT_FALSE(rings_valid(cw, &why));
  EXPECT_NE(why.find("outer"), std::string::npos);
  PolygonWithHoles bowtie;
  bowtie.outer = {{0, 0}, {2, 2}, {2, 0}, {0, 2}};
  EXPECT_FALSE(rings_valid(bowtie, &why));
  EXPECT_NE(why.find("not simple"), std::string::npos) << why;
  PolygonWithHoles hole = p;
  hole.holes = {{{0.5, 0.5}, {1.5, 0.5}, {1.5, 1.5}}};  // counter-clockwise hole
  EXPECT_FALSE(rings_valid(hole, &why));
  EXPECT_NE(why.find("holes[0]"), std::string::npos) << why;
  PolygonWithHoles tiny;
  tiny.outer = {{0, 0}, {1, 0}};
  EXPECT_FALSE(rings_valid(tiny, &why));
}

TEST(PolygonCheck, DiscsAreCheckedWhole) {
  PolygonWithHoles sq;
  sq.outer = {{0, 0}, {4, 0}, {4, 4}, {0, 4}};
  EXPECT_TRUE(disc_strictly_inside(sq, {2, 2}, 1.9));
  EXPECT_FALSE(disc_strictly_inside(sq, {2, 2}, 2.0));
  // A notch between sampled circle points: 32 samples of the circle would miss it.
  PolygonWithHoles notched;
  const double a = 2 * M_PI / 64;  // between two of 32 samples
  const Vec2 tip{2 + 1.5 * std::cos(a), 2 + 1.5 * std::sin(a)};
  notched.outer = {{0, 0}, {4, 0}, {4, 2 + 0.01}, tip, {4, 2 + 0.2}, {4, 4}, {0, 4}};
  ASSERT_TRUE(rings_valid(notched));
  EXPECT_FALSE(disc_strictly_inside(notched, {2, 2}, 1.6));
}

}  // namespace
}  // namespace saegt::geometry
