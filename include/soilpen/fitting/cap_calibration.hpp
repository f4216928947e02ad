// Calibration of the cap's free constants to the source study's results (docs/validation.md, the
// source study):
//   S1 the cap's crush ends within the first 2.0-2.5 mm of penetration at 35-57 m/s;
//   S2 the cap takes 0.5-2 % of the impact energy at 45 m/s;
//   S3 the contact force on the cap peaks at the beginning (first 10 % of the path);
//   S4 the final crush differs by < 20 % across the velocities, the depth clearly;
//   S5 at 35 m/s the margin is within +-10 % of the threshold, at >= 45 m/s >= +20 %;
//   S6 a weakened cap (deeper cuts) raises the margin at 35 m/s: here for every depth of a set
//      of deeper cuts (StudyCheckOptions), so that it says deeper cuts make initiation more
//      reliable, not that one depth happens to.
// "Penetration" in S1 is the body's travel since first contact (face path + crush), vertical.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "soilpen/body/imitator.hpp"
#include "soilpen/soil/resistance_law.hpp"

namespace soilpen {

struct StudyCheck {
  std::string id;  ///< "S1" .. "S6"
  std::string description;
  double value = 0;      ///< the measured quantity (see description)
  double violation = 0;  ///< 0 when met; > 0 a normalised distance from the target
  bool met() const { return violation == 0; }
};

struct StudyChecks {
  std::vector<StudyCheck> checks;
  std::array<double, 4> velocities{35, 45, 52, 57};
  std::array<double, 4> crush_m{}, complete_depth_m{}, energy_J{}, margin_J{}, depth_m{};
  double energy_fraction_45 = 0;
  /// S6 at the deepest extra cut (StudyCheckOptions::weakened_extra_cut_m): the margin at
  /// 35 m/s of the weakened cap (0 when that cap is invalid).
  double weakened_margin_35_J = 0;
  /// S6 per depth of the set, shallowest first: the extra cut and the weakened cap's margin
  /// at 35 m/s (0 when invalid); the last is the deepest (weakened_margin_35_J).
  std::vector<double> weakened_extra_cuts_m, weakened_margins_35_J;
  /// The least margin gain over the set, min_k (weakened margin_k - margin at 35 m/s): S6's
  /// value, > 0 when every deeper cut raises the margin.
  double weakened_least_gain_J = 0;
  double total_violation() const;
  bool all_met() const;
};

struct StudyCheckOptions {
  double angle_deg = 80;                 ///< the study's plots are for a steep impact
  double weakened_extra_cut_m = 0.2e-3;  ///< S6: the deepest extra cut of the set
  /// S6's set of deeper cuts: weakened_extra_cut_m k / weakened_depths, k = 1 .. n (the
  /// default 0.05, 0.1, 0.15, 0.2 mm); S6's violation is the worst over the set. Why a set:
  /// "deeper cuts make initiation more reliable" is a claim about the trend, and a zoned cap
  /// can meet it at one depth only (a zone made crushable there) while losing margin at the
  /// shallower ones (docs/physics.md); 0.05 mm steps resolve the depth at which a zone first
  /// becomes crushable to a quarter of the deepest cut. 1: the deepest alone, S6 as the
  /// records written before the set (fits/README.md) were fitted.
  int weakened_depths = 4;
  /// The set's extra cuts, shallowest first (the last is exactly weakened_extra_cut_m).
  std::vector<double> weakened_extra_cuts_m() const;
  /// Throws std::invalid_argument naming the wrong field.
  void validate() const;
};

/// The most crush work a cap with a massless face (cap.hpp) can absorb while the body
/// travels `body_travel_m` after first contact at impact speed V, on the soil law `law`:
///     E <= A_f L max_{0 <= u <= V} sigma_n(u) (1 - u/V).
/// Why: while the cap crushes, the face balance gives the transmitted force A_f sigma_n(u) at
/// the face speed u = v - v_c >= 0, so the crush work per unit body travel is
/// dE/dL = A_f sigma_n(u) v_c / v = A_f sigma_n(u) (1 - u/v) <= A_f max_u sigma_n(u)(1 - u/V)
/// for v <= V (the body slows while the cap is loaded, its right side grows with v); without
/// crushing dE/dL = 0. Whatever the zones, collapse loads and rate law. With sigma_n = R + C u
/// + B rho u^2 the maximiser is the root of 3 B rho u^2 - 2 (B rho V - C) u - (C V - R) = 0 in
/// [0, V] (massless_face_ceiling_speed). It is why S1 and S2 are incompatible with the default
/// soil: see tests/body/test_cap_study.cpp.
double massless_face_ceiling_speed_mps(const ResistanceLaw& law, double impact_velocity_mps);
double massless_face_energy_ceiling_J(double face_area_m2, const ResistanceLaw& law,
                                      double impact_velocity_mps, double body_travel_m);

/// Runs the forward model at the study's four velocities and evaluates S1-S6.
StudyChecks evaluate_study_checks(const Imitator& imitator, const ResistanceLaw& law,
                                  const StudyCheckOptions& options = {});

/// Handling safety, a constraint of every fit (not one of the study's results): the cap must
/// not crush at a handling impact (5 m/s, a drop of v^2/(2 g) = 1.27 m) and must not
/// initiate below the study's 35 m/s limit. 0 switches a part off (the fits recorded before
/// the constraint existed are reproduced with both 0: CapRecord).
struct HandlingOptions {
  double no_crush_speed_mps = 5;     ///< no crush at an impact at this speed (0: off)
  double initiation_limit_mps = 35;  ///< no initiation below this speed (0: off)
  /// Where "below the limit" is checked, as fractions of initiation_limit_mps: a cap whose
  /// criterion grows with the impact speed (every cap the fits produced) cannot initiate
  /// between them if it does not at them and at the limit, which S5 puts on the threshold.
  std::array<double, 2> below_limit_fractions{0.6, 0.9};
  /// Throws std::invalid_argument naming the wrong field.
  void validate() const;
};

struct HandlingCheck {
  /// The impact speed above which zone 1 crushes, v* with A_f sigma_n(v*) = (1 + mu_bc) P_1
  /// (the massless face meets its highest force at the impact speed: sigma_n rises with the
  /// speed and the body only slows); 0 when the static resistance R alone crushes it.
  double crush_onset_mps = 0;
  std::array<double, 2> below_limit_mps{};  ///< the speeds checked below the limit
  std::array<double, 2> margin_below_J{};   ///< the criterion's margin there
  std::array<bool, 2> initiated_below{};    ///< initiated there (a violation)
  double violation = 0;  ///< 0 when met; > 0 a normalised distance from meeting it
  bool met() const { return violation == 0; }
};

/// The crush onset speed of the cap's first zone on `law` (HandlingCheck::crush_onset_mps):
/// the positive root of A_f (R + C v + B rho v^2) = (1 + mu_bc) P_1.
double cap_crush_onset_speed_mps(const CapSpec& cap, const ResistanceLaw& law);

/// Evaluates the handling constraint for the imitator's cap (runs at `angle_deg`).
HandlingCheck evaluate_handling(const Imitator& imitator, const ResistanceLaw& law,
                                const HandlingOptions& options, double angle_deg);

/// The calibration's threshold from the cap energy at 35 m/s (S5's "on the limit"): that
/// energy, but never below 0. Why: the cap energy is an integrated ODE state, and a cap that
/// just fails to crush at 35 m/s ends a few 1e-12 J below 0 (within the solver's energy
/// tolerance, 1e-9 of the impact energy); taken as it is, the threshold would be negative,
/// an invalid cap (CapSpec::invalid_reason), and the fit stopped there (the S2-S6 fit with
/// seeds 6 and 7: -6.5e-12 J and -5.3e-12 J). NaN is a NumericalError.
double calibrated_threshold_J(double cap_energy_35_J);

struct CapCalibrationOptions {
  StudyCheckOptions checks;
  std::uint32_t seed = 20261213;  ///< nlopt::srand seed of the global stage (GN_CRS2_LM)
  int global_evaluations = 800;   ///< per start
  int local_evaluations = 300;    ///< per start
  /// Independent starts: the whole global + local fit with seeds seed, seed + 1, ...,
  /// seed + starts - 1 from the same start point; the lowest objective is kept (the lowest
  /// seed on a tie). Why: one CRS run does not find the optimum reliably on this objective
  /// (piecewise smooth, flat parts): with 800 + 300 evaluations, seeds 1-6 and 20261213 ended
  /// at 0.44, 2.73, 2.69, 2.94, 2.69, 0.68 and 0.92 (measured 2026-12-16), and which one a
  /// seed reaches moves with any change of the forward model's numerics.
  int starts = 1;
  /// Weight of S1's violation in the objective (the others weigh 1). S1 and S2 exclude each
  /// other on the derived soil (massless_face_energy_ceiling_J: at most 0.505 % of the impact
  /// energy at 45 m/s if the crush ends within 2.5 mm), so with a small weight (e.g. 1e-3)
  /// the calibration meets S2-S6 and, among the caps that do, prefers the one closest to S1.
  /// 1 (default): all six alike, the calibration of fits/cap_trainer.json.
  double s1_weight = 1;
  /// Aim inside S2, S4, S5, S6 by a margin (S2 >= 0.55 %, S4 spread <= 0.18, S5 margins >=
  /// +25 % from 45 m/s, S6 gain >= 5 % of the threshold), so that a calibrated cap meets them
  /// robustly rather than by round-off at a bound. The checks keep the study's bounds.
  bool interior_margins = false;
  /// Handling safety, a constraint: a cap that violates it scores kInfeasiblePenalty plus
  /// its violation (above any cap that meets it, whatever their S1-S6 misses), and a fit
  /// whose best cap still violates it throws NumericalError rather than return it.
  HandlingOptions handling;
  /// Throws std::invalid_argument naming the wrong field, what it expects and its value.
  void validate() const;
  bool valid() const;
};

/// The fit's objective at a cap: the weighted S1-S6 violations (S1 by s1_weight, S2-S6 by 1;
/// S6 a fitted result like the others), plus the interior margins' shortfall if asked, plus
/// kInfeasiblePenalty + 10 x the handling violation when the handling constraint is violated.
inline constexpr double kInfeasiblePenalty = 1000;
double calibration_objective(const StudyChecks& checks, const HandlingCheck& handling,
                             const CapCalibrationOptions& options);

/// Free constants: collapse coefficient k, face diameter, the three zone strokes and
/// thicknesses (the cut depth stays as given; the zone diameters follow the face, a
/// cylindrical cup); the
/// threshold is set to the cap energy at 35 m/s (S5's "on the limit"). Minimises the
/// weighted violation (S1 by s1_weight, S2-S6 by 1; plus the interior margins' shortfall if
/// asked) with NLopt (GN_CRS2_LM, seeded, then
/// LN_BOBYQA).
struct CapCalibration {
  CapSpec cap;                           ///< the calibrated cap
  StudyChecks checks;                    ///< at the calibrated cap
  HandlingCheck handling;                ///< at the calibrated cap (met, or the fit throws)
  double objective = 0;                  ///< the weighted violation at the calibrated cap
  int evaluations = 0;                   ///< of the objective, all starts
  std::uint32_t best_seed = 0;           ///< the seed of the start that was kept
  std::vector<double> start_objectives;  ///< per start, in seed order
  std::string nlopt_result;
  std::vector<std::string> free_names;
  std::vector<double> free_values, lower, upper;
};

CapCalibration calibrate_cap(const Imitator& imitator, const ResistanceLaw& law,
                             const CapCalibrationOptions& options = {});

}  // namespace soilpen
