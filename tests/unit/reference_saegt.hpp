#pragma once
// A brute-force reference of Algorithm 1, written from the paper and saegt-algorithm.md
// independently of the library's fast paths: a dense GP (Eigen Cholesky) recomputed from scratch
// at every step, intervals over every cell, S_t by a maximum over all of S_{t-1}, g_t by counting
// every pair of cells, the subgoal by sorting. O(|D|^2) per step: small grids only.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include "saegt/core/grid.hpp"
#include "saegt/gp/measurement.hpp"

namespace saegt::test {

struct ReferenceCase {
  core::GridParams grid;
  double sigma_f = 1, lengthscale = 1, sigma_noise = 0.1, prior_mean = 0, jitter = 0;
  double beta = 4, L = 1, h = 0;
  bool sqrt_beta = true;
  bool closure = false;
  int n_frontier = 5;
  std::optional<core::Vec2> goal;
  std::vector<core::CellIndex> initial_safe;
  std::vector<std::vector<gp::Measurement>> steps;
};

struct ReferenceStep {
  std::size_t n_safe, n_frontier, n_empty;
  std::optional<core::CellIndex> subgoal;
  std::vector<core::CellIndex> acceptable;  // every subgoal some exact-tie breaking could give
};

struct ReferenceResult {
  std::vector<double> mu, sigma, lower, upper;
  std::vector<char> safe, frontier;
  std::vector<long long> g;
  std::vector<ReferenceStep> history;
};

inline ReferenceResult reference_replay(const ReferenceCase& c, double tie_tol = 1e-9) {
  const core::Grid grid(c.grid);
  const int n = grid.size();
  const double inf = std::numeric_limits<double>::infinity();
  const double a = c.sqrt_beta ? std::sqrt(c.beta) : c.beta;
  const double sf2 = c.sigma_f * c.sigma_f;
  auto kern = [&](core::Vec2 p, core::Vec2 q) {
    const double dx = p.x - q.x, dy = p.y - q.y;
    return sf2 * std::exp(-(dx * dx + dy * dy) / (2 * c.lengthscale * c.lengthscale));
  };
  auto dist = [&](int i, int j) {
    const long dx = grid.ix(i) - grid.ix(j), dy = grid.iy(i) - grid.iy(j);
    return grid.resolution() * std::sqrt(static_cast<double>(dx * dx + dy * dy));
  };

  ReferenceResult r;
  r.mu.assign(n, c.prior_mean);
  r.sigma.assign(n, c.sigma_f);
  std::vector<double> lo(n, -inf), hi(n, inf), clo(n, -inf), chi(n, inf);
  std::vector<char> S(n, 0);
  for (int k : c.initial_safe) S[k] = 1;
  for (int k = 0; k < n; ++k) {
    if (S[k]) lo[k] = c.h;
  }
  std::vector<gp::Measurement> data;

  auto predict = [&]() {
    const int m = static_cast<int>(data.size());
    if (m == 0) return;
    Eigen::MatrixXd K(m, m);
    Eigen::VectorXd y(m);
    for (int i = 0; i < m; ++i) {
      y(i) = data[i].value - c.prior_mean;
      for (int j = 0; j < m; ++j) K(i, j) = kern(data[i].position, data[j].position);
      K(i, i) += c.sigma_noise * c.sigma_noise + c.jitter;
    }
    const Eigen::LLT<Eigen::MatrixXd> llt(K);
    const Eigen::VectorXd alpha = llt.solve(y);
    for (int k = 0; k < n; ++k) {
      Eigen::VectorXd ks(m);
      for (int i = 0; i < m; ++i) ks(i) = kern(grid.centre(k), data[i].position);
      r.mu[k] = c.prior_mean + ks.dot(alpha);
      const Eigen::VectorXd v = llt.matrixL().solve(ks);
      r.sigma[k] = std::sqrt(std::max(0.0, sf2 - v.squaredNorm()));
    }
  };

  std::vector<char> G(n, 0);
  std::vector<long long> g(n, 0);
  auto begin_step = [&]() {
    ReferenceStep st{};
    // Line 5 (clamp).
    std::size_t empty = 0;
    for (int k = 0; k < n; ++k) {
      if (std::max(lo[k], clo[k]) > std::min(hi[k], chi[k])) ++empty;
      const double l1 = std::max(lo[k], std::min(clo[k], hi[k]));
      const double u1 = std::min(hi[k], std::max(chi[k], l1));
      lo[k] = l1;
      hi[k] = u1;
    }
    // Line 6.
    auto hop = [&](const std::vector<char>& prev) {
      std::vector<char> next(n, 0);
      for (int x2 = 0; x2 < n; ++x2) {
        double best = -inf;
        for (int x = 0; x < n; ++x) {
          if (prev[x]) best = std::max(best, lo[x] - c.L * dist(x, x2));
        }
        next[x2] = (best - c.h) >= 0.0;
      }
      return next;
    };
    std::vector<char> S1 = hop(S);
    if (c.closure) {
      for (;;) {
        std::vector<char> S2 = hop(S1);
        if (S2 == S1) break;
        S1 = S2;
      }
    }
    S = S1;
    // Line 7.
    for (int x = 0; x < n; ++x) {
      long long count = 0;
      for (int x2 = 0; x2 < n; ++x2) {
        if (!S[x2] && (hi[x] - c.L * dist(x, x2)) >= c.h) ++count;
      }
      g[x] = count;
      G[x] = S[x] && count > 0;
    }
    // Lines 8-10, with the set of choices exact ties allow.
    std::vector<int> cand;
    for (int x = 0; x < n; ++x) {
      if (G[x]) cand.push_back(x);
    }
    auto width = [&](int x) { return hi[x] - lo[x]; };
    auto at_least = [&](double w, double best) {  // w ties with or beats best (within tie_tol)
      return w >= best || w >= best - tie_tol * std::max(1.0, std::abs(best));
    };
    if (!cand.empty()) {
      if (c.goal) {
        auto gd = [&](int x) {
          const core::Vec2 p = grid.centre(x);
          return std::hypot(p.x - c.goal->x, p.y - c.goal->y);
        };
        std::stable_sort(cand.begin(), cand.end(),
                         [&](int p, int q) { return gd(p) < gd(q) || (gd(p) == gd(q) && p < q); });
        const std::size_t m = std::min<std::size_t>(std::max(c.n_frontier, 0), cand.size());
        if (m > 0) {
          int best = cand[0];
          for (std::size_t i = 1; i < m; ++i) {
            if (width(cand[i]) > width(best)) best = cand[i];
          }
          st.subgoal = best;
          // Acceptable: candidates within tie_tol of the best width among those whose distance is
          // within tie_tol of the cut (a different sort of equal distances could include them).
          const double cut = gd(cand[m - 1]);
          for (int x : cand) {
            if (gd(x) <= cut + tie_tol && at_least(width(x), width(best))) {
              st.acceptable.push_back(x);
            }
          }
        }
      } else {
        int best = cand[0];
        for (int x : cand) {
          if (width(x) > width(best)) best = x;
        }
        st.subgoal = best;
        for (int x : cand) {
          if (at_least(width(x), width(best))) st.acceptable.push_back(x);
        }
      }
    }
    st.n_safe = static_cast<std::size_t>(std::count(S.begin(), S.end(), 1));
    st.n_frontier = static_cast<std::size_t>(std::count(G.begin(), G.end(), 1));
    st.n_empty = empty;
    r.history.push_back(st);
  };
  auto observe = [&](const std::vector<gp::Measurement>& batch) {
    data.insert(data.end(), batch.begin(), batch.end());
    predict();
    for (int k = 0; k < n; ++k) {
      clo[k] = r.mu[k] - a * r.sigma[k];
      chi[k] = r.mu[k] + a * r.sigma[k];
    }
  };
  for (const auto& batch : c.steps) {
    begin_step();
    observe(batch);
  }
  begin_step();
  r.lower = lo;
  r.upper = hi;
  r.safe = S;
  r.frontier = G;
  r.g = g;
  return r;
}

}  // namespace saegt::test
