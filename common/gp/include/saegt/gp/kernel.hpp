#pragma once
/// @file
/// The RBF kernel of the traversability GP (paper Eq. 2) and its fixed hyperparameters.

#include <cmath>

#include "saegt/core/types.hpp"

namespace saegt::gp {

/// Fixed GP hyperparameters (no fitting). Units: f is the traversability score (e.g. h = 1000 at
/// the paper's scale), so sigma_f, sigma_noise and prior_mean are in units of f.
struct KernelParams {
  double sigma_f = 1.0;      ///< signal standard deviation, finite, > 0 (units of f)
  double lengthscale = 1.0;  ///< RBF lengthscale, metres, finite, > 0
  double sigma_noise = 0.1;  ///< measurement noise standard deviation, finite, >= 0 (units of f)
  double prior_mean = 0.0;   ///< constant prior mean m0, finite (units of f)
  double jitter = 0.0;       ///< extra diagonal term added to K, finite, >= 0 (units of f^2)

  /// @throws core::ConfigError naming `kernel.<field>`.
  void validate() const;

  /// sigma_f^2, the prior variance.
  double signal_variance() const { return sigma_f * sigma_f; }
  /// sigma_noise^2 + jitter, the diagonal term of K = k(X, X) + (sigma_noise^2 + jitter) I.
  double diagonal_term() const { return sigma_noise * sigma_noise + jitter; }

  /// k(a, b) = sigma_f^2 exp(-|a - b|^2 / (2 lengthscale^2)).
  double operator()(core::Vec2 a, core::Vec2 b) const {
    return signal_variance() *
           std::exp(-(a - b).squared_norm() / (2.0 * lengthscale * lengthscale));
  }

  /// Distance beyond which k / sigma_f^2 < `relative_tolerance`:
  /// `lengthscale * sqrt(2 ln(1 / relative_tolerance))` (7.43 lengthscales for 1e-12, 8.03 for
  /// 1e-14).
  double cutoff_radius(double relative_tolerance) const {
    return lengthscale * std::sqrt(2.0 * std::log(1.0 / relative_tolerance));
  }
};

}  // namespace saegt::gp
