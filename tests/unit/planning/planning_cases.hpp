#pragma once
// Random certified regions for the planner tests: a random certificate (a connected chain of
// discs on a 60 x 60 grid of 0.5 m cells), its certified polygon (common/geometry), and a
// feasibility oracle (4-connected flood fill of valid footprint centres at 0.1 m).
#include <cmath>
#include <memory>
#include <optional>
#include <queue>
#include <random>
#include <vector>

#include "saegt/geometry/certified_region.hpp"
#include "saegt/planning/global_planner.hpp"
#include "saegt/safety/certificate.hpp"

namespace saegt::planning::test {

struct Case {
  core::GridParams grid;
  std::shared_ptr<safety::Certificate> certificate;
  std::shared_ptr<const FootprintRegion> region;
};

inline Case random_case(std::uint64_t seed, double rover_radius) {
  Case c;
  c.grid.nx = c.grid.ny = 60;
  c.grid.resolution = 0.5;
  const core::Grid grid(c.grid);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::vector<safety::Disc> discs{{{15.0, 15.0}, 4.0}};
  for (int i = 0; i < 30; ++i) {
    const auto& from = discs[static_cast<std::size_t>(rng() % discs.size())];
    const double a = 2 * M_PI * u01(rng), d = from.radius * (0.5 + 0.4 * u01(rng));
    core::Vec2 p = from.centre + core::Vec2{d * std::cos(a), d * std::sin(a)};
    p.x = std::clamp(p.x, 2.0, 28.0);
    p.y = std::clamp(p.y, 2.0, 28.0);
    // Snap to a cell centre (certificate discs sit on cell centres).
    const auto k = *grid.cell_of(p);
    discs.push_back({grid.centre(k), 1.2 + 2.5 * u01(rng)});
  }
  discs[0].centre = grid.centre(*grid.cell_of({15.0, 15.0}));
  c.certificate = std::make_shared<safety::Certificate>(grid, discs);
  const auto r = geometry::build_certified_region(grid, *c.certificate, discs[0].centre);
  FootprintParams fp;
  fp.radius = rover_radius;
  c.region = std::make_shared<const FootprintRegion>(
      std::vector<geometry::PolygonWithHoles>{r.region->exact}, fp);
  return c;
}

// Whether a path of footprint centres joins a and b (flood fill at 0.1 m over valid centres).
inline bool feasible(const FootprintRegion& region, core::Vec2 a, core::Vec2 b) {
  const double s = 0.1;
  const core::Vec2 lo = region.lower();
  const int nx = static_cast<int>((region.upper().x - lo.x) / s) + 1;
  const int ny = static_cast<int>((region.upper().y - lo.y) / s) + 1;
  auto idx = [&](core::Vec2 p) {
    return std::make_pair(static_cast<int>((p.x - lo.x) / s), static_cast<int>((p.y - lo.y) / s));
  };
  std::vector<std::uint8_t> seen(static_cast<std::size_t>(nx) * ny, 0);
  auto centre = [&](int ix, int iy) {
    return core::Vec2{lo.x + (ix + 0.5) * s, lo.y + (iy + 0.5) * s};
  };
  const auto [ax, ay] = idx(a);
  const auto [bx, by] = idx(b);
  std::queue<std::pair<int, int>> q;
  q.push({ax, ay});
  seen[static_cast<std::size_t>(ay) * nx + ax] = 1;
  while (!q.empty()) {
    const auto [x, y] = q.front();
    q.pop();
    if (x == bx && y == by) return true;
    const int dx[4] = {1, -1, 0, 0}, dy[4] = {0, 0, 1, -1};
    for (int k = 0; k < 4; ++k) {
      const int X = x + dx[k], Y = y + dy[k];
      if (X < 0 || Y < 0 || X >= nx || Y >= ny) continue;
      auto& f = seen[static_cast<std::size_t>(Y) * nx + X];
      if (f || !(region.contains_disc(centre(X, Y)) || (X == bx && Y == by))) continue;
      f = 1;
      q.push({X, Y});
    }
  }
  return false;
}

// Dense check against the certificate's discs, independent of the planner's checker: along every
// segment, every 1 cm, the footprint centre and 16 points of its boundary circle are certified.
inline bool inside_certificate(const safety::Certificate& cert, const std::vector<Pose2>& path,
                               double r) {
  for (std::size_t i = 0; i + 1 < path.size() || (i == 0 && path.size() == 1); ++i) {
    const core::Vec2 a = path[i].p, b = path.size() == 1 ? a : path[i + 1].p;
    const int n = static_cast<int>((b - a).norm() / 0.01) + 1;
    for (int k = 0; k <= n; ++k) {
      const core::Vec2 p = a + (b - a) * (static_cast<double>(k) / n);
      if (!cert.contains(p)) return false;
      for (int j = 0; j < 16; ++j) {
        const double t = 2 * M_PI * j / 16;
        if (!cert.contains(p + core::Vec2{r * std::cos(t), r * std::sin(t)})) return false;
      }
    }
  }
  return true;
}

// Random valid footprint centre of the region.
inline std::optional<core::Vec2> random_valid(const FootprintRegion& region, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> ux(region.lower().x, region.upper().x),
      uy(region.lower().y, region.upper().y);
  for (int i = 0; i < 10000; ++i) {
    const core::Vec2 p{ux(rng), uy(rng)};
    if (region.contains_disc(p)) return p;
  }
  return std::nullopt;
}

struct Stats {
  int pairs = 0, succeeded = 0, failed = 0, outside = 0;
  double worst_ratio_to_straight = 0.0;
};

// 100 feasible random pairs over 10 random regions with `params`; every returned path is
// checked densely against the certificate.
inline Stats run_pairs(const PlannerParams& params, double radius, int pairs) {
  Stats s;
  GlobalPlanner planner(params);
  std::mt19937_64 rng(123);
  for (int region_seed = 0; s.pairs < pairs; ++region_seed) {
    const Case c = random_case(static_cast<std::uint64_t>(region_seed) + 1, radius);
    for (int k = 0; k < 10 && s.pairs < pairs; ++k) {
      const auto a = random_valid(*c.region, rng), b = random_valid(*c.region, rng);
      if (!a || !b || !feasible(*c.region, *a, *b)) continue;
      ++s.pairs;
      const PlanResult r = planner.plan(c.region, {{*a, 0.0}, {*b, 0.0}});
      if (!r) {
        ++s.failed;
        continue;
      }
      ++s.succeeded;
      if ((r.path.front().p - *a).norm() > 1e-9 || (r.path.back().p - *b).norm() > 1e-6 ||
          !inside_certificate(*c.certificate, r.path, radius)) {
        ++s.outside;
      }
      s.worst_ratio_to_straight =
          std::max(s.worst_ratio_to_straight, r.length / std::max(1e-9, (*b - *a).norm()));
    }
  }
  return s;
}

}  // namespace saegt::planning::test
