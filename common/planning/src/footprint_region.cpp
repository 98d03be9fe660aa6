// Footprint containment with CGAL's exact predicates (Epick) on double data: no exact
// constructions, so the object is safe to query from several threads at once.
#include "saegt/planning/footprint_region.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_2_algorithms.h>
#include <CGAL/squared_distance_2.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "saegt/core/error.hpp"
#include "saegt/core/format.hpp"

namespace saegt::planning {

using core::Vec2;
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_2;
using Segment = K::Segment_2;

void FootprintParams::validate() const {
  SAEGT_THROW_UNLESS(std::isfinite(radius) && radius >= 0.0, "rover.radius",
                     core::format_number(radius), "finite metres >= 0");
  SAEGT_THROW_UNLESS(std::isfinite(raster_cell) && raster_cell > 0.0, "raster_cell",
                     core::format_number(raster_cell), "finite metres > 0");
}

namespace {
enum : std::uint8_t { kUnknown = 0, kValid = 1, kInvalid = 2 };
}

struct FootprintRegion::Impl {
  std::vector<Segment> edges;
  std::vector<std::uint32_t> edge_polygon;             // polygon index of each edge
  std::vector<std::vector<std::vector<Point>>> rings;  // per polygon: outer, holes...
  // Edge buckets.
  Vec2 origin;
  double bucket = 1.0;
  int nbx = 1, nby = 1;
  std::vector<std::vector<std::uint32_t>> buckets;
  // Raster prefilter of contains_disc.
  double cell = 1.0;
  int nrx = 0, nry = 0;
  std::vector<std::uint8_t> raster;

  template <typename F>
  void for_edges_near(double x0, double y0, double x1, double y1, F&& f) const {
    const int bx0 = std::clamp(static_cast<int>(std::floor((x0 - origin.x) / bucket)), 0, nbx - 1);
    const int bx1 = std::clamp(static_cast<int>(std::floor((x1 - origin.x) / bucket)), 0, nbx - 1);
    const int by0 = std::clamp(static_cast<int>(std::floor((y0 - origin.y) / bucket)), 0, nby - 1);
    const int by1 = std::clamp(static_cast<int>(std::floor((y1 - origin.y) / bucket)), 0, nby - 1);
    for (int by = by0; by <= by1; ++by) {
      for (int bx = bx0; bx <= bx1; ++bx) {
        for (std::uint32_t e : buckets[static_cast<std::size_t>(by) * nbx + bx]) {
          if (!f(edges[e])) return;
        }
      }
    }
  }

  // Calls f on the edges of the buckets that come within r of segment [a, b], bucket rows in
  // order from a to b (so that a blocked segment is usually found blocked early), until f says
  // false. O(buckets the widened segment covers) instead of the segment's whole bounding box.
  template <typename F>
  void for_edges_along(Vec2 a, Vec2 b, double r, F&& f) const {
    auto row_of = [&](double y) {
      return std::clamp(static_cast<int>(std::floor((y - origin.y) / bucket)), 0, nby - 1);
    };
    auto col_of = [&](double x) {
      return std::clamp(static_cast<int>(std::floor((x - origin.x) / bucket)), 0, nbx - 1);
    };
    const int r0 = row_of(std::min(a.y, b.y) - r), r1 = row_of(std::max(a.y, b.y) + r);
    const bool up = b.y >= a.y, right = b.x >= a.x;
    const double dy = b.y - a.y;
    for (int i = 0; i <= r1 - r0; ++i) {
      const int by = up ? r0 + i : r1 - i;
      // The part of the segment whose y lies within r of this row, widened by r in x.
      const double ylo = origin.y + by * bucket - r, yhi = origin.y + (by + 1) * bucket + r;
      double t0 = 0.0, t1 = 1.0;
      if (dy != 0.0) {
        double ta = (ylo - a.y) / dy, tb = (yhi - a.y) / dy;
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(0.0, ta);
        t1 = std::min(1.0, tb);
        if (t0 > t1) continue;
      } else if (a.y < ylo || a.y > yhi) {
        continue;
      }
      const double xa = a.x + (b.x - a.x) * t0, xb = a.x + (b.x - a.x) * t1;
      const int c0 = col_of(std::min(xa, xb) - r), c1 = col_of(std::max(xa, xb) + r);
      for (int j = 0; j <= c1 - c0; ++j) {
        const int bx = right ? c0 + j : c1 - j;
        for (std::uint32_t e : buckets[static_cast<std::size_t>(by) * nbx + bx]) {
          if (!f(edges[e])) return;
        }
      }
    }
  }

