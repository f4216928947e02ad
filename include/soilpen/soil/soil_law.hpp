// The derivation chain of the resistance law from a soil file:
//   hydrostat curve -> fitted HydrostatLaw -> spherical cavity expansion sigma_r(V)
//   -> fitted ResistanceLaw (R, B, C),
// or the soil file's [resistance] override when it gives one.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "soilpen/soil/cavity_expansion.hpp"
#include "soilpen/soil/hydrostat.hpp"
#include "soilpen/soil/resistance_law.hpp"
#include "soilpen/soil/soil.hpp"

namespace soilpen {

struct SoilLawOptions {
  CavityExpansionOptions cavity;
  bool linear_term = true;  ///< fit the velocity-linear term C too
  bool valid() const { return cavity.valid(); }
};

struct SoilLaw {
  ResistanceLaw law;
  bool from_override = false;  ///< true: the soil file's [resistance] table
  std::optional<HydrostatFit> hydrostat;
  std::optional<CavityExpansionTable> cavity;
  std::optional<ResistanceFit> fit;
};

/// Derives the law (or takes the override). With the soil's [resistance_fit] the table is
/// resistance_fit_velocities() and the law is fitted to its points inside the range; without
/// it, the regime sweep cavity_expansion_table() with the law fitted to every point. Throws
/// InputError when the soil has neither a hydrostat nor an override, NumericalError naming
/// the soil file (and the regime) when a solver fails.
SoilLaw derive_soil_law(const Soil& soil, const SoilLawOptions& options = {});

/// The wall speeds of the even table: `samples` log-spaced over [low, high], the same spacing
/// continued below down to max_velocity/samples of the cavity options and above until it
/// passes their max_velocity (so the fit error outside the range can be reported).
std::vector<double> resistance_fit_velocities(const ResistanceFitOptions& fit,
                                              const CavityExpansionOptions& cavity = {});

/// The fit error of a derived law against its cavity table, per regime, inside and outside
/// the fitted range (relative error law/sigma_r - 1 at the table's points).
struct FitErrorBand {
  std::string regime;
  bool inside = true;  ///< inside [low, high] of the range
  int points = 0;
  double rms_relative_error = 0;
  double max_relative_error = 0;
};
struct FitRangeReport {
  double velocity_low_mps = 0;
  double velocity_high_mps = 0;
  bool from_soil_file = false;      ///< false: ResistanceFitOptions' default range
  std::vector<FitErrorBand> bands;  ///< by regime in the table's order, inside before outside
};
/// For the soil's [resistance_fit] range, or the default range when it has none (the law is
/// then fitted to the whole table, the report still tells how it does where it is used).
/// Empty bands for a law from a [resistance] override.
FitRangeReport fit_range_report(const Soil& soil, const SoilLaw& soil_law);

}  // namespace soilpen
