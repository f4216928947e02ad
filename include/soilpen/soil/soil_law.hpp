// The derivation chain of the resistance law from a soil file:
//   hydrostat curve -> fitted HydrostatLaw -> spherical cavity expansion sigma_r(V)
//   -> fitted ResistanceLaw (R, B, C),
// or the soil file's [resistance] override when it gives one.
#pragma once

#include <optional>
#include <string>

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

/// Derives the law (or takes the override). Throws InputError when the soil has neither a
/// hydrostat nor an override, NumericalError when a solver fails.
SoilLaw derive_soil_law(const Soil& soil, const SoilLawOptions& options = {});

}  // namespace soilpen
