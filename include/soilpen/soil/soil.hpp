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

struct Soil {
  std::string name;
  std::string source;  ///< the TOML file it was read from
  Mat14Constants mat14;
  std::optional<HydrostatCurve> hydrostat;
  /// Given directly in the soil file's [resistance] table: overrides the derivation.
  std::optional<ResistanceLaw> resistance_override;
};

/// Reads a soil TOML (see data/soils/README.md): Mat 14 constants, the hydrostat CSV it
/// names (relative to the TOML's folder), and an optional [resistance] override.
Soil read_soil(const std::filesystem::path& path);

}  // namespace soilpen
