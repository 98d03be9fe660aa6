#pragma once
/// @file
/// Exact checks of polygons received from elsewhere (a certificate on the wire) and of whole
/// motion segments against a certified polygon. Every decision uses exact predicates on the
/// double coordinates as given (CGAL's filtered `Exact_predicates_inexact_constructions_kernel`
/// orientation, and comparisons of doubles): no tolerance, no sampling.
///
/// **Polygon inside certified squares** (`find_uncovered_cell`). Let M be a cell mask and U the
/// union of the closed squares of M, the square of cell (i, j) being
/// `[line_x(i), line_x(i+1)] x [line_y(j), line_y(j+1)]` exactly as `core::Grid` computes those
/// doubles. The polygon's region R is the even-odd interior of all its rings. R ⊆ U (up to a
/// boundary of zero area) iff no open square of a cell outside M meets R. An open square Q meets
/// R iff (a) some open edge of a ring meets Q (then the interior side of that edge enters Q), or
/// (b) no edge meets Q and Q's centre lies in R (then Q lies in one face of the plane cut by the
/// rings, so Q ⊆ R or Q ∩ R = ∅). (a) is decided per edge over the cells near it by the
/// separating-axis theorem on the open segment and the open square (x and y projections compared
/// as doubles, the edge's normal by the exact orientation of the four corners); (b) by one
/// scanline per row through the cell centres, where each edge crossing the row (half-open rule)
/// is placed in its column by exact orientation tests against the lattice points. With
/// `safety::square_in_disc` (conservative) this decides R ⊆ U ⊆ union of certified discs.
/// Cost: O(|D| + sum over edges of the cells their bounding boxes cross along the edge) time,
/// O(|D|) memory.

#include <functional>
#include <optional>
#include <string>

#include "saegt/core/grid.hpp"
#include "saegt/core/types.hpp"
#include "saegt/geometry/cell_region.hpp"

namespace saegt::geometry {

/// Exact orientation of c with respect to the directed line a -> b: +1 left (counter-clockwise),
/// -1 right, 0 collinear. O(1).
int orientation(core::Vec2 a, core::Vec2 b, core::Vec2 c);

/// Whether every ring is simple (CGAL `is_simple_2` with exact predicates, O(n log n)), has at
/// least 3 vertices, the outer ring is counter-clockwise and the holes clockwise. On failure
/// `why` names the ring ("outer", "holes[2]") and the reason.
bool rings_valid(const PolygonWithHoles& polygon, std::string* why = nullptr);

/// The first cell outside `mask` whose open square meets the even-odd interior of `polygon`, as
/// "cell (ix, iy)" with the reason, or nullopt when the polygon lies inside the union of the
/// squares of `mask` (see the file comment for the argument). Points of the polygon outside the
/// grid count as uncovered. Cost as stated in the file comment.
std::optional<std::string> find_uncovered_cell(const core::Grid& grid, const CellMask& mask,
                                               const PolygonWithHoles& polygon);

/// The same with membership in M given by `in_mask`, asked at most once per cell and only for
/// the cells the polygon meets (so M need not be built for the whole grid).
std::optional<std::string> find_uncovered_cell(const core::Grid& grid,
                                               const std::function<bool(core::CellIndex)>& in_mask,
                                               const PolygonWithHoles& polygon);

/// Whether the closed segment [a, b] lies strictly inside `polygon` (inside the outer ring and
/// outside every hole, touching no edge): both end points strictly inside and no edge meeting
/// the segment. Exact. O(vertices).
bool segment_strictly_inside(const PolygonWithHoles& polygon, core::Vec2 a, core::Vec2 b);

/// Whether the closed disc of `radius` around `centre` lies strictly inside `polygon`: the centre
/// strictly inside (exact) and every edge farther than `radius` from it (distances in double
/// precision, with a relative margin of 1e-12 against rounding). O(vertices).
bool disc_strictly_inside(const PolygonWithHoles& polygon, core::Vec2 centre, double radius);

/// Exact point-in-polygon: 1 strictly inside the even-odd interior of `ring`, 0 outside, -1 on
/// the boundary. O(vertices).
int exact_ring_side(const Ring& ring, core::Vec2 p);

}  // namespace saegt::geometry
