#include "saegt/gp/exact_gp.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>

#include "saegt/core/error.hpp"

namespace saegt::gp {

GridPosterior exact_posterior(const core::Grid& grid, const KernelParams& kernel,
                              const std::vector<Measurement>& data) {
  kernel.validate();
  const Eigen::Index n = static_cast<Eigen::Index>(data.size());
  const Eigen::Index m = grid.size();
  GridPosterior out;
  out.mean.assign(static_cast<std::size_t>(m), kernel.prior_mean);
  out.variance.assign(static_cast<std::size_t>(m), kernel.signal_variance());
  if (n == 0) return out;

  Eigen::MatrixXd K(n, n);
  Eigen::VectorXd y(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    y(i) = data[i].value - kernel.prior_mean;
    for (Eigen::Index j = 0; j <= i; ++j) {
      K(i, j) = K(j, i) = kernel(data[i].position, data[j].position);
    }
    K(i, i) += kernel.diagonal_term();
  }
  Eigen::LLT<Eigen::MatrixXd> llt(K);
  if (llt.info() != Eigen::Success) {
    throw core::ConfigError("measurements",
                            "positions whose kernel matrix is not positive definite",
                            "kernel.sigma_noise > 0 or kernel.jitter > 0 for repeated positions");
  }
  const Eigen::VectorXd alpha = llt.solve(y);
  constexpr Eigen::Index kChunk = 2048;
  for (Eigen::Index s = 0; s < m; s += kChunk) {
    const Eigen::Index cnt = std::min(kChunk, m - s);
    Eigen::MatrixXd Ks(n, cnt);
    for (Eigen::Index c = 0; c < cnt; ++c) {
      const core::Vec2 x = grid.centre(static_cast<core::CellIndex>(s + c));
      for (Eigen::Index i = 0; i < n; ++i) Ks(i, c) = kernel(x, data[i].position);
    }
    const Eigen::VectorXd mu = Ks.transpose() * alpha;
    llt.matrixL().solveInPlace(Ks);
    for (Eigen::Index c = 0; c < cnt; ++c) {
      const std::size_t k = static_cast<std::size_t>(s + c);
      out.mean[k] = kernel.prior_mean + mu(c);
      out.variance[k] = std::max(0.0, kernel.signal_variance() - Ks.col(c).squaredNorm());
    }
  }
  return out;
}

}  // namespace saegt::gp
