// Weighted least squares with uncertainties, on top of the bounded minimisation
// (optimize.hpp):
//   chi2(theta) = sum_i w_i ((f_i(theta) - y_i) / sigma_i)^2       (w_i = 1; bootstrap counts)
//   Cov(theta)  = s^2 (J^T J)^-1,  s^2 = chi2 / (n - p),  J_ij = d r_i / d theta_j
// (J by central differences at the optimum; Eigen's SVD), standard errors sqrt(diag Cov),
// Wald intervals theta +- t_{n-p} se (GSL's t quantile), and a case-resampling bootstrap
// (seeded, each refit warm-started at the optimum with the local method) with percentile
// intervals. Two constants are reported as not identifiable when |correlation| exceeds a
// limit or the (column-scaled) Jacobian is numerically singular. Bates & Watts (1988),
// Nonlinear Regression Analysis, ch. 2; Efron & Tibshirani (1993), ch. 6 and 13.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "soilpen/numerics/optimize.hpp"

namespace soilpen {

/// The model's predictions for the n observations at the given constants.
using Predictor = std::function<std::vector<double>(const std::vector<double>& constants)>;

struct LeastSquaresProblem {
  std::vector<FreeConstant> constants;
  Predictor predict;
  std::vector<double> observed;  ///< y_i
  std::vector<double> sigma;     ///< sigma_i > 0 (the weights are 1 / sigma_i^2)
};

struct LeastSquaresOptions {
  OptimizerOptions optimizer;
  double jacobian_relative_step = 1e-4;  ///< h_j = step * max(|theta_j|, scale_j)
  double confidence = 0.95;              ///< of the Wald and bootstrap intervals
  int bootstrap_samples = 0;             ///< 0: no bootstrap
  std::uint32_t bootstrap_seed = 20261216;
  int bootstrap_local_evaluations = 200;  ///< maxeval of each warm-started refit
  double correlation_limit = 0.99;        ///< |corr| above this: not identifiable
  double condition_limit = 1e8;           ///< cond(J scaled) above this: singular
  /// Throws std::invalid_argument naming the first field out of its range (and the range).
  void validate() const;
  bool valid() const;  ///< validate() as a bool
};

struct FittedConstant {
  std::string name;
  double value = 0;
  double standard_error = 0;  ///< sqrt(Cov_jj); meaningful only when identifiable
  double ci_low = 0;          ///< Wald interval value -+ t se
  double ci_high = 0;
  double lower_bound = 0;  ///< the fit's bounds
  double upper_bound = 0;
  bool at_bound = false;  ///< the optimum sits on a bound (the Wald interval is then rough)
  // Bootstrap (when bootstrap_samples > 0): spread and percentile interval.
  double bootstrap_sd = 0;
  double bootstrap_low = 0;
  double bootstrap_high = 0;
};

struct LeastSquaresReport {
  OptimizationReport optimization;
  std::vector<FittedConstant> constants;
  std::vector<std::vector<double>> covariance;   ///< p x p, physical units
  std::vector<std::vector<double>> correlation;  ///< p x p
  std::vector<double> predicted;                 ///< f_i at the optimum
  std::vector<double> residuals;                 ///< f_i - y_i
  /// Leverages h_ii = diag(J (J^T J)^-1 J^T) of the weighted Jacobian at the optimum: the
  /// leave-one-out residual is close to r_i / (1 - h_ii) (the hat-matrix approximation).
  std::vector<double> leverage;
  double chi2 = 0;  ///< weighted RSS at the optimum
  double rmse = 0;  ///< sqrt(mean (f_i - y_i)^2), data units
  int n = 0;
  int p = 0;
  double jacobian_condition = 0;  ///< of J with columns scaled by each constant's scale
  bool identifiable = true;
  std::vector<std::string> warnings;  ///< identifiability and bound warnings, as sentences
  int bootstrap_samples = 0;
  std::uint32_t bootstrap_seed = 0;
};

/// chi2 = sum_i ((f_i - y_i) / sigma_i)^2 at the given constants (NumericalError when a
/// prediction is not finite or the model gives the wrong number of them).
double weighted_sum_of_squares(const LeastSquaresProblem& problem,
                               const std::vector<double>& constants);

/// Fits, then computes the covariance, intervals and (optionally) the bootstrap. Needs
/// n > p; throws std::invalid_argument otherwise or for a malformed problem.
LeastSquaresReport fit_least_squares(const LeastSquaresProblem& problem,
                                     const LeastSquaresOptions& options = {});

}  // namespace soilpen
