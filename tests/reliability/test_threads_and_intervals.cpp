// Breadth: the Monte Carlo, importance sampling and subset simulation give the same bits for
// 1, 2, 3 and 7 threads (7 is more than the cores of the machines the suite runs on, so
// workers are preempted mid-batch), and the Clopper-Pearson interval equals reference values
// for successes below the sample count.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "soilpen/reliability/reliability.hpp"

namespace soilpen {
namespace {

// g(u) = beta - alpha.u, alpha a unit vector: P_f = Phi(-beta).
double linear_g(std::span<const double> u) {
  double s = 2.0, norm = 0;
  for (std::size_t i = 0; i < u.size(); ++i) norm += (i + 1.0) * (i + 1.0);
  for (std::size_t i = 0; i < u.size(); ++i) s -= (i + 1.0) / std::sqrt(norm) * u[i];
  return s;
}

TEST(ReliabilityThreads, OneTwoThreeAndSevenThreadsGiveTheSameBits) {
  MonteCarloOptions mo;
  mo.seed = 2718;
  mo.max_samples = 7001;  // not a multiple of any thread count or the batch
  mo.batch = 997;
  ImportanceOptions io;
  io.max_samples = 3001;
  io.batch = 499;
  SubsetOptions so;
  so.samples_per_level = 1000;
  const FormResult f = form(5, linear_g, ThreadEvaluator(1));
  const MonteCarloResult m1 = crude_monte_carlo(5, linear_g, ThreadEvaluator(1), mo);
  const ImportanceResult i1 =
      importance_sampling(5, linear_g, ThreadEvaluator(1), f.design_point, io);
  const SubsetResult s1 = subset_simulation(5, linear_g, ThreadEvaluator(1), so);
  ASSERT_GT(m1.state.failures, 0u);
  for (const int threads : {2, 3, 7}) {
    const ThreadEvaluator ev(threads);
    const MonteCarloResult m = crude_monte_carlo(5, linear_g, ev, mo);
    EXPECT_EQ(m.state.failures, m1.state.failures) << threads;
    EXPECT_EQ(m.p_failure, m1.p_failure) << threads;
    EXPECT_EQ(m.ci_low, m1.ci_low) << threads;
    EXPECT_EQ(m.ci_high, m1.ci_high) << threads;
    const ImportanceResult i = importance_sampling(5, linear_g, ev, f.design_point, io);
    EXPECT_EQ(i.state.sum_w, i1.state.sum_w) << threads;
    EXPECT_EQ(i.state.sum_w2, i1.state.sum_w2) << threads;
    EXPECT_EQ(i.p_failure, i1.p_failure) << threads;
    const SubsetResult s = subset_simulation(5, linear_g, ev, so);
    EXPECT_EQ(s.p_failure, s1.p_failure) << threads;
    EXPECT_EQ(s.cov, s1.cov) << threads;
    EXPECT_EQ(s.model_calls, s1.model_calls) << threads;
  }
}

TEST(ClopperPearson, MatchesBetaQuantileReferencesBelowTheSampleCount) {
  // References: scipy 1.10.1, scipy.stats.beta.ppf(a, k, n - k + 1) and
  // beta.ppf(1 - a, k + 1, n - k) with a = (1 - confidence) / 2 (0 for k = 0, 1 for k = n),
  // printed with %.17g. The first agrees with the tables of Clopper & Pearson (1934,
  // Biometrika 26:404) to their 3 digits: 1 of 10 at 95 % -> [0.0025, 0.445].
  struct Ref {
    unsigned k, n;
    double confidence, low, high;
  };
  const std::vector<Ref> refs{
      {1, 10, 0.95, 0.0025285785444617865, 0.44501611702819538},
      {3, 20, 0.95, 0.032070937185463715, 0.37892682654531396},
      {0, 50, 0.95, 0, 0.071121736464197644},
      {7, 1000, 0.99, 0.0020413865714447601, 0.017046931835088576},
      {49, 50, 0.90, 0.90860186928030262, 0.99897466013276792},
      {250, 100000, 0.95, 0.00219999949642787, 0.0028294100598733963},
      {5, 5, 0.95, 0.47817624989501856, 1},
  };
  for (const Ref& r : refs) {
    double low = -1, high = -1;
    clopper_pearson(r.k, r.n, r.confidence, low, high);
    // 1e-9 relative: bisection on GSL's incomplete beta against scipy's (Boost) quantile;
    // the bisection's bracket ends ~1e-16 wide, GSL's incomplete beta is good to ~1e-14.
    EXPECT_NEAR(low, r.low, 1e-9 * r.low + 1e-300) << r.k << "/" << r.n;
    EXPECT_NEAR(high, r.high, 1e-9 * r.high) << r.k << "/" << r.n;
  }
}

}  // namespace
}  // namespace soilpen
