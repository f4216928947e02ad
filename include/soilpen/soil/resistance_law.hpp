// Resistance law: normal stress on a surface element moving into the soil at normal speed vn,
//     sigma_n(vn) = R + B * rho * vn^2 + C * vn     (vn > 0; zero load for vn <= 0),
// the cavity-expansion form of Forrestal & Luk (1992) with an optional velocity-linear term.
#pragma once

namespace soilpen {

struct ResistanceLaw {
  double static_Pa = 0;          ///< R
  double inertial_B = 1.0;       ///< B, dimensionless
  double linear_Pa_s_per_m = 0;  ///< C
  double density_kg_m3 = 1700;   ///< rho of the undisturbed soil
  /// Depth-dependent static strength, the diagnosis's `overburden` and `surface_layer`
  /// extensions (discrepancy.hpp; 0 for a soil's own law): on a surface element at vertical
  /// depth d below the surface the static term is
  ///     R(d) = R + static_gradient_Pa_per_m d + (d < layer_thickness_m ? layer_static_Pa : 0).
  /// normal_stress() gives the law at d = 0 without the layer; the rigid-nose trajectory adds
  /// the depth terms over the wetted nose (src/penetration/depth_strength.hpp). Not with the cap.
  double static_gradient_Pa_per_m = 0;
  double layer_thickness_m = 0;
  double layer_static_Pa = 0;
  bool has_depth_terms() const {
    return static_gradient_Pa_per_m != 0 || (layer_static_Pa != 0 && layer_thickness_m > 0);
  }

  double normal_stress(double normal_speed_mps) const {
    if (normal_speed_mps <= 0) return 0;
    return static_Pa + inertial_B * density_kg_m3 * normal_speed_mps * normal_speed_mps +
           linear_Pa_s_per_m * normal_speed_mps;
  }
  bool valid() const;
};

}  // namespace soilpen

#include <vector>

namespace soilpen {

/// Quality of a resistance law fitted to a cavity-stress table.
struct ResistanceFit {
  ResistanceLaw law;
  double rms_relative_error = 0;  ///< RMS of (fit - data)/data over the points
  double max_relative_error = 0;
  int points = 0;
  bool with_linear_term = false;
};

/// Weighted linear least squares (weights 1/sigma, so each point counts by its relative
/// error) of sigma = R + B rho v^2 (+ C v) to (velocity, stress) pairs; a coefficient that
/// would come out negative is held at zero (active set) since each term is a resistance.
ResistanceFit fit_resistance_law(const std::vector<double>& velocity_mps,
                                 const std::vector<double>& stress_Pa, double density_kg_m3,
                                 bool with_linear_term);

}  // namespace soilpen
