#include "soilpen/soil/soil_law.hpp"

#include <stdexcept>

#include "soilpen/errors.hpp"

namespace soilpen {

SoilLaw derive_soil_law(const Soil& soil, const SoilLawOptions& options) {
  if (!options.valid()) throw std::invalid_argument("SoilLawOptions: invalid");
  SoilLaw result;
  if (soil.resistance_override) {
    result.law = *soil.resistance_override;
    result.law.density_kg_m3 = soil.mat14.density_kg_m3;
    result.from_override = true;
    return result;
  }
  if (!soil.hydrostat)
    throw InputError(soil.source, 0, "hydrostat", "a [hydrostat] or a [resistance] table");
  result.hydrostat = fit_hydrostat(*soil.hydrostat);
  result.cavity = cavity_expansion_table(soil.mat14, result.hydrostat->law, options.cavity);
  std::vector<double> v, sigma;
  for (const auto& p : result.cavity->points) {
    v.push_back(p.velocity_mps);
    sigma.push_back(p.radial_stress_Pa);
  }
  result.fit = fit_resistance_law(v, sigma, soil.mat14.density_kg_m3, options.linear_term);
  result.law = result.fit->law;
  return result;
}

}  // namespace soilpen
