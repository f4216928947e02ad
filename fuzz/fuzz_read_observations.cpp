// libFuzzer target: read_observations (velocity_mps > 0, angle_deg in (0, 90], depth_m > 0;
// optional sigma_m > 0, mass_kg > 0, text columns soil and shot, numeric covariates).
#include <cmath>

#include "fuzz_support.hpp"
#include "soilpen/fitting/observations.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = soilpen::fuzz::write_input(data, size, "observations.csv");
  try {
    const soilpen::ObservationSet set = soilpen::read_observations(path);
    if (set.rows.empty()) soilpen::fuzz::broken("observations: no rows accepted");
    int previous_line = 0;
    for (const soilpen::Observation& o : set.rows) {
      if (!(std::isfinite(o.velocity_mps) && o.velocity_mps > 0))
        soilpen::fuzz::broken("observations: velocity not finite and > 0");
      if (!(std::isfinite(o.angle_deg) && o.angle_deg > 0 && o.angle_deg <= 90))
        soilpen::fuzz::broken("observations: angle not in (0, 90]");
      if (!(std::isfinite(o.depth_m) && o.depth_m > 0))
        soilpen::fuzz::broken("observations: depth not finite and > 0");
      if (set.has_sigma ? !(std::isfinite(o.sigma_m) && o.sigma_m > 0) : !std::isnan(o.sigma_m))
        soilpen::fuzz::broken("observations: sigma_m neither > 0 (given) nor NaN (absent)");
      if (!std::isnan(o.mass_kg) && !(std::isfinite(o.mass_kg) && o.mass_kg > 0))
        soilpen::fuzz::broken("observations: mass_kg neither > 0 nor NaN");
      if (o.covariates.size() != set.covariate_names.size())
        soilpen::fuzz::broken("observations: covariates per row differ from the header");
      for (const auto& [name, value] : o.covariates)
        if (!std::isfinite(value)) soilpen::fuzz::broken("observations: non-finite covariate");
      if (!(o.line > previous_line)) soilpen::fuzz::broken("observations: lines not increasing");
      previous_line = o.line;
    }
  } catch (const soilpen::InputError&) {
  }
  return 0;
}
