// Weighted least squares with uncertainties (least_squares.hpp).
#include "soilpen/numerics/least_squares.hpp"

#include <fmt/format.h>
#include <gsl/gsl_cdf.h>
#include <gsl/gsl_statistics_double.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <nlopt.hpp>
#include <random>
#include <stdexcept>

#include "numerics/option_check.hpp"
#include "soilpen/errors.hpp"

namespace soilpen {

void LeastSquaresOptions::validate() const {
  optimizer.validate();
  constexpr std::string_view type = "LeastSquaresOptions";
  detail::require_option(jacobian_relative_step > 0 && jacobian_relative_step < 0.1, type,
                         "jacobian_relative_step", jacobian_relative_step, "in (0, 0.1)");
  detail::require_option(confidence > 0 && confidence < 1, type, "confidence", confidence,
                         "in (0, 1)");
  detail::require_option(bootstrap_samples >= 0, type, "bootstrap_samples", bootstrap_samples,
                         ">= 0");
  detail::require_option(bootstrap_samples == 0 || bootstrap_local_evaluations > 0, type,
                         "bootstrap_local_evaluations", bootstrap_local_evaluations,
                         "> 0 when bootstrap_samples > 0");
  detail::require_option(correlation_limit > 0 && correlation_limit <= 1, type, "correlation_limit",
                         correlation_limit, "in (0, 1]");
  detail::require_option(condition_limit > 1, type, "condition_limit", condition_limit, "> 1");
}

bool LeastSquaresOptions::valid() const {
  return detail::valid_options(*this);
}

namespace {

double weighted_chi2(const std::vector<double>& predicted, const LeastSquaresProblem& problem,
                     const std::vector<double>* counts) {
  if (predicted.size() != problem.observed.size()) {
    throw NumericalError(fmt::format("the model gave {} predictions for {} observations",
                                     predicted.size(), problem.observed.size()));
  }
  double chi2 = 0;
  for (std::size_t i = 0; i < predicted.size(); ++i) {
    const double r = (predicted[i] - problem.observed[i]) / problem.sigma[i];
    chi2 += (counts ? (*counts)[i] : 1.0) * r * r;
  }
  return chi2;
}

std::vector<double> checked_predictions(const LeastSquaresProblem& problem,
                                        const std::vector<double>& constants) {
  std::vector<double> predicted = problem.predict(constants);
  for (std::size_t i = 0; i < predicted.size(); ++i) {
    if (!std::isfinite(predicted[i])) {
      throw NumericalError(fmt::format("the model's prediction {} is not finite ({}) at {}", i,
                                       predicted[i], constants_text(problem.constants, constants)));
    }
  }
  return predicted;
}

}  // namespace

double weighted_sum_of_squares(const LeastSquaresProblem& problem,
                               const std::vector<double>& constants) {
  return weighted_chi2(checked_predictions(problem, constants), problem, nullptr);
}

namespace {

// The problem's shape and data; throws std::invalid_argument for a malformed one.
void check_problem(const LeastSquaresProblem& problem) {
  const std::size_t n = problem.observed.size();
  const std::size_t p = problem.constants.size();
  if (!problem.predict) throw std::invalid_argument("least squares: no model");
  if (problem.sigma.size() != n) {
    throw std::invalid_argument(
        fmt::format("least squares: {} sigmas for {} observations", problem.sigma.size(), n));
  }
  if (n <= p) {
    throw std::invalid_argument(fmt::format(
        "least squares: {} observations for {} free constants; need more observations than "
        "free constants",
        n, p));
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(problem.observed[i]) || !(problem.sigma[i] > 0) ||
        !std::isfinite(problem.sigma[i])) {
      throw std::invalid_argument(
          fmt::format("least squares: observation {} needs a finite value and sigma > 0", i));
    }
  }
}

// The Jacobian of the weighted residuals at the optimum and the SVD of its columns scaled by
// each constant's scale.
struct WeightedJacobian {
  Eigen::MatrixXd jacobian;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd;
};

// Sets the condition number and the leverages of `out`.
WeightedJacobian weighted_jacobian(const LeastSquaresProblem& problem,
                                   const LeastSquaresOptions& options,
                                   const std::vector<double>& theta, LeastSquaresReport& out) {
  const std::size_t n = problem.observed.size();
  const std::size_t p = problem.constants.size();
  // Jacobian of the weighted residuals by central differences (one-sided at a bound).
  Eigen::MatrixXd jacobian(n, p);
  Eigen::VectorXd column_scale(p);
  for (std::size_t j = 0; j < p; ++j) {
    const FreeConstant& c = problem.constants[j];
    const double magnitude =
        c.logarithmic ? std::abs(theta[j]) : std::max(std::abs(theta[j]), c.scale);
    const double h = options.jacobian_relative_step * magnitude;
    std::vector<double> plus = theta, minus = theta;
    plus[j] = std::min(theta[j] + h, c.upper);
    minus[j] = std::max(theta[j] - h, c.lower);
    const std::vector<double> f_plus = checked_predictions(problem, plus);
    const std::vector<double> f_minus = checked_predictions(problem, minus);
    for (std::size_t i = 0; i < n; ++i) {
      jacobian(i, j) = (f_plus[i] - f_minus[i]) / ((plus[j] - minus[j]) * problem.sigma[i]);
    }
    column_scale(j) = c.logarithmic ? std::abs(theta[j]) : c.scale;
  }
  const Eigen::MatrixXd scaled_jacobian = jacobian * column_scale.asDiagonal();
  WeightedJacobian result{
      jacobian, Eigen::JacobiSVD<Eigen::MatrixXd>(scaled_jacobian,
                                                  Eigen::ComputeThinU | Eigen::ComputeThinV)};
  const Eigen::JacobiSVD<Eigen::MatrixXd>& svd = result.svd;
  const Eigen::VectorXd& singular = svd.singularValues();
  const double smax = singular(0);
  const double smin = singular(static_cast<Eigen::Index>(p) - 1);
  out.jacobian_condition = smin > 0 ? smax / smin : std::numeric_limits<double>::infinity();
  // Leverages from the left singular vectors of the directions the data fix.
  out.leverage.assign(n, 0.0);
  for (Eigen::Index k = 0; k < static_cast<Eigen::Index>(p); ++k) {
    if (!(singular(k) * options.condition_limit > smax)) continue;
    for (std::size_t i = 0; i < n; ++i) {
      const double u = svd.matrixU()(static_cast<Eigen::Index>(i), k);
      out.leverage[i] += u * u;
    }
  }
  return result;
}

// Covariance s^2 (J^T J)^-1 and correlations, or the warning of a singular Jacobian; the
// identifiability warnings. Returns the t quantile of the intervals.
double covariance_and_identifiability(const LeastSquaresProblem& problem,
                                      const LeastSquaresOptions& options,
                                      const WeightedJacobian& weighted, LeastSquaresReport& out) {
  const std::size_t n = problem.observed.size();
  const std::size_t p = problem.constants.size();
  const Eigen::MatrixXd& jacobian = weighted.jacobian;
  const auto& svd = weighted.svd;
  const bool singular_jacobian = !(out.jacobian_condition < options.condition_limit);
  const double dof = static_cast<double>(n - p);
  const double s2 = out.chi2 / dof;
  const double t = gsl_cdf_tdist_Pinv(0.5 * (1 + options.confidence), dof);
  Eigen::MatrixXd covariance =
      Eigen::MatrixXd::Constant(static_cast<Eigen::Index>(p), static_cast<Eigen::Index>(p),
                                std::numeric_limits<double>::quiet_NaN());
  if (singular_jacobian) {
    out.identifiable = false;
    // The direction the data do not fix: the right singular vector of the smallest value.
    const Eigen::VectorXd null_direction = svd.matrixV().col(static_cast<Eigen::Index>(p) - 1);
    std::vector<std::string> involved;
    for (std::size_t j = 0; j < p; ++j) {
      if (std::abs(null_direction(static_cast<Eigen::Index>(j))) > 0.1)
        involved.push_back(problem.constants[j].name);
    }
    std::string names;
    for (std::size_t k = 0; k < involved.size(); ++k) names += (k ? ", " : "") + involved[k];
    out.warnings.push_back(fmt::format(
        "the Jacobian is singular (condition number {:.3g} > {:.3g}): the data do not fix {} "
        "separately; no standard errors are given",
        out.jacobian_condition, options.condition_limit, names));
  } else {
    const Eigen::MatrixXd information = jacobian.transpose() * jacobian;
    covariance = s2 * information.inverse();
  }

  out.covariance.assign(p, std::vector<double>(p));
  out.correlation.assign(p, std::vector<double>(p));
  for (std::size_t j = 0; j < p; ++j) {
    for (std::size_t k = 0; k < p; ++k) {
      const auto J = static_cast<Eigen::Index>(j), K = static_cast<Eigen::Index>(k);
      out.covariance[j][k] = covariance(J, K);
      out.correlation[j][k] = covariance(J, K) / std::sqrt(covariance(J, J) * covariance(K, K));
    }
  }
  if (!singular_jacobian) {
    for (std::size_t j = 0; j < p; ++j) {
      for (std::size_t k = j + 1; k < p; ++k) {
        if (std::abs(out.correlation[j][k]) > options.correlation_limit) {
          out.identifiable = false;
          out.warnings.push_back(fmt::format(
              "{} and {} are not separately identifiable: correlation {:.4f} (|r| > {})",
              problem.constants[j].name, problem.constants[k].name, out.correlation[j][k],
              options.correlation_limit));
        }
      }
    }
  }
  return t;
}

// The fitted constants with their Wald intervals and bound warnings.
void fitted_constants(const LeastSquaresProblem& problem, const std::vector<double>& theta,
                      double t, LeastSquaresReport& out) {
  const std::size_t p = problem.constants.size();
  for (std::size_t j = 0; j < p; ++j) {
    const FreeConstant& c = problem.constants[j];
    FittedConstant f;
    f.name = c.name;
    f.value = theta[j];
    f.lower_bound = c.lower;
    f.upper_bound = c.upper;
    f.standard_error = std::sqrt(out.covariance[j][j]);
    f.ci_low = f.value - t * f.standard_error;
    f.ci_high = f.value + t * f.standard_error;
    const double tolerance = 1e-9 * (c.upper - c.lower);
    f.at_bound = theta[j] - c.lower <= tolerance || c.upper - theta[j] <= tolerance;
    if (f.at_bound) {
      out.warnings.push_back(fmt::format(
          "{} = {:.6g} sits on a bound of [{:.6g}, {:.6g}]: its Wald interval is only indicative",
          c.name, f.value, c.lower, c.upper));
    }
    out.constants.push_back(f);
  }
}

// Case-resampling bootstrap: the observations drawn with replacement (as counts), each
// refit warm-started at the optimum with the local method alone.
void bootstrap(const LeastSquaresProblem& problem, const LeastSquaresOptions& options,
               const std::vector<double>& theta, LeastSquaresReport& out) {
  const std::size_t n = problem.observed.size();
  const std::size_t p = problem.constants.size();
  out.bootstrap_samples = options.bootstrap_samples;
  out.bootstrap_seed = options.bootstrap_seed;
  // mt19937_64's output sequence is fixed by the C++ standard (unlike std:: distributions),
  // so the draws below are the same with every standard library.
  std::mt19937_64 engine(options.bootstrap_seed);
  std::vector<std::vector<double>> draws(p);
  OptimizerOptions refit = options.optimizer;
  refit.global = GlobalMethod::none;
  refit.local_evaluations = options.bootstrap_local_evaluations;
  std::vector<FreeConstant> warm = problem.constants;
  for (std::size_t j = 0; j < p; ++j) warm[j].initial = theta[j];
  std::vector<double> counts(n);
  for (int b = 0; b < options.bootstrap_samples; ++b) {
    std::fill(counts.begin(), counts.end(), 0.0);
    for (std::size_t i = 0; i < n; ++i) counts[engine() % n] += 1;
    const Objective resampled = [&](const std::vector<double>& values) {
      return weighted_chi2(checked_predictions(problem, values), problem, &counts);
    };
    const OptimizationReport r = minimize(warm, resampled, refit);
    for (std::size_t j = 0; j < p; ++j) draws[j].push_back(r.values[j]);
  }
  const double tail = 0.5 * (1 - options.confidence);
  for (std::size_t j = 0; j < p; ++j) {
    std::vector<double>& d = draws[j];
    std::sort(d.begin(), d.end());
    FittedConstant& f = out.constants[j];
    f.bootstrap_sd = d.size() > 1 ? gsl_stats_sd(d.data(), 1, d.size()) : 0.0;
    f.bootstrap_low = gsl_stats_quantile_from_sorted_data(d.data(), 1, d.size(), tail);
    f.bootstrap_high = gsl_stats_quantile_from_sorted_data(d.data(), 1, d.size(), 1 - tail);
  }
}

}  // namespace

