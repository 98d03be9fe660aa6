#include "saegt/control/diffeomorphism.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <string>

#include "saegt/core/error.hpp"
#include "saegt/core/format.hpp"

namespace saegt::control {

using core::Vec2;

namespace {

double dot(Vec2 a, Vec2 b) {
  return a.x * b.x + a.y * b.y;
}
Vec2 rot90(Vec2 v) {
  return {-v.y, v.x};
}  // J(a, b) = (-b, a)
Vec2 unit(Vec2 v) {
  return v * (1.0 / v.norm());
}

struct Value {
  double v;
  Vec2 g;
};

// R-conjunction φ_p(a, b) = a + b - (|a|^p + |b|^p)^(1/p), scaled against overflow.
Value r_and(Value a, Value b, double p) {
  const double m = std::max(std::abs(a.v), std::abs(b.v));
  if (m == 0.0) return {0.0, a.g + b.g};
  const double root =
      m * std::pow(std::pow(std::abs(a.v) / m, p) + std::pow(std::abs(b.v) / m, p), 1.0 / p);
  const double fa = 1.0 - std::copysign(std::pow(std::abs(a.v) / root, p - 1.0), a.v);
  const double fb = 1.0 - std::copysign(std::pow(std::abs(b.v) / root, p - 1.0), b.v);
  return {a.v + b.v - root, a.g * fa + b.g * fb};
}

Value fold(const std::vector<InwardHalfPlane>& hs, Vec2 x, double p) {
  Value acc{hs.front()(x), hs.front().n};
  for (std::size_t i = 1; i < hs.size(); ++i) acc = r_and(acc, {hs[i](x), hs[i].n}, p);
  return acc;
}

// Half-planes of a counter-clockwise polygon, duplicates (collinear edges) and zero-length
// edges dropped.
std::vector<InwardHalfPlane> halfplanes(const std::vector<Vec2>& poly) {
  std::vector<InwardHalfPlane> out;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Vec2 a = poly[i], b = poly[(i + 1) % poly.size()];
    const Vec2 t = b - a;
    if (t.norm() <= 1e-12) continue;
    const InwardHalfPlane h{rot90(unit(t)), a};
    bool duplicate = false;
    for (const InwardHalfPlane& o : out) {
      duplicate = duplicate || ((o.n - h.n).norm() < 1e-12 && std::abs(o(h.a)) < 1e-12);
    }
    if (!duplicate) out.push_back(h);
  }
  return out;
}

std::vector<InwardHalfPlane> offset(std::vector<InwardHalfPlane> hs, double e) {
  for (InwardHalfPlane& h : hs) h.a = h.a - h.n * e;
  return hs;
}

std::vector<InwardHalfPlane> box_halfplanes(const geometry::Box& w) {
  return {{{0, 1}, w.min}, {{-1, 0}, w.max}, {{0, -1}, w.max}, {{1, 0}, w.min}};
}

double polygon_area(const ConvexPolygon& p) {
  double a = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec2 u = p[i], v = p[(i + 1) % p.size()];
    a += u.x * v.y - v.x * u.y;
  }
  return 0.5 * a;
}

}  // namespace

void DiffeoParams::validate() const {
  using core::format_number;
  SAEGT_THROW_UNLESS(p >= 2 && std::fmod(p, 2.0) == 0.0, "diffeo.p", format_number(p),
                     "an even number >= 2");
  for (const auto& [key, v] : {std::pair<const char*, double>{"diffeo.epsilon", epsilon},
                               {"diffeo.collar", collar},
                               {"diffeo.mu1", mu1},
                               {"diffeo.mu2", mu2},
                               {"diffeo.ray_offset", ray_offset}}) {
    SAEGT_THROW_UNLESS(std::isfinite(v) && v > 0.0, key, format_number(v), "a number > 0");
  }
  SAEGT_THROW_UNLESS(root_radius > 0.0 && root_radius < 1.0, "diffeo.root_radius",
                     format_number(root_radius), "a fraction in (0, 1)");
}

bool DiffeoValue::finite() const {
  return std::isfinite(y.x) && std::isfinite(y.y) && std::isfinite(j[0][0]) &&
         std::isfinite(j[0][1]) && std::isfinite(j[1][0]) && std::isfinite(j[1][1]);
}

