// The search for the nearest failure point beyond HL-RF (search_design_point): on a limit
// state with a kink whose nearest failure point the gradient at the median cannot see, with
// the exact answer in closed form; unchanged results where HL-RF is right; thread-count
// independence; failed solves listed, not taken as failure points; and on the trainer at
// 45 m/s, importance sampling about the searched point against crude Monte Carlo.
#include <gsl/gsl_cdf.h>
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "soilpen/io/io.hpp"
#include "soilpen/reliability/reliability.hpp"
#include "soilpen/reliability/uncertainty.hpp"

namespace soilpen {
namespace {

constexpr int kDim = 6;

// s = w.u with w = (0, 1, 1, 1, 1, 1)/sqrt(5), orthogonal to e_1.
double along_w(std::span<const double> u) {
  double s = 0;
  for (int k = 1; k < kDim; ++k) s += u[k];
  return s / std::sqrt(5.0);
}

// g = 5 - u_1 - 10 max(0, s - 2): continuous, its slope jumps at s = 2. The gradient at the
// median is -e_1, so HL-RF converges to the local design point 5 e_1 (beta 5); the failure
// region behind the kink, u_1 + 10 s >= 25 with s >= 2, is nearer: its nearest point is
// 25 (e_1 + 10 w)/101, beta = 25/sqrt(101) = 2.4876.
double kinked(std::span<const double> u) {
  return 5 - u[0] - 10 * std::max(0.0, along_w(u) - 2);
}

const double kNearestBeta = 25 / std::sqrt(101.0);

std::vector<double> nearest_point() {
  std::vector<double> u(kDim, 250.0 / 101 / std::sqrt(5.0));
  u[0] = 25.0 / 101;
  return u;
}

TEST(DesignPointSearch, FindsTheFailureRegionBehindAKink) {
  const ThreadEvaluator evaluator(1);
  const FormResult local = form(kDim, kinked, evaluator);
  ASSERT_TRUE(local.converged);
  ASSERT_NEAR(local.beta, 5, 1e-6);  // HL-RF's local design point
  const DesignPointSearch s = search_design_point(kDim, kinked, evaluator, local);
  ASSERT_TRUE(s.moved);
  EXPECT_GT(s.failing_directions, 0);
  EXPECT_EQ(s.directions, 1 + 2 * kDim + 20 * kDim);
  // COBYLA's tolerance is 1e-5 in u; 1e-4 allows for where it stops on the constraint.
  EXPECT_NEAR(s.result.beta, kNearestBeta, 1e-4);
  const std::vector<double> exact = nearest_point();
  for (int k = 0; k < kDim; ++k) {
    EXPECT_NEAR(s.result.design_point[k], exact[k], 1e-3) << k;
    EXPECT_NEAR(s.result.alpha[k], s.result.design_point[k] / s.result.beta, 1e-15);
  }
  EXPECT_LE(s.result.g_at_design_point, 0);  // a failure point, not an approximation of one
  EXPECT_DOUBLE_EQ(s.result.g_at_design_point, kinked(s.result.design_point));
  EXPECT_NEAR(s.result.p_failure, gsl_cdf_ugaussian_P(-kNearestBeta), 1e-6);
  EXPECT_EQ(s.result.g_at_origin, local.g_at_origin);
  EXPECT_TRUE(s.solver_failures.empty());
}

TEST(DesignPointSearch, ImportanceSamplingAboutTheSearchedPointIsExact) {
  // P_f = P(s < 2) P(u_1 > 5) + int_2^inf phi(s) Phi(10 s - 25) ds (u_1 and s independent
  // standard normals); the integral by composite Simpson on [2, 12] (the tail beyond is
  // below 1e-30), 20000 intervals: error far below 1e-10.
  const int n = 20000;
  const double a = 2, b = 12, h = (b - a) / n;
  auto f = [](double s) {
    return std::exp(-0.5 * s * s) / std::sqrt(2 * M_PI) * gsl_cdf_ugaussian_P(10 * s - 25);
  };
  double sum = f(a) + f(b);
  for (int i = 1; i < n; ++i) sum += (i % 2 ? 4 : 2) * f(a + i * h);
  const double exact = gsl_cdf_ugaussian_P(2) * gsl_cdf_ugaussian_Q(5) + sum * h / 3;

  const ThreadEvaluator evaluator(2);
  const FormResult local = form(kDim, kinked, evaluator);
  const DesignPointSearch s = search_design_point(kDim, kinked, evaluator, local);
  ImportanceOptions o;
  o.seed = 11;
  o.max_samples = 20000;
  const ImportanceResult at_search =
      importance_sampling(kDim, kinked, evaluator, s.result.design_point, o);
  // 3 standard errors (seed fixed before the result was seen).
  EXPECT_NEAR(at_search.p_failure, exact, 3 * at_search.cov * at_search.p_failure)
      << "exact " << exact;
  // About HL-RF's point the region behind the kink is sampled only in the tail of the
  // proposal: P comes out 60 times too small (1.0e-4 against 6.4e-3).
  const ImportanceResult at_local =
      importance_sampling(kDim, kinked, evaluator, local.design_point, o);
  EXPECT_LT(at_local.p_failure, 0.1 * exact);
}

TEST(DesignPointSearch, LeavesACorrectDesignPointUnchanged) {
  // Linear g = 3.5 - alpha.u: nothing fails inside |u| < beta, so the result is HL-RF's.
  auto linear = [](std::span<const double> u) {
    double s = 3.5;
    for (int k = 0; k < 5; ++k) s -= u[k] * (k + 1) / std::sqrt(55.0);
    return s;
  };
  const ThreadEvaluator evaluator(1);
  const FormResult local = form(5, linear, evaluator);
  const DesignPointSearch s = search_design_point(5, linear, evaluator, local);
  EXPECT_FALSE(s.moved);
  EXPECT_EQ(s.failing_directions, 0);
  EXPECT_EQ(s.result.beta, local.beta);
  EXPECT_EQ(s.result.design_point, local.design_point);
  EXPECT_EQ(s.result.alpha, local.alpha);
  EXPECT_EQ(s.model_calls, static_cast<std::uint64_t>(s.directions) * 16);  // every radius
  // The median already fails: no search at all.
  auto failing = [](std::span<const double> u) { return -1 - u[0]; };
  const FormResult neg = form(5, failing, evaluator);
  const DesignPointSearch none = search_design_point(5, failing, evaluator, neg);
  EXPECT_FALSE(none.moved);
  EXPECT_EQ(none.model_calls, 0u);
  EXPECT_EQ(none.result.beta, neg.beta);
}

TEST(DesignPointSearch, OneAndTwoThreadsGiveTheSameBits) {
  const FormResult local = form(kDim, kinked, ThreadEvaluator(1));
  const DesignPointSearch one = search_design_point(kDim, kinked, ThreadEvaluator(1), local);
  const DesignPointSearch two = search_design_point(kDim, kinked, ThreadEvaluator(2), local);
  EXPECT_EQ(one.result.beta, two.result.beta);
  EXPECT_EQ(one.result.design_point, two.result.design_point);
  EXPECT_EQ(one.model_calls, two.model_calls);
  // Another seed draws other directions, and finds the same point.
  DesignPointSearchOptions o;
  o.seed = 2;
  const DesignPointSearch other = search_design_point(kDim, kinked, ThreadEvaluator(1), local, o);
  EXPECT_NEAR(other.result.beta, kNearestBeta, 1e-4);
}

TEST(DesignPointSearch, FailedSolvesAreListedNotTakenAsFailurePoints) {
  // The solver "fails" wherever u_3 > 1.5; the failure region behind the kink is still
  // reached where u_3 <= 1.5 (its nearest point has u_3 = 1.107).
  auto flaky = [](std::span<const double> u) {
    if (u[2] > 1.5) throw NumericalError("no convergence (test)");
    return kinked(u);
  };
  const ThreadEvaluator evaluator(1);
  const FormResult local = form(kDim, flaky, evaluator);
  ASSERT_NEAR(local.beta, 5, 1e-6);
  const DesignPointSearch s = search_design_point(kDim, flaky, evaluator, local);
  ASSERT_FALSE(s.solver_failures.empty());
  for (const SolverFailure& f : s.solver_failures) {
    EXPECT_GT(f.u[2], 1.5);
    EXPECT_EQ(f.message, "no convergence (test)");
  }
  EXPECT_TRUE(s.moved);
  EXPECT_LE(s.result.g_at_design_point, 0);
  EXPECT_LE(s.result.design_point[2], 1.5);
  EXPECT_LT(s.result.beta, 3.0);
}

TEST(DesignPointSearch, RejectsInvalidOptionsAndDimensions) {
  const FormResult local = form(kDim, kinked, ThreadEvaluator(1));
  DesignPointSearchOptions o;
  o.radii = 1;
  EXPECT_THROW(search_design_point(kDim, kinked, ThreadEvaluator(1), local, o),
               std::invalid_argument);
  o = {};
  o.max_radius = std::nan("");
  EXPECT_THROW(search_design_point(kDim, kinked, ThreadEvaluator(1), local, o),
               std::invalid_argument);
  EXPECT_THROW(search_design_point(kDim - 1, kinked, ThreadEvaluator(1), local),
               std::invalid_argument);
}

TEST(DesignPointSearch, TrainerAt45mpsImportanceSamplingAgreesWithMonteCarlo) {
  // The default spec at 45 m/s (README): HL-RF stops at a local design point (beta 3.6,
  // P 1.4e-4; 7.3 and 1e-13 with the previous default cap) while crude Monte Carlo finds
  // P_f of order 7e-3 behind a kink. Importance
  // sampling about the searched point must agree with crude Monte Carlo: their difference
  // within 3 combined standard errors (seeds fixed before the results were seen).
  const UncertaintySpec spec =
      read_uncertainty_spec(default_data_dir() / "uncertainty" / "trainer_45mps.toml");
  const CapLimitState state(spec);
  const LimitStateFunction g = [&state](std::span<const double> u) { return state(u); };
  const ThreadEvaluator evaluator(2);
  const int d = state.dimension();
  const FormResult local = form(d, g, evaluator);
  const DesignPointSearch s = search_design_point(d, g, evaluator, local);
  ASSERT_TRUE(s.moved);
  EXPECT_LT(s.result.beta, local.beta - 1);
  EXPECT_LE(state(s.result.design_point), 0);

  ImportanceOptions io;
  io.seed = 1;
  io.max_samples = 2000;
  const ImportanceResult is = importance_sampling(d, g, evaluator, s.result.design_point, io);
  MonteCarloOptions mo;
  mo.seed = 1;
  mo.max_samples = 8192;
  const MonteCarloResult mc = crude_monte_carlo(d, g, evaluator, mo);
  ASSERT_GT(mc.state.failures, 10u);
  const double se_is = is.cov * is.p_failure;
  const double se_mc = std::sqrt(mc.p_failure * (1 - mc.p_failure) / mc.state.samples);
  EXPECT_NEAR(is.p_failure, mc.p_failure, 3 * std::hypot(se_is, se_mc))
      << "IS " << is.p_failure << " MC " << mc.p_failure;
  EXPECT_TRUE(is.state.solver_failures.empty());
  EXPECT_TRUE(mc.state.solver_failures.empty());
}

}  // namespace
}  // namespace soilpen
