#include "saegt/safety/certificate.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "saegt/core/error.hpp"

namespace saegt::safety {

using core::Vec2;

Certificate::Certificate(const core::Grid& grid) : Certificate(grid, {}) {}

namespace {
// Bucket index of coordinate v, given 1 / bucket side: clamped in double before the conversion
// (huge radii or far points must not overflow an int). Monotone in v, so a disc registered in
// the buckets of [c - r, c + r] is found from any point inside it. Truncation is floor for the
// non-negative values that reach it.
int bucket_of(double v, double origin, double inv_bucket, int n) {
  const double b = (v - origin) * inv_bucket;
  if (!(b >= 0.0)) return 0;  // also NaN
  if (b >= static_cast<double>(n - 1)) return n - 1;
  return static_cast<int>(b);
}
}  // namespace

Certificate::Certificate(const core::Grid& grid, std::vector<Disc> discs)
    : grid_(grid), discs_(std::move(discs)) {
  inv_bucket_ = 1.0 / (4.0 * grid_.resolution());
  nbx_ = std::max(1, static_cast<int>(std::ceil(grid_.nx() / 4.0)));
  nby_ = std::max(1, static_cast<int>(std::ceil(grid_.ny() / 4.0)));
  const Vec2 o = grid_.origin();
  // Compressed buckets (counting sort, two passes): bucket b holds members_[start_[b] ..
  // start_[b + 1]).
  const std::size_t nb = static_cast<std::size_t>(nbx_) * nby_;
  start_.assign(nb + 1, 0);
  auto for_each_bucket = [&](const Disc& d, auto&& f) {
    const int bx0 = bucket_of(d.centre.x - d.radius, o.x, inv_bucket_, nbx_);
    const int bx1 = bucket_of(d.centre.x + d.radius, o.x, inv_bucket_, nbx_);
    const int by0 = bucket_of(d.centre.y - d.radius, o.y, inv_bucket_, nby_);
    const int by1 = bucket_of(d.centre.y + d.radius, o.y, inv_bucket_, nby_);
    for (int by = by0; by <= by1; ++by) {
      for (int bx = bx0; bx <= bx1; ++bx) f(static_cast<std::size_t>(by) * nbx_ + bx);
    }
  };
  for (std::uint32_t i = 0; i < discs_.size(); ++i) {
    const Disc& d = discs_[i];
    SAEGT_DEMAND(d.radius >= 0.0);
    if (std::isinf(d.radius)) {
      everywhere_.push_back(i);
      continue;
    }
    for_each_bucket(d, [&](std::size_t b) { ++start_[b + 1]; });
  }
  for (std::size_t b = 0; b < nb; ++b) start_[b + 1] += start_[b];
  members_.resize(start_[nb]);
  std::vector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
  for (std::uint32_t i = 0; i < discs_.size(); ++i) {
    if (std::isinf(discs_[i].radius)) continue;
    for_each_bucket(discs_[i], [&](std::size_t b) { members_[fill[b]++] = i; });
  }
}

Certificate Certificate::from_safety(const SafetyMap& safety) {
  const auto& cells = safety.safe_cells();
  const std::size_t before = cells.size() - safety.newly_safe().size();
  const double h = safety.params().h, L = safety.params().lipschitz;
  const core::Grid& grid = safety.grid();
  std::vector<Disc> discs;
  for (std::size_t i = 0; i < before; ++i) {
    const double l = safety.lower()[cells[i]];
    if (!(l >= h)) continue;
    const double r = L > 0.0 ? (l - h) / L : std::numeric_limits<double>::infinity();
    discs.push_back({grid.centre(cells[i]), r});
  }
  return Certificate(grid, std::move(discs));
}

// Visits every disc whose bucket range meets the box, possibly more than once (a disc spans
// several buckets): the callers' results do not depend on repetitions, and no mutable state is
// needed, so a shared certificate can be queried from several threads.
template <typename F>
void Certificate::for_each_near(double x0, double y0, double x1, double y1, F&& f) const {
  for (std::uint32_t i : everywhere_) f(discs_[i]);
  const Vec2 o = grid_.origin();
  const int bx0 = bucket_of(x0, o.x, inv_bucket_, nbx_);
  const int bx1 = bucket_of(x1, o.x, inv_bucket_, nbx_);
  const int by0 = bucket_of(y0, o.y, inv_bucket_, nby_);
  const int by1 = bucket_of(y1, o.y, inv_bucket_, nby_);
  for (int by = by0; by <= by1; ++by) {
    for (int bx = bx0; bx <= bx1; ++bx) {
      const std::size_t b = static_cast<std::size_t>(by) * nbx_ + bx;
      for (std::uint32_t j = start_[b]; j < start_[b + 1]; ++j) f(discs_[members_[j]]);
    }
  }
}

bool Certificate::contains(Vec2 p) const {
  bool inside = false;
  for_each_near(p.x, p.y, p.x, p.y, [&](const Disc& d) {
    inside = inside || (p - d.centre).squared_norm() <= d.radius * d.radius;
  });
  return inside;
}

bool Certificate::covers_segment(Vec2 a, Vec2 b) const {
  const Vec2 ab = b - a;
  const double len2 = ab.squared_norm();
  if (len2 == 0.0) return contains(a);
  std::vector<std::pair<double, double>> chords;
  for_each_near(std::min(a.x, b.x), std::min(a.y, b.y), std::max(a.x, b.x), std::max(a.y, b.y),
                [&](const Disc& d) {
                  if (std::isinf(d.radius)) {
                    chords.push_back({0.0, 1.0});
                    return;
                  }
                  // |a + t ab - c|^2 <= r^2  <=>  len2 t^2 + 2 t (ab.(a-c)) + |a-c|^2 - r^2 <= 0
                  const Vec2 ac = a - d.centre;
                  const double bq = ab.x * ac.x + ab.y * ac.y;
                  const double cq = ac.squared_norm() - d.radius * d.radius;
                  const double disc = bq * bq - len2 * cq;
                  if (disc < 0.0) return;
                  const double s = std::sqrt(disc);
                  const double t0 = (-bq - s) / len2, t1 = (-bq + s) / len2;
                  if (t1 < 0.0 || t0 > 1.0) return;
                  chords.push_back({std::max(t0, 0.0), std::min(t1, 1.0)});
                });
  std::sort(chords.begin(), chords.end());
  double reach = 0.0;
  for (const auto& [t0, t1] : chords) {
    if (t0 > reach) return false;
    reach = std::max(reach, t1);
    if (reach >= 1.0) return true;
  }
  return reach >= 1.0;
}

double radius_quantum(const core::Grid& grid) {
  return std::hypot(grid.nx() * grid.resolution(), grid.ny() * grid.resolution()) / 65534.0;
}

std::uint16_t radius_units(double r, double q) {
  if (std::isinf(r)) return kInfiniteRadiusUnits;
  double units = std::clamp(std::floor(r / q), 0.0, 65534.0);
  while (units > 0.0 && units * q > r) units -= 1.0;  // never round outwards
  return static_cast<std::uint16_t>(units);
}

double radius_of_units(std::uint16_t u, double q) {
  return u == kInfiniteRadiusUnits ? std::numeric_limits<double>::infinity()
                                   : static_cast<double>(u) * q;
}

Certificate quantise_down(const Certificate& c) {
  const double q = radius_quantum(c.grid());
  std::vector<Disc> discs = c.discs();
  for (Disc& d : discs) d.radius = radius_of_units(radius_units(d.radius, q), q);
  return Certificate(c.grid(), std::move(discs));
}

}  // namespace saegt::safety