Diffeomorphism::Diffeomorphism(std::vector<DiffeoNode> nodes, DiffeoParams params)
    : nodes_(std::move(nodes)), params_(params) {
  params_.validate();
}

void Diffeomorphism::add_interior_obstacle(const std::vector<ConvexPolygon>& pieces,
                                           const geometry::Box& w) {
  add_obstacle(pieces, w, false);
}

void Diffeomorphism::add_boundary_obstacle(const std::vector<ConvexPolygon>& pieces,
                                           const geometry::Box& w) {
  add_obstacle(pieces, w, true);
}

namespace {

// Whether segment (a, b) lies on the border of w.
bool on_border(Vec2 a, Vec2 b, const geometry::Box& w) {
  const double e = 1e-9;
  return (std::abs(a.x - w.min.x) < e && std::abs(b.x - w.min.x) < e) ||
         (std::abs(a.x - w.max.x) < e && std::abs(b.x - w.max.x) < e) ||
         (std::abs(a.y - w.min.y) < e && std::abs(b.y - w.min.y) < e) ||
         (std::abs(a.y - w.max.y) < e && std::abs(b.y - w.max.y) < e);
}

// Convex polygons overlapping with positive area (touching does not count): separating axes.
bool overlap(const ConvexPolygon& a, const ConvexPolygon& b) {
  if (a.size() < 3 || b.size() < 3) return false;
  for (const ConvexPolygon* poly : {&a, &b}) {
    for (std::size_t i = 0; i < poly->size(); ++i) {
      const Vec2 p = (*poly)[i], q = (*poly)[(i + 1) % poly->size()];
      const Vec2 n = rot90(q - p);
      double amin = 1e300, amax = -1e300, bmin = 1e300, bmax = -1e300;
      for (const Vec2& v : a) amin = std::min(amin, dot(n, v)), amax = std::max(amax, dot(n, v));
      for (const Vec2& v : b) bmin = std::min(bmin, dot(n, v)), bmax = std::max(bmax, dot(n, v));
      const double tol = 1e-9 * n.norm();
      if (amax <= bmin + tol || bmax <= amin + tol) return false;
    }
  }
  return true;
}

ConvexPolygon polygon_of(const std::vector<InwardHalfPlane>& hs, const geometry::Box& w,
                         double margin) {
  ConvexPolygon poly{{w.min.x - margin, w.min.y - margin},
                     {w.max.x + margin, w.min.y - margin},
                     {w.max.x + margin, w.max.y + margin},
                     {w.min.x - margin, w.max.y + margin}};
  for (const InwardHalfPlane& h : hs) poly = clip(poly, {h.n * -1.0, -dot(h.n, h.a)});
  return poly;
}

}  // namespace

void Diffeomorphism::set_collar(DiffeoNode& node, double width) const {
  node.collar_width = width;
  node.collar = offset(halfplanes(node.augmented_polygon), width);
  if (!(node.root && !node.boundary)) {
    const Vec2 v0 = node.v0;
    // v1 follows c in the augmented polygon (v0, c, v1, ...).
    const Vec2 v1 = node.augmented_polygon[2];
    node.collar.push_back({rot90(unit(node.c - v0)), node.c});  // the wedge at c
    node.collar.push_back({rot90(unit(v1 - node.c)), node.c});
  }
  if (!node.boundary) {
    const std::vector<InwardHalfPlane> wh = box_halfplanes(workspace_);
    node.collar.insert(node.collar.end(), wh.begin(), wh.end());
  }
  const ConvexPolygon poly = polygon_of(node.collar, workspace_, 4.0 * width + 1.0);
  geometry::Box b{{1e300, 1e300}, {-1e300, -1e300}};
  for (const Vec2& v : poly) {
    b.min = {std::min(b.min.x, v.x), std::min(b.min.y, v.y)};
    b.max = {std::max(b.max.x, v.x), std::max(b.max.y, v.y)};
  }
  node.collar_box = b;
}

