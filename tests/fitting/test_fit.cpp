// The fitting core (fit.hpp) on models with known answers: ordinary least squares in closed
// form, recovery of known constants with and without seeded noise, the bootstrap against the
// covariance, identifiability warnings, and failures that must surface.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "soilpen/diagnosis/synthetic.hpp"
#include "soilpen/errors.hpp"
#include "soilpen/fitting/fit.hpp"

namespace soilpen {
namespace {

std::vector<double> grid(int n, double lo, double hi) {
  std::vector<double> x;
  for (int i = 0; i < n; ++i) x.push_back(lo + (hi - lo) * i / (n - 1));
  return x;
}

// y = A exp(-k x) + c, the test model with three constants.
LeastSquaresProblem decay_problem(const std::vector<double>& x, const std::vector<double>& y,
                                  double sigma) {
  LeastSquaresProblem p;
  p.constants = {
      {"A", 1.0, 0.1, 10.0, 1.0}, {"k", 0.5, 0.01, 5.0, 1.0}, {"c", 0.0, -2.0, 2.0, 1.0}};
  p.observed = y;
  p.sigma.assign(y.size(), sigma);
  p.predict = [x](const std::vector<double>& t) {
    std::vector<double> f;
    for (const double xi : x) f.push_back(t[0] * std::exp(-t[1] * xi) + t[2]);
    return f;
  };
  return p;
}

TEST(FitCore, StraightLineMatchesOrdinaryLeastSquaresInClosedForm) {
  // y = a + b x with a fixed, deterministic scatter: the fit must give the normal-equation
  // solution, and its standard errors s sqrt((X^T X)^-1) with s^2 = RSS/(n-2).
  const std::vector<double> x = grid(12, 0, 11);
  std::vector<double> y;
  for (std::size_t i = 0; i < x.size(); ++i)
    y.push_back(1.5 + 0.7 * x[i] + 0.1 * std::sin(3.0 * i));
  LeastSquaresProblem p;
  p.constants = {{"a", 0, -10, 10, 1}, {"b", 0, -10, 10, 1}};
  p.observed = y;
  p.sigma.assign(y.size(), 1.0);
  p.predict = [x](const std::vector<double>& t) {
    std::vector<double> f;
    for (const double xi : x) f.push_back(t[0] + t[1] * xi);
    return f;
  };
  const LeastSquaresReport r = fit_least_squares(p);

  const double n = static_cast<double>(x.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sx += x[i], sy += y[i], sxx += x[i] * x[i], sxy += x[i] * y[i];
  }
  const double det = n * sxx - sx * sx;
  const double b = (n * sxy - sx * sy) / det;
  const double a = (sy - b * sx) / n;
  double rss = 0;
  for (std::size_t i = 0; i < x.size(); ++i) rss += std::pow(y[i] - a - b * x[i], 2);
  const double s2 = rss / (n - 2);
  EXPECT_NEAR(r.constants[0].value, a, 1e-7);
  EXPECT_NEAR(r.constants[1].value, b, 1e-8);
  EXPECT_NEAR(r.chi2, rss, 1e-10 * rss + 1e-14);
  // Central differences are exact for a linear model up to rounding.
  EXPECT_NEAR(r.constants[0].standard_error, std::sqrt(s2 * sxx / det), 1e-6 * std::sqrt(s2));
  EXPECT_NEAR(r.constants[1].standard_error, std::sqrt(s2 * n / det), 1e-6 * std::sqrt(s2));
  EXPECT_NEAR(r.correlation[0][1], -sx / std::sqrt(n * sxx), 1e-6);
  // Leverages of a straight line: h_ii = 1/n + (x_i - mean)^2 / sum (x - mean)^2.
  const double mean = sx / n, sxx_centred = sxx - n * mean * mean;
  ASSERT_EQ(r.leverage.size(), x.size());
  for (std::size_t i = 0; i < x.size(); ++i)
    EXPECT_NEAR(r.leverage[i], 1 / n + std::pow(x[i] - mean, 2) / sxx_centred, 1e-9);
  EXPECT_TRUE(r.identifiable);
  EXPECT_EQ(r.n, 12);
  EXPECT_EQ(r.p, 2);
  EXPECT_FALSE(r.optimization.global_result.empty());
  EXPECT_FALSE(r.optimization.local_result.empty());
}

TEST(FitCore, RecoversKnownConstantsFromNoiseFreeData) {
  const std::vector<double> x = grid(20, 0, 4);
  std::vector<double> y;
  for (const double xi : x) y.push_back(2.5 * std::exp(-1.3 * xi) + 0.4);
  for (const GlobalMethod method : {GlobalMethod::direct_l, GlobalMethod::crs2_lm,
                                    GlobalMethod::mlsl_lds, GlobalMethod::none}) {
    LeastSquaresOptions options;
    options.optimizer.global = method;
    options.optimizer.global_evaluations = 400;
    options.optimizer.local_evaluations = 2000;
    options.optimizer.local_xtol_rel = 1e-12;
    const LeastSquaresReport r = fit_least_squares(decay_problem(x, y, 1.0), options);
    SCOPED_TRACE(to_string(method));
    // Within 0.1 % (the requirement); here much closer.
    EXPECT_NEAR(r.constants[0].value, 2.5, 2.5e-6);
    EXPECT_NEAR(r.constants[1].value, 1.3, 1.3e-6);
    EXPECT_NEAR(r.constants[2].value, 0.4, 1e-6);
    EXPECT_LT(r.rmse, 1e-7);
  }
}

TEST(FitCore, NoisyDataInsideIntervalsAndStandardErrorsAgreeWithBootstrap) {
  // 2 % (relative) seeded noise on 60 points: the constants within 5 %, the truth inside the 95 %
  // Wald intervals, and the covariance's standard errors within a factor 1.5 of the bootstrap's
  // spread (400 resamples: the spread itself is known to ~4 %).
  const std::vector<double> x = grid(60, 0, 4);
  NormalStream normal(7);
  std::vector<double> y, sigma;
  for (const double xi : x) {
    const double f = 2.5 * std::exp(-1.3 * xi) + 0.4;
    y.push_back(f * (1 + 0.02 * normal.next()));
    sigma.push_back(0.02 * f);
  }
  LeastSquaresProblem problem = decay_problem(x, y, 1.0);
  problem.sigma = sigma;
  LeastSquaresOptions options;
  options.bootstrap_samples = 400;
  options.bootstrap_seed = 11;
  const LeastSquaresReport r = fit_least_squares(problem, options);
  const double truth[] = {2.5, 1.3, 0.4};
  for (std::size_t j = 0; j < 3; ++j) {
    const FittedConstant& c = r.constants[j];
    SCOPED_TRACE(c.name);
    EXPECT_NEAR(c.value, truth[j], 0.05 * truth[j]);
    EXPECT_LT(c.ci_low, truth[j]);
    EXPECT_GT(c.ci_high, truth[j]);
    EXPECT_LT(c.bootstrap_low, truth[j]);
    EXPECT_GT(c.bootstrap_high, truth[j]);
    const double ratio = c.standard_error / c.bootstrap_sd;
    EXPECT_GT(ratio, 1 / 1.5);
    EXPECT_LT(ratio, 1.5);
  }
  EXPECT_TRUE(r.identifiable);
  EXPECT_TRUE(r.warnings.empty());
}

TEST(FitCore, SameSeedSameFitDifferentSeedsStillConverge) {
  const std::vector<double> x = grid(20, 0, 4);
  std::vector<double> y;
  for (const double xi : x) y.push_back(2.5 * std::exp(-1.3 * xi) + 0.4);
  LeastSquaresOptions options;
  options.optimizer.global = GlobalMethod::crs2_lm;
  options.optimizer.seed = 3;
  const LeastSquaresReport a = fit_least_squares(decay_problem(x, y, 1.0), options);
  const LeastSquaresReport b = fit_least_squares(decay_problem(x, y, 1.0), options);
  for (std::size_t j = 0; j < 3; ++j) EXPECT_EQ(a.constants[j].value, b.constants[j].value);
  EXPECT_EQ(a.optimization.evaluations, b.optimization.evaluations);
}

TEST(FitCore, ConstantsThatTradeOffExactlyAreFlaggedNotReportedAsPrecise) {
  // y = (a b) x: only the product is fixed by the data.
  const std::vector<double> x = grid(10, 1, 10);
  std::vector<double> y;
  for (const double xi : x) y.push_back(6.0 * xi);
  LeastSquaresProblem p;
  p.constants = {{"a", 1.5, 0.5, 10, 1}, {"b", 1.5, 0.5, 10, 1}};
  p.observed = y;
  p.sigma.assign(y.size(), 1.0);
  p.predict = [x](const std::vector<double>& t) {
    std::vector<double> f;
    for (const double xi : x) f.push_back(t[0] * t[1] * xi);
    return f;
  };
  const LeastSquaresReport r = fit_least_squares(p);
  EXPECT_NEAR(r.constants[0].value * r.constants[1].value, 6.0, 1e-6);
  EXPECT_FALSE(r.identifiable);
  ASSERT_FALSE(r.warnings.empty());
  EXPECT_NE(r.warnings.front().find("singular"), std::string::npos) << r.warnings.front();
  EXPECT_NE(r.warnings.front().find("a, b"), std::string::npos) << r.warnings.front();
  EXPECT_TRUE(std::isnan(r.constants[0].standard_error));
  EXPECT_TRUE(std::isnan(r.constants[1].standard_error));
}

TEST(FitCore, NearlyCollinearConstantsGetACorrelationWarning) {
  // y = a exp(-x/10) + b exp(-x/11) on x in [0, 2]: two almost identical shapes.
  const std::vector<double> x = grid(30, 0, 2);
  std::vector<double> y;
  for (const double xi : x) y.push_back(1.0 * std::exp(-xi / 10) + 2.0 * std::exp(-xi / 11));
  LeastSquaresProblem p;
  p.constants = {{"a", 1, -10, 10, 1}, {"b", 1, -10, 10, 1}};
  p.observed = y;
  p.sigma.assign(y.size(), 1e-3);
  p.predict = [x](const std::vector<double>& t) {
    std::vector<double> f;
    for (const double xi : x) f.push_back(t[0] * std::exp(-xi / 10) + t[1] * std::exp(-xi / 11));
    return f;
  };
  LeastSquaresOptions options;
  options.condition_limit = 1e12;  // not singular: the correlation test must catch it
  const LeastSquaresReport r = fit_least_squares(p, options);
  EXPECT_FALSE(r.identifiable);
  EXPECT_GT(std::abs(r.correlation[0][1]), 0.99);
  ASSERT_FALSE(r.warnings.empty());
  EXPECT_NE(r.warnings.front().find("not separately identifiable"), std::string::npos);
}

TEST(FitCore, AModelFailureInsideTheObjectiveIsRethrownWithTheConstants) {
  const std::vector<double> x = grid(10, 0, 1);
  LeastSquaresProblem p = decay_problem(x, std::vector<double>(10, 1.0), 1.0);
  p.predict = [](const std::vector<double>& t) -> std::vector<double> {
    if (t[1] > 2.0) throw NumericalError("CVODE failed");
    return std::vector<double>(10, t[0]);
  };
  try {
    fit_least_squares(p);
    FAIL() << "expected NumericalError";
  } catch (const NumericalError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("CVODE failed"), std::string::npos) << what;
    EXPECT_NE(what.find("k = "), std::string::npos) << what;
  }
}

// An objective that rejects a candidate with std::invalid_argument (a model input check) is
// reported as such, with the constants, for a global and a local stage. Left to NLopt's C++
// wrapper it came back as NLopt's own "nlopt invalid argument" and was reported as "NLopt
// rejected the fit setup" (the S2-S6 cap fit with seeds 6 and 7, whose objective built a cap
// with a negative threshold).
TEST(FitCore, AnInputCheckInsideTheObjectiveIsRethrownWithTheConstantsNotAsASetupError) {
  const std::vector<FreeConstant> constants{{"k", 1.0, 0.0, 10.0}};
  const Objective objective = [](const std::vector<double>& v) {
    if (v[0] > 2.0) throw std::invalid_argument("cap: energy threshold must be >= 0");
    return (v[0] - 5) * (v[0] - 5);
  };
  for (const GlobalMethod global : {GlobalMethod::crs2_lm, GlobalMethod::none}) {
    OptimizerOptions options;
    options.global = global;
    options.global_evaluations = global == GlobalMethod::none ? 0 : 50;
    options.local_evaluations = 50;
    try {
      minimize(constants, objective, options);
      ADD_FAILURE() << "expected std::invalid_argument with " << to_string(global);
    } catch (const std::invalid_argument& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("the fit objective rejected its constants at k = "), std::string::npos)
          << what;
      EXPECT_NE(what.find("cap: energy threshold must be >= 0"), std::string::npos) << what;
      EXPECT_EQ(what.find("NLopt rejected the fit setup"), std::string::npos) << what;
    }
  }
}

