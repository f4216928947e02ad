// Depth-dependent static strength on the nose (the `overburden` and `surface_layer`
// extensions of the diagnosis, discrepancy.hpp): the law's R becomes, at a surface element
// at vertical depth d below the surface,
//     R(d) = R + g_R d + (d < h ? R_layer : 0)
// (g_R = static_gradient_Pa_per_m, h = layer_thickness_m, R_layer = layer_static_Pa). With
// the tip at path z on a path inclined at theta, the element at axial station s from the tip
// is at d = (z - s) sin(theta), so the extra axial force over the wetted nose is, with
// G0(s) = the axial force of a unit uniform stress on the nose up to station s (friction
// included; NoseGeometry's load moment),
//     F = g_R sin(theta) [ (z - s_w) G0(s_w) + int_0^s_w G0(s) ds ]
//         + R_layer [ G0(s_w) - G0(max(0, z - h / sin(theta))) ],        s_w = min(z, L)
// (integration by parts of int (z - s) dG0). A flat tip disc adds its area times the same
// terms at d = z sin(theta). Valid for the rigid nose (the cap's face is not extended).
#pragma once

#include <vector>

#include "soilpen/body/nose.hpp"
#include "soilpen/soil/resistance_law.hpp"

namespace soilpen {

class DepthStaticForce {
 public:
  /// G0 from the nose's own (C1 Hermite) load-moment table; its integral tabulated at
  /// `points` nodes by the trapezoidal rule (error ~ L^2/points^2 relative, ~1e-7), read
  /// back with the integral of the linear interpolant (C1 in s). `nose` must outlive this.
  DepthStaticForce(const NoseGeometry& nose, const ResistanceLaw& law, int points = 2000);
  /// The extra axial force at tip path z (m) on a path with sin(theta), moving (v > 0).
  double operator()(double path_m, double sin_angle) const;

 private:
  double g0(double s) const;
  double g0_integral(double s) const;
  const NoseGeometry* nose_;  // outlives this (the model's own)
  ResistanceLaw law_;
  ResistanceLaw unit_;  // R = 1, B = C = 0: axial_force_fast then gives G0
  double nose_length_;
  double disc_area_;
  double ds_;
  std::vector<double> g0_, i0_;
};

}  // namespace soilpen