void Diffeomorphism::add_obstacle(const std::vector<ConvexPolygon>& pieces, const geometry::Box& w,
                                  bool boundary) {
  params_.validate();
  workspace_ = w;
  const std::size_t n = pieces.size();
  SAEGT_THROW_UNLESS(n > 0, "obstacle", "no pieces", "at least one convex piece");
  const int obstacle = obstacles_++;
  const int base = static_cast<int>(pieces_.size());
  pieces_.insert(pieces_.end(), pieces.begin(), pieces.end());
  auto same = [](Vec2 a, Vec2 b) { return (a - b).norm() <= 1e-9; };
  // Root: the largest piece (interior) or the piece with the longest border edge (pocket).
  std::size_t root = 0, root_edge = 0;
  double best = -1.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!boundary) {
      if (polygon_area(pieces[i]) > best) best = polygon_area(pieces[i]), root = i;
      continue;
    }
    for (std::size_t k = 0; k < pieces[i].size(); ++k) {
      const Vec2 a = pieces[i][k], b = pieces[i][(k + 1) % pieces[i].size()];
      if (on_border(a, b, w) && (b - a).norm() > best)
        best = (b - a).norm(), root = i, root_edge = k;
    }
  }
  SAEGT_THROW_UNLESS(
      best > 0.0, "obstacle", boundary ? "a pocket off the border" : "empty pieces",
      boundary ? "a piece with an edge on the workspace border" : "pieces with area");
  std::vector<int> parent(n, -1), depth(n, -1);
  std::vector<std::size_t> shared_edge(n, 0);  // index k of the child's edge (k, k+1)
  std::queue<std::size_t> q;
  q.push(root);
  depth[root] = 0;
  while (!q.empty()) {
    const std::size_t i = q.front();
    q.pop();
    for (std::size_t j = 0; j < n; ++j) {
      if (depth[j] >= 0) continue;
      const ConvexPolygon& a = pieces[i];
      const ConvexPolygon& b = pieces[j];
      for (std::size_t k = 0; k < b.size() && depth[j] < 0; ++k) {
        const Vec2 b0 = b[k], b1 = b[(k + 1) % b.size()];
        for (std::size_t l = 0; l < a.size(); ++l) {
          if (same(a[l], b1) && same(a[(l + 1) % a.size()], b0)) {
            depth[j] = depth[i] + 1;
            parent[j] = static_cast<int>(i);
            shared_edge[j] = k;
            q.push(j);
            break;
          }
        }
      }
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    SAEGT_THROW_UNLESS(depth[i] >= 0, "obstacle pieces", "piece " + std::to_string(i),
                       "pieces connected through full shared edges");
  }
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return depth[a] > depth[b]; });
  for (std::size_t i : order) {
    DiffeoNode node;
    node.obstacle = obstacle;
    node.piece = base + static_cast<int>(i);
    node.parent_piece = parent[i] < 0 ? -1 : base + parent[i];
    const ConvexPolygon& piece = pieces[i];
    if (parent[i] < 0 && !boundary) {
      node.root = true;
      Vec2 c{0, 0};
      for (const Vec2& v : piece) c = c + v;
      node.c = c * (1.0 / static_cast<double>(piece.size()));
      node.augmented = halfplanes(piece);
      double clearance = std::numeric_limits<double>::infinity();
      for (const InwardHalfPlane& h : node.augmented) clearance = std::min(clearance, h(node.c));
      node.rho = params_.root_radius * clearance;
      node.augmented_polygon = piece;
    } else {
      // Vertices rotated so that v0 -> v1 is the shared edge (child) or the border edge (root).
      const std::size_t first = parent[i] < 0 ? root_edge : shared_edge[i];
      ConvexPolygon v;
      for (std::size_t k = 0; k < piece.size(); ++k) v.push_back(piece[(first + k) % piece.size()]);
      const Vec2 v0 = v[0], v1 = v[1], m = (v0 + v1) * 0.5;
      node.n_e = rot90(unit(v1 - v0));
      node.v0 = v0;
      if (parent[i] < 0) {
        node.root = true;
        node.boundary = true;
        node.c = m - node.n_e * (2.0 * params_.ray_offset);  // just outside the border
      } else {
        std::size_t far = 2;
        for (std::size_t k = 2; k < v.size(); ++k) {
          if (dot(node.n_e, v[k] - v0) > dot(node.n_e, v[far] - v0)) far = k;
        }
        const Vec2 d = unit(m - v[far]);
        // Admissible region: the parent and the child's two edges next to the shared edge.
        std::vector<InwardHalfPlane> region =
            halfplanes(pieces[static_cast<std::size_t>(parent[i])]);
        for (const InwardHalfPlane& h : halfplanes(v)) {
          const bool next_edge = std::abs(h(v1)) < 1e-12 && std::abs(h(v[2 % v.size()])) < 1e-12;
          const bool prev_edge = std::abs(h(v.back())) < 1e-12 && std::abs(h(v0)) < 1e-12;
          if (next_edge || prev_edge) region.push_back(h);
        }
        const Vec2 start = m + d * params_.ray_offset;
        double t_exit = std::numeric_limits<double>::infinity();
        for (const InwardHalfPlane& h : region) {
          const double nd = dot(h.n, d);
          if (nd < 0) t_exit = std::min(t_exit, -h(start) / nd);
        }
        // No exit along the ray (degenerate pieces, e.g. of a polygon that is not on the cell
        // lattice): not constructible, the caller falls back.
        SAEGT_THROW_UNLESS(std::isfinite(t_exit), "diffeo.pieces", "a child piece with no exit",
                           "convex pieces whose centre ray leaves the parent");
        node.c = (m + (start + d * t_exit)) * 0.5;
      }
      ConvexPolygon aug{v0, node.c};
      for (std::size_t k = 1; k < v.size(); ++k) aug.push_back(v[k]);
      node.augmented_polygon = aug;
      node.augmented = halfplanes(aug);
    }
    set_collar(node, params_.collar);
    nodes_.push_back(std::move(node));
  }
}

