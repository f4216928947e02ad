// Young's empirical soil penetration equation as a peer estimate (C. W. Young, "Penetration
// Equations", Sandia report SAND97-2426, 1997), SI form (docs/validation.md, checked in
// public code):
//     V <  61 m/s:  D = 0.0008   S N K (m/A)^0.7 ln(1 + 2.15e-4 V^2)
//     V >= 61 m/s:  D = 0.000018 S N K (m/A)^0.7 (V - 30.5)
// D the penetration along the path in m, V the impact speed in m/s, m the mass in kg, A the
// cross-section in m^2, K = 0.46 m^0.15 the mass scaling for m < 182 kg (1 above), S the
// soil's penetrability number and N the nose performance coefficient:
//     ogive N = 0.18 sqrt(CRH - 0.25) + 0.56 (a hemisphere is the ogive of CRH 0.5),
//     cone  N = 0.25 L/d + 0.56,   flat N = 0.56.
// The two branches are Young's own and do not join at 61 m/s (the high branch is ~17 %
// above the low one there); they are used as given. Young states the equations for
// penetrations of more than about 3 calibres; shallower cases are flagged, not corrected.
// A peer estimate, not a target: S is a soil class number (ranges recalled, not measured).
#pragma once

#include <cmath>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "soilpen/body/imitator.hpp"

namespace soilpen {

/// One soil's S-number (data/young.toml), matched to a soil by its name.
struct YoungSoil {
  std::string soil_name;
  double s_number = 0;
};

struct YoungInputs {
  double s_number = 0;          ///< soil penetrability number S, > 0
  double nose_coefficient = 0;  ///< N, > 0
  double mass_kg = 0;           ///< > 0
  double diameter_m = 0;        ///< > 0
  /// Every field finite and > 0; throws std::invalid_argument naming the wrong field, what
  /// it expects and its value.
  void validate() const;
  bool valid() const;
};

struct YoungEstimate {
  double path_m = 0;   ///< D, along the path
  double depth_m = 0;  ///< D sin(angle): vertical, for a straight path (as the 1-D model)
  double s_number = 0;
  double nose_coefficient = 0;
  double mass_factor = 0;             ///< K
  double calibres = 0;                ///< D / diameter
  bool high_velocity_branch = false;  ///< V >= 61 m/s
  bool valid = false;                 ///< D >= 3 calibres: inside Young's stated range
};

/// Velocity separating Young's low- and high-velocity soil branches, m/s.
inline constexpr double kYoungBranchVelocity = 61.0;
/// Minimum penetration, in calibres, for which Young states the equation.
inline constexpr double kYoungMinCalibres = 3.0;

/// Young's nose performance coefficient N of a nose profile on a body of `diameter_m`.
/// Throws std::invalid_argument for a tabulated profile (Young gives no rule for it: give N
/// explicitly) or an invalid diameter.
double young_nose_coefficient(const NoseProfile& nose, double diameter_m);

/// Young's mass factor K = 0.46 m^0.15 for m < 182 kg, 1 otherwise.
double young_mass_factor(double mass_kg);

/// Young's estimate at impact speed `velocity_mps` (> 0) and impact angle `angle_deg` to the
/// horizontal (in (0, 90]). Throws std::invalid_argument for invalid inputs.
YoungEstimate young_estimate(const YoungInputs& inputs, double velocity_mps, double angle_deg);

/// The S-number for the soil named `soil_name` in `table`, or a negative value if absent.
double young_s_number_for(const std::vector<YoungSoil>& table, const std::string& soil_name);

/// Reads Young's S-numbers (data/young.toml): an array of tables [[soil]], each with a
/// non-empty `name` unique in the file (a soil file's name) and a finite `s_number` > 0; no
/// other keys. Errors name the entry by its 0-based index (soil[1].s_number) and its line.
std::vector<YoungSoil> read_young_s_numbers(const std::filesystem::path& path);

}  // namespace soilpen
