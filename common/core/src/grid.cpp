#include "saegt/core/grid.hpp"

#include <cmath>
#include <string>

#include "saegt/core/error.hpp"
#include "saegt/core/format.hpp"

namespace saegt::core {

void GridParams::validate() const {
  SAEGT_THROW_UNLESS(nx >= 1, "grid.nx", std::to_string(nx), "an integer >= 1");
  SAEGT_THROW_UNLESS(ny >= 1, "grid.ny", std::to_string(ny), "an integer >= 1");
  SAEGT_THROW_UNLESS(static_cast<long long>(nx) * ny <= kMaxCells, "grid.nx*grid.ny",
                     std::to_string(static_cast<long long>(nx) * ny),
                     "at most " + std::to_string(kMaxCells) + " cells");
  SAEGT_THROW_UNLESS(std::isfinite(resolution) && resolution > 0.0, "grid.resolution",
                     format_number(resolution), "a finite number > 0 (metres)");
  SAEGT_THROW_UNLESS(std::isfinite(origin.x), "grid.origin[0]", format_number(origin.x),
                     "a finite number (metres)");
  SAEGT_THROW_UNLESS(std::isfinite(origin.y), "grid.origin[1]", format_number(origin.y),
                     "a finite number (metres)");
}

Grid::Grid(const GridParams& params)
    : params_(params),
      nx_(params.nx),
      ny_(params.ny),
      res_(params.resolution),
      origin_(params.origin) {
  params_.validate();
}

std::optional<CellIndex> Grid::cell_of(Vec2 p) const {
  if (!std::isfinite(p.x) || !std::isfinite(p.y)) return std::nullopt;
  const double fx = std::floor((p.x - origin_.x) / res_);
  const double fy = std::floor((p.y - origin_.y) / res_);
  if (fx < 0.0 || fy < 0.0 || fx >= nx_ || fy >= ny_) return std::nullopt;
  return index(static_cast<int>(fx), static_cast<int>(fy));
}

}  // namespace saegt::core
