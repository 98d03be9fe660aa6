#pragma once
/// @file
/// Where the rover's footprint may be: a disc of radius `r` (the rover radius plus a margin) must
/// lie inside the certified polygons (polygons with holes, metres; the scout's certificate). The
/// region is an immutable snapshot, shared read-only between a planner's threads and swapped only
/// between plans.
///
/// Containment is decided without eroding the polygons: a disc of radius r centred at c lies in
/// the union of disjoint polygons iff c lies inside one polygon P and every boundary edge of P is
/// at distance >= r from c. A swept disc (the capsule of a straight motion a -> b) lies inside iff
/// a lies inside P and every edge of P is at distance >= r from the segment [a, b] (for r = 0 the
/// segment must not touch the boundary at all). Orientation and point-in-polygon tests use CGAL's
/// exact predicates (Epick); distances are computed in double precision.

#include <cstdint>
#include <memory>
#include <vector>

#include "saegt/core/types.hpp"
#include "saegt/geometry/cell_region.hpp"

namespace saegt::planning {

/// Parameters of a footprint region.
struct FootprintParams {
  double radius = 0.3;        ///< footprint radius r (rover radius + margin), metres, >= 0
  double raster_cell = 0.05;  ///< prefilter raster cell side, metres, > 0
  /// @throws core::ConfigError naming `rover.radius` or `raster_cell`.
  void validate() const;
};

/// The certified region seen by a disc-shaped robot.
class FootprintRegion {
 public:
  /// @param polygons disjoint polygons with holes (outer counter-clockwise, holes clockwise).
  /// Builds an edge bucket index and the raster prefilter: O(E + raster cells x edges nearby).
  /// @throws core::ConfigError for invalid parameters.
  FootprintRegion(std::vector<geometry::PolygonWithHoles> polygons, const FootprintParams& params);
  ~FootprintRegion();
  FootprintRegion(const FootprintRegion&) = delete;
  FootprintRegion& operator=(const FootprintRegion&) = delete;

  /// Whether the footprint centred at c lies inside the region. O(1) in the raster's interior
  /// and exterior cells; O(edges near c) near the boundary.
  bool contains_disc(core::Vec2 c) const;
  /// Whether the footprint swept along [a, b] lies inside, with an extra radius `extra` >= 0
  /// (e.g. the sagitta of a chord standing for an arc). O(edges near the segment).
  bool contains_capsule(core::Vec2 a, core::Vec2 b, double extra = 0.0) const;
  /// Index of the polygon containing p (strictly: a point on the boundary is in none), or -1.
  /// Exact; O(edges in the part of p's bucket row right of p).
  int polygon_of(core::Vec2 p) const;
  /// The same by CGAL's bounded_side_2 on every ring: O(vertices). The reference of tests.
  int polygon_of_reference(core::Vec2 p) const;
  /// Distance from p to the nearest boundary edge (any polygon), metres. O(edges near p), up to
  /// the whole boundary when p is far from it.
  double clearance(core::Vec2 p) const;

  const std::vector<geometry::PolygonWithHoles>& polygons() const { return polygons_; }
  double radius() const { return params_.radius; }
  /// Bounding box of the polygons.
  core::Vec2 lower() const { return lo_; }
  core::Vec2 upper() const { return hi_; }
  std::size_t edge_count() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<geometry::PolygonWithHoles> polygons_;
  FootprintParams params_;
  core::Vec2 lo_, hi_;
};

}  // namespace saegt::planning
