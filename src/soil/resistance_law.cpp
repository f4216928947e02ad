// Resistance law: validity of the constants.
#include "soilpen/soil/resistance_law.hpp"

#include <cmath>

namespace soilpen {

bool ResistanceLaw::valid() const {
  return std::isfinite(static_Pa) && std::isfinite(inertial_B) &&
         std::isfinite(linear_Pa_s_per_m) && std::isfinite(density_kg_m3) && static_Pa >= 0 &&
         inertial_B >= 0 && linear_Pa_s_per_m >= 0 && density_kg_m3 > 0 &&
         std::isfinite(static_gradient_Pa_per_m) && static_gradient_Pa_per_m >= 0 &&
         std::isfinite(layer_thickness_m) && layer_thickness_m >= 0 &&
         std::isfinite(layer_static_Pa) && layer_static_Pa >= 0;
}

}  // namespace soilpen
