#include "saegt/geometry/cell_region.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <unordered_map>

namespace saegt::geometry {

using core::CellIndex;
using core::Vec2;

double signed_area(const Ring& r) {
  double a = 0.0;
  for (std::size_t i = 0, n = r.size(); i < n; ++i) {
    const Vec2& p = r[i];
    const Vec2& q = r[(i + 1) % n];
    a += p.x * q.y - q.x * p.y;
  }
  return 0.5 * a;
}

double PolygonWithHoles::area() const {
  double a = signed_area(outer);
  for (const Ring& h : holes) a += signed_area(h);
  return a;
}

std::size_t PolygonWithHoles::vertex_count() const {
  std::size_t n = outer.size();
  for (const Ring& h : holes) n += h.size();
  return n;
}

namespace {
// Crossing-number test; -1 on the boundary, 1 inside, 0 outside.
int ring_side(const Ring& r, Vec2 p) {
  bool inside = false;
  for (std::size_t i = 0, n = r.size(); i < n; ++i) {
    const Vec2& a = r[i];
    const Vec2& b = r[(i + 1) % n];
    // On the segment?
    const double cross = (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x);
    if (cross == 0.0 && std::min(a.x, b.x) <= p.x && p.x <= std::max(a.x, b.x) &&
        std::min(a.y, b.y) <= p.y && p.y <= std::max(a.y, b.y)) {
      return -1;
    }
    if ((a.y > p.y) != (b.y > p.y)) {
      const double x = a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y);
      if (x > p.x) inside = !inside;
    }
  }
  return inside ? 1 : 0;
}
}  // namespace

bool PolygonWithHoles::strictly_contains(Vec2 p) const {
  if (ring_side(outer, p) != 1) return false;
  for (const Ring& h : holes) {
    if (ring_side(h, p) != 0) return false;
  }
  return true;
}

bool square_in_disc(const core::Grid& grid, int ix, int iy, const safety::Disc& d) {
  if (std::isinf(d.radius)) return true;
  if (!(d.radius >= 0.0)) return false;
  const double x0 = grid.line_x(ix) - d.centre.x, x1 = grid.line_x(ix + 1) - d.centre.x;
  const double y0 = grid.line_y(iy) - d.centre.y, y1 = grid.line_y(iy + 1) - d.centre.y;
  const double far2 = std::max(x0 * x0, x1 * x1) + std::max(y0 * y0, y1 * y1);
  // Conservative in exact arithmetic: the computed far2 is within a relative 4u (u = 2^-53) of
  // the true squared distance of the corner, r * r within u of r^2, so far2 <= r^2 (1 - 2e-15)
  // implies the true distance is <= r.
  return far2 <= d.radius * d.radius * (1.0 - 2e-15);
}

CellMask strictly_certified_cells(const core::Grid& grid, const safety::Certificate& cert) {
  CellMask mask(static_cast<std::size_t>(grid.size()), 0);
  const double res = grid.resolution();
  for (const safety::Disc& d : cert.discs()) {
    const auto c = grid.cell_of(d.centre);
    if (!c) continue;
    if (std::isinf(d.radius)) {
      std::fill(mask.begin(), mask.end(), 1);
      return mask;
    }
    // The smallest square needs r >= res / sqrt(2).
    if (!(d.radius >= 0.7 * res)) continue;
    const int cx = grid.ix(*c), cy = grid.iy(*c);
    // Index reach, clamped in double before the conversion (a huge finite radius must not
    // overflow an int).
    const double reach = std::floor(d.radius / res) + 1.0;
    const int R =
        static_cast<int>(std::min(reach, static_cast<double>(std::max(grid.nx(), grid.ny()))));
    const int iy0 = std::max(0, cy - R), iy1 = std::min(grid.ny() - 1, cy + R);
    for (int iy = iy0; iy <= iy1; ++iy) {
      // In a row, square_in_disc holds on one run of columns around cx (the farthest corner's
      // distance grows monotonically with |ix - cx|, also in rounded arithmetic): find its
      // ends from an estimate, corrected with the predicate itself, and mark the run.
      if (!square_in_disc(grid, cx, iy, d)) continue;
      const double fy = std::max(std::abs(grid.line_y(iy) - d.centre.y),
                                 std::abs(grid.line_y(iy + 1) - d.centre.y));
      const double half_span = std::sqrt(std::max(0.0, d.radius * d.radius - fy * fy));
      const int est =
          static_cast<int>(std::min(std::floor(half_span / res), static_cast<double>(R)));
      int lo = std::max(0, cx - est), hi = std::min(grid.nx() - 1, cx + est);
      while (lo < cx && !square_in_disc(grid, lo, iy, d)) ++lo;
      while (lo > 0 && square_in_disc(grid, lo - 1, iy, d)) --lo;
      while (hi > cx && !square_in_disc(grid, hi, iy, d)) --hi;
      while (hi < grid.nx() - 1 && square_in_disc(grid, hi + 1, iy, d)) ++hi;
      std::fill(mask.begin() + grid.index(lo, iy), mask.begin() + grid.index(hi, iy) + 1, 1);
    }
  }
  return mask;
}

