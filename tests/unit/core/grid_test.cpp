#include "saegt/core/grid.hpp"

#include <gtest/gtest.h>

#include "saegt_test/grids.hpp"

#include <limits>

#include "saegt/core/error.hpp"
#include "saegt/core/format.hpp"

namespace saegt::core {
namespace {

Grid make(int nx, int ny, double res, Vec2 o) {
  return test::grid_of(nx, ny, res, o);
}

TEST(Grid, IndexingIsRowMajorXFastest) {
  const Grid g = make(8, 6, 0.5, {-1.0, 2.0});
  EXPECT_EQ(g.size(), 48);
  EXPECT_EQ(g.index(3, 2), 2 * 8 + 3);
  EXPECT_EQ(g.ix(19), 3);
  EXPECT_EQ(g.iy(19), 2);
  EXPECT_DOUBLE_EQ(g.centre(0).x, -0.75);
  EXPECT_DOUBLE_EQ(g.centre(0).y, 2.25);
  EXPECT_DOUBLE_EQ(g.centre(g.index(7, 5)).x, -1.0 + 7.5 * 0.5);
}

TEST(Grid, CellOfUsesFloorAndRejectsOutside) {
  const Grid g = make(8, 6, 0.5, {-1.0, 2.0});
  EXPECT_EQ(g.cell_of({-1.0, 2.0}), 0);  // the outer corner belongs to cell 0
  EXPECT_EQ(g.cell_of({-0.5, 2.0}), 1);  // a cell edge belongs to the upper cell
  EXPECT_EQ(g.cell_of({-0.75, 2.25}), 0);
  EXPECT_EQ(g.cell_of({2.999, 4.999}), 47);
  EXPECT_FALSE(g.cell_of({3.0, 3.0}).has_value());  // x_max is outside
  EXPECT_FALSE(g.cell_of({-1.0001, 3.0}).has_value());
  EXPECT_FALSE(g.cell_of({0.0, std::numeric_limits<double>::quiet_NaN()}).has_value());
}

TEST(Grid, DistancesAreBetweenCentres) {
  const Grid g = make(10, 10, 0.3, {0, 0});
  EXPECT_DOUBLE_EQ(g.distance(g.index(1, 1), g.index(4, 5)), 0.3 * 5.0);
  EXPECT_EQ(g.offset_distance(3, 4), g.offset_distance(-4, 3));
}

TEST(GridParams, ValidationNamesTheKey) {
  auto key_of = [](GridParams p) {
    try {
      p.validate();
    } catch (const ConfigError& e) {
      return e.key();
    }
    return std::string("none");
  };
  GridParams p;
  p.nx = 0;
  EXPECT_EQ(key_of(p), "grid.nx");
  p = GridParams{};
  p.resolution = -1;
  EXPECT_EQ(key_of(p), "grid.resolution");
  p = GridParams{};
  p.origin.y = std::numeric_limits<double>::infinity();
  EXPECT_EQ(key_of(p), "grid.origin[1]");
  p = GridParams{};
  EXPECT_EQ(key_of(p), "none");
}

TEST(ConfigError, MessageIsOneLineWithKeyValueExpectation) {
  const ConfigError e("kernel.lengthscale", "-1", "a finite number > 0");
  EXPECT_STREQ(e.what(), "kernel.lengthscale: got -1, expected a finite number > 0");
}

TEST(FormatNumber, RoundTrips) {
  EXPECT_EQ(format_number(0.5), "0.5");
  EXPECT_EQ(format_number(0.1), "0.1");
  EXPECT_EQ(format_number(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_EQ(std::stod(format_number(1.0 / 3.0)), 1.0 / 3.0);
}

}  // namespace
}  // namespace saegt::core
