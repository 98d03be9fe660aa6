#pragma once
// The scout's walk that bench_core and bench_certificate time: a smooth random terrain, an
// Explorer (Algorithm 1) and a persistent random walk measuring at every footstep.
//
// Terrain (values around 1, one Gaussian bump per 20000 cells, at least 4): 0 "rough":
// amplitude -1.2..0.5, width 4-12 lengthscales (lengthscale capped at 10 cells), with unsafe
// hollows the walk crosses, which stop the certificate from following it; 1 "gentle": amplitude
// -0.15..0.15, width 8-24 lengthscales, safe everywhere, so the certificate follows the whole
// walk (the case with about 10^6 certified cells at 2000 x 2000). h = 0.3; L = 1.5 x the
// terrain's largest gradient; sigma_f 1, sigma_noise 0.05, prior mean 1, beta 9, n_frontier 10,
// goal near the far corner; S_0 a disc of radius 3 cells around the cell nearest the centre with
// f >= 0.9, where the walk starts (1.5 cells per step, heading noise N(0, 0.3 rad), reflected at
// the border).

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <vector>

#include "saegt/core/grid.hpp"
#include "saegt/explore/explorer.hpp"

namespace saegt::bench {

using saegt::core::CellIndex;
using saegt::core::Grid;
using saegt::core::GridParams;
using saegt::core::Vec2;

struct Terrain {
  std::vector<std::array<double, 4>> bumps;  // x, y, amplitude, width
  /// max |grad f| over the cell centres of an n-by-n grid (central differences).
  double max_gradient(int n) const {
    double g = 0.0;
    const double e = 1e-3;
    for (int iy = 0; iy < n; ++iy) {
      for (int ix = 0; ix < n; ++ix) {
        const Vec2 c{ix + 0.5, iy + 0.5};
        const double gx = ((*this)({c.x + e, c.y}) - (*this)({c.x - e, c.y})) / (2 * e);
        const double gy = ((*this)({c.x, c.y + e}) - (*this)({c.x, c.y - e})) / (2 * e);
        g = std::max(g, std::hypot(gx, gy));
      }
    }
    return g;
  }
  double operator()(Vec2 p) const {
    double v = 1.0;
    for (const auto& b : bumps) {
      const double d2 = (p.x - b[0]) * (p.x - b[0]) + (p.y - b[1]) * (p.y - b[1]);
      v += b[2] * std::exp(-d2 / (2 * b[3] * b[3]));
    }
    return v;
  }
};

class Walker {
 public:
  Walker(double size, Vec2 start, std::uint64_t seed) : size_(size), rng_(seed), p_(start) {}
  /// Next footstep of a persistent random walk: 1.5 cells, heading noise N(0, 0.3 rad).
  Vec2 next() {
    heading_ += turn_(rng_);
    Vec2 q{p_.x + 1.5 * std::cos(heading_), p_.y + 1.5 * std::sin(heading_)};
    if (q.x < 0.01 || q.x > size_ - 0.01) {
      heading_ = M_PI - heading_;
      q.x = std::clamp(q.x < 0.01 ? -q.x : 2 * size_ - q.x, 0.01, size_ - 0.01);
    }
    if (q.y < 0.01 || q.y > size_ - 0.01) {
      heading_ = -heading_;
      q.y = std::clamp(q.y < 0.01 ? -q.y : 2 * size_ - q.y, 0.01, size_ - 0.01);
    }
    p_ = q;
    return p_;
  }

 private:
  double size_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> turn_{0.0, 0.3};
  Vec2 p_;
  double heading_ = 0.7;
};

/// An n x n grid of 1 m cells (cells = metres), lengthscale `ell` cells, `gentle` terrain or not.
class ScoutWalk {
 public:
  ScoutWalk(int nx, double ell, bool gentle)
      : grid_(params(nx)),
        rng_(42),
        terrain_(make_terrain(nx, ell, gentle, rng_)),
        explorer_(grid_, explorer_params(nx, ell), initial_safe(nx)),
        walker_(nx, start_, 7) {
    explorer_.advance();
  }
  /// One iteration: a footstep, its measurement, Algorithm 1's step.
  void iteration() {
    const Vec2 x = walker_.next();
    position_ = x;
    explorer_.observe({{x, terrain_(x) + noise_(rng_)}});
    explorer_.advance();
  }
  const Grid& grid() const { return grid_; }
  const saegt::explore::Explorer& explorer() const { return explorer_; }
  /// Where the walk is (the last footstep).
  Vec2 position() const { return position_; }

 private:
  static GridParams params(int nx) {
    GridParams gp;
    gp.nx = gp.ny = nx;
    gp.resolution = 1.0;
    return gp;
  }
  static Terrain make_terrain(int nx, double ell, bool gentle, std::mt19937_64& rng) {
    Terrain terrain;
    std::uniform_real_distribution<double> upos(0.0, nx);
    std::uniform_real_distribution<double> uamp(gentle ? -0.15 : -1.2, gentle ? 0.15 : 0.5);
    std::uniform_real_distribution<double> uwid(gentle ? 8.0 : 4.0, gentle ? 24.0 : 12.0);
    const int n_bumps = std::max(4, nx * nx / 20000);
    for (int i = 0; i < n_bumps; ++i) {
      terrain.bumps.push_back({upos(rng), upos(rng), uamp(rng), uwid(rng) * std::min(ell, 10.0)});
    }
    return terrain;
  }
  saegt::explore::ExplorerParams explorer_params(int nx, double ell) const {
    saegt::explore::ExplorerParams p;
    p.gp.kernel.sigma_f = 1.0;
    p.gp.kernel.lengthscale = ell;
    p.gp.kernel.sigma_noise = 0.05;
    p.gp.kernel.prior_mean = 1.0;
    p.safety.beta = 9.0;
    p.safety.lipschitz = 1.5 * terrain_.max_gradient(nx);  // a margin of 1.5 on the true bound
    p.safety.h = 0.3;
    p.goal = Vec2{0.9 * nx, 0.9 * nx};
    p.n_frontier = 10;
    return p;
  }
  // Also sets start_: the cell nearest the centre whose terrain is comfortably safe (f >= 0.9).
  std::vector<CellIndex> initial_safe(int nx) {
    start_ = {nx / 2.0, nx / 2.0};
    double best = 1e300;
    for (CellIndex k = 0; k < grid_.size(); ++k) {
      const double d = (grid_.centre(k) - Vec2{nx / 2.0, nx / 2.0}).norm();
      if (d < best && terrain_(grid_.centre(k)) >= 0.9) {
        best = d;
        start_ = grid_.centre(k);
      }
    }
    std::vector<CellIndex> s0;
    for (CellIndex k = 0; k < grid_.size(); ++k) {
      if ((grid_.centre(k) - start_).norm() <= 3.0) s0.push_back(k);
    }
    position_ = start_;
    return s0;
  }

  Grid grid_;
  std::mt19937_64 rng_;
  Terrain terrain_;
  Vec2 start_, position_;
  saegt::explore::Explorer explorer_;
  Walker walker_;
  std::normal_distribution<double> noise_{0.0, 0.05};
};

}  // namespace saegt::bench
