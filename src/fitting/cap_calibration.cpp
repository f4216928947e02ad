#include "soilpen/fitting/cap_calibration.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string_view>
#include <utility>

#include "cap_problem.hpp"
#include "numerics/option_check.hpp"
#include "soilpen/errors.hpp"
#include "soilpen/fitting/fit.hpp"
#include "soilpen/penetration/trajectory.hpp"

namespace soilpen {

double StudyChecks::total_violation() const {
  double sum = 0;
  for (const auto& c : checks) sum += c.violation;
  return sum;
}

bool StudyChecks::all_met() const {
  return std::all_of(checks.begin(), checks.end(), [](const StudyCheck& c) { return c.met(); });
}

namespace {

// Distance of x below lo or above hi, relative to the violated bound.
double outside(double x, double lo, double hi) {
  if (x < lo) return (lo - x) / lo;
  if (x > hi) return (x - hi) / hi;
  return 0;
}

}  // namespace

double calibrated_threshold_J(double cap_energy_35_J) {
  if (std::isnan(cap_energy_35_J)) throw NumericalError("the cap energy at 35 m/s is NaN");
  return std::max(0.0, cap_energy_35_J);
}

void HandlingOptions::validate() const {
  constexpr std::string_view type = "CapCalibrationOptions.handling";
  detail::require_option(std::isfinite(no_crush_speed_mps) && no_crush_speed_mps >= 0, type,
                         "no_crush_speed_mps", no_crush_speed_mps, "a speed >= 0 (0: off)");
  detail::require_option(std::isfinite(initiation_limit_mps) && initiation_limit_mps >= 0, type,
                         "initiation_limit_mps", initiation_limit_mps, "a speed >= 0 (0: off)");
  for (double f : below_limit_fractions)
    detail::require_option(f > 0 && f < 1, type, "below_limit_fractions", f, "fractions in (0, 1)");
}

double cap_crush_onset_speed_mps(const CapSpec& cap, const ResistanceLaw& law) {
  const double area = 0.25 * std::numbers::pi * cap.face_diameter_m * cap.face_diameter_m;
  const double ps = CapCrushLaw(cap).static_resistance_zone(0);
  const double a = area * law.inertial_B * law.density_kg_m3, b = area * law.linear_Pa_s_per_m;
  const double c = area * law.static_Pa - ps;
  if (c >= 0) return 0;
  if (a == 0) return b > 0 ? -c / b : std::numeric_limits<double>::infinity();
  return (-b + std::sqrt(b * b - 4 * a * c)) / (2 * a);
}

namespace {

// The handling check on `model`, the imitator's forward model under `law`.
HandlingCheck handling_on(const PenetrationModel& model, const Imitator& imitator,
                          const ResistanceLaw& law, const HandlingOptions& options,
                          double angle_deg) {
  HandlingCheck out;
  out.crush_onset_mps = cap_crush_onset_speed_mps(*imitator.cap, law);
  const double v_safe = options.no_crush_speed_mps;
  if (v_safe > 0) out.violation += std::max(0.0, (v_safe - out.crush_onset_mps) / v_safe);
  if (options.initiation_limit_mps > 0) {
    const double threshold = imitator.cap->initiation_threshold_J();
    for (std::size_t i = 0; i < 2; ++i) {
      const double v = options.below_limit_fractions[i] * options.initiation_limit_mps;
      const CapResult cap = *model.solve({v, angle_deg}).cap;
      out.below_limit_mps[i] = v;
      out.margin_below_J[i] = cap.margin_J;
      out.initiated_below[i] = cap.initiated;
      if (cap.initiated)
        out.violation += 0.01 + (threshold > 0 ? std::max(0.0, cap.margin_J) / threshold : 1.0);
    }
  }
  return out;
}

StudyChecks study_checks_on(const PenetrationModel& model, const Imitator& imitator,
                            const ResistanceLaw& law, const StudyCheckOptions& options);

}  // namespace

HandlingCheck evaluate_handling(const Imitator& imitator, const ResistanceLaw& law,
                                const HandlingOptions& options, double angle_deg) {
  if (!imitator.cap) throw std::invalid_argument("the handling check needs a cap");
  return handling_on(PenetrationModel(imitator, law), imitator, law, options, angle_deg);
}

double massless_face_ceiling_speed_mps(const ResistanceLaw& law, double V) {
  if (!(V > 0)) throw std::invalid_argument("massless_face_ceiling_speed_mps: V must be > 0");
  const double b_rho = law.inertial_B * law.density_kg_m3, c = law.linear_Pa_s_per_m;
  // sigma_n on the face at speed u -> 0+ keeps R (normal_stress drops it at u = 0 exactly).
  const auto f = [&](double u) { return (law.static_Pa + (c + b_rho * u) * u) * (1 - u / V); };
  double u = 0;
  if (b_rho > 0) {
    const double half_b = b_rho * V - c;  // 3 a u^2 - 2 half_b u - (c V - R) = 0
    const double disc = half_b * half_b + 3 * b_rho * (c * V - law.static_Pa);
    if (disc >= 0) u = (half_b + std::sqrt(disc)) / (3 * b_rho);
  } else if (c > 0) {
    u = 0.5 * (V - law.static_Pa / c);  // f linear-times-linear: the vertex
  }
  u = std::clamp(u, 0.0, V);
  return f(u) >= f(0) ? u : 0.0;  // the interior maximum, or the end u = 0+ (f(V) = 0)
}

double massless_face_energy_ceiling_J(double face_area_m2, const ResistanceLaw& law, double V,
                                      double body_travel_m) {
  const double u = massless_face_ceiling_speed_mps(law, V);
  const double sigma =
      law.static_Pa + (law.linear_Pa_s_per_m + law.inertial_B * law.density_kg_m3 * u) * u;
  return face_area_m2 * body_travel_m * sigma * (1 - u / V);
}

std::vector<double> StudyCheckOptions::weakened_extra_cuts_m() const {
  std::vector<double> cuts;
  for (int k = 1; k <= weakened_depths; ++k)
    cuts.push_back(k == weakened_depths ? weakened_extra_cut_m
                                        : weakened_extra_cut_m * k / weakened_depths);
  return cuts;
}

void StudyCheckOptions::validate() const {
  constexpr std::string_view type = "StudyCheckOptions";
  detail::require_option(std::isfinite(angle_deg) && angle_deg > 0 && angle_deg <= 90, type,
                         "angle_deg", angle_deg, "an angle in (0, 90] deg");
  detail::require_option(std::isfinite(weakened_extra_cut_m) && weakened_extra_cut_m > 0, type,
                         "weakened_extra_cut_m", weakened_extra_cut_m, "a depth > 0 m");
  detail::require_option(weakened_depths >= 1 && weakened_depths <= 20, type, "weakened_depths",
                         weakened_depths, "1 to 20 depths");
}

StudyChecks evaluate_study_checks(const Imitator& imitator, const ResistanceLaw& law,
                                  const StudyCheckOptions& options) {
  if (!imitator.cap) throw std::invalid_argument("study checks need an imitator with a cap");
  options.validate();
  return study_checks_on(PenetrationModel(imitator, law), imitator, law, options);
}

namespace cap_detail {

CapAssessment assess_cap(const Imitator& imitator, const ResistanceLaw& law,
                         const StudyCheckOptions& checks, const HandlingOptions& handling) {
  if (!imitator.cap) throw std::invalid_argument("study checks need an imitator with a cap");
  const PenetrationModel model(imitator, law);
  return {study_checks_on(model, imitator, law, checks),
          handling_on(model, imitator, law, handling, checks.angle_deg)};
}

}  // namespace cap_detail

namespace {

StudyChecks study_checks_on(const PenetrationModel& model, const Imitator& imitator,
                            const ResistanceLaw& law, const StudyCheckOptions& options) {
  StudyChecks out;
  double s1 = 0, s3 = 0, worst_peak_ratio = 0;
  for (std::size_t i = 0; i < out.velocities.size(); ++i) {
    const TrajectoryResult r = model.solve({out.velocities[i], options.angle_deg});
    const CapResult& cap = *r.cap;
    out.crush_m[i] = cap.crush_m;
    out.complete_depth_m[i] = cap.crush_m > 0 ? cap.crush_complete_at_depth_m : 0;
    out.energy_J[i] = cap.energy_J;
    out.margin_J[i] = cap.margin_J;
    out.depth_m[i] = r.depth_m;
    if (out.velocities[i] == 45) out.energy_fraction_45 = cap.energy_fraction;
    s1 += out.complete_depth_m[i] > 0 ? outside(out.complete_depth_m[i], 2.0e-3, 2.5e-3) : 1.0;
    const double peak_ratio = cap.peak_face_force_path_m / r.path_m;
    worst_peak_ratio = std::max(worst_peak_ratio, peak_ratio);
    s3 += std::max(0.0, peak_ratio - 0.1) / 0.1;
  }
  const double threshold = imitator.cap->initiation_threshold_J();
  const auto [min_crush, max_crush] = std::minmax_element(out.crush_m.begin(), out.crush_m.end());
  const double spread = *max_crush > 0 ? (*max_crush - *min_crush) / *max_crush : 1.0;
  const double depth_spread = (out.depth_m[3] - out.depth_m[0]) / out.depth_m[0];

  double s5 = 0;
  if (threshold > 0) {
    s5 += std::max(0.0, std::abs(out.margin_J[0]) / threshold - 0.1) / 0.1;
    for (std::size_t i = 1; i < 4; ++i)
      s5 += std::max(0.0, 0.2 - out.margin_J[i] / threshold) / 0.2;
  } else {
    s5 = 4;
  }

  // S6 over the set of deeper cuts: each depth's shortfall normalised like before (the
  // margin lost over the threshold, plus 0.01 so a zero gain is a miss; 1 for a cap the cut
  // makes invalid), the worst of them the violation.
  double s6 = 0;
  const std::vector<double> cuts = options.weakened_extra_cuts_m();
  out.weakened_least_gain_J = std::numeric_limits<double>::infinity();
  for (const double extra : cuts) {
    Imitator weakened = imitator;
    weakened.cap->cut_depth_m += extra;
    double margin = 0, violation = 1;
    if (weakened.cap->valid()) {
      // The same nose: re-target the model (bit-identical to a new one, without its tables).
      margin = model.with_imitator(weakened, law).solve({35, options.angle_deg}).cap->margin_J;
      const double gain = margin - out.margin_J[0];
      violation = gain > 0 ? 0.0 : (threshold > 0 ? -gain / threshold : 0.0) + 0.01;
    }
    out.weakened_extra_cuts_m.push_back(extra);
    out.weakened_margins_35_J.push_back(margin);
    out.weakened_least_gain_J = std::min(out.weakened_least_gain_J, margin - out.margin_J[0]);
    s6 = std::max(s6, violation);
  }
  out.weakened_margin_35_J = out.weakened_margins_35_J.back();

  out.checks = {
      {"S1", "crush ends within 2.0-2.5 mm of penetration at 35-57 m/s (value: worst mm)",
       1e3 * *std::max_element(out.complete_depth_m.begin(), out.complete_depth_m.end()), s1},
      {"S2", "cap takes 0.5-2 % of the impact energy at 45 m/s (value: %)",
       100 * out.energy_fraction_45, outside(out.energy_fraction_45, 0.005, 0.02)},
      {"S3", "cap force peaks within the first 10 % of the path (value: worst fraction)",
       worst_peak_ratio, s3},
      {"S4", "final crush differs < 20 % across velocities, depth > 10 % (value: crush spread)",
       spread, std::max(0.0, spread - 0.2) / 0.2 + std::max(0.0, 0.1 - depth_spread) / 0.1},
      {"S5",
       "margin within +-10 % of threshold at 35 m/s, >= +20 % at 45-57 (value: margin/threshold at "
       "45)",
       threshold > 0 ? out.margin_J[1] / threshold : 0, s5},
      {"S6",
       cuts.size() == 1
           ? fmt::format(
                 "deeper cuts ({:.3g} mm) raise the margin at 35 m/s (value: margin gain J)",
                 1e3 * cuts.back())
           : fmt::format("deeper cuts raise the margin at 35 m/s, each of {} depths to {:.3g} mm "
                         "(value: least margin gain J)",
                         cuts.size(), 1e3 * cuts.back()),
       out.weakened_least_gain_J, s6},
  };
  return out;
}

}  // namespace

namespace {

// CapCalibrationOptions::interior_margins: how far a cap falls short of aiming inside S2,
// S4, S5 and S6 (a meets-by-round-off cap would flip a regression test when the numerics
// change), each shortfall normalised like the checks' violations.
double interior_shortfall(const StudyChecks& c) {
  const double threshold = c.energy_J[0] - c.margin_J[0];
  const auto [lo, hi] = std::minmax_element(c.crush_m.begin(), c.crush_m.end());
  const double spread = *hi > 0 ? (*hi - *lo) / *hi : 1.0;
  double sum =
      std::max(0.0, 0.0055 - c.energy_fraction_45) / 0.005 + std::max(0.0, spread - 0.18) / 0.2;
  if (threshold > 0) {
    for (std::size_t i = 1; i < 4; ++i)
      sum += std::max(0.0, 0.25 - c.margin_J[i] / threshold) / 0.2;
    sum += std::max(0.0, 0.05 - c.weakened_least_gain_J / threshold) / 0.05;
  }
  return sum;
}

}  // namespace

double calibration_objective(const StudyChecks& checks, const HandlingCheck& handling,
                             const CapCalibrationOptions& options) {
  double sum = options.interior_margins ? interior_shortfall(checks) : 0.0;
  for (const StudyCheck& c : checks.checks)
    sum += (c.id == "S1" ? options.s1_weight : 1.0) * c.violation;
  if (!handling.met()) sum += kInfeasiblePenalty + 10 * handling.violation;
  return sum;
}

void CapCalibrationOptions::validate() const {
  constexpr std::string_view type = "CapCalibrationOptions";
  detail::require_option(global_evaluations > 0, type, "global_evaluations", global_evaluations,
                         "a budget > 0");
  detail::require_option(local_evaluations >= 0, type, "local_evaluations", local_evaluations,
                         "a budget >= 0");
  detail::require_option(std::isfinite(s1_weight) && s1_weight >= 0, type, "s1_weight", s1_weight,
                         "a finite weight >= 0");
  checks.validate();
  detail::require_option(starts >= 1 && starts <= 1000, type, "starts", starts, "1 to 1000 starts");
  handling.validate();
}

bool CapCalibrationOptions::valid() const {
  return detail::valid_options(*this);
}

CapCalibration calibrate_cap(const Imitator& imitator, const ResistanceLaw& law,
                             const CapCalibrationOptions& options) {
  if (!imitator.cap) throw std::invalid_argument("calibrate_cap: the imitator has no cap");
  options.validate();
  const cap_detail::CalibrationProblem problem{&imitator, &law, &options};
  CapCalibration out;
  std::vector<FreeConstant> constants = cap_detail::cap_free_constants(imitator, options.checks);
  for (const FreeConstant& c : constants) {
    out.free_names.push_back(c.name);
    out.lower.push_back(c.lower);
    out.upper.push_back(c.upper);
  }
  // Through the fitting core: GN_CRS2_LM (seeded) then LN_BOBYQA, the same bounds and
  // objective, stopping early when all six are met (total violation 0).
  OptimizerOptions optimizer;
  optimizer.global = GlobalMethod::crs2_lm;
  optimizer.global_evaluations = options.global_evaluations;
  optimizer.local_evaluations = options.local_evaluations;
  optimizer.local_xtol_rel = 1e-6;
  optimizer.stop_value = 0;
  const Objective objective = [&](const std::vector<double>& values) {
    const cap_detail::CapAssessment a =
        cap_detail::assess_cap(problem.imitator_for(values), law, options.checks, options.handling);
    return calibration_objective(a.checks, a.handling, options);
  };
  OptimizationReport best_report;
  for (int start = 0; start < options.starts; ++start) {
    optimizer.seed = options.seed + static_cast<std::uint32_t>(start);
    OptimizationReport report = minimize(constants, objective, optimizer);
    out.evaluations += report.evaluations;
    out.start_objectives.push_back(report.objective);
    if (start == 0 || report.objective < best_report.objective) {
      best_report = std::move(report);
      out.best_seed = optimizer.seed;
    }
    if (best_report.objective <= 0) break;  // all six met: no start can do better
  }
  const std::vector<double> x = best_report.values;
  const Imitator best = problem.imitator_for(x);
  out.cap = *best.cap;
  cap_detail::CapAssessment assessed =
      cap_detail::assess_cap(best, law, options.checks, options.handling);
  out.checks = std::move(assessed.checks);
  out.handling = assessed.handling;
  out.objective = calibration_objective(out.checks, out.handling, options);
  out.nlopt_result =
      best_report.local_result.empty() ? best_report.global_result : best_report.local_result;
  out.free_values = x;
  if (!out.handling.met()) {
    throw NumericalError(fmt::format(
        "fit cap: no cap found that meets the handling constraint (crush onset {:.4g} m/s, "
        "wanted >= {:.4g}; initiation below {:.4g} m/s: {}); widen the search (--starts, "
        "budgets) or start from a safe cap",
        out.handling.crush_onset_mps, options.handling.no_crush_speed_mps,
        options.handling.initiation_limit_mps,
        out.handling.initiated_below[0] || out.handling.initiated_below[1] ? "yes" : "no"));
  }
  return out;
}

}  // namespace soilpen
