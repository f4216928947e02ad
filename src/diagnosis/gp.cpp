#include "soilpen/diagnosis/gp.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "soilpen/errors.hpp"
#include "soilpen/numerics/optimize.hpp"

namespace soilpen {

void GpOptions::validate() const {
  if (!(std::isnan(fixed_noise_sd) || (std::isfinite(fixed_noise_sd) && fixed_noise_sd > 0)))
    throw std::invalid_argument(fmt::format(
        "GpOptions.fixed_noise_sd: expected > 0 or NaN (fitted), got {}", fixed_noise_sd));
  if (global_evaluations < 0)
    throw std::invalid_argument(
        fmt::format("GpOptions.global_evaluations: expected >= 0, got {}", global_evaluations));
  if (local_evaluations < 1)
    throw std::invalid_argument(
        fmt::format("GpOptions.local_evaluations: expected >= 1, got {}", local_evaluations));
}

double gp_kernel(GpKernel kernel, const GpHyper& hyper, const std::vector<double>& a,
                 const std::vector<double>& b) {
  double r2 = 0;
  for (std::size_t j = 0; j < a.size(); ++j) {
    const double d = (a[j] - b[j]) / hyper.length[j];
    r2 += d * d;
  }
  const double s2 = hyper.signal_sd * hyper.signal_sd;
  if (kernel == GpKernel::squared_exponential) return s2 * std::exp(-0.5 * r2);
  const double r = std::sqrt(5 * r2);
  return s2 * (1 + r + r * r / 3) * std::exp(-r);
}

namespace {

Eigen::MatrixXd covariance(GpKernel kernel, const GpHyper& hyper,
                           const std::vector<std::vector<double>>& x) {
  const auto n = static_cast<Eigen::Index>(x.size());
  Eigen::MatrixXd k(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j <= i; ++j) {
      k(i, j) = k(j, i) =
          gp_kernel(kernel, hyper, x[static_cast<std::size_t>(i)], x[static_cast<std::size_t>(j)]);
    }
    k(i, i) += hyper.noise_sd * hyper.noise_sd;
  }
  return k;
}

Eigen::LLT<Eigen::MatrixXd> factor(const Eigen::MatrixXd& k) {
  Eigen::LLT<Eigen::MatrixXd> llt(k);
  if (llt.info() != Eigen::Success)
    throw NumericalError("Gaussian process: the covariance matrix is not positive definite");
  return llt;
}

double lml_of(const Eigen::LLT<Eigen::MatrixXd>& llt, const Eigen::VectorXd& y) {
  const Eigen::VectorXd alpha = llt.solve(y);
  const Eigen::MatrixXd& l = llt.matrixLLT();
  double log_det_half = 0;
  for (Eigen::Index i = 0; i < l.rows(); ++i) log_det_half += std::log(l(i, i));
  const double n = static_cast<double>(y.size());
  return -0.5 * y.dot(alpha) - log_det_half - 0.5 * n * std::log(2 * std::numbers::pi);
}

}  // namespace

double gp_log_marginal_likelihood(GpKernel kernel, const GpHyper& hyper,
                                  const std::vector<std::vector<double>>& x,
                                  const std::vector<double>& y) {
  const Eigen::VectorXd v =
      Eigen::Map<const Eigen::VectorXd>(y.data(), static_cast<Eigen::Index>(y.size()));
  return lml_of(factor(covariance(kernel, hyper, x)), v);
}

double GpFit::mean(const std::vector<double>& at) const {
  double m = 0;
  for (std::size_t i = 0; i < x.size(); ++i) m += gp_kernel(kernel, hyper, at, x[i]) * alpha[i];
  return m;
}

