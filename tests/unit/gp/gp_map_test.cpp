#include "saegt/gp/gp_map.hpp"

#include <gtest/gtest.h>

#include <random>

#include "saegt/core/error.hpp"
#include "saegt/gp/exact_gp.hpp"
#include "test_util.hpp"

namespace saegt::gp {
namespace {

using core::Grid;
using core::GridParams;
using core::Vec2;

GpMapParams make_params(double sf, double ell, double sn, double m0 = 0.0) {
  GpMapParams p;
  p.kernel.sigma_f = sf;
  p.kernel.lengthscale = ell;
  p.kernel.sigma_noise = sn;
  p.kernel.prior_mean = m0;
  return p;
}

Grid make_grid(int nx, int ny, double res, Vec2 origin = {0, 0}) {
  return test::grid_of(nx, ny, res, origin);
}

TEST(GpMap, PriorBeforeAnyMeasurement) {
  const Grid grid = make_grid(5, 4, 0.5);
  const GpMap gp(grid, make_params(2.0, 1.0, 0.1, 3.0));
  for (core::CellIndex k = 0; k < grid.size(); ++k) {
    EXPECT_EQ(gp.mean()[k], 3.0);
    EXPECT_EQ(gp.stddev(k), 2.0);
  }
  EXPECT_EQ(gp.num_measurements(), 0u);
}

TEST(GpMap, OneMeasurementClosedForm) {
  const Grid grid = make_grid(6, 5, 0.4, {-1.0, 2.0});
  const GpMapParams p = make_params(1.3, 0.7, 0.2, 0.5);
  GpMap gp(grid, p);
  const Measurement m{{0.13, 2.71}, 1.9};
  ASSERT_EQ(gp.add(m), AddStatus::kOk);
  const double s = p.kernel.signal_variance() + p.kernel.diagonal_term();
  for (core::CellIndex k = 0; k < grid.size(); ++k) {
    const double kx = p.kernel(grid.centre(k), m.position);
    EXPECT_NEAR(gp.mean()[k], 0.5 + kx * (1.9 - 0.5) / s, 1e-14);
    EXPECT_NEAR(gp.raw_variance()[k], p.kernel.signal_variance() - kx * kx / s, 1e-14);
  }
}

// A huge lengthscale: every cell is within the kernel's reach, and the radius of the cells a
// measurement changes is far beyond any int (its conversion was undefined: found by fuzz_replay;
// the sanitizer job runs this under UBSan). The map matches the closed form.
TEST(GpMap, HugeLengthscaleCoversTheGridWithoutOverflow) {
  const Grid grid = make_grid(3, 5, 0.5);
  const GpMapParams p = make_params(2.0, 1.5e107, 0.1, 0.4);
  GpMap gp(grid, p);
  const Measurement m{{0.3, 0.2}, 0.9};
  ASSERT_EQ(gp.add(m), AddStatus::kOk);
  const double s = p.kernel.signal_variance() + p.kernel.diagonal_term();
  for (core::CellIndex k = 0; k < grid.size(); ++k) {
    const double kx = p.kernel(grid.centre(k), m.position);
    EXPECT_NEAR(gp.mean()[k], 0.4 + kx * (0.9 - 0.4) / s, 1e-12) << k;
  }
}

TEST(GpMap, TwoMeasurementsClosedForm) {
  const Grid grid = make_grid(7, 7, 0.3);
  GpMapParams p = make_params(0.9, 0.5, 0.05, -0.2);
  p.kernel.jitter = 1e-4;
  GpMap gp(grid, p);
  const Measurement a{{0.4, 0.5}, 0.7}, b{{0.9, 1.3}, -0.1};
  gp.add(a);
  gp.add(b);
  const double d = p.kernel.diagonal_term();
  const double kaa = p.kernel(a.position, a.position) + d, kbb = kaa;
  const double kab = p.kernel(a.position, b.position);
  const double det = kaa * kbb - kab * kab;
  const double ya = a.value + 0.2, yb = b.value + 0.2;
  // K^-1 = [kbb -kab; -kab kaa] / det
  for (core::CellIndex k = 0; k < grid.size(); ++k) {
    const double ka = p.kernel(grid.centre(k), a.position);
    const double kb = p.kernel(grid.centre(k), b.position);
    const double alpha_a = (kbb * ya - kab * yb) / det, alpha_b = (-kab * ya + kaa * yb) / det;
    const double quad = (ka * (kbb * ka - kab * kb) + kb * (-kab * ka + kaa * kb)) / det;
    EXPECT_NEAR(gp.mean()[k], -0.2 + ka * alpha_a + kb * alpha_b, 1e-13);
    EXPECT_NEAR(gp.raw_variance()[k], p.kernel.signal_variance() - quad, 1e-13);
  }
}

// The incremental, local update agrees with the exact dense recomputation on grids much larger
// than the kernel cutoff, where the truncation really acts.
struct WalkCase {
  int n;
  double ell_cells;
  double step_cells;
  double sn;
};

class GpMapAgreement : public ::testing::TestWithParam<WalkCase> {};

TEST_P(GpMapAgreement, MatchesExactRecomputation) {
  const WalkCase c = GetParam();
  const Grid grid = make_grid(90, 70, 0.25, {-3.0, 1.0});
  const double ell = c.ell_cells * grid.resolution();
  const GpMapParams p = make_params(1.7, ell, c.sn, 0.4);
  GpMap gp(grid, p);
  std::mt19937_64 rng(1234 + c.n);
  const auto walk = test::random_walk(rng, grid, {0.5, 4.0}, c.n, c.step_cells * grid.resolution());
  const test::BumpTerrain terrain = test::BumpTerrain::random(rng, grid, 6);
  std::normal_distribution<double> noise(0.0, c.sn);
  std::vector<Measurement> data;
  for (const Vec2& x : walk) {
    data.push_back({x, terrain(x) + noise(rng)});
    ASSERT_EQ(gp.add(data.back()), AddStatus::kOk);
  }
  const GridPosterior exact = exact_posterior(grid, p.kernel, data);
  const double sf2 = p.kernel.signal_variance();
  double worst_mu = 0, worst_var = 0;
  for (core::CellIndex k = 0; k < grid.size(); ++k) {
    worst_mu = std::max(worst_mu, std::abs(gp.mean()[k] - exact.mean[k]) / p.kernel.sigma_f);
    worst_var = std::max(worst_var,
                         std::abs(std::max(0.0, gp.raw_variance()[k]) - exact.variance[k]) / sf2);
  }
  EXPECT_LT(worst_mu, 1e-9) << "mean, relative to sigma_f";
  EXPECT_LT(worst_var, 1e-9) << "variance, relative to sigma_f^2";
  // Point predictions between cells agree too.
  std::uniform_real_distribution<double> ux(grid.origin().x, grid.x_max());
  std::uniform_real_distribution<double> uy(grid.origin().y, grid.y_max());
  for (int i = 0; i < 20; ++i) {
    const Vec2 q{ux(rng), uy(rng)};
    core::GridParams one;
    one.nx = one.ny = 1;
    one.resolution = 1e-6;
    one.origin = {q.x - 0.5e-6, q.y - 0.5e-6};
    const GridPosterior e = exact_posterior(Grid(one), p.kernel, data);
    const PointPosterior got = gp.predict(q);
    EXPECT_NEAR(got.mean, e.mean[0], 1e-9 * p.kernel.sigma_f);
    EXPECT_NEAR(got.variance, e.variance[0], 1e-9 * sf2);
  }
}

INSTANTIATE_TEST_SUITE_P(Walks, GpMapAgreement,
                         ::testing::Values(WalkCase{150, 2.0, 1.5, 0.1},
                                           WalkCase{300, 3.0, 1.0, 0.05},
                                           WalkCase{400, 1.5, 2.0, 0.02},
                                           WalkCase{250, 4.0, 3.0, 0.2},
                                           WalkCase{600, 3.0, 1.0, 0.01}));

TEST(GpMap, FirstMeasurementChangesOnlyCellsWithinCutoff) {
  const Grid grid = make_grid(200, 200, 0.1);
  GpMap gp(grid, make_params(1.0, 0.2, 0.1));
  const Vec2 x{10.03, 9.97};
  gp.add({x, 2.0});
  const double r = gp.cutoff_radius();
  EXPECT_NEAR(r, 0.2 * std::sqrt(2 * std::log(1e14)), 1e-12);
  // Changed: at least the disc where the kernel is above tolerance, at most its bounding square.
  std::size_t in_square = 0;
  for (core::CellIndex k = 0; k < grid.size(); ++k) {
    const core::Vec2 d = grid.centre(k) - x;
    const bool square = std::abs(d.x) <= r && std::abs(d.y) <= r;
    in_square += square;
    if (!square) {
      EXPECT_EQ(gp.mean()[k], 0.0);
      EXPECT_EQ(gp.raw_variance()[k], 1.0);
    } else if (d.norm() <= r) {
      EXPECT_GT(gp.mean()[k], 0.0);
      EXPECT_LE(gp.raw_variance()[k], 1.0);  // (k^2 underflows against 1 near the edge)
    }
  }
  EXPECT_EQ(gp.changed_cells().size(), in_square);
  EXPECT_EQ(gp.last_update().cells_changed, in_square);
}

TEST(GpMap, RepeatedPositionWithoutNoiseIsDegenerate) {
  const Grid grid = make_grid(10, 10, 0.5);
  GpMap gp(grid, make_params(1.0, 1.0, 0.0));
  EXPECT_EQ(gp.add({{1.0, 1.0}, 0.5}), AddStatus::kOk);
  const std::vector<double> before = gp.mean();
  EXPECT_EQ(gp.add({{1.0, 1.0}, 0.6}), AddStatus::kDegenerate);
  EXPECT_EQ(gp.num_measurements(), 1u);
  EXPECT_EQ(gp.mean(), before);
}

TEST(GpMap, RepeatedPositionsWithNoiseAverage) {
  const Grid grid = make_grid(4, 4, 1.0);
  GpMap gp(grid, make_params(1.0, 1.5, 0.3));
  std::vector<Measurement> data;
  for (int i = 0; i < 5; ++i) {
    data.push_back({{1.5, 1.5}, 0.2 * i});
    gp.add(data.back());
  }
  const GridPosterior e = exact_posterior(grid, gp.params().kernel, data);
  for (core::CellIndex k = 0; k < grid.size(); ++k) {
    EXPECT_NEAR(gp.mean()[k], e.mean[k], 1e-13);
    EXPECT_NEAR(gp.raw_variance()[k], e.variance[k], 1e-13);
  }
}

TEST(GpMapParams, RejectsBadValuesNamingTheKey) {
  const Grid grid = make_grid(3, 3, 1.0);
  auto expect_key = [&](GpMapParams p, const std::string& key) {
    try {
      GpMap gp(grid, p);
      ADD_FAILURE() << "no error for " << key;
    } catch (const core::ConfigError& e) {
      EXPECT_EQ(e.key(), key) << e.what();
    }
  };
  GpMapParams p = make_params(1, 1, 0.1);
  p.kernel.lengthscale = 0.0;
  expect_key(p, "kernel.lengthscale");
  p = make_params(1, 1, -0.1);
  expect_key(p, "kernel.sigma_noise");
  p = make_params(0, 1, 0.1);
  expect_key(p, "kernel.sigma_f");
  p = make_params(1, 1, 0.1);
  p.kernel.jitter = -1;
  expect_key(p, "kernel.jitter");
  p = make_params(1, 1, 0.1);
  p.truncation_tolerance = 0.1;
  expect_key(p, "gp.truncation_tolerance");
}

}  // namespace
}  // namespace saegt::gp
