#include "soilpen/fit.hpp"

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

#include "soilpen/io.hpp"

namespace soilpen {

bool FreeConstant::valid() const {
  const bool bounds = std::isfinite(lower) && std::isfinite(upper) && lower < upper &&
                      std::isfinite(initial) && initial >= lower && initial <= upper;
  if (!bounds || name.empty()) return false;
  return logarithmic ? lower > 0 : (std::isfinite(scale) && scale > 0);
}

double FreeConstant::to_x(double value) const {
  return logarithmic ? std::log10(value) : value / scale;
}

double FreeConstant::from_x(double x) const {
  return logarithmic ? std::pow(10.0, x) : x * scale;
}

const char* to_string(GlobalMethod method) {
  switch (method) {
    case GlobalMethod::none:
      return "none";
    case GlobalMethod::direct_l:
      return "direct_l";
    case GlobalMethod::crs2_lm:
      return "crs2_lm";
    case GlobalMethod::mlsl_lds:
      return "mlsl_lds";
  }
  return "?";
}

GlobalMethod parse_global_method(std::string_view text) {
  for (GlobalMethod m : {GlobalMethod::none, GlobalMethod::direct_l, GlobalMethod::crs2_lm,
                         GlobalMethod::mlsl_lds}) {
    if (text == to_string(m)) return m;
  }
  throw std::invalid_argument(fmt::format(
      "global method: expected one of none, direct_l, crs2_lm, mlsl_lds, got '{}'", text));
}

const char* to_string(LocalMethod method) {
  switch (method) {
    case LocalMethod::bobyqa:
      return "bobyqa";
    case LocalMethod::cobyla:
      return "cobyla";
    case LocalMethod::neldermead:
      return "neldermead";
    case LocalMethod::sbplx:
      return "sbplx";
  }
  return "?";
}

LocalMethod parse_local_method(std::string_view text) {
  for (LocalMethod m :
       {LocalMethod::bobyqa, LocalMethod::cobyla, LocalMethod::neldermead, LocalMethod::sbplx}) {
    if (text == to_string(m)) return m;
  }
  throw std::invalid_argument(fmt::format(
      "local method: expected one of bobyqa, cobyla, neldermead, sbplx, got '{}'", text));
}

bool OptimizerOptions::valid() const {
  return global_evaluations >= 0 && local_evaluations >= 0 &&
         (global != GlobalMethod::none || local_evaluations > 0) &&
         (global == GlobalMethod::none || global_evaluations > 0) && local_xtol_rel >= 0 &&
         local_ftol_abs >= 0 && !std::isnan(stop_value);
}

bool LeastSquaresOptions::valid() const {
  return optimizer.valid() && jacobian_relative_step > 0 && jacobian_relative_step < 0.1 &&
         confidence > 0 && confidence < 1 && bootstrap_samples >= 0 &&
         (bootstrap_samples == 0 || bootstrap_local_evaluations > 0) && correlation_limit > 0 &&
         correlation_limit <= 1 && condition_limit > 1;
}

namespace {

nlopt::algorithm nlopt_algorithm(GlobalMethod method) {
  switch (method) {
    case GlobalMethod::direct_l:
      return nlopt::GN_DIRECT_L;
    case GlobalMethod::crs2_lm:
      return nlopt::GN_CRS2_LM;
    case GlobalMethod::mlsl_lds:
      return nlopt::G_MLSL_LDS;
    case GlobalMethod::none:
      break;
  }
  throw std::logic_error("no NLopt algorithm for GlobalMethod::none");
}

nlopt::algorithm nlopt_algorithm(LocalMethod method) {
  switch (method) {
    case LocalMethod::bobyqa:
      return nlopt::LN_BOBYQA;
    case LocalMethod::cobyla:
      return nlopt::LN_COBYLA;
    case LocalMethod::neldermead:
      return nlopt::LN_NELDERMEAD;
    case LocalMethod::sbplx:
      return nlopt::LN_SBPLX;
  }
  return nlopt::LN_BOBYQA;
}

std::string result_text(nlopt::result result) {
  return nlopt_result_to_string(static_cast<nlopt_result>(result));
}

std::string constants_text(const std::vector<FreeConstant>& constants,
                           const std::vector<double>& values) {
  std::string text;
  for (std::size_t j = 0; j < constants.size(); ++j) {
    text += fmt::format("{}{} = {:.8g}", j ? ", " : "", constants[j].name, values[j]);
  }
  return text;
}

/// The objective as NLopt sees it (scaled x), counting calls and keeping the best point;
/// a NumericalError or std::invalid_argument from the objective is kept and NLopt stopped,
/// to be rethrown by the caller with the constants it was thrown at. (Left to NLopt's C++
/// wrapper, an invalid_argument from the objective comes back as NLopt's own "nlopt invalid
/// argument", indistinguishable from a bad set-up: the S2-S6 cap fit with seeds 6 and 7.)
struct ScaledObjective {
  ScaledObjective(const std::vector<FreeConstant>& c, const Objective& f)
      : constants(&c), objective(&f) {}
  const std::vector<FreeConstant>* constants;
  const Objective* objective;
  int evaluations = 0;
  std::exception_ptr error;
  std::string error_at;
  double best_value = std::numeric_limits<double>::infinity();
  std::vector<double> best_x;

