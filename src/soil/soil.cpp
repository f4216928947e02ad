// Mat 14 yield surface: J2 = a0 + a1 p + a2 p^2, shear strength sqrt(3 J2).
#include "soilpen/soil/soil.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <string_view>

#include "numerics/option_check.hpp"

namespace soilpen {

double Mat14Constants::yield_stress_difference(double p) const {
  const double j2 = a0_Pa2 + a1_Pa * p + a2 * p * p;
  return std::sqrt(3.0 * std::max(0.0, j2));
}

double Mat14Constants::yield_slope(double p) const {
  const double j2 = a0_Pa2 + a1_Pa * p + a2 * p * p;
  const double dj2 = a1_Pa + 2.0 * a2 * p;
  if (j2 > 0) {
    // d/dp sqrt(3 J2) = 3 J2' / (2 sqrt(3 J2))
    return 3.0 * dj2 / (2.0 * std::sqrt(3.0 * j2));
  }
  // A double root (a1^2 = 4 a0 a2, e.g. the cohesionless a0 = a1 = 0): sqrt(3 J2) is
  // sqrt(3 a2) |p - p0|, so take the limit from the compression side at the root itself.
  if (a2 > 0 && a1_Pa * a1_Pa == 4.0 * a0_Pa2 * a2) {
    const double root = -a1_Pa / (2.0 * a2);
    const double slope = std::sqrt(3.0 * a2);
    return p >= root ? slope : -slope;
  }
  return 0.0;  // outside the yield surface's domain: zero strength, zero slope
}

void ResistanceFitOptions::validate() const {
  constexpr std::string_view type = "ResistanceFitOptions";
  detail::require_option(std::isfinite(velocity_low_mps) && velocity_low_mps > 0, type,
                         "velocity_low_mps", velocity_low_mps, "a low end > 0 m/s");
  detail::require_option(std::isfinite(velocity_high_mps) && velocity_high_mps > velocity_low_mps,
                         type, "velocity_high_mps", velocity_high_mps,
                         "a finite high end above the low end");
  detail::require_option(samples >= 3, type, "samples", samples,
                         "at least 3 points in the fitted range");
}

bool ResistanceFitOptions::valid() const {
  return detail::valid_options(*this);
}

}  // namespace soilpen
