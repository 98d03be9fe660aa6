// The only translation unit of common/ that includes CGAL (exact constructions kernel, Boolean
// set operations, polyline simplification): heavy headers are compiled once.
#include "saegt/geometry/certified_region.hpp"

#include <CGAL/Boolean_set_operations_2.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Partition_traits_2.h>
#include <CGAL/Polygon_2.h>
#include <CGAL/Polygon_with_holes_2.h>
#include <CGAL/partition_2.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <list>

#include "saegt/core/error.hpp"
#include "saegt/core/format.hpp"

namespace saegt::geometry {

namespace {

using K = CGAL::Exact_predicates_exact_constructions_kernel;
using Point = K::Point_2;
using Polygon = CGAL::Polygon_2<K>;
using Pwh = CGAL::Polygon_with_holes_2<K>;

Polygon to_cgal(const Ring& r) {
  Polygon p;
  for (const core::Vec2& v : r) p.push_back(Point(v.x, v.y));
  return p;
}

Pwh to_cgal(const PolygonWithHoles& p) {
  Pwh out(to_cgal(p.outer));
  for (const Ring& h : p.holes) out.add_hole(to_cgal(h));
  return out;
}

Ring from_cgal(const Polygon& p) {
  Ring r;
  for (auto it = p.vertices_begin(); it != p.vertices_end(); ++it) {
    r.push_back({CGAL::to_double(it->x()), CGAL::to_double(it->y())});
  }
  return r;
}

double exact_area(const Pwh& p) {
  K::FT a = p.outer_boundary().area();
  for (auto h = p.holes_begin(); h != p.holes_end(); ++h) a += h->area();
  return CGAL::to_double(a);
}

// Drops vertices on the line through their neighbours (exactly, with the kernel's predicates).
Polygon without_collinear(const Polygon& p) {
  std::vector<Point> pts(p.vertices_begin(), p.vertices_end());
  bool changed = true;
  while (changed && pts.size() > 3) {
    changed = false;
    for (std::size_t i = 0; i < pts.size() && pts.size() > 3; ++i) {
      const Point& a = pts[(i + pts.size() - 1) % pts.size()];
      const Point& c = pts[(i + 1) % pts.size()];
      if (CGAL::collinear(a, pts[i], c) || a == pts[i]) {
        pts.erase(pts.begin() + static_cast<long>(i));
        changed = true;
        --i;
      }
    }
  }
  return Polygon(pts.begin(), pts.end());
}

// Splits a closed vertex chain that visits some vertex more than once into loops that do not.
std::vector<Ring> split_at_repeated_vertices(const Ring& ring) {
  std::vector<Ring> out;
  std::vector<core::Vec2> stack;
  for (const core::Vec2& v : ring) {
    auto it = std::find(stack.begin(), stack.end(), v);
    if (it != stack.end()) {
      out.emplace_back(it, stack.end());  // the loop from the earlier visit back to here
      stack.erase(it + 1, stack.end());
    } else {
      stack.push_back(v);
    }
  }
  out.push_back(stack);
  return out;
}

}  // namespace

std::vector<Ring> convex_partition(const Ring& ring) {
  using Traits = CGAL::Partition_traits_2<K>;
  const Polygon p = without_collinear(to_cgal(ring));
  std::vector<Ring> out;
  if (p.is_convex()) {
    out.push_back(from_cgal(p));
    return out;
  }
  std::list<Traits::Polygon_2> parts;
  CGAL::approx_convex_partition_2(p.vertices_begin(), p.vertices_end(), std::back_inserter(parts));
  for (const auto& part : parts) {
    Ring r;
    for (auto it = part.vertices_begin(); it != part.vertices_end(); ++it) {
      r.push_back({CGAL::to_double(it->x()), CGAL::to_double(it->y())});
    }
    out.push_back(std::move(r));
  }
  return out;
}

void RegionParams::validate_params() const {
  SAEGT_THROW_UNLESS(std::isfinite(simplify_tolerance) && simplify_tolerance >= 0.0,
                     "geometry.simplify_tolerance", core::format_number(simplify_tolerance),
                     "a distance >= 0 (metres)");
}

bool is_valid(const PolygonWithHoles& p) {
  if (p.outer.size() < 3) return false;
  const Polygon outer = to_cgal(p.outer);
  if (!outer.is_simple() || outer.orientation() != CGAL::COUNTERCLOCKWISE) return false;
  for (const Ring& h : p.holes) {
    const Polygon hole = to_cgal(h);
    if (h.size() < 3 || !hole.is_simple() || hole.orientation() != CGAL::CLOCKWISE) return false;
  }
  return true;
}

bool is_subset(const PolygonWithHoles& inner, const PolygonWithHoles& outer) {
  std::list<Pwh> diff;
  CGAL::difference(to_cgal(inner), to_cgal(outer), std::back_inserter(diff));
  K::FT area = 0;
  for (const Pwh& d : diff) {
    area += d.outer_boundary().area();
    for (auto h = d.holes_begin(); h != d.holes_end(); ++h) area += h->area();
  }
  return area == 0;
}

// W = bbox(P), the pockets (W minus P's outer ring) and P's holes as obstacles, and their convex
// pieces, from region.polygon.
static void decompose_obstacles(CertifiedRegion& region) {
  region.pockets.clear();
  region.interior.clear();
  region.obstacle_pieces.clear();
  const Ring& outer = region.polygon.outer;
  Box w{outer.front(), outer.front()};
  for (const core::Vec2& v : outer) {
    w.min = {std::min(w.min.x, v.x), std::min(w.min.y, v.y)};
    w.max = {std::max(w.max.x, v.x), std::max(w.max.y, v.y)};
  }
  region.workspace = w;
  Polygon box;
  box.push_back(Point(w.min.x, w.min.y));
  box.push_back(Point(w.max.x, w.min.y));
  box.push_back(Point(w.max.x, w.max.y));
  box.push_back(Point(w.min.x, w.max.y));
  std::list<Pwh> pockets;
  CGAL::difference(box, to_cgal(outer), std::back_inserter(pockets));
  double obstacle_area = 0.0;
  for (const Pwh& p : pockets) {
    // Boolean results may be weakly simple (a boundary touching itself at a vertex where P meets
    // the box in a single point): split at repeated vertices into simple loops. Orientation by
    // signed area (Polygon_2::orientation() requires a simple polygon).
    for (Ring loop : split_at_repeated_vertices(from_cgal(p.outer_boundary()))) {
      if (loop.size() < 3) continue;
      if (signed_area(loop) < 0) std::reverse(loop.begin(), loop.end());
      if (signed_area(loop) <= 0) continue;
      bool touches_border = false;
      for (std::size_t i = 0; i < loop.size(); ++i) {
        const core::Vec2 a = loop[i], b = loop[(i + 1) % loop.size()];
        touches_border = touches_border || (a.x == b.x && (a.x == w.min.x || a.x == w.max.x)) ||
                         (a.y == b.y && (a.y == w.min.y || a.y == w.max.y));
      }
      (touches_border ? region.pockets : region.interior).push_back(std::move(loop));
    }
    obstacle_area += exact_area(p);
  }
  for (const Ring& h : region.polygon.holes) {
    Ring obstacle(h.rbegin(), h.rend());
    obstacle_area += signed_area(obstacle);
    region.interior.push_back(std::move(obstacle));
  }
  region.obstacle_area = obstacle_area;
  for (const Ring& o : region.pockets) region.obstacle_pieces.push_back(convex_partition(o));
  for (const Ring& o : region.interior) region.obstacle_pieces.push_back(convex_partition(o));
}

std::optional<ExactComponent> exact_component(const core::Grid& grid,
                                              const safety::Certificate& certificate,
                                              core::Vec2 robot) {
  CellMask mask = strictly_certified_cells(grid, certificate);
  const auto robot_cell = grid.cell_of(robot);
  if (!robot_cell || !mask[*robot_cell]) return std::nullopt;
  std::vector<int> labels = label_components(grid, mask);
  ExactComponent e;
  CellMask comp = component_mask(labels, labels[*robot_cell]);
  e.pinch_cells_removed = remove_diagonal_pinches(grid, comp);
  if (!comp[*robot_cell]) {  // the robot's own cell was a pinch: keep its side of it
    comp[*robot_cell] = 1;
  }
  labels = label_components(grid, comp);
  e.component = component_mask(labels, labels[*robot_cell]);
  e.certified_cells =
      static_cast<std::size_t>(std::count(e.component.begin(), e.component.end(), 1));
  std::vector<PolygonWithHoles> outline = trace_outline(grid, e.component);
  SAEGT_DEMAND(outline.size() == 1);
  e.polygon = std::move(outline.front());
  return e;
}

RegionResult build_certified_region(const core::Grid& grid, const safety::Certificate& certificate,
                                    core::Vec2 robot, const RegionParams& params) {
  params.validate_params();
  RegionResult result;
  std::optional<ExactComponent> e = exact_component(grid, certificate, robot);
  if (!e) {
    result.status = RegionStatus::kRobotNotCertified;
    return result;
  }
  CertifiedRegion region;
  region.pinch_cells_removed = e->pinch_cells_removed;
  region.certified_cells = e->certified_cells;
  region.exact = std::move(e->polygon);
  region.component = std::move(e->component);
  region.polygon = region.exact;
  const CellMask& comp = region.component;

  if (params.mode == RegionParams::Mode::kConcaveHull && region.certified_cells >= 3) {
    std::vector<core::Vec2> centres;
    for (core::CellIndex k = 0; k < grid.size(); ++k) {
      if (comp[k]) centres.push_back(grid.centre(k));
    }
    const Ring hull = concave_hull(centres, params.concavity);
    std::list<Pwh> parts;
    CGAL::intersection(to_cgal(PolygonWithHoles{hull, {}}), to_cgal(region.exact),
                       std::back_inserter(parts));
    for (const Pwh& part : parts) {
      PolygonWithHoles candidate;
      candidate.outer = from_cgal(part.outer_boundary());
      for (auto h = part.holes_begin(); h != part.holes_end(); ++h) {
        candidate.holes.push_back(from_cgal(*h));
      }
      if (candidate.strictly_contains(robot) && is_valid(candidate)) {
        region.polygon = std::move(candidate);
        region.simplified = true;
        break;
      }
    }
  } else if (params.simplify_tolerance > 0.0) {
    PolygonWithHoles candidate = simplify_inward(region.exact, params.simplify_tolerance, robot);
    if (is_valid(candidate) && candidate.strictly_contains(robot) &&
        (!params.validate || is_subset(candidate, region.exact))) {
      region.polygon = std::move(candidate);
      region.simplified = true;
    }
  }
  decompose_obstacles(region);
  result.region = std::move(region);
  return result;
}

}  // namespace saegt::geometry