  std::vector<double> physical(const std::vector<double>& x) const {
    std::vector<double> values(x.size());
    for (std::size_t j = 0; j < x.size(); ++j) values[j] = (*constants)[j].from_x(x[j]);
    return values;
  }

  static double call(const std::vector<double>& x, std::vector<double>&, void* data) {
    auto* self = static_cast<ScaledObjective*>(data);
    ++self->evaluations;
    const std::vector<double> values = self->physical(x);
    double value = 0;
    try {
      value = (*self->objective)(values);
    } catch (const NumericalError&) {
      self->error = std::current_exception();
      self->error_at = constants_text(*self->constants, values);
      throw nlopt::forced_stop();
    } catch (const std::invalid_argument&) {
      self->error = std::current_exception();
      self->error_at = constants_text(*self->constants, values);
      throw nlopt::forced_stop();
    }
    // A non-finite objective is a model failure too: never optimised over silently.
    if (!std::isfinite(value)) {
      self->error = std::make_exception_ptr(
          NumericalError(fmt::format("the objective is not finite ({})", value)));
      self->error_at = constants_text(*self->constants, values);
      throw nlopt::forced_stop();
    }
    if (value < self->best_value) {
      self->best_value = value;
      self->best_x = x;
    }
    return value;
  }

  [[noreturn]] void rethrow() const {
    try {
      std::rethrow_exception(error);
    } catch (const NumericalError& e) {
      throw NumericalError(fmt::format("{} (in the fit objective at {})", e.what(), error_at));
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(
          fmt::format("the fit objective rejected its constants at {}: {}", error_at, e.what()));
    }
  }
};

/// One NLopt stage from x (updated to the stage's best point); returns the result text.
std::string run_stage(nlopt::opt& opt, ScaledObjective& objective, std::vector<double>& x) {
  double value = 0;
  nlopt::result result = nlopt::FAILURE;
  std::string text;
  try {
    result = opt.optimize(x, value);
    text = result_text(result);
  } catch (const nlopt::forced_stop&) {
    if (objective.error) objective.rethrow();
    text = "NLOPT_FORCED_STOP";
  } catch (const nlopt::roundoff_limited&) {
    text = "NLOPT_ROUNDOFF_LIMITED";
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("NLopt rejected the fit setup: ") + e.what());
  } catch (const std::runtime_error&) {
    text = "NLOPT_FAILURE";
  }
  if (objective.error) objective.rethrow();
  // The stage's best point, also when NLopt stopped with an error code.
  if (!objective.best_x.empty()) x = objective.best_x;
  return text;
}

void check_constants(const std::vector<FreeConstant>& constants) {
  if (constants.empty()) throw std::invalid_argument("a fit needs at least one free constant");
  for (const FreeConstant& c : constants) {
    if (!c.valid()) {
      throw std::invalid_argument(fmt::format(
          "free constant '{}': expected finite bounds lower < upper with the start inside "
          "(and a scale > 0, or lower > 0 when logarithmic), got start {}, bounds [{}, {}]",
          c.name, c.initial, c.lower, c.upper));
    }
  }
}

}  // namespace