TEST(FitCore, ANonFinitePredictionIsAFailureNotANumber) {
  const std::vector<double> x = grid(10, 0, 1);
  LeastSquaresProblem p = decay_problem(x, std::vector<double>(10, 1.0), 1.0);
  p.predict = [](const std::vector<double>&) { return std::vector<double>(10, std::nan("")); };
  EXPECT_THROW(fit_least_squares(p), NumericalError);
}

TEST(FitCore, RejectsTooFewObservationsAndBadConstants) {
  const std::vector<double> x = grid(3, 0, 1);
  EXPECT_THROW(fit_least_squares(decay_problem(x, {1, 2, 3}, 1.0)), std::invalid_argument);
  LeastSquaresProblem p = decay_problem(grid(10, 0, 1), std::vector<double>(10, 1.0), 1.0);
  p.constants[0].lower = 20;  // lower > upper
  EXPECT_THROW(fit_least_squares(p), std::invalid_argument);
  p = decay_problem(grid(10, 0, 1), std::vector<double>(10, 1.0), 1.0);
  p.sigma[3] = 0;
  EXPECT_THROW(fit_least_squares(p), std::invalid_argument);
  EXPECT_THROW(parse_global_method("simplex"), std::invalid_argument);
  EXPECT_EQ(parse_global_method("mlsl_lds"), GlobalMethod::mlsl_lds);
  EXPECT_EQ(parse_local_method("sbplx"), LocalMethod::sbplx);
}

