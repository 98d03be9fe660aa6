#pragma once
// Helpers shared by the unit tests: seeded random walks, random terrains and relative comparison.

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "saegt/core/grid.hpp"
#include "saegt/gp/measurement.hpp"
#include "saegt_test/grids.hpp"

namespace saegt::test {

/// |a - b| <= rel * max(1, |b|) * scale.
inline bool close_rel(double a, double b, double rel, double scale = 1.0) {
  if (std::isinf(a) || std::isinf(b)) return a == b;
  return std::abs(a - b) <= rel * std::max(1.0, std::abs(b)) * scale;
}

/// A smooth random terrain: base plus Gaussian bumps (centre, amplitude, width).
struct BumpTerrain {
  double base = 1.0;
  struct Bump {
    double x, y, amplitude, width;
  };
  std::vector<Bump> bumps;
  double operator()(core::Vec2 p) const {
    double v = base;
    for (const Bump& b : bumps) {
      const double d2 = (p.x - b.x) * (p.x - b.x) + (p.y - b.y) * (p.y - b.y);
      v += b.amplitude * std::exp(-d2 / (2 * b.width * b.width));
    }
    return v;
  }
  static BumpTerrain random(std::mt19937_64& rng, const core::Grid& grid, int count) {
    std::uniform_real_distribution<double> ux(grid.origin().x, grid.x_max());
    std::uniform_real_distribution<double> uy(grid.origin().y, grid.y_max());
    std::uniform_real_distribution<double> ua(-1.5, 0.6);
    std::uniform_real_distribution<double> uw(0.1, 0.3);
    const double span = std::max(grid.x_max() - grid.origin().x, grid.y_max() - grid.origin().y);
    BumpTerrain t;
    for (int i = 0; i < count; ++i) t.bumps.push_back({ux(rng), uy(rng), ua(rng), uw(rng) * span});
    return t;
  }
};

/// A persistent random walk (as a scout would walk) of `n` steps of `step` metres, reflected at
/// the grid border, starting at `start`.
inline std::vector<core::Vec2> random_walk(std::mt19937_64& rng, const core::Grid& grid,
                                           core::Vec2 start, int n, double step,
                                           double turn_sigma = 0.6) {
  std::normal_distribution<double> turn(0.0, turn_sigma);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::vector<core::Vec2> out;
  core::Vec2 p = start;
  double heading = 2 * M_PI * u01(rng);
  const double eps = 1e-9;
  for (int i = 0; i < n; ++i) {
    out.push_back(p);
    heading += turn(rng);
    core::Vec2 q{p.x + step * std::cos(heading), p.y + step * std::sin(heading)};
    if (q.x < grid.origin().x + eps || q.x > grid.x_max() - eps) {
      heading = M_PI - heading;
      q.x = std::clamp(2 * std::clamp(q.x, grid.origin().x, grid.x_max()) - q.x,
                       grid.origin().x + eps, grid.x_max() - eps);
    }
    if (q.y < grid.origin().y + eps || q.y > grid.y_max() - eps) {
      heading = -heading;
      q.y = std::clamp(2 * std::clamp(q.y, grid.origin().y, grid.y_max()) - q.y,
                       grid.origin().y + eps, grid.y_max() - eps);
    }
    p = q;
  }
  return out;
}

/// Directory of test data (set by CMake through SAEGT_TEST_DATA).
inline std::string data_dir() {
  const char* d = std::getenv("SAEGT_TEST_DATA");
  return d ? d : "tests/data";
}

}  // namespace saegt::test
