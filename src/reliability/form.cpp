// FORM by improved HL-RF (reliability.hpp).
#include <gsl/gsl_cdf.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "methods_detail.hpp"
#include "soilpen/errors.hpp"
#include "soilpen/reliability/reliability.hpp"

namespace soilpen {

using namespace reliability_detail;

// ---------------------------------------------------------------------------------------
// FORM
// ---------------------------------------------------------------------------------------

void FormOptions::validate() const {
  check_option(gradient_step > 0 && std::isfinite(gradient_step), "FormOptions.gradient_step",
               "a finite step > 0 in u", gradient_step);
  check_option(max_iterations > 0, "FormOptions.max_iterations", "> 0", max_iterations);
  check_option(tolerance_u > 0, "FormOptions.tolerance_u", "> 0", tolerance_u);
  check_option(tolerance_g > 0, "FormOptions.tolerance_g", "> 0", tolerance_g);
}

bool FormOptions::valid() const { return valid_options(*this); }

FormResult form(int d, const LimitStateFunction& g, const Evaluator& evaluator,
                const FormOptions& options) {
  options.validate();
  if (d < 1) throw std::invalid_argument("form: dimension must be >= 1");
  FormResult r;
  const double h = options.gradient_step;
  auto require = [](const Evaluation& e, std::span<const double> u) {
    if (!e.ok()) {
      std::string where;
      for (double x : u) where += (where.empty() ? "" : ", ") + std::to_string(x);
      throw NumericalError("FORM: the limit state failed at u = (" + where + "): " + e.error);
    }
    return e.g;
  };
  // g at u and the central-difference gradient: one batch of 2d + 1 points.
  auto value_and_gradient = [&](const std::vector<double>& u, std::vector<double>& grad) {
    const auto values = evaluator.evaluate(
        2 * d + 1, d,
        [&](std::uint64_t i, std::span<double> p) {
          std::copy(u.begin(), u.end(), p.begin());
          if (i > 0) p[(i - 1) / 2] += (i % 2 == 1 ? h : -h);
        },
        g);
    r.model_calls += 2 * d + 1;
    std::vector<double> p(u);
    for (int k = 0; k < d; ++k) {
      p[k] = u[k] + h;
      const double plus = require(values[1 + 2 * k], p);
      p[k] = u[k] - h;
      const double minus = require(values[2 + 2 * k], p);
      p[k] = u[k];
      grad[k] = (plus - minus) / (2 * h);
    }
    return require(values[0], u);
  };
  auto value = [&](const std::vector<double>& u) {
    const auto values = evaluator.evaluate(
        1, d, [&](std::uint64_t, std::span<double> p) { std::copy(u.begin(), u.end(), p.begin()); },
        g);
    ++r.model_calls;
    return require(values[0], u);
  };

  std::vector<double> u(d, 0.0), grad(d);
  double gu = value_and_gradient(u, grad);
  r.g_at_origin = gu;
  const double g_scale = std::max(std::abs(gu), 1e-300);
  for (r.iterations = 1; r.iterations <= options.max_iterations; ++r.iterations) {
    const double gg = dot(grad, grad);
    if (!(gg > 0)) throw NumericalError("FORM: the gradient of the limit state vanishes");
    // HL-RF: u_new = [(grad.u - g)/|grad|^2] grad; search direction d = u_new - u.
    const double factor = (dot(grad, u) - gu) / gg;
    std::vector<double> target(d), dir(d);
    for (int k = 0; k < d; ++k) {
      target[k] = factor * grad[k];
      dir[k] = target[k] - u[k];
    }
    // Armijo on the merit m = |u|^2/2 + c |g|, c > |u|/|grad| (Zhang & Der Kiureghian).
    const double norm_grad = std::sqrt(gg);
    const double c = 2 * std::sqrt(dot(u, u)) / norm_grad + 10;
    auto merit = [&](const std::vector<double>& x, double gx) {
      return 0.5 * dot(x, x) + c * std::abs(gx);
    };
    const double m0 = merit(u, gu);
    // Directional derivative of the merit along dir (g' = grad.dir).
    const double slope = dot(u, dir) + c * (gu >= 0 ? 1 : -1) * dot(grad, dir);
    double step = 1;
    std::vector<double> trial(d);
    double g_trial = 0;
    for (int ls = 0; ls < 20; ++ls) {
      for (int k = 0; k < d; ++k) trial[k] = u[k] + step * dir[k];
      g_trial = value(trial);
      if (merit(trial, g_trial) <= m0 + 0.5 * step * std::min(slope, 0.0) || step < 1e-6) break;
      step *= 0.5;
    }
    double change = 0;
    for (int k = 0; k < d; ++k) change += (trial[k] - u[k]) * (trial[k] - u[k]);
    u = trial;
    gu = value_and_gradient(u, grad);
    if (std::sqrt(change) <= options.tolerance_u && std::abs(gu) <= options.tolerance_g * g_scale) {
      r.converged = true;
      break;
    }
  }
  r.iterations = std::min(r.iterations, options.max_iterations);
  r.design_point = u;
  r.g_at_design_point = gu;
  const double norm_grad = std::sqrt(dot(grad, grad));
  r.alpha.resize(d);
  for (int k = 0; k < d; ++k) r.alpha[k] = -grad[k] / norm_grad;
  r.beta = std::sqrt(dot(u, u));
  if (r.g_at_origin < 0) r.beta = -r.beta;  // the median point fails: beta < 0
  r.p_failure = gsl_cdf_ugaussian_P(-r.beta);
  return r;
}

}  // namespace soilpen