  // Index of the polygon containing p (strictly inside its outer ring, outside its holes), -1
  // (also on the boundary). Exact: a ray from p towards +x, crossings counted per polygon with the
  // half-open rule and CGAL's exact orientation, over the buckets of p's row right of p only;
  // an edge is counted in the first of its buckets that the ray visits. O(edges in that part of
  // the row).
  int polygon_of(Vec2 p) const {
    if (edges.empty() || p.x < origin.x || p.y < origin.y) return -1;
    const int by = static_cast<int>(std::floor((p.y - origin.y) / bucket));
    const int bxp = static_cast<int>(std::floor((p.x - origin.x) / bucket));
    if (by >= nby || bxp >= nbx) return -1;
    const Point q(p.x, p.y);
    std::vector<char> odd(rings.size(), 0);
    for (int bx = bxp; bx < nbx; ++bx) {
      for (std::uint32_t e : buckets[static_cast<std::size_t>(by) * nbx + bx]) {
        const Segment& s = edges[e];
        const double xmin = std::min(s.source().x(), s.target().x());
        const int first = std::max(
            bxp, std::clamp(static_cast<int>(std::floor((xmin - origin.x) / bucket)), 0, nbx - 1));
        if (first != bx) continue;
        const double y0 = s.source().y(), y1 = s.target().y();
        if (y0 == p.y && y1 == p.y) {
          if (std::min(s.source().x(), s.target().x()) <= p.x &&
              p.x <= std::max(s.source().x(), s.target().x())) {
            return -1;  // on a horizontal edge
          }
          continue;
        }
        if ((y0 > p.y) == (y1 > p.y)) continue;
        const auto o = CGAL::orientation(s.source(), s.target(), q);
        if (o == CGAL::COLLINEAR) return -1;  // on the edge
        if ((y1 > y0) == (o == CGAL::LEFT_TURN)) odd[edge_polygon[e]] ^= 1;
      }
    }
    for (std::size_t i = 0; i < odd.size(); ++i) {
      if (odd[i]) return static_cast<int>(i);
    }
    return -1;
  }
  // The old whole-ring test, kept as the reference of polygon_of (unit-tested equal).
  int polygon_of_by_rings(Vec2 p) const {
    const Point q(p.x, p.y);
    for (std::size_t i = 0; i < rings.size(); ++i) {
      const auto& poly = rings[i];
      if (CGAL::bounded_side_2(poly[0].begin(), poly[0].end(), q, K()) != CGAL::ON_BOUNDED_SIDE) {
        continue;
      }
      bool in_hole = false;
      for (std::size_t h = 1; h < poly.size() && !in_hole; ++h) {
        in_hole =
            CGAL::bounded_side_2(poly[h].begin(), poly[h].end(), q, K()) != CGAL::ON_UNBOUNDED_SIDE;
      }
      if (!in_hole) return static_cast<int>(i);
    }
    return -1;
  }
  bool inside_any(Vec2 p) const { return polygon_of(p) >= 0; }

