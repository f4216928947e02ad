// Reliability methods against a limit state with a known answer: g(u) = beta - alpha.u with
// |alpha| = 1 is linear in standard normals, so P_f = Phi(-beta) exactly, the design point
// is beta alpha and FORM is exact. Also: Sobol indices of a linear function, thread-count
// independence, resumed = uninterrupted runs, solver failures listed, and the field-test
// evidence figures of docs/validation.md.
// The statistical checks use 3-standard-error (99.73 %) intervals, with seeds fixed before
// the results were seen: a 95 % interval misses 1 run in 20 by construction.
#include <gsl/gsl_cdf.h>
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <numeric>
#include <vector>

#include "soilpen/errors.hpp"
#include "soilpen/reliability/reliability.hpp"
#include "soilpen/reliability/uncertainty.hpp"

namespace soilpen {
namespace {

struct Linear {
  double beta;
  std::vector<double> alpha;  // unit vector
  std::shared_ptr<std::atomic<long>> calls = std::make_shared<std::atomic<long>>(0);
  double operator()(std::span<const double> u) const {
    ++*calls;
    double s = beta;
    for (std::size_t i = 0; i < u.size(); ++i) s -= alpha[i] * u[i];
    return s;
  }
  double exact() const { return gsl_cdf_ugaussian_P(-beta); }
};

Linear linear(double beta, int d) {
  Linear g{beta, std::vector<double>(d)};
  double norm = 0;
  for (int i = 0; i < d; ++i) norm += (i + 1.0) * (i + 1.0);
  for (int i = 0; i < d; ++i) g.alpha[i] = (i + 1.0) / std::sqrt(norm);
  return g;
}

TEST(ReliabilityForm, ExactOnALinearLimitState) {
  const Linear g = linear(3.5, 5);
  const FormResult r = form(5, g, ThreadEvaluator(1));
  ASSERT_TRUE(r.converged);
  EXPECT_NEAR(r.beta, 3.5, 1e-9);
  EXPECT_NEAR(r.p_failure, g.exact(), 1e-12);
  for (int i = 0; i < 5; ++i) {
    EXPECT_NEAR(r.design_point[i], 3.5 * g.alpha[i], 1e-9);
    EXPECT_NEAR(r.alpha[i], g.alpha[i], 1e-9);
  }
  EXPECT_EQ(r.model_calls, static_cast<std::uint64_t>(*g.calls));
  // The median in the failure domain: beta < 0.
  const FormResult neg = form(5, linear(-1.25, 5), ThreadEvaluator(1));
  EXPECT_NEAR(neg.beta, -1.25, 1e-9);
  EXPECT_NEAR(neg.p_failure, gsl_cdf_ugaussian_P(1.25), 1e-12);
}

TEST(ReliabilityMonteCarlo, ExactWithinItsIntervalAndStopsOnTheCov) {
  const Linear g = linear(1.5, 4);  // P_f = 0.0668
  MonteCarloOptions o;
  o.seed = 11;
  o.max_samples = 20000;
  o.confidence = 0.9973;
  const MonteCarloResult r = crude_monte_carlo(4, g, ThreadEvaluator(2), o);
  EXPECT_EQ(r.state.samples, 20000u);
  EXPECT_LE(r.ci_low, g.exact());
  EXPECT_GE(r.ci_high, g.exact());
  const double p = r.p_failure;
  EXPECT_DOUBLE_EQ(r.cov, std::sqrt((1 - p) / (20000 * p)));
  // Stopping rule: the first batch boundary with CoV <= 0.05 (needs ~5600 samples).
  o.target_cov = 0.05;
  o.max_samples = 1000000;
  const MonteCarloResult s = crude_monte_carlo(4, g, ThreadEvaluator(2), o);
  EXPECT_TRUE(s.reached_target_cov);
  EXPECT_LE(s.cov, 0.05);
  EXPECT_EQ(s.state.samples % o.batch, 0u);
  EXPECT_LT(s.state.samples, 12000u);
  EXPECT_LE(s.ci_low, g.exact());
  EXPECT_GE(s.ci_high, g.exact());
}

TEST(ReliabilityImportance, ExactWithinItsIntervalAtTheDesignPoint) {
  const Linear g = linear(4.0, 6);  // P_f = 3.17e-5
  const FormResult f = form(6, g, ThreadEvaluator(1));
  ImportanceOptions o;
  o.seed = 5;
  o.max_samples = 4000;
  const ImportanceResult r = importance_sampling(6, g, ThreadEvaluator(2), f.design_point, o);
  EXPECT_NEAR(r.p_failure, g.exact(), 3 * r.cov * r.p_failure);
  // The stated 95 % interval is p +- 1.96 se.
  EXPECT_NEAR(r.ci_high - r.p_failure, 1.959964 * r.cov * r.p_failure, 1e-6 * r.p_failure);
  // About half the points fail at the design point: CoV ~ 1/sqrt(N) * O(1).
  EXPECT_LT(r.cov, 0.05);
  EXPECT_GT(r.state.hits, 1500u);
}

TEST(ReliabilitySubset, ReachesOneInAMillionWithCovBelowPointThree) {
  const double beta = -gsl_cdf_ugaussian_Pinv(1e-6);  // 4.7534
  const Linear g = linear(beta, 10);
  SubsetOptions o;
  o.seed = 3;
  o.samples_per_level = 4000;
  const SubsetResult r = subset_simulation(10, g, ThreadEvaluator(2), o);
  ASSERT_TRUE(r.reached_failure_domain);
  EXPECT_LE(r.cov, 0.3);
  EXPECT_LE(r.model_calls, 200000u);
  EXPECT_EQ(r.model_calls, static_cast<std::uint64_t>(*g.calls));
  // Lognormal 3-sigma band: ln P within 3 sqrt(ln(1 + cov^2)) of ln 1e-6.
  EXPECT_LE(std::abs(std::log(r.p_failure / 1e-6)), 3 * std::sqrt(std::log1p(r.cov * r.cov)));
  EXPECT_LT(r.ci_low, r.p_failure);
  EXPECT_GT(r.ci_high, r.p_failure);
  EXPECT_GE(r.levels.size(), 6u);
  for (const SubsetLevel& level : r.levels) EXPECT_GT(level.conditional_probability, 0);
}

TEST(ReliabilitySobol, LinearFunctionIndicesAreTheSquaredWeights) {
  // g = 1 + u1 + 2 u2 + 3 u3: S_i = S_Ti = a_i^2 / 14, no interactions.
  auto g = [](std::span<const double> u) { return 1 + u[0] + 2 * u[1] + 3 * u[2]; };
  SobolOptions o;
  o.seed = 17;
  o.samples = 20000;
  const SobolResult r = sobol_indices(3, g, ThreadEvaluator(2), o);
  EXPECT_EQ(r.model_calls, 20000u * 5);
  EXPECT_NEAR(r.variance, 14.0, 14.0 * 0.03);
  const double exact[3] = {1 / 14.0, 4 / 14.0, 9 / 14.0};
  for (int i = 0; i < 3; ++i) {
    // Within 3 of its standard errors (99.7 %), and the errors are small.
    EXPECT_NEAR(r.first[i], exact[i], 3 * r.first_se[i]) << i;
    EXPECT_NEAR(r.total[i], exact[i], 3 * r.total_se[i]) << i;
    EXPECT_LT(r.first_se[i], 0.02);
    EXPECT_LT(r.total_se[i], 0.02);
  }
}

TEST(ReliabilityReproducibility, OneAndTwoThreadsGiveTheSameBits) {
  const Linear g = linear(2.0, 5);
  MonteCarloOptions mo;
  mo.seed = 99;
  mo.max_samples = 5000;
  const MonteCarloResult m1 = crude_monte_carlo(5, g, ThreadEvaluator(1), mo);
  const MonteCarloResult m2 = crude_monte_carlo(5, g, ThreadEvaluator(2), mo);
  EXPECT_EQ(m1.state.failures, m2.state.failures);
  EXPECT_EQ(m1.p_failure, m2.p_failure);
  const FormResult f = form(5, g, ThreadEvaluator(1));
  ImportanceOptions io;
  io.max_samples = 3000;
  const ImportanceResult i1 = importance_sampling(5, g, ThreadEvaluator(1), f.design_point, io);
  const ImportanceResult i2 = importance_sampling(5, g, ThreadEvaluator(2), f.design_point, io);
  EXPECT_EQ(i1.state.sum_w, i2.state.sum_w);
  EXPECT_EQ(i1.state.sum_w2, i2.state.sum_w2);
  SubsetOptions so;
  so.samples_per_level = 1000;
  const SubsetResult s1 = subset_simulation(5, g, ThreadEvaluator(1), so);
  const SubsetResult s2 = subset_simulation(5, g, ThreadEvaluator(2), so);
  EXPECT_EQ(s1.p_failure, s2.p_failure);
  EXPECT_EQ(s1.cov, s2.cov);
  EXPECT_EQ(s1.model_calls, s2.model_calls);
}

TEST(ReliabilityReproducibility, ResumedRunEqualsUninterruptedRun) {
  const Linear g = linear(1.0, 3);
  MonteCarloOptions o;
  o.seed = 4;
  o.max_samples = 8192;
  const MonteCarloResult whole = crude_monte_carlo(3, g, ThreadEvaluator(2), o);
  MonteCarloOptions half = o;
  half.max_samples = 4096;
  const MonteCarloResult first = crude_monte_carlo(3, g, ThreadEvaluator(1), half);
  const MonteCarloResult rest = crude_monte_carlo(3, g, ThreadEvaluator(2), o, &first.state);
  EXPECT_EQ(rest.state.samples, whole.state.samples);
  EXPECT_EQ(rest.state.failures, whole.state.failures);
  EXPECT_EQ(rest.p_failure, whole.p_failure);
  EXPECT_EQ(rest.model_calls, 4096u);

  const FormResult f = form(3, linear(3.0, 3), ThreadEvaluator(1));
  ImportanceOptions io;
  io.max_samples = 3000;
  io.batch = 500;
  const ImportanceResult iw =
      importance_sampling(3, linear(3.0, 3), ThreadEvaluator(2), f.design_point, io);
  ImportanceOptions ih = io;
  ih.max_samples = 1500;
  const ImportanceResult i1 =
      importance_sampling(3, linear(3.0, 3), ThreadEvaluator(1), f.design_point, ih);
  const ImportanceResult i2 =
      importance_sampling(3, linear(3.0, 3), ThreadEvaluator(2), f.design_point, io, &i1.state);
  EXPECT_EQ(i2.state.sum_w, iw.state.sum_w);
  EXPECT_EQ(i2.p_failure, iw.p_failure);
  EXPECT_EQ(i2.cov, iw.cov);
}

TEST(ReliabilityFailures, SolverFailuresAreCountedAndListedWithTheirInputs) {
  // Fails (throws) where u0 > 2: P(U0 > 2) = 0.02275; those count as failures of g.
  auto g = [](std::span<const double> u) {
    if (u[0] > 2) throw NumericalError("synthetic failure");
    return 10.0;
  };
  MonteCarloOptions o;
  o.seed = 8;
  o.max_samples = 4000;
  const MonteCarloResult r = crude_monte_carlo(2, g, ThreadEvaluator(2), o);
  const PhiloxStream stream(8, 0);  // the Monte Carlo stream
  std::uint64_t expected = 0;
  std::vector<double> u(2);
  for (std::uint64_t i = 0; i < 4000; ++i) {
    stream.normals(i, u);
    if (u[0] > 2) ++expected;
  }
  ASSERT_GT(expected, 50u);
  EXPECT_EQ(r.state.failures, expected);
  ASSERT_EQ(r.state.solver_failures.size(), expected);
  for (const SolverFailure& f : r.state.solver_failures) {
    stream.normals(f.index, u);
    EXPECT_EQ(f.u, u);
    EXPECT_GT(f.u[0], 2);
    EXPECT_EQ(f.message, "synthetic failure");
  }
  EXPECT_THROW(form(
                   2, [](std::span<const double>) -> double { throw NumericalError("x"); },
                   ThreadEvaluator(1)),
               NumericalError);
}

TEST(ReliabilityEvidence, FieldRecordFiguresMatchTheReference) {
  EvidenceOptions o;
  o.successes = 100;
  o.trials = 100;
  o.prior_weight = 0;  // uniform prior: Beta(101, 1)
  const EvidenceResult e = combine_evidence(0.03, o);
  EXPECT_NEAR(e.reliability_lower_bound, 0.97049, 5e-6);  // 0.05^(1/100)
  EXPECT_NEAR(e.reliability_lower_bound, std::pow(0.05, 0.01), 1e-12);
  EXPECT_DOUBLE_EQ(e.posterior_a, 101);
  EXPECT_DOUBLE_EQ(e.posterior_b, 1);
  EXPECT_NEAR(e.posterior_lower_bound, 0.97077, 5e-6);
  EXPECT_NEAR(e.record_probability, 0.048, 5e-4);             // (1 - 0.03)^100
  EXPECT_TRUE(e.contradicts_model);                           // below 5 %
  EXPECT_FALSE(combine_evidence(0.01, o).contradicts_model);  // 0.366
  EXPECT_NEAR(combine_evidence(0.05, o).record_probability, 0.006, 5e-4);
  EXPECT_TRUE(combine_evidence(0.05, o).contradicts_model);
  o.confidence = 0.90;
  EXPECT_NEAR(combine_evidence(0.03, o).reliability_lower_bound, 0.97724, 5e-6);
  o.confidence = 0.99;
  EXPECT_NEAR(combine_evidence(0.03, o).reliability_lower_bound, 0.95499, 5e-6);
  // R >= 0.99 at 95 % needs 299 successes in a row: 298 is not enough.
  o.confidence = 0.95;
  o.successes = o.trials = 299;
  EXPECT_GE(combine_evidence(0, o).reliability_lower_bound, 0.99);
  o.successes = o.trials = 298;
  EXPECT_LT(combine_evidence(0, o).reliability_lower_bound, 0.99);
  // The model as prior: n0 pseudo-trials at the model's reliability.
  o.successes = o.trials = 100;
  o.prior_weight = 50;
  const EvidenceResult m = combine_evidence(0.1, o);
  EXPECT_DOUBLE_EQ(m.prior_a, 1 + 45);
  EXPECT_DOUBLE_EQ(m.prior_b, 1 + 5);
  EXPECT_DOUBLE_EQ(m.posterior_mean, 146.0 / 152.0);
  EXPECT_THROW(combine_evidence(1.5, o), std::invalid_argument);
  o.successes = 101;
  EXPECT_THROW(combine_evidence(0.1, o), std::invalid_argument);
}

}  // namespace
}  // namespace soilpen