std::vector<int> label_components(const core::Grid& grid, const CellMask& mask, int* count) {
  std::vector<int> label(mask.size(), -1);
  int next = 0;
  std::vector<CellIndex> stack;
  for (CellIndex k = 0; k < grid.size(); ++k) {
    if (!mask[k] || label[k] >= 0) continue;
    label[k] = next;
    stack.push_back(k);
    while (!stack.empty()) {
      const CellIndex c = stack.back();
      stack.pop_back();
      const int ix = grid.ix(c), iy = grid.iy(c);
      const int nb[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
      for (const auto& d : nb) {
        const int jx = ix + d[0], jy = iy + d[1];
        if (!grid.in_bounds(jx, jy)) continue;
        const CellIndex j = grid.index(jx, jy);
        if (mask[j] && label[j] < 0) {
          label[j] = next;
          stack.push_back(j);
        }
      }
    }
    ++next;
  }
  if (count) *count = next;
  return label;
}

CellMask component_mask(const std::vector<int>& labels, int label) {
  CellMask m(labels.size(), 0);
  for (std::size_t k = 0; k < labels.size(); ++k) m[k] = labels[k] == label;
  return m;
}

std::size_t remove_diagonal_pinches(const core::Grid& grid, CellMask& mask) {
  auto at = [&](int ix, int iy) { return grid.in_bounds(ix, iy) && mask[grid.index(ix, iy)] != 0; };
  auto degree = [&](int ix, int iy) {
    return at(ix + 1, iy) + at(ix - 1, iy) + at(ix, iy + 1) + at(ix, iy - 1);
  };
  std::size_t removed = 0;
  // Blocks are identified by their lower-left cell (bx, by), covering (bx..bx+1, by..by+1).
  std::vector<std::pair<int, int>> todo;
  for (int by = -1; by < grid.ny(); ++by) {
    for (int bx = -1; bx < grid.nx(); ++bx) todo.push_back({bx, by});
  }
  while (!todo.empty()) {
    const auto [bx, by] = todo.back();
    todo.pop_back();
    const bool a = at(bx, by), b = at(bx + 1, by), c = at(bx, by + 1), d = at(bx + 1, by + 1);
    int rx = 0, ry = 0;
    if (a && d && !b && !c) {
      // Keep the better connected one.
      if (degree(bx, by) <= degree(bx + 1, by + 1)) {
        rx = bx, ry = by;
      } else {
        rx = bx + 1, ry = by + 1;
      }
    } else if (b && c && !a && !d) {
      if (degree(bx + 1, by) <= degree(bx, by + 1)) {
        rx = bx + 1, ry = by;
      } else {
        rx = bx, ry = by + 1;
      }
    } else {
      continue;
    }
    mask[grid.index(rx, ry)] = 0;
    ++removed;
    for (int dy = -1; dy <= 0; ++dy) {
      for (int dx = -1; dx <= 0; ++dx) todo.push_back({rx + dx, ry + dy});
    }
  }
  return removed;
}

std::vector<PolygonWithHoles> trace_outline(const core::Grid& grid, const CellMask& mask) {
  // Lattice vertices (ix, iy) in [0, nx] x [0, ny]; directed boundary edges keep the cells on
  // their left, so outer rings run counter-clockwise and holes clockwise.
  const int nx = grid.nx();
  auto vid = [&](int ix, int iy) { return static_cast<long long>(iy) * (nx + 1) + ix; };
  std::unordered_map<long long, std::vector<long long>> out;  // vertex -> successors
  auto in = [&](int ix, int iy) { return grid.in_bounds(ix, iy) && mask[grid.index(ix, iy)]; };
  for (int iy = 0; iy < grid.ny(); ++iy) {
    for (int ix = 0; ix < nx; ++ix) {
      if (!in(ix, iy)) continue;
      if (!in(ix, iy - 1)) out[vid(ix, iy)].push_back(vid(ix + 1, iy));          // bottom
      if (!in(ix + 1, iy)) out[vid(ix + 1, iy)].push_back(vid(ix + 1, iy + 1));  // right
      if (!in(ix, iy + 1)) out[vid(ix + 1, iy + 1)].push_back(vid(ix, iy + 1));  // top
      if (!in(ix - 1, iy)) out[vid(ix, iy + 1)].push_back(vid(ix, iy));          // left
    }
  }
  auto point = [&](long long v) {
    const int ix = static_cast<int>(v % (nx + 1)), iy = static_cast<int>(v / (nx + 1));
    return Vec2{grid.line_x(ix), grid.line_y(iy)};
  };
  auto dir = [&](long long a, long long b) {
    const long long d = b - a;
    if (d == 1) return 0;       // +x
    if (d == nx + 1) return 1;  // +y
    if (d == -1) return 2;      // -x
    return 3;                   // -y
  };
  std::vector<Ring> rings;
  while (!out.empty()) {
    auto it = out.begin();
    const long long start = it->first;
    std::vector<long long> loop{start};
    long long cur = start, prev = -1;
    for (;;) {
      auto& succ = out[cur];
      std::size_t pick = 0;
      if (succ.size() > 1 && prev >= 0) {  // pinch: turn left (keep to the current cell)
        const int din = dir(prev, cur);
        for (std::size_t i = 0; i < succ.size(); ++i) {
          if (dir(cur, succ[i]) == (din + 1) % 4) pick = i;
        }
      }
      const long long next = succ[pick];
      succ.erase(succ.begin() + static_cast<long>(pick));
      if (succ.empty()) out.erase(cur);
      prev = cur;
      cur = next;
      if (cur == start) break;
      loop.push_back(cur);
    }
    // Merge collinear vertices.
    Ring ring;
    const std::size_t n = loop.size();
    for (std::size_t i = 0; i < n; ++i) {
      const long long a = loop[(i + n - 1) % n], b = loop[i], c = loop[(i + 1) % n];
      if (dir(a, b) != dir(b, c)) ring.push_back(point(b));
    }
    rings.push_back(std::move(ring));
  }
  // Assign holes (negative area) to the smallest outer ring containing them.
  std::vector<PolygonWithHoles> polys;
  std::vector<const Ring*> holes;
  for (const Ring& r : rings) {
    if (signed_area(r) > 0) {
      polys.push_back({r, {}});
    } else {
      holes.push_back(&r);
    }
  }
  for (const Ring* h : holes) {
    // A point just inside the hole's first edge, on the hole side (right of a CW edge... the
    // hole's interior is on the right of its directed edges).
    const Vec2 a = (*h)[0], b = (*h)[1];
    const Vec2 mid = (a + b) * 0.5;
    const Vec2 t = b - a;
    const double len = t.norm();
    const Vec2 probe = mid + Vec2{t.y, -t.x} * (1e-3 * grid.resolution() / len);
    int best = -1;
    double best_area = 0;
    for (std::size_t i = 0; i < polys.size(); ++i) {
      PolygonWithHoles only_outer{polys[i].outer, {}};
      if (!only_outer.strictly_contains(probe)) continue;
      const double ar = signed_area(polys[i].outer);
      if (best < 0 || ar < best_area) {
        best = static_cast<int>(i);
        best_area = ar;
      }
    }
    if (best >= 0) polys[static_cast<std::size_t>(best)].holes.push_back(*h);
  }
  return polys;
}

}  // namespace saegt::geometry

