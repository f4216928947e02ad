// Bounded minimisation over NLopt (optimize.hpp).
#include "soilpen/numerics/optimize.hpp"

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

void OptimizerOptions::validate() const {
  constexpr std::string_view type = "OptimizerOptions";
  detail::require_option(global_evaluations >= 0, type, "global_evaluations", global_evaluations,
                         ">= 0");
  detail::require_option(global == GlobalMethod::none || global_evaluations > 0, type,
                         "global_evaluations", global_evaluations,
                         "> 0 with a global method (or global = none)");
  detail::require_option(local_evaluations >= 0, type, "local_evaluations", local_evaluations,
                         ">= 0");
  detail::require_option(global != GlobalMethod::none || local_evaluations > 0, type,
                         "local_evaluations", local_evaluations,
                         "> 0 without a global method (global = none)");
  detail::require_option(local_xtol_rel >= 0, type, "local_xtol_rel", local_xtol_rel, ">= 0");
  detail::require_option(local_ftol_abs >= 0, type, "local_ftol_abs", local_ftol_abs, ">= 0");
  detail::require_option(!std::isnan(stop_value), type, "stop_value", stop_value,
                         "a number (-inf: never stop early)");
}

bool OptimizerOptions::valid() const {
  return detail::valid_options(*this);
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

}  // namespace

std::string constants_text(const std::vector<FreeConstant>& constants,
                           const std::vector<double>& values) {
  std::string text;
  for (std::size_t j = 0; j < constants.size(); ++j) {
    text += fmt::format("{}{} = {:.8g}", j ? ", " : "", constants[j].name, values[j]);
  }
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

OptimizationReport minimize(const std::vector<FreeConstant>& constants, const Objective& objective,
                            const OptimizerOptions& options) {
  check_constants(constants);
  options.validate();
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

}  // namespace soilpen
