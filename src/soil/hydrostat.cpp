#include "soilpen/soil/hydrostat.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "soilpen/errors.hpp"
#include "soilpen/numerics/least_squares.hpp"

namespace soilpen {

bool HydrostatLaw::valid() const {
  return std::isfinite(initial_modulus_Pa) && initial_modulus_Pa > 0 &&
         std::isfinite(locking_strain) && locking_strain > 0 && std::isfinite(exponent) &&
         exponent > 0;
}

double HydrostatLaw::pressure(double strain) const {
  if (strain <= 0) return initial_modulus_Pa * strain;  // tension side: linear (not used)
  const double x = strain / locking_strain;
  if (x >= 1) return std::numeric_limits<double>::infinity();
  return initial_modulus_Pa * strain * std::pow(1 - x, -exponent);
}

double HydrostatLaw::tangent_modulus(double strain) const {
  if (strain <= 0) return initial_modulus_Pa;
  const double x = strain / locking_strain;
  if (x >= 1) return std::numeric_limits<double>::infinity();
  // d/de [K0 e (1-x)^-m] = K0 (1-x)^-m [1 + m x/(1-x)]
  return initial_modulus_Pa * std::pow(1 - x, -exponent) * (1 + exponent * x / (1 - x));
}

double HydrostatLaw::strain_at(double pressure_Pa) const {
  if (!(pressure_Pa >= 0)) throw std::invalid_argument("HydrostatLaw::strain_at: p < 0");
  if (pressure_Pa == 0) return 0;
  // p(e) is increasing from 0 to infinity on [0, e_lock): bisection in x = e/e_lock,
  // refined by Newton steps that stay inside the bracket.
  double lo = 0, hi = locking_strain;
  double e = std::min(pressure_Pa / initial_modulus_Pa, 0.5 * locking_strain);
  for (int it = 0; it < 200; ++it) {
    const double f = pressure(e) - pressure_Pa;
    if (f > 0)
      hi = e;
    else
      lo = e;
    const double step = f / tangent_modulus(e);
    double next = e - step;
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (std::abs(next - e) <= 1e-15 * locking_strain) return next;
    e = next;
  }
  return e;
}

HydrostatFit fit_hydrostat(const HydrostatCurve& curve) {
  const std::size_t n = curve.pressure_Pa.size();
  if (n < 2 || curve.ln_volume_ratio.size() != n)
    throw InputError(curve.source, 0, "", "a hydrostat of at least 2 points");
  if (!(curve.ln_volume_ratio.back() < 0 && curve.pressure_Pa.back() > 0))
    throw InputError(curve.source, 0, "", "a hydrostat with compression > 0");
  const LeastSquaresProblem problem = hydrostat_problem(curve);
  // Global stage (deterministic DIRECT-L) then a local polish (BOBYQA), through the fitting
  // core; `soilpen fit hydrostat` adds the uncertainties with fit_least_squares.
  OptimizerOptions options;
  options.global = GlobalMethod::direct_l;
  options.global_evaluations = 3000;
  options.local_evaluations = 20000;
  options.local_xtol_rel = 1e-12;
  options.local_ftol_abs = 1e-20;
  const OptimizationReport report = minimize(
      problem.constants,
      [&](const std::vector<double>& values) {
        // Near lock the pressures overflow: such a point is merely bad (1e30), not a
        // failure, so DIRECT keeps searching.
        const std::vector<double> p = problem.predict(values);
        double sum = 0;
        for (std::size_t i = 0; i < n; ++i) {
          const double r = (p[i] - problem.observed[i]) / problem.sigma[i];
          sum += r * r;
        }
        return std::isfinite(sum) ? sum : 1e30;
      },
      options);
  std::vector<double> strain(n), pressure(curve.pressure_Pa);
  for (std::size_t i = 0; i < n; ++i) strain[i] = -curve.ln_volume_ratio[i];
  const double max_strain = strain.back();

  HydrostatFit fit;
  fit.law = hydrostat_law_from(report.values);
  fit.evaluations = report.evaluations;
  fit.nlopt_result = report.local_result;
  double sum2 = 0, max_abs = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double r = fit.law.pressure(strain[i]) - pressure[i];
    sum2 += r * r;
    max_abs = std::max(max_abs, std::abs(r));
  }
  fit.rms_residual_Pa = std::sqrt(sum2 / static_cast<double>(n));
  fit.max_abs_residual_Pa = max_abs;
  fit.max_data_strain = max_strain;
  fit.modulus_at_max_data_Pa = fit.law.tangent_modulus(max_strain);
  return fit;
}

nlohmann::json hydrostat_fit_json(const HydrostatFit& fit) {
  return {{"initial_modulus_Pa", fit.law.initial_modulus_Pa},
          {"locking_strain", fit.law.locking_strain},
          {"exponent", fit.law.exponent},
          {"rms_residual_Pa", fit.rms_residual_Pa},
          {"max_abs_residual_Pa", fit.max_abs_residual_Pa},
          {"max_data_strain", fit.max_data_strain},
          {"modulus_at_max_data_Pa", fit.modulus_at_max_data_Pa},
          {"evaluations", fit.evaluations},
          {"nlopt_result", fit.nlopt_result}};
}

LeastSquaresProblem hydrostat_problem(const HydrostatCurve& curve) {
  const std::size_t n = curve.pressure_Pa.size();
  if (n < 2 || curve.ln_volume_ratio.size() != n)
    throw std::invalid_argument("hydrostat fit: a curve of at least 2 points");
  auto strain = std::make_shared<std::vector<double>>(n);
  LeastSquaresProblem problem;
  for (std::size_t i = 0; i < n; ++i) {
    (*strain)[i] = -curve.ln_volume_ratio[i];
    problem.observed.push_back(curve.pressure_Pa[i]);
  }
  const double max_strain = strain->back();
  const double max_pressure = problem.observed.back();
  if (!(max_strain > 0 && max_pressure > 0))
    throw std::invalid_argument("hydrostat fit: a curve with compression > 0");
  problem.sigma.assign(n, max_pressure);
  const double secant = max_pressure / max_strain;
  problem.constants = {
      {"initial_modulus_Pa", secant, secant * 1e-3, secant * 10, 1, true},
      {"locking_strain", 2 * max_strain, (1 + 1e-6) * max_strain, 20 * max_strain, max_strain},
      {"exponent", 1.0, 0.01, 20.0, 1.0},
  };
  problem.predict = [strain](const std::vector<double>& values) {
    const HydrostatLaw law = hydrostat_law_from(values);
    std::vector<double> p;
    p.reserve(strain->size());
    // The bounds keep the locking strain beyond the data, so every pressure is finite
    // (if huge near lock).
    for (const double e : *strain) p.push_back(law.pressure(e));
    return p;
  };
  return problem;
}

HydrostatLaw hydrostat_law_from(const std::vector<double>& constants) {
  HydrostatLaw law;
  law.initial_modulus_Pa = constants.at(0);
  law.locking_strain = constants.at(1);
  law.exponent = constants.at(2);
  return law;
}

}  // namespace soilpen
