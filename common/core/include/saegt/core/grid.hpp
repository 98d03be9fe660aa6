#pragma once
/// @file
/// The discretised workspace D (saegt-algorithm.md, "Grid D").

#include <optional>

#include "saegt/core/types.hpp"

namespace saegt::core {

/// Geometry of the grid D. Validated by validate() (called by the Grid constructor).
struct GridParams {
  int nx = 1;               ///< columns (x direction), >= 1
  int ny = 1;               ///< rows (y direction), >= 1; nx * ny <= kMaxCells
  double resolution = 1.0;  ///< cell side, metres, finite and > 0
  Vec2 origin{0.0, 0.0};    ///< outer corner of cell (0, 0), metres, finite

  /// Largest supported number of cells (flat indices are 32-bit).
  static constexpr long long kMaxCells = 200'000'000;

  /// @throws ConfigError naming `grid.<field>` when a field is out of range.
  void validate() const;
};

/// Square cells of side `resolution`; cell (ix, iy) has centre `origin + (i + 0.5) * resolution`
/// and flat index `iy * nx + ix`. A point p lies in cell `floor((p - origin) / resolution)`.
class Grid {
 public:
  /// @throws ConfigError when `params` is invalid.
  explicit Grid(const GridParams& params);

  int nx() const { return nx_; }
  int ny() const { return ny_; }
  /// Number of cells |D| = nx * ny.
  CellIndex size() const { return static_cast<CellIndex>(static_cast<long long>(nx_) * ny_); }
  double resolution() const { return res_; }
  Vec2 origin() const { return origin_; }
  const GridParams& params() const { return params_; }

  CellIndex index(int ix, int iy) const { return iy * nx_ + ix; }
  int ix(CellIndex k) const { return k % nx_; }
  int iy(CellIndex k) const { return k / nx_; }
  bool in_bounds(int ix, int iy) const { return ix >= 0 && iy >= 0 && ix < nx_ && iy < ny_; }

  /// x coordinate of the centre of column ix, metres.
  double centre_x(int ix) const { return origin_.x + (ix + 0.5) * res_; }
  /// y coordinate of the centre of row iy, metres.
  double centre_y(int iy) const { return origin_.y + (iy + 0.5) * res_; }
  Vec2 centre(CellIndex k) const { return {centre_x(ix(k)), centre_y(iy(k))}; }
  /// x coordinate of the lattice line between columns i - 1 and i (`origin.x + i * res`), metres.
  /// Every cell square, traced outline and certificate check uses exactly this value, so that
  /// the squares a scout certifies and the squares a receiver verifies are the same doubles.
  double line_x(int i) const { return origin_.x + i * res_; }
  /// y coordinate of the lattice line between rows j - 1 and j (`origin.y + j * res`), metres.
  double line_y(int j) const { return origin_.y + j * res_; }

  /// The cell containing `p` (floor convention), or nullopt when p is outside the grid or not
  /// finite.
  std::optional<CellIndex> cell_of(Vec2 p) const;

  /// Centre-to-centre distance for an index offset, computed as `res * sqrt(dix^2 + diy^2)`
  /// (the convention the reference uses; bit-identical for equal offsets).
  double offset_distance(int dix, int diy) const {
    return res_ * std::sqrt(static_cast<double>(static_cast<long long>(dix) * dix +
                                                static_cast<long long>(diy) * diy));
  }
  /// Distance between two cell centres, metres.
  double distance(CellIndex a, CellIndex b) const {
    return offset_distance(ix(a) - ix(b), iy(a) - iy(b));
  }

  /// Lower x edge of the grid, metres (the world span is [origin, origin + n * res)).
  double x_max() const { return origin_.x + nx_ * res_; }
  double y_max() const { return origin_.y + ny_ * res_; }

 private:
  GridParams params_;
  int nx_;
  int ny_;
  double res_;
  Vec2 origin_;
};

}  // namespace saegt::core