namespace saegt::geometry {

std::optional<CertifiedRegion> smoothed_region(const CertifiedRegion& region, double tolerance,
                                               const std::vector<core::Vec2>& keep_inside,
                                               const std::optional<Box>& clip) {
  if (!(tolerance > 0.0)) return std::nullopt;
  PolygonWithHoles p = simplify_inward(region.polygon, tolerance, keep_inside);
  if (!is_valid(p)) return std::nullopt;
  if (clip) {
    // The part inside the box that holds the first kept point (or the largest part).
    Polygon box;
    box.push_back(Point(clip->min.x, clip->min.y));
    box.push_back(Point(clip->max.x, clip->min.y));
    box.push_back(Point(clip->max.x, clip->max.y));
    box.push_back(Point(clip->min.x, clip->max.y));
    std::list<Pwh> parts;
    CGAL::intersection(to_cgal(p), box, std::back_inserter(parts));
    std::optional<PolygonWithHoles> best;
    double best_area = -1.0;
    for (const Pwh& part : parts) {
      PolygonWithHoles c;
      c.outer = from_cgal(part.outer_boundary());
      for (auto h = part.holes_begin(); h != part.holes_end(); ++h)
        c.holes.push_back(from_cgal(*h));
      if (!keep_inside.empty()) {
        if (c.strictly_contains(keep_inside.front())) {
          best = std::move(c);
          break;
        }
        continue;
      }
      const double a = CGAL::to_double(part.outer_boundary().area());
      if (a > best_area) {
        best_area = a;
        best = std::move(c);
      }
    }
    if (!best || !is_valid(*best)) return std::nullopt;
    p = std::move(*best);
  }
  for (const core::Vec2& k : keep_inside) {
    if (!p.strictly_contains(k)) return std::nullopt;
  }
  CertifiedRegion out = region;
  out.polygon = std::move(p);
  out.simplified = true;
  decompose_obstacles(out);
  return out;
}

}  // namespace saegt::geometry