LeastSquaresReport fit_least_squares(const LeastSquaresProblem& problem,
                                     const LeastSquaresOptions& options) {
  check_constants(problem.constants);
  options.validate();
  check_problem(problem);
  const std::size_t n = problem.observed.size();
  const std::size_t p = problem.constants.size();
  const Objective chi2 = [&](const std::vector<double>& theta) {
    return weighted_sum_of_squares(problem, theta);
  };
  LeastSquaresReport out;
  out.optimization = minimize(problem.constants, chi2, options.optimizer);
  const std::vector<double>& theta = out.optimization.values;
  out.n = static_cast<int>(n);
  out.p = static_cast<int>(p);
  out.predicted = checked_predictions(problem, theta);
  out.chi2 = weighted_chi2(out.predicted, problem, nullptr);
  double sum2 = 0;
  for (std::size_t i = 0; i < n; ++i) {
    out.residuals.push_back(out.predicted[i] - problem.observed[i]);
    sum2 += out.residuals.back() * out.residuals.back();
  }
  out.rmse = std::sqrt(sum2 / static_cast<double>(n));

  const WeightedJacobian weighted = weighted_jacobian(problem, options, theta, out);
  const double t = covariance_and_identifiability(problem, options, weighted, out);
  fitted_constants(problem, theta, t, out);
  if (options.bootstrap_samples > 0) bootstrap(problem, options, theta, out);
  return out;
}

}  // namespace soilpen
