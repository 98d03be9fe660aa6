#pragma once
/// @file
/// From the continuous certificate to cell sets and their exact outline (design note
/// reactive-navigation.md, Part A, with the project decision: a cell square counts only when one
/// certified disc covers it whole). Pure grid code, no CGAL.

#include <cstdint>
#include <optional>
#include <vector>

#include "saegt/core/grid.hpp"
#include "saegt/core/types.hpp"
#include "saegt/safety/certificate.hpp"

namespace saegt::geometry {

/// One flag per cell, row-major.
using CellMask = std::vector<std::uint8_t>;

using core::Ring;

/// A polygon with holes: outer ring counter-clockwise, holes clockwise.
struct PolygonWithHoles {
  Ring outer;
  std::vector<Ring> holes;
  /// Signed-area sum (outer positive, holes negative), m^2.
  double area() const;
  /// Point-in-polygon-with-holes (strictly inside the outer ring and outside every hole); points
  /// on the boundary count as outside. O(vertices).
  bool strictly_contains(core::Vec2 p) const;
  std::size_t vertex_count() const;
};

/// Signed area of a ring (positive when counter-clockwise), m^2.
double signed_area(const Ring& ring);

/// Whether the square of cell (ix, iy), with corners on the lattice lines `grid.line_x/line_y`,
/// lies inside disc `d`: its farthest corner within the radius. Decided conservatively with a
/// rigorous floating-point error bound (a relative 2e-15 margin on r^2), so `true` implies
/// containment in exact arithmetic; NaN or negative radii give false, +inf gives true. O(1).
bool square_in_disc(const core::Grid& grid, int ix, int iy, const safety::Disc& d);

/// Cells whose whole square lies inside one disc of `certificate` (square_in_disc). A subset of
/// S_t. Deterministic: a scout and a receiver computing it from the same discs get the same mask.
/// Cost O(sum over discs of (min(radius / res, max(nx, ny)))^2).
CellMask strictly_certified_cells(const core::Grid& grid, const safety::Certificate& certificate);

/// 4-connected component labels (-1 outside the mask), components numbered from 0 in order of
/// their lowest flat index. O(|D|).
std::vector<int> label_components(const core::Grid& grid, const CellMask& mask,
                                  int* count = nullptr);

/// The cells of `label` in `labels` as a mask.
CellMask component_mask(const std::vector<int>& labels, int label);

/// Removes diagonal-only contacts (2x2 blocks where exactly two diagonal cells are set), which
/// would make the outline touch itself at a vertex, by clearing one cell of each such pair (the
/// one with fewer 4-neighbours in the mask), repeating until none is left. The result is a subset
/// of the input. Returns the number of cells removed. O(|D| + removed * 9).
std::size_t remove_diagonal_pinches(const core::Grid& grid, CellMask& mask);

/// The exact outline of the union of the cell squares of `mask` (cell edges traced on the
/// lattice, collinear vertices merged): one outer ring per connected piece and its holes. With a
/// single 4-connected component free of diagonal pinches the result is one simple polygon with
/// simple, pairwise disjoint holes. O(boundary edges).
std::vector<PolygonWithHoles> trace_outline(const core::Grid& grid, const CellMask& mask);

}  // namespace saegt::geometry

namespace saegt::geometry {

/// Conservative simplification: removes vertices whose removal only cuts area off the polygon
/// (turns towards the polygon's side: convex corners of the outer ring, reflex corners of holes,
/// and collinear vertices), nearest to their new chord first, while the removed vertex is within
/// `tolerance` of the chord, no other vertex lies in the cut-off triangle (so rings stay simple
/// and disjoint) and `keep_inside` stays out of it. The result is a subset of the input, with
/// Hausdorff distance at most `tolerance`. Rings keep at least 3 vertices.
/// Cost: O(n log n) plus O(vertices per bucket) per candidate, n the vertex count.
PolygonWithHoles simplify_inward(const PolygonWithHoles& polygon, double tolerance,
                                 core::Vec2 keep_inside);
/// The same, keeping every point of `keep_inside` out of the cut-off triangles. O(|keep|) more
/// per candidate.
PolygonWithHoles simplify_inward(const PolygonWithHoles& polygon, double tolerance,
                                 const std::vector<core::Vec2>& keep_inside);

}  // namespace saegt::geometry

namespace saegt::geometry {

/// The point nearest to `target` that lies strictly inside `polygon` at least `margin` from its
/// boundary, searched among the boundary points nearest to the target moved inward by `margin`
/// along their edge's normal (the polygon lies on the left of every directed edge); `target`
/// itself when it already qualifies. nullopt when no candidate qualifies. O(n^2) worst case for
/// n vertices (each candidate is checked against every edge), O(n log n) typically.
std::optional<core::Vec2> project_inside(const PolygonWithHoles& polygon, core::Vec2 target,
                                         double margin);

}  // namespace saegt::geometry

namespace saegt::geometry {

/// Park & Oh's concave hull (as in concaveman; the SAEGT authors' construction): start from the
/// convex hull and dig each edge (b, c) towards its nearest admissible inner point p (closer to bc
/// than to the neighbouring edges, within |bc| / N of it, bp and pc crossing no edge) when
/// min(|pb|, |pc|) <= |bc| / N; edges shorter than `length_threshold` are final. The result is a
/// simple counter-clockwise polygon through a subset of the points containing all of them.
/// N -> infinity gives the convex hull. Brute force: O(n^2) per dig, for figures (n <= a few
/// thousand). @pre at least 3 points, not all collinear.
Ring concave_hull(const std::vector<core::Vec2>& points, double concavity = 1.0,
                  double length_threshold = 0.0);

}  // namespace saegt::geometry
