// Gaussian-process regression for the discrepancy map of a diagnosis: what a flexible
// correction over (velocity, angle) would make of the baseline's standardised residuals.
//
// Model (Rasmussen & Williams 2006, Gaussian Processes for Machine Learning, ch. 2, 4, 5):
// y = f(x) + eps, f ~ GP(0, k), eps ~ N(0, noise^2 I), with the Matern 5/2 kernel
//     k(x, x') = s^2 (1 + sqrt5 r + 5 r^2 / 3) exp(-sqrt5 r),  r^2 = sum_j ((x_j - x'_j) / l_j)^2
// (or the squared exponential s^2 exp(-r^2 / 2)). With K = k(X, X) + noise^2 I = L L^T
// (Cholesky), the log marginal likelihood is
//     ln p(y) = -y^T K^-1 y / 2 - sum_i ln L_ii - n ln(2 pi) / 2,
// the posterior mean at x* is k(x*, X) K^-1 y, and the leave-one-out residual of point i is
// [K^-1 y]_i / [K^-1]_ii (eq. 5.12). The hyper-parameters s, l_j (and the noise, unless
// fixed) maximise ln p(y) over bounded logarithmic ranges (NLopt: DIRECT-L, then BOBYQA).
#pragma once

#include <cstdint>
#include <vector>

namespace soilpen {

enum class GpKernel { matern52, squared_exponential };

struct GpHyper {
  double signal_sd = 1;
  std::vector<double> length;  ///< per input dimension, in the inputs' units
  double noise_sd = 1;
};

struct GpOptions {
  GpKernel kernel = GpKernel::matern52;
  /// The noise level when known (> 0); NaN: fitted with the other hyper-parameters.
  double fixed_noise_sd = 1;
  int global_evaluations = 300;
  int local_evaluations = 400;
  std::uint32_t seed = 20261216;
  /// Throws std::invalid_argument naming the first wrong field.
  void validate() const;
};

/// k(a, b) for the kernel and hyper-parameters.
double gp_kernel(GpKernel kernel, const GpHyper& hyper, const std::vector<double>& a,
                 const std::vector<double>& b);

/// ln p(y | X, hyper) by the Cholesky factor (header formula). Throws NumericalError when K
/// is not positive definite.
double gp_log_marginal_likelihood(GpKernel kernel, const GpHyper& hyper,
                                  const std::vector<std::vector<double>>& x,
                                  const std::vector<double>& y);

struct GpFit {
  GpKernel kernel = GpKernel::matern52;
  GpHyper hyper;
  double log_marginal_likelihood = 0;
  std::vector<std::vector<double>> x;
  std::vector<double> alpha;         ///< K^-1 y
  std::vector<double> loo_residual;  ///< y_i - (leave-one-out mean at x_i)
  std::vector<double> fitted;        ///< posterior mean at the data
  /// Posterior mean at a point.
  double mean(const std::vector<double>& at) const;
};

/// Fits the hyper-parameters by marginal likelihood. Inputs x (n points of d >= 1
/// coordinates) with y; length scales bounded to [0.05, 20] x each input's range (a
/// dimension without spread keeps a fixed length: it does not matter), the signal to
/// [1e-3, 10] x max(sd(y), noise). Needs n >= 3.
GpFit fit_gp(const std::vector<std::vector<double>>& x, const std::vector<double>& y,
             const GpOptions& options = {});

}  // namespace soilpen
