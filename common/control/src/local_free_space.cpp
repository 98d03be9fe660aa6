#include "saegt/control/local_free_space.hpp"

#include "saegt/geometry/polygon_check.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace saegt::control {

using core::Vec2;

namespace {
double dot(Vec2 a, Vec2 b) {
  return a.x * b.x + a.y * b.y;
}

Vec2 closest_on_segment(Vec2 p, Vec2 a, Vec2 b) {
  const Vec2 ab = b - a;
  const double len2 = ab.squared_norm();
  if (len2 == 0.0) return a;
  const double t = std::clamp(dot(p - a, ab) / len2, 0.0, 1.0);
  return a + ab * t;
}
}  // namespace

ConvexPolygon clip(const ConvexPolygon& poly, const HalfPlane& h) {
  ConvexPolygon out;
  const std::size_t n = poly.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 a = poly[i], b = poly[(i + 1) % n];
    const double da = dot(h.n, a) - h.c, db = dot(h.n, b) - h.c;
    if (da <= 0) out.push_back(a);
    if ((da < 0 && db > 0) || (da > 0 && db < 0)) {
      const double t = da / (da - db);
      out.push_back(a + (b - a) * t);
    }
  }
  return out;
}

bool contains(const ConvexPolygon& poly, Vec2 x) {
  const std::size_t n = poly.size();
  if (n < 3) return false;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 a = poly[i], b = poly[(i + 1) % n];
    if ((b.x - a.x) * (x.y - a.y) - (b.y - a.y) * (x.x - a.x) < 0) return false;
  }
  return true;
}

Vec2 closest_point(const ConvexPolygon& poly, Vec2 x) {
  if (contains(poly, x)) return x;
  Vec2 best = poly.front();
  double best_d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Vec2 q = closest_on_segment(x, poly[i], poly[(i + 1) % poly.size()]);
    const double d = (q - x).squared_norm();
    if (d < best_d) {
      best_d = d;
      best = q;
    }
  }
  return best;
}

ConvexPolygon local_free_space(Vec2 x, const geometry::Box& w,
                               const std::vector<ConvexPolygon>& pieces) {
  ConvexPolygon lf{w.min, {w.max.x, w.min.y}, w.max, {w.min.x, w.max.y}};
  for (const ConvexPolygon& k : pieces) {
    const Vec2 pi = closest_point(k, x);
    const Vec2 d = pi - x;
    if (d.squared_norm() == 0.0) return {};  // x is in (or on) an obstacle
    const Vec2 m = (x + pi) * 0.5;
    lf = clip(lf, {d, dot(m, d)});
    if (lf.empty()) return lf;
  }
  return lf;
}

StepResult fallback_step(Vec2 x, Vec2 goal, double dt, const geometry::Box& w,
                         const std::vector<ConvexPolygon>& pieces,
                         const geometry::PolygonWithHoles& safe, const FallbackParams& p) {
  StepResult r;
  r.local_free_space = local_free_space(x, w, pieces);
  if (r.local_free_space.size() < 3) {
    r.refused = true;
    return r;
  }
  const Vec2 target = closest_point(r.local_free_space, goal);
  Vec2 u = (target - x) * std::min(p.gain, 1.0 / dt);  // k dt <= 1 keeps the step in LF
  const double speed = u.norm();
  if (speed > p.max_speed) u = u * (p.max_speed / speed);
  if (u.squared_norm() == 0.0) return r;
  const int halvings = shield(x, dt, safe, p.max_shield_halvings, u);
  r.velocity = u;
  r.refused = halvings < 0;
  r.shield_halvings = halvings < 0 ? p.max_shield_halvings + 1 : halvings;
  return r;
}

int shield(Vec2 x, double dt, const geometry::PolygonWithHoles& safe, int max_halvings,
           Vec2& velocity) {
  for (int halvings = 0; halvings <= max_halvings; ++halvings) {
    const Vec2 v = velocity * std::ldexp(1.0, -halvings);
    if (geometry::segment_strictly_inside(safe, x, x + v * dt)) {  // the whole step
      velocity = v;
      return halvings;
    }
  }
  velocity = {0.0, 0.0};
  return -1;
}

}  // namespace saegt::control
