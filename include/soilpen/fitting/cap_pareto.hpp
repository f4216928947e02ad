// The Pareto front of the study's results S1-S6 over the cap's free constants: which
// combinations of S1-S6 the lumped cap model can meet together on a soil, under the handling
// constraint (cap_calibration.hpp). A multi-objective search over calibrate_cap's space
// (collapse coefficient, face diameter, zone strokes and thicknesses; the threshold follows
// S5 at 35 m/s): a seeded Latin hypercube screen, then local refinements (LN_BOBYQA) of the
// weighted sums that emphasise each result in turn, each started from the front's best point
// for its weights. Every evaluated cap that meets the handling constraint enters the archive;
// the front is its non-dominated set in the six normalised violations (StudyCheck::violation).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "soilpen/fitting/cap_calibration.hpp"

namespace soilpen {

struct CapParetoOptions {
  /// The study checks, the handling constraint (and the angle) of the fits; its seed and
  /// budgets are not used here.
  CapCalibrationOptions calibration;
  std::uint32_t seed = 20261218;  ///< of the Latin hypercube (std::mt19937_64)
  int samples = 512;              ///< points of the screen
  int refinements = 14;           ///< local runs: two per emphasis (S1..S6, all alike)
  int local_evaluations = 120;    ///< per local run
  /// Throws std::invalid_argument naming the wrong field.
  void validate() const;
};

struct CapParetoPoint {
  std::vector<double> values;         ///< the free constants (CapParetoFront::free_names)
  CapSpec cap;                        ///< with the threshold the fit would give it
  std::array<double, 6> violation{};  ///< S1..S6
  double crush_onset_mps = 0;
  int met() const;
  std::string met_ids() const;  ///< e.g. "S1 S3 S4 S5"
  double total() const;
};

/// a dominates b: no worse in every violation and better in one.
bool dominates(const std::array<double, 6>& a, const std::array<double, 6>& b);

struct CapParetoFront {
  std::vector<std::string> free_names;
  std::vector<double> lower, upper;
  /// Non-dominated, by results met (most first), then total violation.
  std::vector<CapParetoPoint> points;
  int evaluations = 0;  ///< caps evaluated
  int feasible = 0;     ///< of them, meeting the handling constraint
  int best_met() const;
};

CapParetoFront cap_pareto_front(const Imitator& imitator, const ResistanceLaw& law,
                                const CapParetoOptions& options = {});

}  // namespace soilpen
