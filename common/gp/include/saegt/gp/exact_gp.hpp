#pragma once
/// @file
/// Exact, dense GP posterior over the grid: the full recomputation used to check GpMap.

#include <vector>

#include "saegt/core/grid.hpp"
#include "saegt/gp/kernel.hpp"
#include "saegt/gp/measurement.hpp"

namespace saegt::gp {

/// Posterior per cell (row-major).
struct GridPosterior {
  std::vector<double> mean;      ///< mu(x), units of f
  std::vector<double> variance;  ///< sigma^2(x) clipped at 0, units of f^2
};

/// The exact posterior of f at every cell centre given all `data`: dense Cholesky of
/// `K = k(X,X) + (sigma_noise^2 + jitter) I`, then `mu = m0 + k(x,X) K^-1 (y - m0)` and
/// `sigma^2 = sigma_f^2 - |L^-1 k(X,x)|^2`.
/// Cost O(n^3 + |D| n^2) time, O(n^2 + |D|) memory: for tests and small problems only.
/// @throws core::ConfigError when K is not positive definite (repeated positions without noise).
GridPosterior exact_posterior(const core::Grid& grid, const KernelParams& kernel,
                              const std::vector<Measurement>& data);

}  // namespace saegt::gp
