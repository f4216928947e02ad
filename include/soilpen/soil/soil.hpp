// Soil: the LS-DYNA Mat 14 (*MAT_SOIL_AND_FOAM_FAILURE) constants, the hydrostat and an
// optional resistance-law override, in SI units.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "soilpen/soil/hydrostat.hpp"
#include "soilpen/soil/resistance_law.hpp"

namespace soilpen {

struct Mat14Constants {
  double density_kg_m3 = 1700;
  double shear_modulus_Pa = 1.84e6;
  double bulk_unloading_Pa = 69e6;
  double a0_Pa2 = 0;  ///< J2 = a0 + a1 p + a2 p^2
  double a1_Pa = 0;
  double a2 = 0.3;
  double pressure_cutoff_Pa = -50e6;  ///< as printed in the study (remark in the soil file)
  double vcr = 0;
  double ref = 0;

  /// Shear strength as |sigma_r - sigma_theta| = sqrt(3 J2) on the yield surface, at mean
  /// stress p (compression positive); zero where a0 + a1 p + a2 p^2 < 0.
  double yield_stress_difference(double p) const;
  /// d/dp of yield_stress_difference.
  double yield_slope(double p) const;
};

/// Where the resistance law is fitted: the soil file's [resistance_fit] table. With it the
/// cavity table is even in the wall speed V (log-spaced, resistance_fit_table) and the law is
/// fitted to the points inside the range only; without it the table is the regime sweep of
/// cavity_expansion_table() and the law is fitted to all its points.
struct ResistanceFitOptions {
  /// The default range: the normal speeds V sin(beta) of the default trainer's ogive nose
  /// (crh 1.5) at the four charges' impact speeds 35, 45, 52 and 57 m/s, each surface
  /// element weighted by its inertial load moment (axial area x (V sin beta)^2, the B term
  /// of the axial force); 13.6 and 37.9 m/s are that distribution's 5 % and 95 % quantiles,
  /// rounded to half a m/s (recomputed from the trainer in tests/soil/test_soil_verification).
  static constexpr double kDefaultLowMps = 13.5;
  static constexpr double kDefaultHighMps = 38.0;
  double velocity_low_mps = kDefaultLowMps;
  double velocity_high_mps = kDefaultHighMps;
  int samples = 12;  ///< table points inside the range (more continue the spacing outside)
  /// Throws std::invalid_argument naming the wrong field, what it expects and its value.
  void validate() const;
  bool valid() const;
};

struct Soil {
  std::string name;
  std::string source;  ///< the TOML file it was read from
  Mat14Constants mat14;
  std::optional<HydrostatCurve> hydrostat;
  /// Given directly in the soil file's [resistance] table: overrides the derivation.
  std::optional<ResistanceLaw> resistance_override;
  /// The soil file's [resistance_fit] table, if it has one.
  std::optional<ResistanceFitOptions> resistance_fit;
};

/// Reads a soil TOML (see data/soils/README.md): Mat 14 constants, the hydrostat CSV it
/// names (relative to the TOML's folder), and an optional [resistance] override.
Soil read_soil(const std::filesystem::path& path);

}  // namespace soilpen
