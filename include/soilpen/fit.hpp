// The fitting core: bounded minimisation over NLopt (a global stage polished by a local
// one, seeded, with evaluation budgets) and, on top of it, weighted least squares with
// uncertainties:
//   chi2(theta) = sum_i w_i ((f_i(theta) - y_i) / sigma_i)^2       (w_i = 1; bootstrap counts)
//   Cov(theta)  = s^2 (J^T J)^-1,  s^2 = chi2 / (n - p),  J_ij = d r_i / d theta_j
// (J by central differences at the optimum; Eigen's SVD), standard errors sqrt(diag Cov),
// Wald intervals theta +- t_{n-p} se (GSL's t quantile), and a case-resampling bootstrap
// (seeded, each refit warm-started at the optimum with the local method) with percentile
// intervals. Two constants are reported as not identifiable when |correlation| exceeds a
// limit or the (column-scaled) Jacobian is numerically singular. Bates & Watts (1988),
// Nonlinear Regression Analysis, ch. 2; Efron & Tibshirani (1993), ch. 6 and 13.
//
// The objective and the model are plain functions of the constants (physical units), so
// every target - hydrostat, penetration depths, force histories, the cap - goes through the
// same code. A model failure (NumericalError) inside the objective stops the optimiser and
// is rethrown with the constants at which it happened; it is never turned into a number.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "soilpen/hydrostat.hpp"
#include "soilpen/imitator.hpp"
#include "soilpen/observations.hpp"
#include "soilpen/resistance_law.hpp"
#include "soilpen/trajectory.hpp"