void Diffeomorphism::separate_collars() {
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    DiffeoNode& node = nodes_[i];
    for (int halvings = 0; halvings <= 8; ++halvings) {
      set_collar(node, params_.collar * std::ldexp(1.0, -halvings));
      const ConvexPolygon collar = polygon_of(node.collar, workspace_, 4.0 * params_.collar);
      bool clear = true;
      for (std::size_t k = 0; k < pieces_.size() && clear; ++k) {
        const int kp = static_cast<int>(k);
        if (kp == node.piece || kp == node.parent_piece) continue;
        // Pieces of the same obstacle evaluated earlier are already purged into their parents.
        bool earlier_same = false;
        for (std::size_t e = 0; e < i; ++e) {
          earlier_same =
              earlier_same || (nodes_[e].piece == kp && nodes_[e].obstacle == node.obstacle);
        }
        if (earlier_same) continue;
        clear = !overlap(collar, pieces_[k]);
      }
      if (clear) break;
    }
  }
}

std::vector<std::pair<Vec2, double>> Diffeomorphism::model_disks() const {
  std::vector<std::pair<Vec2, double>> out;
  for (const DiffeoNode& n : nodes_) {
    if (n.root && !n.boundary) out.push_back({n.c, n.rho});
  }
  return out;
}

DiffeoValue Diffeomorphism::eval_node(const DiffeoNode& node, Vec2 x) const {
  DiffeoValue out;
  out.y = x;
  const DiffeoParams& P = params_;
  const Value B = fold(node.augmented, x, P.p);
  const double beta = -B.v;
  if (!(beta < P.epsilon)) return out;  // σ_β = 0
  const Value G = fold(node.collar, x, P.p);
  if (!(G.v > 0.0)) return out;  // σ_γ = 0
  const Vec2 xc = x - node.c;
  const double r = xc.norm();
  if (r == 0.0) return out;
  const Vec2 grad_beta = B.g * -1.0;
  const double sb = std::exp(P.mu1 / P.epsilon - P.mu1 / (P.epsilon - beta));
  const Vec2 gsb = grad_beta * (-P.mu1 * sb / ((P.epsilon - beta) * (P.epsilon - beta)));
  const double alpha = G.v / r;
  const Vec2 galpha = G.g * (1.0 / r) - xc * (G.v / (r * r * r));
  const double sg = std::exp(-P.mu2 / alpha);
  const Vec2 gsg = galpha * (P.mu2 * sg / (alpha * alpha));
  const double N = sg * sb, D = N + 1.0 - sb;
  double sigma;
  Vec2 gsigma{0, 0};
  if (D <= 0.0) {
    sigma = 1.0;
  } else {
    const Vec2 gN = gsb * sg + gsg * sb;
    const Vec2 gD = gN - gsb;
    sigma = N / D;
    gsigma = (gN * D - gD * N) * (1.0 / (D * D));
  }
  if (sigma == 0.0) return out;
  double nu;
  Vec2 gnu;
  if (node.root && !node.boundary) {
    nu = node.rho / r;
    gnu = xc * (-node.rho / (r * r * r));
  } else {
    const double num = dot(node.n_e, node.v0 - node.c), den = dot(node.n_e, xc);
    nu = num / den;
    gnu = node.n_e * (-num / (den * den));
  }
  const double f = 1.0 + sigma * (nu - 1.0);
  out.y = x + xc * (sigma * (nu - 1.0));
  out.j[0][0] = f + (nu - 1.0) * xc.x * gsigma.x + sigma * xc.x * gnu.x;
  out.j[0][1] = (nu - 1.0) * xc.x * gsigma.y + sigma * xc.x * gnu.y;
  out.j[1][0] = (nu - 1.0) * xc.y * gsigma.x + sigma * xc.y * gnu.x;
  out.j[1][1] = f + (nu - 1.0) * xc.y * gsigma.y + sigma * xc.y * gnu.y;
  return out;
}

