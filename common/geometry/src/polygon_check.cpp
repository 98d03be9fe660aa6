// Exact polygon checks with CGAL's filtered exact predicates (Epick: no exact constructions are
// needed, so this translation unit stays much lighter than certified_region.cpp).
#include "saegt/geometry/polygon_check.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_2_algorithms.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "saegt/core/format.hpp"

namespace saegt::geometry {

using core::CellIndex;
using core::Vec2;

namespace {
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
K::Point_2 pt(Vec2 p) {
  return {p.x, p.y};
}

std::string point_text(Vec2 p) {
  return "(" + core::format_number(p.x) + ", " + core::format_number(p.y) + ")";
}

// Separating-axis test of the open segment (p, q) against the open square (x0,x1) x (y0,y1).
bool open_segment_meets_open_square(Vec2 p, Vec2 q, double x0, double x1, double y0, double y1) {
  if (p.x == q.x) {
    if (!(x0 < p.x && p.x < x1)) return false;
  } else if (!(std::max(std::min(p.x, q.x), x0) < std::min(std::max(p.x, q.x), x1))) {
    return false;
  }
  if (p.y == q.y) {
    if (!(y0 < p.y && p.y < y1)) return false;
  } else if (!(std::max(std::min(p.y, q.y), y0) < std::min(std::max(p.y, q.y), y1))) {
    return false;
  }
  bool left = false, right = false;
  for (const Vec2 c : {Vec2{x0, y0}, Vec2{x1, y0}, Vec2{x1, y1}, Vec2{x0, y1}}) {
    const int o = orientation(p, q, c);
    left = left || o > 0;
    right = right || o < 0;
  }
  return left && right;
}
}  // namespace

int orientation(Vec2 a, Vec2 b, Vec2 c) {
  const CGAL::Orientation o = CGAL::orientation(pt(a), pt(b), pt(c));
  return o == CGAL::LEFT_TURN ? 1 : o == CGAL::RIGHT_TURN ? -1 : 0;
}

int exact_ring_side(const Ring& r, Vec2 p) {
  bool inside = false;
  for (std::size_t i = 0, n = r.size(); i < n; ++i) {
    const Vec2& a = r[i];
    const Vec2& b = r[(i + 1) % n];
    const int o = orientation(a, b, p);
    if (o == 0 && std::min(a.x, b.x) <= p.x && p.x <= std::max(a.x, b.x) &&
        std::min(a.y, b.y) <= p.y && p.y <= std::max(a.y, b.y)) {
      return -1;
    }
    // Crossing of the ray from p towards +x (half-open rule on y).
    if ((a.y > p.y) != (b.y > p.y)) {
      if (b.y > a.y ? o > 0 : o < 0) inside = !inside;
    }
  }
  return inside ? 1 : 0;
}

bool rings_valid(const PolygonWithHoles& poly, std::string* why) {
  auto check = [&](const Ring& r, const std::string& name, bool ccw) {
    auto fail = [&](const std::string& what) {
      if (why != nullptr) *why = name + ": " + what;
      return false;
    };
    if (r.size() < 3) {
      return fail("got " + std::to_string(r.size()) + " vertices, expected at least 3");
    }
    for (const Vec2& p : r) {
      if (!std::isfinite(p.x) || !std::isfinite(p.y)) return fail("a vertex is not finite");
    }
    std::vector<K::Point_2> pts;
    pts.reserve(r.size());
    for (const Vec2& p : r) pts.push_back(pt(p));
    if (!CGAL::is_simple_2(pts.begin(), pts.end(), K())) {
      return fail("the ring is not simple (it touches or crosses itself)");
    }
    const CGAL::Orientation o = CGAL::orientation_2(pts.begin(), pts.end(), K());
    if (o != (ccw ? CGAL::COUNTERCLOCKWISE : CGAL::CLOCKWISE)) {
      return fail(std::string("wrong orientation, expected ") +
                  (ccw ? "counter-clockwise" : "clockwise"));
    }
    return true;
  };
  if (!check(poly.outer, "outer", true)) return false;
  for (std::size_t i = 0; i < poly.holes.size(); ++i) {
    if (!check(poly.holes[i], "holes[" + std::to_string(i) + "]", false)) return false;
  }
  return true;
}

std::optional<std::string> find_uncovered_cell(const core::Grid& g, const CellMask& mask,
                                               const PolygonWithHoles& poly) {
  if (mask.size() != static_cast<std::size_t>(g.size())) return "mask: wrong size for the grid";
  return find_uncovered_cell(
      g, [&](core::CellIndex k) { return mask[static_cast<std::size_t>(k)] != 0; }, poly);
}

std::optional<std::string> find_uncovered_cell(const core::Grid& g,
                                               const std::function<bool(CellIndex)>& in_mask,
                                               const PolygonWithHoles& poly) {
  const int nx = g.nx(), ny = g.ny();
  // The argument needs every cell centre strictly inside its square (true unless the resolution
  // is below the coordinates' rounding).
  for (int i = 0; i < nx; ++i) {
    if (!(g.line_x(i) < g.centre_x(i) && g.centre_x(i) < g.line_x(i + 1))) {
      return "grid: column " + std::to_string(i) + " has no representable interior";
    }
  }
  for (int j = 0; j < ny; ++j) {
    if (!(g.line_y(j) < g.centre_y(j) && g.centre_y(j) < g.line_y(j + 1))) {
      return "grid: row " + std::to_string(j) + " has no representable interior";
    }
  }
  std::vector<const Ring*> rings{&poly.outer};
  for (const Ring& h : poly.holes) rings.push_back(&h);
  const double xmin = g.line_x(0), xmax = g.line_x(nx), ymin = g.line_y(0), ymax = g.line_y(ny);
  for (const Ring* r : rings) {
    for (const Vec2& p : *r) {
      if (!(p.x >= xmin && p.x <= xmax && p.y >= ymin && p.y <= ymax)) {
        return "vertex " + point_text(p) + " lies outside the grid";
      }
    }
  }
  const double ox = g.origin().x, oy = g.origin().y, res = g.resolution();
  // Column of x: the i with line_x(i) <= x < line_x(i + 1), clamped to [0, nx - 1].
  auto col = [&](double x) {
    int i = static_cast<int>(std::clamp(std::floor((x - ox) / res), 0.0, nx - 1.0));
    while (i > 0 && x < g.line_x(i)) --i;
    while (i < nx - 1 && x >= g.line_x(i + 1)) ++i;
    return i;
  };
  auto row = [&](double y) {
    int j = static_cast<int>(std::clamp(std::floor((y - oy) / res), 0.0, ny - 1.0));
    while (j > 0 && y < g.line_y(j)) --j;
    while (j < ny - 1 && y >= g.line_y(j + 1)) ++j;
    return j;
  };
  auto cell_text = [&](int ix, int iy) {
    return "cell (" + std::to_string(ix) + ", " + std::to_string(iy) + ")";
  };

  // (a) Cells whose open square an open edge meets.
  std::vector<std::uint8_t> crossed(static_cast<std::size_t>(g.size()), 0);
  for (const Ring* r : rings) {
    for (std::size_t e = 0, n = r->size(); e < n; ++e) {
      const Vec2 p = (*r)[e], q = (*r)[(e + 1) % n];
      if (p == q) continue;
      const double lox = std::min(p.x, q.x), hix = std::max(p.x, q.x);
      const double loy = std::min(p.y, q.y), hiy = std::max(p.y, q.y);
      const int c0 = std::max(0, col(lox) - 1), c1 = std::min(nx - 1, col(hix) + 1);
      const int rlo = row(loy), rhi = row(hiy);
      for (int c = c0; c <= c1; ++c) {
        const double xa = std::max(g.line_x(c), lox), xb = std::min(g.line_x(c + 1), hix);
        if (xa > xb) continue;
        double ya = loy, yb = hiy;
        if (p.x != q.x) {
          const double s = (q.y - p.y) / (q.x - p.x);
          ya = p.y + (xa - p.x) * s;
          yb = p.y + (xb - p.x) * s;
          if (ya > yb) std::swap(ya, yb);
          ya = std::max(ya, loy);
          yb = std::min(yb, hiy);
        }
        // One row of slack each way absorbs the rounding of the interpolation; the exact test
        // below decides.
        const int r0 = std::max(rlo, row(ya) - 1), r1 = std::min(rhi, row(yb) + 1);
        for (int j = r0; j <= r1; ++j) {
          const CellIndex k = g.index(c, j);
          if (crossed[k]) continue;
          if (!open_segment_meets_open_square(p, q, g.line_x(c), g.line_x(c + 1), g.line_y(j),
                                              g.line_y(j + 1))) {
            continue;
          }
          if (!in_mask(k)) {
            return cell_text(c, j) + " is not certified, but the edge " + point_text(p) + " - " +
                   point_text(q) + " passes through it";
          }
          crossed[k] = 1;
        }
      }
    }
  }

  // (b) Cells met by no edge whose centre lies inside: one scanline per row.
  std::vector<std::vector<int>> crossings(static_cast<std::size_t>(ny));
  for (const Ring* r : rings) {
    for (std::size_t e = 0, n = r->size(); e < n; ++e) {
      Vec2 u = (*r)[e], w = (*r)[(e + 1) % n];
      if (u.y == w.y) continue;
      if (u.y > w.y) std::swap(u, w);  // upward: u.y < w.y
      // Rows whose centre line y = cy satisfies u.y <= cy < w.y.
      for (int j = row(u.y); j <= row(w.y); ++j) {
        const double cy = g.centre_y(j);
        if (!(u.y <= cy && cy < w.y)) continue;
        // x* = the crossing's abscissa; x* < X  <=>  (X, cy) lies right of u -> w.
        auto less = [&](double X) { return orientation(u, w, Vec2{X, cy}) < 0; };
        const double xs = u.x + (cy - u.y) * (w.x - u.x) / (w.y - u.y);
        int c = std::clamp(col(xs), 0, nx);
        while (c > 0 && less(g.line_x(c))) --c;
        while (c < nx && !less(g.line_x(c + 1))) ++c;
        crossings[static_cast<std::size_t>(j)].push_back(c);
      }
    }
  }
  std::vector<std::uint8_t> toggles(static_cast<std::size_t>(nx) + 1);
  for (int j = 0; j < ny; ++j) {
    auto& cs = crossings[static_cast<std::size_t>(j)];
    if (cs.empty()) continue;
    std::fill(toggles.begin(), toggles.end(), 0);
    for (int c : cs) toggles[static_cast<std::size_t>(c)] ^= 1;
    std::uint8_t inside = 0;
    for (int i = 0; i < nx; ++i) {
      inside ^= toggles[static_cast<std::size_t>(i)];
      const CellIndex k = g.index(i, j);
      if (inside && !crossed[k] && !in_mask(k)) {
        return cell_text(i, j) + " is not certified, but it lies inside the polygon";
      }
    }
  }
  return std::nullopt;
}

bool segment_strictly_inside(const PolygonWithHoles& poly, Vec2 a, Vec2 b) {
  auto inside = [&](Vec2 p) {
    if (exact_ring_side(poly.outer, p) != 1) return false;
    for (const Ring& h : poly.holes) {
      if (exact_ring_side(h, p) != 0) return false;
    }
    return true;
  };
  if (!inside(a) || (!(a == b) && !inside(b))) return false;
  if (a == b) return true;
  const K::Segment_2 s(pt(a), pt(b));
  auto touches = [&](const Ring& r) {
    for (std::size_t i = 0, n = r.size(); i < n; ++i) {
      const Vec2 p = r[i], q = r[(i + 1) % n];
      const bool hit = p == q ? orientation(a, b, p) == 0 && std::min(a.x, b.x) <= p.x &&
                                    p.x <= std::max(a.x, b.x) && std::min(a.y, b.y) <= p.y &&
                                    p.y <= std::max(a.y, b.y)
                              : CGAL::do_intersect(s, K::Segment_2(pt(p), pt(q)));
      if (hit) {
        return true;
      }
    }
    return false;
  };
  if (touches(poly.outer)) return false;
  for (const Ring& h : poly.holes) {
    if (touches(h)) return false;
  }
  return true;
}

bool disc_strictly_inside(const PolygonWithHoles& poly, Vec2 c, double radius) {
  if (exact_ring_side(poly.outer, c) != 1) return false;
  for (const Ring& h : poly.holes) {
    if (exact_ring_side(h, c) != 0) return false;
  }
  const double need = radius * (1.0 + 1e-12);
  auto far = [&](const Ring& r) {
    for (std::size_t i = 0, n = r.size(); i < n; ++i) {
      const Vec2 a = r[i], b = r[(i + 1) % n], ab = b - a;
      const double len2 = ab.squared_norm();
      double t = len2 > 0.0 ? ((c.x - a.x) * ab.x + (c.y - a.y) * ab.y) / len2 : 0.0;
      t = std::clamp(t, 0.0, 1.0);
      if (!((c - (a + ab * t)).norm() > need)) return false;
    }
    return true;
  };
  if (!far(poly.outer)) return false;
  for (const Ring& h : poly.holes) {
    if (!far(h)) return false;
  }
  return true;
}

}  // namespace saegt::geometry
