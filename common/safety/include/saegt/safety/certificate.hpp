#pragma once
/// @file
/// The continuous certified region (saegt-algorithm.md, "From grid certificate to continuous
/// safety"): the union of the discs of radius `(l_t(x) - h) / L` around the centres of the cells x
/// of S_{t-1} with `l_t(x) >= h`. Under the model assumptions (`l_t <= f`, L a true Lipschitz
/// bound of f) every point of it has f >= h; it is what an agent may traverse.

#include <cstdint>
#include <vector>

#include "saegt/core/grid.hpp"
#include "saegt/core/types.hpp"
#include "saegt/safety/safe_set.hpp"

namespace saegt::safety {

/// A certified disc.
struct Disc {
  core::Vec2 centre;  ///< cell centre, metres
  double radius;      ///< metres (+inf when L = 0)
};

/// An immutable union of discs with a bucket index for point and segment queries. Queries keep no
/// state, so one certificate may be shared (`std::shared_ptr<const Certificate>`) between threads.
class Certificate {
 public:
  /// An empty certificate over `grid` (contains nothing).
  explicit Certificate(const core::Grid& grid);
  /// @pre every radius is >= 0 (or +inf); checked (SAEGT_DEMAND). Radii of any finite size are
  /// indexed safely (bucket ranges are clamped before integer conversion).
  Certificate(const core::Grid& grid, std::vector<Disc> discs);

  /// The certificate of the current step of `safety`: discs of S_{t-1} (the cells that were safe
  /// before the last update_safe_set()) with their current l. O(|S|).
  static Certificate from_safety(const SafetyMap& safety);

  /// Whether p lies in some disc (|p - c| <= r). O(discs in p's bucket).
  bool contains(core::Vec2 p) const;
  /// Whether the whole segment [a, b] lies in the union: the union of the discs' chords covers
  /// it (exact up to rounding). O(k log k), k the discs near the segment.
  bool covers_segment(core::Vec2 a, core::Vec2 b) const;

  const std::vector<Disc>& discs() const { return discs_; }
  bool empty() const { return discs_.empty(); }
  const core::Grid& grid() const { return grid_; }

 private:
  template <typename F>
  void for_each_near(double x0, double y0, double x1, double y1, F&& f) const;

  core::Grid grid_;
  std::vector<Disc> discs_;
  std::vector<std::uint32_t> everywhere_;  // discs with infinite radius
  double inv_bucket_;                      // 1 / bucket side (4 cells)
  int nbx_ = 0, nby_ = 0;
  std::vector<std::uint32_t> start_, members_;  // compressed buckets
};

/// Radii as the wire carries them (SafeRegion.radii): 16-bit multiples of a quantum, rounded
/// down so that a receiver's union of discs lies inside the scout's; kInfiniteRadiusUnits stands
/// for +inf (L = 0). What a scout publishes (polygons included) is built from the quantised
/// certificate, so that receivers verify exactly what the scout used. The quantum is fixed per
/// grid, so quantisation is monotone: as l_t never decreases, neither does a quantised radius,
/// and receivers can check that the certified region only grows, disc by disc.
inline constexpr std::uint16_t kInfiniteRadiusUnits = 65535;

/// The quantum of a grid: its diagonal / 65534, metres, > 0. A disc centred in the grid with a
/// radius of 65534 quanta (the diagonal) covers the whole grid, so clamping larger radii there
/// loses nothing inside it. (0.27 mm for a 15 m x 10 m grid, 2.2 mm for 100 m x 100 m.) O(1).
double radius_quantum(const core::Grid& grid);
/// r in units of `quantum`, rounded down (never outwards), at most 65534; +inf gives
/// kInfiniteRadiusUnits. Monotone in r. @pre r >= 0, quantum > 0.
std::uint16_t radius_units(double r, double quantum);
/// The radius a receiver decodes from `units` (metres).
double radius_of_units(std::uint16_t units, double quantum);
/// The certificate as a receiver decodes it: every radius replaced by
/// radius_of_units(radius_units(r, q), q). O(discs).
Certificate quantise_down(const Certificate& certificate);

}  // namespace saegt::safety