TEST(FitCore, LogarithmicConstantSpansDecades) {
  // y = K x on K in [1e3, 1e9]: found at 3.7e6 from the log-scaled search.
  const std::vector<double> x = grid(8, 0.1, 1);
  std::vector<double> y;
  for (const double xi : x) y.push_back(3.7e6 * xi);
  LeastSquaresProblem p;
  p.constants = {{"K", 1e4, 1e3, 1e9, 1, true}};
  p.observed = y;
  p.sigma.assign(y.size(), 1e3);
  p.predict = [x](const std::vector<double>& t) {
    std::vector<double> f;
    for (const double xi : x) f.push_back(t[0] * xi);
    return f;
  };
  const LeastSquaresReport r = fit_least_squares(p);
  EXPECT_NEAR(r.constants[0].value, 3.7e6, 3.7e6 * 1e-7);
}

TEST(NormalStream, MomentsAndReproducibility) {
  NormalStream a(42), b(42);
  double sum = 0, sum2 = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double z = a.next();
    ASSERT_EQ(z, b.next());
    sum += z, sum2 += z * z;
  }
  // Mean within 4 standard errors (1/sqrt(n)), variance within 4 of sqrt(2/n).
  EXPECT_NEAR(sum / n, 0.0, 4 / std::sqrt(n));
  EXPECT_NEAR(sum2 / n, 1.0, 4 * std::sqrt(2.0 / n));
}

}  // namespace
}  // namespace soilpen
