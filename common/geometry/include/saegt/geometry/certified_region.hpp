#pragma once
/// @file
/// The certified polygon P of the robot's component, the workspace W = bbox(P) and the obstacles
/// W \ P (boundary pockets and interior holes), built exactly (CGAL, exact constructions) and
/// validated: P is a subset of the union U of strictly certified squares, simple, oriented, and
/// contains the robot strictly. CGAL stays inside the one translation unit that implements this.

#include <optional>
#include <string>
#include <vector>

#include "saegt/core/grid.hpp"
#include "saegt/geometry/cell_region.hpp"
#include "saegt/safety/certificate.hpp"

namespace saegt::geometry {

/// Parameters of the region construction.
struct RegionParams {
  /// kExact: P is the union U of strictly certified squares (optionally simplified);
  /// kConcaveHull: the paper's construction for figure parity, the Park & Oh concave hull of the
  /// component's cell centres, always intersected with U (the raw hull covers uncertified cells).
  enum class Mode { kExact, kConcaveHull } mode = Mode::kExact;
  double concavity = 1.0;  ///< Park & Oh N (kConcaveHull), > 0
  /// Tolerance of the conservative (inward-only) simplification, metres (0: keep the exact
  /// outline). The result is kept only when it validates (simple, oriented, robot strictly
  /// inside, a subset of U by exact Boolean difference); otherwise the exact outline is used.
  double simplify_tolerance = 0.0;
  /// Validate P ⊆ U with exact Boolean operations (cost O(n log n)); always on in tests.
  bool validate = true;
  /// @throws core::ConfigError naming `geometry.simplify_tolerance`.
  void validate_params() const;
};

/// An axis-aligned rectangle, metres.
struct Box {
  core::Vec2 min, max;
};

/// The geometry of one certificate, as seen from the robot.
struct CertifiedRegion {
  PolygonWithHoles polygon;    ///< P (simplified when that validated, else = exact)
  PolygonWithHoles exact;      ///< U restricted to the robot's component (after pinch removal)
  bool simplified = false;     ///< the simplification was kept
  Box workspace;               ///< W = bbox(P)
  std::vector<Ring> pockets;   ///< components of W minus P's outer ring (counter-clockwise)
  std::vector<Ring> interior;  ///< P's holes as obstacles (counter-clockwise)
  /// Convex pieces of every obstacle (pockets first, then interior), counter-clockwise, from
  /// Hertel-Mehlhorn (`approx_convex_partition_2`, at most 4x the optimal count) after removing
  /// collinear vertices; their areas sum to the obstacle's.
  std::vector<std::vector<Ring>> obstacle_pieces;
  std::size_t certified_cells = 0;  ///< strictly certified cells of the robot's component
  CellMask component;               ///< those cells (row-major); their centres are inside `exact`
  std::size_t pinch_cells_removed = 0;
  double obstacle_area = 0.0;  ///< area of pockets + interior, m^2
};

/// Why no region could be built.
enum class RegionStatus {
  kOk,
  kRobotNotCertified,  ///< the robot's cell is not a strictly certified square
};

struct RegionResult {
  RegionStatus status = RegionStatus::kOk;
  std::optional<CertifiedRegion> region;
  explicit operator bool() const { return region.has_value(); }
};

/// Builds the region of the component that contains `robot`. Cost: O(|D| + sum of disc areas)
/// for the mask, O(boundary) for the outline, O(n log n) for the exact Boolean operations on the
/// n outline vertices, O(n log n) for the convex partition of the obstacles.
/// The region with P smoothed for a reactive controller: P simplified inward by `tolerance`
/// (geometry::simplify_inward; a subset of P within that Hausdorff distance) with every point of
/// `keep_inside` kept strictly inside, and W, the obstacles and their convex pieces rebuilt from
/// it (`exact` and `component` are those of `region`). nullopt when tolerance <= 0 or the result
/// is not a valid polygon strictly containing every kept point. The controller's model only:
/// safety is judged on `region.polygon`. Cost: as the simplification and the obstacle
/// decomposition, O(n log n).
/// With `clip`, P_m is further cut to the box: the part holding keep_inside's first point (or
/// the largest part when none is given), so that the model is local.
std::optional<CertifiedRegion> smoothed_region(const CertifiedRegion& region, double tolerance,
                                               const std::vector<core::Vec2>& keep_inside,
                                               const std::optional<Box>& clip = std::nullopt);

RegionResult build_certified_region(const core::Grid& grid, const safety::Certificate& certificate,
                                    core::Vec2 robot, const RegionParams& params = {});

/// The exact part of build_certified_region alone: the strictly certified component holding
/// `robot` (pinches removed, the robot's side kept) and its exact outline, the same `exact`,
/// `component`, `certified_cells` and `pinch_cells_removed`, without the simplification and the
/// obstacle decomposition. nullopt when the robot's cell is not strictly certified.
/// Cost O(|D| + sum of disc areas + boundary), no CGAL.
struct ExactComponent {
  PolygonWithHoles polygon;  ///< the exact outline of `component`
  CellMask component;
  std::size_t certified_cells = 0;
  std::size_t pinch_cells_removed = 0;
};
std::optional<ExactComponent> exact_component(const core::Grid& grid,
                                              const safety::Certificate& certificate,
                                              core::Vec2 robot);

/// Exact checks (CGAL, exact constructions): whether `inner` minus `outer` has zero area.
bool is_subset(const PolygonWithHoles& inner, const PolygonWithHoles& outer);
/// Convex partition of a simple counter-clockwise polygon (collinear vertices removed first).
/// @pre `ring` is simple and counter-clockwise.
std::vector<Ring> convex_partition(const Ring& ring);
/// Whether every ring is simple, the outer ring counter-clockwise and the holes clockwise.
bool is_valid(const PolygonWithHoles& p);

}  // namespace saegt::geometry