GpFit fit_gp(const std::vector<std::vector<double>>& x, const std::vector<double>& y,
             const GpOptions& options) {
  options.validate();
  if (x.size() != y.size() || x.size() < 3)
    throw std::invalid_argument(fmt::format(
        "fit_gp: expected >= 3 points with one value each, got {} and {}", x.size(), y.size()));
  const std::size_t d = x.front().size();
  std::vector<double> range(d, 0);
  for (std::size_t j = 0; j < d; ++j) {
    double lo = x.front()[j], hi = lo;
    for (const auto& p : x) {
      lo = std::min(lo, p[j]);
      hi = std::max(hi, p[j]);
    }
    range[j] = hi - lo;
  }
  double mean_y = 0, var_y = 0;
  for (const double v : y) mean_y += v / static_cast<double>(y.size());
  for (const double v : y) var_y += (v - mean_y) * (v - mean_y) / static_cast<double>(y.size());
  const bool fit_noise = std::isnan(options.fixed_noise_sd);
  const double noise0 = fit_noise ? std::max(std::sqrt(var_y), 1e-6) : options.fixed_noise_sd;
  const double signal_hi = 10 * std::max(std::sqrt(var_y + mean_y * mean_y), noise0);

  // Free constants: ln-scaled signal, the lengths of the dimensions with spread, the noise.
  std::vector<FreeConstant> constants{
      {"signal_sd", 0.3 * signal_hi, 1e-3 * signal_hi, signal_hi, 1, true}};
  std::vector<std::size_t> spread;
  for (std::size_t j = 0; j < d; ++j) {
    if (range[j] > 0) {
      spread.push_back(j);
      constants.push_back(
          {fmt::format("length_{}", j), 0.5 * range[j], 0.05 * range[j], 20 * range[j], 1, true});
    }
  }
  if (fit_noise) constants.push_back({"noise_sd", noise0, 1e-3 * noise0, 10 * noise0, 1, true});
  const auto hyper_of = [&](const std::vector<double>& theta) {
    GpHyper h;
    h.signal_sd = theta[0];
    h.length.assign(d, 1.0);  // a dimension without spread: any length gives r = 0
    for (std::size_t k = 0; k < spread.size(); ++k) h.length[spread[k]] = theta[1 + k];
    h.noise_sd = fit_noise ? theta.back() : options.fixed_noise_sd;
    return h;
  };
  const Eigen::VectorXd yv =
      Eigen::Map<const Eigen::VectorXd>(y.data(), static_cast<Eigen::Index>(y.size()));
  OptimizerOptions opt;
  opt.global = options.global_evaluations > 0 ? GlobalMethod::direct_l : GlobalMethod::none;
  opt.global_evaluations = std::max(1, options.global_evaluations);
  opt.local_evaluations = options.local_evaluations;
  opt.local_xtol_rel = 1e-6;
  opt.seed = options.seed;
  const OptimizationReport r = minimize(
      constants,
      [&](const std::vector<double>& theta) {
        Eigen::LLT<Eigen::MatrixXd> llt(covariance(options.kernel, hyper_of(theta), x));
        if (llt.info() != Eigen::Success) return 1e300;  // not positive definite: no optimum
        return -lml_of(llt, yv);
      },
      opt);

  GpFit fit;
  fit.kernel = options.kernel;
  fit.hyper = hyper_of(r.values);
  fit.x = x;
  const Eigen::LLT<Eigen::MatrixXd> llt = factor(covariance(fit.kernel, fit.hyper, x));
  fit.log_marginal_likelihood = lml_of(llt, yv);
  const Eigen::VectorXd alpha = llt.solve(yv);
  const Eigen::MatrixXd k_inv = llt.solve(Eigen::MatrixXd::Identity(yv.size(), yv.size()));
  const double noise2 = fit.hyper.noise_sd * fit.hyper.noise_sd;
  for (Eigen::Index i = 0; i < yv.size(); ++i) {
    fit.alpha.push_back(alpha(i));
    fit.loo_residual.push_back(alpha(i) / k_inv(i, i));
    // f at x_i: (K - noise^2 I) K^-1 y = y - noise^2 alpha.
    fit.fitted.push_back(yv(i) - noise2 * alpha(i));
  }
  return fit;
}

}  // namespace soilpen