DiffeoValue Diffeomorphism::eval(Vec2 x) const {
  DiffeoValue acc;
  acc.y = x;
  for (const DiffeoNode& node : nodes_) {
    const Vec2 y = acc.y;
    if (y.x < node.collar_box.min.x || y.x > node.collar_box.max.x || y.y < node.collar_box.min.y ||
        y.y > node.collar_box.max.y) {
      continue;  // outside the support: h_i is the identity
    }
    const DiffeoValue v = eval_node(node, acc.y);
    double j[2][2];
    for (int r = 0; r < 2; ++r) {
      for (int c = 0; c < 2; ++c) j[r][c] = v.j[r][0] * acc.j[0][c] + v.j[r][1] * acc.j[1][c];
    }
    acc.y = v.y;
    for (int r = 0; r < 2; ++r) {
      for (int c = 0; c < 2; ++c) acc.j[r][c] = j[r][c];
    }
  }
  return acc;
}

}  // namespace saegt::control

namespace saegt::control {

DiffeoStep diffeo_step(const Diffeomorphism& h, Vec2 x, Vec2 model_goal, double dt,
                       const geometry::Box& w, const geometry::PolygonWithHoles& safe,
                       const DiffeoControlParams& p) {
  DiffeoStep r;
  const DiffeoValue v = h.eval(x);
  if (!v.finite()) {
    r.fault = true;
    r.reason = "non-finite h or Dh";
    return r;
  }
  const double det = v.det();
  if (!(det > p.det_min)) {
    r.fault = true;
    r.reason = "det Dh below the minimum";
    return r;
  }
  const Vec2 y = v.y;
  ConvexPolygon lf{w.min, {w.max.x, w.min.y}, w.max, {w.min.x, w.max.y}};
  for (const DiffeoNode& n : h.nodes()) {
    if (!n.root) continue;
    Vec2 pi = n.c;
    const Vec2 yc = y - n.c;
    const double d = yc.norm();
    if (!n.boundary && d > 0) pi = n.c + yc * (n.rho / d);
    const Vec2 dir = pi - y;
    if (dir.squared_norm() == 0.0) {
      r.fault = true;
      r.reason = "the model point is on an obstacle";
      return r;
    }
    const Vec2 m = (y + pi) * 0.5;
    lf = clip(lf, {dir, dot(m, dir)});
  }
  r.model_free_space = lf;
  if (lf.size() < 3) {
    r.fault = true;
    r.reason = "empty local free space";
    return r;
  }
  const Vec2 target = closest_point(lf, model_goal);
  const Vec2 u = (target - y) * std::min(p.gain, 1.0 / dt);
  // ẋ = Dh^-1 u.
  Vec2 xdot{(v.j[1][1] * u.x - v.j[0][1] * u.y) / det, (-v.j[1][0] * u.x + v.j[0][0] * u.y) / det};
  const double speed = xdot.norm();
  if (speed > p.max_speed) xdot = xdot * (p.max_speed / speed);
  if (xdot.squared_norm() == 0.0) return r;
  const int halvings = shield(x, dt, safe, p.max_shield_halvings, xdot);
  if (halvings < 0) {
    r.fault = true;
    r.reason = "the shield refused every step";
    r.shield_halvings = p.max_shield_halvings + 1;
    return r;
  }
  r.velocity = xdot;
  r.shield_halvings = halvings;
  return r;
}

}  // namespace saegt::control