namespace saegt::geometry {

namespace {

double cross(Vec2 a, Vec2 b, Vec2 c) {
  return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

double distance_to_segment(Vec2 p, Vec2 a, Vec2 b) {
  const Vec2 ab = b - a;
  const double len2 = ab.squared_norm();
  double t = len2 > 0 ? ((p.x - a.x) * ab.x + (p.y - a.y) * ab.y) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return (p - (a + ab * t)).norm();
}

// p strictly inside triangle abc (counter-clockwise), or on its open edge bc... we reject points
// inside or on the closed triangle except the three corners.
bool in_closed_triangle(Vec2 p, Vec2 a, Vec2 b, Vec2 c) {
  if (p == a || p == b || p == c) return false;
  const double d1 = cross(a, b, p), d2 = cross(b, c, p), d3 = cross(c, a, p);
  const bool has_neg = d1 < 0 || d2 < 0 || d3<0, has_pos = d1> 0 || d2 > 0 || d3 > 0;
  return !(has_neg && has_pos);
}

}  // namespace

PolygonWithHoles simplify_inward(const PolygonWithHoles& polygon, double tolerance,
                                 Vec2 keep_inside) {
  return simplify_inward(polygon, tolerance, std::vector<Vec2>{keep_inside});
}

PolygonWithHoles simplify_inward(const PolygonWithHoles& polygon, double tolerance,
                                 const std::vector<Vec2>& keep_inside) {
  // All rings in one doubly linked structure.
  struct V {
    Vec2 p;
    int prev, next, ring;
    bool alive;
  };
  std::vector<V> v;
  std::vector<int> ring_size;
  auto add_ring = [&](const Ring& r) {
    const int base = static_cast<int>(v.size()), n = static_cast<int>(r.size());
    const int id = static_cast<int>(ring_size.size());
    for (int i = 0; i < n; ++i)
      v.push_back({r[i], base + (i + n - 1) % n, base + (i + 1) % n, id, true});
    ring_size.push_back(n);
  };
  add_ring(polygon.outer);
  for (const Ring& h : polygon.holes) add_ring(h);
  if (v.empty()) return polygon;
  // Buckets of vertices for the empty-triangle test.
  double x0 = v[0].p.x, y0 = v[0].p.y, x1 = x0, y1 = y0;
  for (const V& a : v) {
    x0 = std::min(x0, a.p.x), y0 = std::min(y0, a.p.y);
    x1 = std::max(x1, a.p.x), y1 = std::max(y1, a.p.y);
  }
  const double cell = std::max(tolerance, 1e-9) * 2.0;
  const int bx = static_cast<int>((x1 - x0) / cell) + 1,
            by = static_cast<int>((y1 - y0) / cell) + 1;
  std::vector<std::vector<int>> buckets(static_cast<std::size_t>(bx) * by);
  auto bucket = [&](Vec2 p) {
    const int i = std::clamp(static_cast<int>((p.x - x0) / cell), 0, bx - 1);
    const int j = std::clamp(static_cast<int>((p.y - y0) / cell), 0, by - 1);
    return static_cast<std::size_t>(j) * bx + i;
  };
  for (int i = 0; i < static_cast<int>(v.size()); ++i) buckets[bucket(v[i].p)].push_back(i);

  // removed[i]: the original vertices already removed between alive vertex i and its successor;
  // the chord that replaces them must stay within `tolerance` of all of them (Hausdorff bound).
  std::vector<std::vector<Vec2>> removed(v.size());
  // Cost of removing i, or +inf when not allowed.
  auto cost = [&](int i) {
    const V& a = v[i];
    if (!a.alive || ring_size[a.ring] <= 3) return std::numeric_limits<double>::infinity();
    const Vec2 p = v[a.prev].p, q = v[a.next].p;
    if (cross(p, a.p, q) < 0) return std::numeric_limits<double>::infinity();  // would add area
    double d = distance_to_segment(a.p, p, q);
    for (const Vec2& r : removed[a.prev]) d = std::max(d, distance_to_segment(r, p, q));
    for (const Vec2& r : removed[i]) d = std::max(d, distance_to_segment(r, p, q));
    if (d > tolerance) return std::numeric_limits<double>::infinity();
    for (const Vec2& k : keep_inside) {
      if (in_closed_triangle(k, p, a.p, q)) return std::numeric_limits<double>::infinity();
    }
    // No other vertex in the cut-off triangle (its extent is within the chord plus tolerance).
    const double tx0 = std::min({p.x, a.p.x, q.x}), tx1 = std::max({p.x, a.p.x, q.x});
    const double ty0 = std::min({p.y, a.p.y, q.y}), ty1 = std::max({p.y, a.p.y, q.y});
    const int i0 = std::clamp(static_cast<int>((tx0 - x0) / cell), 0, bx - 1);
    const int i1 = std::clamp(static_cast<int>((tx1 - x0) / cell), 0, bx - 1);
    const int j0 = std::clamp(static_cast<int>((ty0 - y0) / cell), 0, by - 1);
    const int j1 = std::clamp(static_cast<int>((ty1 - y0) / cell), 0, by - 1);
    for (int j = j0; j <= j1; ++j) {
      for (int ii = i0; ii <= i1; ++ii) {
        for (int o : buckets[static_cast<std::size_t>(j) * bx + ii]) {
          if (o == i || o == a.prev || o == a.next || !v[o].alive) continue;
          if (in_closed_triangle(v[o].p, p, a.p, q)) return std::numeric_limits<double>::infinity();
        }
      }
    }
    return d;
  };
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> heap;
  std::vector<double> current(v.size());
  for (int i = 0; i < static_cast<int>(v.size()); ++i) {
    current[i] = cost(i);
    if (std::isfinite(current[i])) heap.push({current[i], i});
  }
  while (!heap.empty()) {
    const auto [c, i] = heap.top();
    heap.pop();
    if (!v[i].alive || c != current[i]) continue;
    const double now = cost(i);  // neighbours may have changed the triangle
    if (now != c) {
      current[i] = now;
      if (std::isfinite(now)) heap.push({now, i});
      continue;
    }
    v[i].alive = false;
    --ring_size[v[i].ring];
    auto& keep = removed[v[i].prev];
    keep.push_back(v[i].p);
    keep.insert(keep.end(), removed[i].begin(), removed[i].end());
    removed[i].clear();
    v[v[i].prev].next = v[i].next;
    v[v[i].next].prev = v[i].prev;
    for (int n : {v[i].prev, v[i].next}) {
      current[n] = cost(n);
      if (std::isfinite(current[n])) heap.push({current[n], n});
    }
  }
  PolygonWithHoles out;
  std::vector<Ring> rings(ring_size.size());
  std::vector<int> first(ring_size.size(), -1);
  for (int i = 0; i < static_cast<int>(v.size()); ++i) {
    if (v[i].alive && first[v[i].ring] < 0) first[v[i].ring] = i;
  }
  for (std::size_t r = 0; r < rings.size(); ++r) {
    for (int i = first[r];;) {
      rings[r].push_back(v[i].p);
      i = v[i].next;
      if (i == first[r]) break;
    }
  }
  out.outer = std::move(rings[0]);
  for (std::size_t r = 1; r < rings.size(); ++r) out.holes.push_back(std::move(rings[r]));
  return out;
}

}  // namespace saegt::geometry

namespace saegt::geometry {

namespace {
double boundary_distance(const PolygonWithHoles& p, Vec2 x) {
  double d = std::numeric_limits<double>::infinity();
  auto scan = [&](const Ring& r) {
    for (std::size_t i = 0; i < r.size(); ++i)
      d = std::min(d, distance_to_segment(x, r[i], r[(i + 1) % r.size()]));
  };
  scan(p.outer);
  for (const Ring& h : p.holes) scan(h);
  return d;
}
}  // namespace

std::optional<Vec2> project_inside(const PolygonWithHoles& p, Vec2 target, double margin) {
  if (p.strictly_contains(target) && boundary_distance(p, target) >= margin) return target;
  std::vector<std::pair<double, Vec2>> candidates;
  auto scan = [&](const Ring& r) {
    for (std::size_t i = 0; i < r.size(); ++i) {
      const Vec2 a = r[i], b = r[(i + 1) % r.size()];
      const Vec2 ab = b - a;
      const double len2 = ab.squared_norm();
      if (len2 == 0.0) continue;
      const double t =
          std::clamp(((target.x - a.x) * ab.x + (target.y - a.y) * ab.y) / len2, 0.0, 1.0);
      const double len = std::sqrt(len2);
      const Vec2 q = a + ab * t + Vec2{-ab.y / len, ab.x / len} * margin;
      candidates.push_back({(q - target).norm(), q});
    }
  };
  scan(p.outer);
  for (const Ring& h : p.holes) scan(h);
  std::sort(candidates.begin(), candidates.end(),
            [](const auto& x, const auto& y) { return x.first < y.first; });
  for (const auto& [d, q] : candidates) {
    if (p.strictly_contains(q) && boundary_distance(p, q) >= margin * (1 - 1e-9)) return q;
  }
  return std::nullopt;
}

}  // namespace saegt::geometry

namespace saegt::geometry {

namespace {

bool segments_cross(Vec2 a, Vec2 b, Vec2 c, Vec2 d) {
  // Proper or touching intersection of [a, b] and [c, d], shared end points excluded by callers.
  const double d1 = cross(c, d, a), d2 = cross(c, d, b), d3 = cross(a, b, c), d4 = cross(a, b, d);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) {
    return true;
  }
  auto on = [](Vec2 p, Vec2 q, Vec2 r) {
    return std::min(p.x, q.x) <= r.x && r.x <= std::max(p.x, q.x) && std::min(p.y, q.y) <= r.y &&
           r.y <= std::max(p.y, q.y);
  };
  return (d1 == 0 && on(c, d, a)) || (d2 == 0 && on(c, d, b)) || (d3 == 0 && on(a, b, c)) ||
         (d4 == 0 && on(a, b, d));
}

}  // namespace

Ring concave_hull(const std::vector<Vec2>& input, double concavity, double length_threshold) {
  std::vector<Vec2> pts = input;
  std::sort(pts.begin(), pts.end(),
            [](Vec2 a, Vec2 b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  // Monotone chain convex hull (counter-clockwise, collinear points dropped).
  std::vector<Vec2> hull(2 * pts.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  for (std::size_t i = pts.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  hull.resize(k - 1);
  // Polygon as a linked list over point indices; inner points are the rest.
  std::vector<Vec2> verts = hull;
  std::vector<int> next(verts.size()), prev(verts.size());
  for (std::size_t i = 0; i < verts.size(); ++i) {
    next[i] = static_cast<int>((i + 1) % verts.size());
    prev[i] = static_cast<int>((i + verts.size() - 1) % verts.size());
  }
  std::vector<std::uint8_t> used(pts.size(), 0);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    for (const Vec2& h : hull) used[i] = used[i] || pts[i] == h;
  }
  std::queue<int> edges;  // edge (v, next[v])
  for (std::size_t i = 0; i < verts.size(); ++i) edges.push(static_cast<int>(i));
  auto polygon_edges_cross = [&](Vec2 a, Vec2 b, int skip_from) {
    int v = 0;
    do {
      const int w = next[v];
      if (v != skip_from) {
        const Vec2 c = verts[v], d = verts[w];
        if (!(c == a || c == b || d == a || d == b) && segments_cross(a, b, c, d)) return true;
      }
      v = w;
    } while (v != 0);
    return false;
  };
  while (!edges.empty()) {
    const int bi = edges.front();
    edges.pop();
    const int ci = next[bi];
    const Vec2 b = verts[bi], c = verts[ci];
    const double len = (c - b).norm();
    if (len < length_threshold) continue;
    const Vec2 a = verts[prev[bi]], d = verts[next[ci]];
    const double max_d = len / concavity;
    // Inner points by distance to bc; the nearest admissible one is the only one tried.
    std::vector<std::pair<double, std::size_t>> cand;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      if (used[i]) continue;
      const double dist = distance_to_segment(pts[i], b, c);
      if (dist <= max_d) cand.push_back({dist, i});
    }
    std::sort(cand.begin(), cand.end());
    for (const auto& [dist, i] : cand) {
      const Vec2 p = pts[i];
      if (!(dist < distance_to_segment(p, a, b) && dist < distance_to_segment(p, c, d))) continue;
      if (polygon_edges_cross(b, p, bi) || polygon_edges_cross(p, c, bi)) continue;
      if (std::min((p - b).norm(), (p - c).norm()) <= max_d) {
        verts.push_back(p);
        const int pi = static_cast<int>(verts.size()) - 1;
        next.push_back(ci);
        prev.push_back(bi);
        next[bi] = pi;
        prev[ci] = pi;
        used[i] = 1;
        edges.push(bi);
        edges.push(pi);
      }
      break;
    }
  }
  Ring out;
  int v = 0;
  do {
    out.push_back(verts[v]);
    v = next[v];
  } while (v != 0);
  return out;
}

}  // namespace saegt::geometry