namespace soilpen {

/// One free constant. The optimiser works in x = value / scale, or x = log10(value) for a
/// logarithmic constant (one that spans decades, e.g. a modulus; then lower > 0).
struct FreeConstant {
  std::string name;
  double initial = 0;
  double lower = 0;
  double upper = 1;
  double scale = 1;  ///< a typical magnitude (> 0); unused when logarithmic
  bool logarithmic = false;
  bool valid() const;
  double to_x(double value) const;
  double from_x(double x) const;
};

enum class GlobalMethod { none, direct_l, crs2_lm, mlsl_lds };
const char* to_string(GlobalMethod method);
/// "none", "direct_l" (GN_DIRECT_L), "crs2_lm" (GN_CRS2_LM), "mlsl_lds" (G_MLSL_LDS with
/// the local method as its sub-optimiser); throws std::invalid_argument otherwise.
GlobalMethod parse_global_method(std::string_view text);

enum class LocalMethod { bobyqa, cobyla, neldermead, sbplx };
const char* to_string(LocalMethod method);
/// "bobyqa" (LN_BOBYQA), "cobyla", "neldermead", "sbplx"; std::invalid_argument otherwise.
LocalMethod parse_local_method(std::string_view text);

struct OptimizerOptions {
  GlobalMethod global = GlobalMethod::direct_l;
  LocalMethod local = LocalMethod::bobyqa;
  int global_evaluations = 150;  ///< maxeval of the global stage
  int local_evaluations = 400;   ///< maxeval of the local stage (0: no polish)
  double local_xtol_rel = 1e-9;  ///< relative step tolerance of the local stage (in x)
  double local_ftol_abs = 0;     ///< absolute objective tolerance of the local stage (0: off)
  /// Stop as soon as the objective reaches this value (-inf: never).
  double stop_value = -1e300;
  std::uint32_t seed = 20261216;  ///< nlopt::srand before the global stage
  bool valid() const;
};

/// Objective of the constants in physical units. May throw NumericalError.
using Objective = std::function<double(const std::vector<double>& constants)>;

struct OptimizationReport {
  std::vector<std::string> names;
  std::vector<double> values;  ///< the best point, physical units
  double objective = 0;
  int evaluations = 0;  ///< of the objective, both stages
  int global_evaluations = 0;
  int local_evaluations = 0;
  std::string global_result;  ///< NLopt's result code as text ("" when there was no stage)
  std::string local_result;
};

/// Minimises `objective` within the constants' bounds: global stage, then local polish
/// from the global best. Throws std::invalid_argument for invalid constants or options,
/// and rethrows a NumericalError raised by the objective (with the constants appended).
OptimizationReport minimize(const std::vector<FreeConstant>& constants, const Objective& objective,
                            const OptimizerOptions& options = {});

/// The model's predictions for the n observations at the given constants.
using Predictor = std::function<std::vector<double>(const std::vector<double>& constants)>;

struct LeastSquaresProblem {
  std::vector<FreeConstant> constants;
  Predictor predict;
  std::vector<double> observed;  ///< y_i
  std::vector<double> sigma;     ///< sigma_i > 0 (the weights are 1 / sigma_i^2)
};

struct LeastSquaresOptions {
  OptimizerOptions optimizer;
  double jacobian_relative_step = 1e-4;  ///< h_j = step * max(|theta_j|, scale_j)
  double confidence = 0.95;              ///< of the Wald and bootstrap intervals
  int bootstrap_samples = 0;             ///< 0: no bootstrap
  std::uint32_t bootstrap_seed = 20261216;
  int bootstrap_local_evaluations = 200;  ///< maxeval of each warm-started refit
  double correlation_limit = 0.99;        ///< |corr| above this: not identifiable
  double condition_limit = 1e8;           ///< cond(J scaled) above this: singular
  bool valid() const;
};

struct FittedConstant {
  std::string name;
  double value = 0;
  double standard_error = 0;  ///< sqrt(Cov_jj); meaningful only when identifiable
  double ci_low = 0;          ///< Wald interval value -+ t se
  double ci_high = 0;
  double lower_bound = 0;  ///< the fit's bounds
  double upper_bound = 0;
  bool at_bound = false;  ///< the optimum sits on a bound (the Wald interval is then rough)
  // Bootstrap (when bootstrap_samples > 0): spread and percentile interval.
  double bootstrap_sd = 0;
  double bootstrap_low = 0;
  double bootstrap_high = 0;
};

struct LeastSquaresReport {
  OptimizationReport optimization;
  std::vector<FittedConstant> constants;
  std::vector<std::vector<double>> covariance;   ///< p x p, physical units
  std::vector<std::vector<double>> correlation;  ///< p x p
  std::vector<double> predicted;                 ///< f_i at the optimum
  std::vector<double> residuals;                 ///< f_i - y_i
  /// Leverages h_ii = diag(J (J^T J)^-1 J^T) of the weighted Jacobian at the optimum: the
  /// leave-one-out residual is close to r_i / (1 - h_ii) (the hat-matrix approximation).
  std::vector<double> leverage;
  double chi2 = 0;  ///< weighted RSS at the optimum
  double rmse = 0;  ///< sqrt(mean (f_i - y_i)^2), data units
  int n = 0;
  int p = 0;
  double jacobian_condition = 0;  ///< of J with columns scaled by each constant's scale
  bool identifiable = true;
  std::vector<std::string> warnings;  ///< identifiability and bound warnings, as sentences
  int bootstrap_samples = 0;
  std::uint32_t bootstrap_seed = 0;
};

/// chi2 = sum_i ((f_i - y_i) / sigma_i)^2 at the given constants (NumericalError when a
/// prediction is not finite or the model gives the wrong number of them).
double weighted_sum_of_squares(const LeastSquaresProblem& problem,
                               const std::vector<double>& constants);

/// Fits, then computes the covariance, intervals and (optionally) the bootstrap. Needs
/// n > p; throws std::invalid_argument otherwise or for a malformed problem.
LeastSquaresReport fit_least_squares(const LeastSquaresProblem& problem,
                                     const LeastSquaresOptions& options = {});

// ---- Fit targets: the forward model as a least-squares problem --------------------------

/// The constants a penetration or force fit can free: the law's static_Pa (R),
/// inertial_B (B), linear_Pa_s_per_m (C) and the imitator's friction_soil (mu).
const std::vector<std::string>& model_constant_names();
/// Sets / reads one named constant; std::invalid_argument names the allowed ones otherwise.
void set_model_constant(const std::string& name, double value, ResistanceLaw& law,
                        Imitator& imitator);
double model_constant(const std::string& name, const ResistanceLaw& law, const Imitator& imitator);
/// A named constant started at its current value, with default bounds and scale:
/// static_Pa [0, 5 MPa] (scale 1e5), inertial_B [0.01, 20] (1), linear_Pa_s_per_m
/// [0, 1e6] (1e5), friction_soil [0, 1] (0.1); the start is clamped into the bounds.
FreeConstant default_free_constant(const std::string& name, const ResistanceLaw& law,
                                   const Imitator& imitator);

/// The forward model a fit calls: imitator, law and solve options. `threads` solves of one
/// prediction run in parallel (the model is thread-safe; results do not depend on it).
struct ForwardSetup {
  Imitator imitator;
  ResistanceLaw law;
  TrajectoryOptions trajectory;
  int threads = 2;
  bool valid() const { return threads >= 1 && trajectory.valid(); }
};

/// Final vertical depths at the observations' impact conditions (and masses) against the
/// observed depths; sigma from the file's sigma_m or 1 m for every row (the noise level
/// is then estimated from the residuals: s^2 = RSS / (n - p)).
LeastSquaresProblem penetration_problem(const ForwardSetup& setup,
                                        const ObservationSet& observations,
                                        std::vector<FreeConstant> constants);

/// The model's CFC-filtered contact force (trajectory.filter) at the history's times - or,
/// for a depth-only history, at its depths - against the history's force; the history is
/// filtered with the same CFC filter when it has times and `filter_data` is set (a uniform
/// record may end with one sample off the grid, as `simulate --history` writes it; any other
/// record is resampled uniformly at its mean period first). Beyond the model's stop the
/// model force holds its last value (continuous in the constants). sigma from sigma_N or 1 N.
LeastSquaresProblem force_problem(const ForwardSetup& setup, const ForceHistory& history,
                                  const ImpactConditions& impact,
                                  std::vector<FreeConstant> constants, bool filter_data = true);

/// The history's force as it is compared (filtered as force_problem does).
std::vector<double> compared_force(const ForceHistory& history, const CfcFilterOptions& filter,
                                   bool filter_data);

/// The locking hydrostat p = K0 e / (1 - e/e_lock)^m against the curve's pressures
/// (sigma = the largest pressure for every point, so each counts by its share of the range):
/// constants initial_modulus_Pa (logarithmic, 1e-3..10 x the secant modulus),
/// locking_strain (1..20 x the largest strain) and exponent (0.01..20).
LeastSquaresProblem hydrostat_problem(const HydrostatCurve& curve);
HydrostatLaw hydrostat_law_from(const std::vector<double>& constants);

/// What `soilpen simulate --fit FILE` takes from a fit record (read_fit_record, io.hpp):
/// the fitted resistance law (its "law" object: static_Pa, inertial_B, linear_Pa_s_per_m,
/// density_kg_m3) and friction_soil when the fit freed it.
struct FitRecord {
  std::string file;
  std::string kind;  ///< "penetration" or "force"
  ResistanceLaw law;
  std::optional<double> friction_soil;
};

}  // namespace soilpen