  // True when no edge comes closer than r to p (for r = 0: no edge passes through p).
  bool clear_of_edges(Vec2 p, double r) const {
    const Point q(p.x, p.y);
    const double r2 = r * r;
    bool clear = true;
    for_edges_near(p.x - r, p.y - r, p.x + r, p.y + r, [&](const Segment& e) {
      const double d2 = CGAL::squared_distance(q, e);
      if (d2 < r2 || (r == 0.0 && d2 == 0.0)) clear = false;
      return clear;
    });
    return clear;
  }
};

FootprintRegion::FootprintRegion(std::vector<geometry::PolygonWithHoles> polygons,
                                 const FootprintParams& params)
    : impl_(std::make_unique<Impl>()), polygons_(std::move(polygons)), params_(params) {
  params_.validate();
  Impl& m = *impl_;
  lo_ = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  hi_ = {-lo_.x, -lo_.y};
  for (std::size_t i = 0; i < polygons_.size(); ++i) {
    std::vector<std::vector<Point>> poly;
    auto add_ring = [&](const geometry::Ring& ring, const char* what) {
      SAEGT_THROW_UNLESS(ring.size() >= 3,
                         std::string("polygons[") + std::to_string(i) + "]." + what,
                         std::to_string(ring.size()) + " vertices", "at least 3");
      std::vector<Point> pts;
      for (std::size_t k = 0; k < ring.size(); ++k) {
        const Vec2 a = ring[k], b = ring[(k + 1) % ring.size()];
        SAEGT_THROW_UNLESS(std::isfinite(a.x) && std::isfinite(a.y),
                           std::string("polygons[") + std::to_string(i) + "]." + what,
                           "a non-finite vertex", "finite metres");
        pts.emplace_back(a.x, a.y);
        m.edges.emplace_back(Point(a.x, a.y), Point(b.x, b.y));
        m.edge_polygon.push_back(static_cast<std::uint32_t>(i));
        lo_ = {std::min(lo_.x, a.x), std::min(lo_.y, a.y)};
        hi_ = {std::max(hi_.x, a.x), std::max(hi_.y, a.y)};
      }
      poly.push_back(std::move(pts));
    };
    add_ring(polygons_[i].outer, "outer");
    for (const auto& h : polygons_[i].holes) add_ring(h, "holes");
    m.rings.push_back(std::move(poly));
  }
  if (m.edges.empty()) {
    lo_ = hi_ = {0.0, 0.0};
  }
  // Buckets about twice the mean edge length, at most 512 per side.
  const double w = std::max(hi_.x - lo_.x, 1e-9), h = std::max(hi_.y - lo_.y, 1e-9);
  double mean = 0.0;
  for (const auto& e : m.edges) mean += std::sqrt(e.squared_length());
  mean = m.edges.empty() ? 1.0 : mean / static_cast<double>(m.edges.size());
  m.bucket = std::max({2.0 * mean, w / 512.0, h / 512.0, 1e-6});
  m.origin = lo_;
  m.nbx = std::max(1, static_cast<int>(std::ceil(w / m.bucket)));
  m.nby = std::max(1, static_cast<int>(std::ceil(h / m.bucket)));
  m.buckets.assign(static_cast<std::size_t>(m.nbx) * m.nby, {});
  for (std::uint32_t e = 0; e < m.edges.size(); ++e) {
    const auto bb = m.edges[e].bbox();
    const int bx0 =
        std::clamp(static_cast<int>(std::floor((bb.xmin() - lo_.x) / m.bucket)), 0, m.nbx - 1);
    const int bx1 =
        std::clamp(static_cast<int>(std::floor((bb.xmax() - lo_.x) / m.bucket)), 0, m.nbx - 1);
    const int by0 =
        std::clamp(static_cast<int>(std::floor((bb.ymin() - lo_.y) / m.bucket)), 0, m.nby - 1);
    const int by1 =
        std::clamp(static_cast<int>(std::floor((bb.ymax() - lo_.y) / m.bucket)), 0, m.nby - 1);
    for (int by = by0; by <= by1; ++by) {
      for (int bx = bx0; bx <= bx1; ++bx)
        m.buckets[static_cast<std::size_t>(by) * m.nbx + bx].push_back(e);
    }
  }

  // Raster prefilter (at most about 2^20 cells): inside flags by scanlines at the cell centres,
  // then a cell is valid when its centre is inside and no edge is within r + half diagonal,
  // invalid when the centre is outside with no edge within the half diagonal, or inside with an
  // edge closer than r - half diagonal; otherwise the exact test decides.
  if (m.edges.empty()) return;
  m.cell = std::max({params_.raster_cell, w / 1024.0, h / 1024.0});
  m.nrx = static_cast<int>(std::ceil(w / m.cell));
  m.nry = static_cast<int>(std::ceil(h / m.cell));
  m.raster.assign(static_cast<std::size_t>(m.nrx) * m.nry, kUnknown);
  const double hd = m.cell * std::sqrt(0.5);
  const double r = params_.radius;
  std::vector<double> xs;
  for (int iy = 0; iy < m.nry; ++iy) {
    const double y = lo_.y + (iy + 0.5) * m.cell;
    xs.clear();
    for (const auto& e : m.edges) {
      const double y0 = e.source().y(), y1 = e.target().y();
      if ((y0 <= y) == (y1 <= y)) continue;  // half-open rule: each crossing counted once
      const double t = (y - y0) / (y1 - y0);
      xs.push_back(e.source().x() + t * (e.target().x() - e.source().x()));
    }
    std::sort(xs.begin(), xs.end());
    std::size_t next = 0;
    bool inside = false;
    for (int ix = 0; ix < m.nrx; ++ix) {
      const double x = lo_.x + (ix + 0.5) * m.cell;
      while (next < xs.size() && xs[next] < x) {
        inside = !inside;
        ++next;
      }
      std::uint8_t state = kUnknown;
      if (inside) {
        if (m.clear_of_edges({x, y}, r + hd)) {
          state = kValid;
        } else if (r > hd && !m.clear_of_edges({x, y}, r - hd)) {
          state = kInvalid;
        }
      } else if (m.clear_of_edges({x, y}, hd)) {
        state = kInvalid;
      }
      m.raster[static_cast<std::size_t>(iy) * m.nrx + ix] = state;
    }
  }
}

FootprintRegion::~FootprintRegion() = default;

std::size_t FootprintRegion::edge_count() const {
  return impl_->edges.size();
}

int FootprintRegion::polygon_of(Vec2 p) const {
  return impl_->polygon_of(p);
}

int FootprintRegion::polygon_of_reference(Vec2 p) const {
  return impl_->polygon_of_by_rings(p);
}

bool FootprintRegion::contains_disc(Vec2 c) const {
  const Impl& m = *impl_;
  if (!(std::isfinite(c.x) && std::isfinite(c.y)) || m.edges.empty()) return false;
  if (c.x < lo_.x || c.y < lo_.y || c.x > hi_.x || c.y > hi_.y) return false;
  if (!m.raster.empty()) {
    const int ix = std::min(m.nrx - 1, static_cast<int>((c.x - lo_.x) / m.cell));
    const int iy = std::min(m.nry - 1, static_cast<int>((c.y - lo_.y) / m.cell));
    const std::uint8_t s = m.raster[static_cast<std::size_t>(iy) * m.nrx + ix];
    if (s != kUnknown) return s == kValid;
  }
  return m.inside_any(c) && m.clear_of_edges(c, params_.radius);
}

bool FootprintRegion::contains_capsule(Vec2 a, Vec2 b, double extra) const {
  const Impl& m = *impl_;
  if (!(std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(b.x) && std::isfinite(b.y))) {
    return false;
  }
  if (!contains_disc(a) || !contains_disc(b)) return false;
  const double r = params_.radius + std::max(0.0, extra);
  const Segment s(Point(a.x, a.y), Point(b.x, b.y));
  if (s.is_degenerate()) return true;
  const double r2 = r * r;
  bool ok = true;
  m.for_edges_along(a, b, r, [&](const Segment& e) {
    if (r == 0.0) {
      ok = !CGAL::do_intersect(s, e);
    } else {
      ok = !(CGAL::squared_distance(s, e) < r2);
    }
    return ok;
  });
  return ok;
}

double FootprintRegion::clearance(Vec2 p) const {
  const Point q(p.x, p.y);
  double best = std::numeric_limits<double>::infinity();
  for (const auto& e : impl_->edges) best = std::min(best, CGAL::squared_distance(q, e));
  return std::sqrt(best);
}

}  // namespace saegt::planning
