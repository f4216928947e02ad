// Cap test fixtures shared by the cap tests (test_cap.cpp, test_cap_settled.cpp,
// test_cap_calibration.cpp, test_cap_shipped.cpp): a hand-made three-zone test cap, the
// trainer-like rigid body carrying it, and the default sand's derived law.
#pragma once

#include <cmath>
#include <numbers>

#include "soilpen/body/cap.hpp"
#include "soilpen/body/imitator.hpp"
#include "soilpen/io/io.hpp"
#include "soilpen/soil/soil_law.hpp"

namespace soilpen::test {

inline CapSpec test_cap() {
  CapSpec c;
  c.face_diameter_m = 0.030;
  c.zones = {CapZone{0.6e-3, 0.030, 0.7e-3}, CapZone{0.8e-3, 0.032, 0.6e-3},
             CapZone{1.0e-3, 0.034, 0.5e-3}};
  c.cut_depth_m = 0.1e-3;
  c.collapse_coefficient = 2.0;
  c.energy_threshold_J = 3.0;
  return c;
}

/// A 3.2 kg, 82 mm body with a 1.5 CRH ogive (soil friction 0.4) carrying `cap`.
inline Imitator trainer_with_cap(const CapSpec& cap) {
  Imitator imitator;
  imitator.mass_kg = 3.2;
  imitator.diameter_m = 0.082;
  imitator.nose.shape = NoseShape::ogive;
  imitator.nose.crh = 1.5;
  imitator.friction_soil = 0.4;
  imitator.cap = cap;
  return imitator;
}

/// The law derived from data/soils/dry_loose_sand.toml, derived once per process.
inline const ResistanceLaw& derived_sand_law() {
  static const ResistanceLaw law =
      derive_soil_law(read_soil(default_data_dir() / "soils" / "dry_loose_sand.toml")).law;
  return law;
}

/// The crush onset speed of a zone: the v* > 0 with A_f sigma_n(v*) = P_s (the zone's static
/// resistance), A_f = pi D_f^2/4, sigma_n = R + B rho v^2 + C v (the positive root of the
/// quadratic; 0 when R alone reaches P_s).
inline double crush_onset_speed(const CapSpec& cap, const ResistanceLaw& soil, int zone) {
  const double area = 0.25 * std::numbers::pi * cap.face_diameter_m * cap.face_diameter_m;
  const double ps = CapCrushLaw(cap).static_resistance_zone(zone);
  const double a = area * soil.inertial_B * soil.density_kg_m3, b = area * soil.linear_Pa_s_per_m;
  const double c = area * soil.static_Pa - ps;
  if (c >= 0) return 0;
  return (-b + std::sqrt(b * b - 4 * a * c)) / (2 * a);
}

}  // namespace soilpen::test