OptimizationReport minimize(const std::vector<FreeConstant>& constants, const Objective& objective,
                            const OptimizerOptions& options) {
  check_constants(constants);
  if (!options.valid()) throw std::invalid_argument("OptimizerOptions: invalid");
  const auto p = static_cast<unsigned>(constants.size());
  std::vector<double> lower(p), upper(p), x(p);
  for (unsigned j = 0; j < p; ++j) {
    lower[j] = constants[j].to_x(constants[j].lower);
    upper[j] = constants[j].to_x(constants[j].upper);
    x[j] = std::clamp(constants[j].to_x(constants[j].initial), lower[j], upper[j]);
  }
  ScaledObjective scaled(constants, objective);
  const auto configure = [&](nlopt::opt& opt, int evaluations) {
    opt.set_lower_bounds(lower);
    opt.set_upper_bounds(upper);
    opt.set_min_objective(ScaledObjective::call, &scaled);
    opt.set_maxeval(evaluations);
    opt.set_stopval(options.stop_value);
  };

  OptimizationReport report;
  for (const FreeConstant& c : constants) report.names.push_back(c.name);
  if (options.global != GlobalMethod::none) {
    nlopt::srand(options.seed);
    nlopt::opt global(nlopt_algorithm(options.global), p);
    configure(global, options.global_evaluations);
    nlopt::opt sub(nlopt_algorithm(options.local), p);
    if (options.global == GlobalMethod::mlsl_lds) {
      sub.set_xtol_rel(std::max(options.local_xtol_rel, 1e-6));
      global.set_local_optimizer(sub);
    }
    report.global_result = run_stage(global, scaled, x);
    report.global_evaluations = scaled.evaluations;
  }
  if (options.local_evaluations > 0 && !(scaled.best_value <= options.stop_value)) {
    nlopt::opt local(nlopt_algorithm(options.local), p);
    configure(local, options.local_evaluations);
    local.set_xtol_rel(options.local_xtol_rel);
    if (options.local_ftol_abs > 0) local.set_ftol_abs(options.local_ftol_abs);
    report.local_result = run_stage(local, scaled, x);
    report.local_evaluations = scaled.evaluations - report.global_evaluations;
  }
  report.evaluations = scaled.evaluations;
  report.values = scaled.physical(x);
  report.objective = scaled.best_value;
  return report;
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

LeastSquaresReport fit_least_squares(const LeastSquaresProblem& problem,
                                     const LeastSquaresOptions& options) {
  check_constants(problem.constants);
  if (!options.valid()) throw std::invalid_argument("LeastSquaresOptions: invalid");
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
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(scaled_jacobian,
                                              Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd& singular = svd.singularValues();
  const double smax = singular(0);
  const double smin = singular(static_cast<Eigen::Index>(p) - 1);
  out.jacobian_condition = smin > 0 ? smax / smin : std::numeric_limits<double>::infinity();
  const bool singular_jacobian = !(out.jacobian_condition < options.condition_limit);
  // Leverages from the left singular vectors of the directions the data fix.
  out.leverage.assign(n, 0.0);
  for (Eigen::Index k = 0; k < static_cast<Eigen::Index>(p); ++k) {
    if (!(singular(k) * options.condition_limit > smax)) continue;
    for (std::size_t i = 0; i < n; ++i) {
      const double u = svd.matrixU()(static_cast<Eigen::Index>(i), k);
      out.leverage[i] += u * u;
    }
  }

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

  // Case-resampling bootstrap: the observations drawn with replacement (as counts), each
  // refit warm-started at the optimum with the local method alone.
  if (options.bootstrap_samples > 0) {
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
  return out;
}

}  // namespace soilpen
