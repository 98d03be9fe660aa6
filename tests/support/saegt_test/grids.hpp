#pragma once
// Grids and polygons the tests build again and again.
#include <vector>

#include "saegt/core/grid.hpp"
#include "saegt/core/types.hpp"

namespace saegt::test {

/// The parameters of a grid of nx x ny cells of side `res` with its outer corner at `origin`.
inline core::GridParams grid_params(int nx, int ny, double res, core::Vec2 origin = {0.0, 0.0}) {
  core::GridParams p;
  p.nx = nx;
  p.ny = ny;
  p.resolution = res;
  p.origin = origin;
  return p;
}

/// That grid.
inline core::Grid grid_of(int nx, int ny, double res, core::Vec2 origin = {0.0, 0.0}) {
  return core::Grid(grid_params(nx, ny, res, origin));
}

/// The axis-aligned box [x0, x1] x [y0, y1] as a counter-clockwise ring.
inline core::Ring box_ring(double x0, double y0, double x1, double y1) {
  return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
}

}  // namespace saegt::test
