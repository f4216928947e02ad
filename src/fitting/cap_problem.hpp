// The cap calibration's search space, shared by calibrate_cap and cap_pareto_front: the free
// constants with their bounds, and the imitator a point of them stands for (the threshold put
// where S5 wants it at 35 m/s).
#pragma once

#include <algorithm>
#include <vector>

#include "soilpen/fitting/cap_calibration.hpp"
#include "soilpen/numerics/optimize.hpp"
#include "soilpen/penetration/trajectory.hpp"

namespace soilpen::cap_detail {

/// A cap's study checks and handling check from one forward model of it (the checks' solves
/// and the handling's share its nose tables); the same as evaluate_study_checks and
/// evaluate_handling (at the checks' angle) called apart.
struct CapAssessment {
  StudyChecks checks;
  HandlingCheck handling;
};
CapAssessment assess_cap(const Imitator& imitator, const ResistanceLaw& law,
                         const StudyCheckOptions& checks, const HandlingOptions& handling);

/// x = (collapse coefficient, face diameter mm, zone strokes mm x3, zone thicknesses mm x3),
/// started at the imitator's cap (clamped into the bounds). The face stays within 0.98 of the
/// calibre; the thicknesses stay above the cut plus S6's extra cut, so the weakened cap
/// exists.
inline std::vector<FreeConstant> cap_free_constants(const Imitator& imitator,
                                                    const StudyCheckOptions& checks) {
  const CapSpec& cap = *imitator.cap;
  const double max_face_mm = 0.98 * imitator.diameter_m * 1e3;
  const double min_t_mm = 1e3 * (cap.cut_depth_m + checks.weakened_extra_cut_m) + 0.05;
  const std::vector<std::string> names{"collapse_coefficient", "face_diameter_mm",
                                       "zone_stroke_mm[0]",    "zone_stroke_mm[1]",
                                       "zone_stroke_mm[2]",    "zone_thickness_mm[0]",
                                       "zone_thickness_mm[1]", "zone_thickness_mm[2]"};
  const std::vector<double> lower{0.3, 15.0, 0.2, 0.2, 0.1, min_t_mm, min_t_mm, min_t_mm};
  const std::vector<double> upper{30.0, max_face_mm, 1.5, 1.5, 1.0, 2.0, 2.0, 2.0};
  const std::vector<double> start{cap.collapse_coefficient,       cap.face_diameter_m * 1e3,
                                  cap.zones[0].stroke_m * 1e3,    cap.zones[1].stroke_m * 1e3,
                                  cap.zones[2].stroke_m * 1e3,    cap.zones[0].thickness_m * 1e3,
                                  cap.zones[1].thickness_m * 1e3, cap.zones[2].thickness_m * 1e3};
  std::vector<FreeConstant> constants;
  for (std::size_t j = 0; j < names.size(); ++j) {
    // The collapse coefficient starts as given, unclamped, as the calibration always has.
    const double x0 = j == 0 ? start[j] : std::clamp(start[j], lower[j], upper[j]);
    constants.push_back({names[j], x0, lower[j], upper[j], 1.0});
  }
  return constants;
}

struct CalibrationProblem {
  const Imitator* base;
  const ResistanceLaw* law;
  const CapCalibrationOptions* options;

  // x = (collapse coefficient, face diameter mm, zone strokes mm x3, zone thicknesses mm x3)
  CapSpec spec_for(const std::vector<double>& x) const {
    CapSpec spec = *base->cap;
    spec.collapse_coefficient = x[0];
    spec.face_diameter_m = x[1] * 1e-3;
    for (int i = 0; i < 3; ++i) {
      spec.zones[i].stroke_m = x[2 + i] * 1e-3;
      spec.zones[i].thickness_m = x[5 + i] * 1e-3;
      // The wall is a cylindrical cup behind the face: its zones share the face's diameter.
      spec.zones[i].diameter_m = spec.face_diameter_m;
    }
    spec.stud_travel_threshold_m = std::min(spec.stud_travel_threshold_m, spec.total_stroke_m());
    spec.stud.gap_m = std::min(spec.stud.gap_m, spec.total_stroke_m());
    return spec;
  }

  // The threshold is put where S5 wants it at 35 m/s: the cap energy there (cap_energy), or
  // the stud's contact energy there (stud_contact; the file's threshold when the stud does
  // not reach the capsule at 35 m/s, since a threshold of 0 would initiate on no contact).
  Imitator imitator_for(const std::vector<double>& x) const {
    Imitator imitator = *base;
    imitator.cap = spec_for(x);
    if (imitator.cap->criterion == InitiationCriterion::stud_contact) {
      const TrajectoryResult r =
          PenetrationModel(imitator, *law).solve({35, options->checks.angle_deg});
      if (r.cap->criterion_energy_J > 0)
        imitator.cap->stud.capsule_threshold_J = r.cap->criterion_energy_J;
      return imitator;
    }
    imitator.cap->energy_threshold_J = 0;
    const TrajectoryResult r =
        PenetrationModel(imitator, *law).solve({35, options->checks.angle_deg});
    imitator.cap->energy_threshold_J = calibrated_threshold_J(r.cap->energy_J);
    return imitator;
  }
};

}  // namespace soilpen::cap_detail
