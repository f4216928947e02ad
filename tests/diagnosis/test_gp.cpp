// The discrepancy map's Gaussian process (gp.hpp): the log marginal likelihood against a
// direct computation, and the recovery of a known smooth function from noisy samples.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <numbers>
#include <vector>

#include "soilpen/diagnosis/gp.hpp"
#include "soilpen/diagnosis/synthetic.hpp"

namespace soilpen {
namespace {

TEST(GaussianProcess, LogMarginalLikelihoodMatchesADirectComputation) {
  // ln p = -y^T K^-1 y / 2 - ln det K / 2 - n ln(2 pi) / 2, with K^-1 and det K from a full
  // LU decomposition rather than the Cholesky factor.
  const std::vector<std::vector<double>> x{{10, 30}, {20, 45}, {35, 60}, {50, 30}, {80, 90}};
  const std::vector<double> y{0.3, -1.2, 0.8, 2.0, -0.4};
  for (const GpKernel kernel : {GpKernel::matern52, GpKernel::squared_exponential}) {
    const GpHyper h{1.7, {25.0, 40.0}, 0.6};
    Eigen::MatrixXd k(5, 5);
    Eigen::VectorXd v(5);
    for (int i = 0; i < 5; ++i) {
      v(i) = y[static_cast<std::size_t>(i)];
      for (int j = 0; j < 5; ++j) {
        k(i, j) =
            gp_kernel(kernel, h, x[static_cast<std::size_t>(i)], x[static_cast<std::size_t>(j)]) +
            (i == j ? h.noise_sd * h.noise_sd : 0.0);
      }
    }
    const Eigen::FullPivLU<Eigen::MatrixXd> lu(k);
    const double direct = -0.5 * v.dot(lu.inverse() * v) - 0.5 * std::log(lu.determinant()) -
                          2.5 * std::log(2 * std::numbers::pi);
    EXPECT_NEAR(gp_log_marginal_likelihood(kernel, h, x, y), direct, 1e-10 * std::abs(direct));
  }
  // Matern 5/2 at r = 1 (one length apart): s^2 (1 + sqrt5 + 5/3) exp(-sqrt5).
  const GpHyper h{2.0, {3.0}, 1.0};
  EXPECT_NEAR(gp_kernel(GpKernel::matern52, h, {0.0}, {3.0}),
              4 * (1 + std::sqrt(5.0) + 5.0 / 3) * std::exp(-std::sqrt(5.0)), 1e-14);
}

TEST(GaussianProcess, RecoversAKnownSmoothFunction) {
  // f(v, a) = 2 sin(v / 15) + (a - 60) / 30 on 8 x 5 points, 3 replicates, noise sd 0.3
  // (seeded), fixed noise 0.3. The posterior mean at the 40 conditions is within 0.25 of f
  // in RMS (the noise of one mean of 3 is 0.17), and the leave-one-out residuals carry
  // little more than the noise: their RMS below 0.45.
  NormalStream normal(99);
  const auto f = [](double v, double a) { return 2 * std::sin(v / 15) + (a - 60) / 30; };
  std::vector<std::vector<double>> x;
  std::vector<double> y;
  for (const double v : {10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0}) {
    for (const double a : {30.0, 45.0, 60.0, 75.0, 90.0}) {
      for (int r = 0; r < 3; ++r) {
        x.push_back({v, a});
        y.push_back(f(v, a) + 0.3 * normal.next());
      }
    }
  }
  GpOptions options;
  options.fixed_noise_sd = 0.3;
  const GpFit fit = fit_gp(x, y, options);
  double err2 = 0, loo2 = 0;
  for (std::size_t i = 0; i < x.size(); i += 3)
    err2 += std::pow(fit.mean(x[i]) - f(x[i][0], x[i][1]), 2);
  for (const double r : fit.loo_residual) loo2 += r * r;
  EXPECT_LT(std::sqrt(err2 / 40), 0.25);
  EXPECT_LT(std::sqrt(loo2 / static_cast<double>(x.size())), 0.45);
  EXPECT_GT(fit.hyper.signal_sd, 0.5);
  // Pure noise: the signal shrinks towards its lower bound, the mean stays near 0.
  std::vector<double> noise;
  for (std::size_t i = 0; i < x.size(); ++i) noise.push_back(0.3 * normal.next());
  const GpFit flat = fit_gp(x, noise, options);
  EXPECT_LT(std::abs(flat.mean({45, 60})), 0.15);
}

}  // namespace
}  // namespace soilpen
