#include "penetration/depth_strength.hpp"

#include <algorithm>
#include <cmath>

namespace soilpen {

DepthStaticForce::DepthStaticForce(const NoseGeometry& nose, const ResistanceLaw& law, int points)
    : nose_(&nose),
      law_(law),
      nose_length_(nose.nose_length_m()),
      disc_area_(nose.tip_disc_area_m2()) {
  unit_.static_Pa = 1;
  unit_.inertial_B = 0;
  unit_.linear_Pa_s_per_m = 0;
  ds_ = nose_length_ / points;
  g0_.resize(static_cast<std::size_t>(points) + 1);
  i0_.assign(g0_.size(), 0.0);
  for (std::size_t k = 0; k < g0_.size(); ++k) {
    // axial_force_fast includes the tip disc at embedment >= 0; G0 here is the surface's.
    g0_[k] = g0(static_cast<double>(k) * ds_);
  }
  for (std::size_t k = 1; k < g0_.size(); ++k)
    i0_[k] = i0_[k - 1] + 0.5 * ds_ * (g0_[k - 1] + g0_[k]);
}

double DepthStaticForce::g0(double s) const {
  if (s <= 0) return 0;
  // axial_force_fast includes the tip disc at embedment >= 0; G0 here is the surface's.
  return nose_->axial_force_fast(unit_, std::min(s, nose_length_), 1.0) - disc_area_;
}

double DepthStaticForce::g0_integral(double s) const {
  if (s <= 0) return 0;
  const double x = std::min(s, nose_length_) / ds_;
  const auto k = std::min(static_cast<std::size_t>(x), g0_.size() - 2);
  const double w = x - static_cast<double>(k);
  // The integral of the linear interpolant over the partial panel.
  return i0_[k] + ds_ * w * (g0_[k] + 0.5 * w * (g0_[k + 1] - g0_[k]));
}

double DepthStaticForce::operator()(double path_m, double sin_angle) const {
  if (!(path_m > 0)) return 0;
  const double wetted = std::min(path_m, nose_length_);
  double force = 0;
  if (law_.static_gradient_Pa_per_m != 0) {
    force += law_.static_gradient_Pa_per_m * sin_angle *
             ((path_m - wetted) * g0(wetted) + g0_integral(wetted) + disc_area_ * path_m);
  }
  if (law_.layer_static_Pa != 0 && law_.layer_thickness_m > 0) {
    const double top = std::clamp(path_m - law_.layer_thickness_m / sin_angle, 0.0, wetted);
    force += law_.layer_static_Pa * (g0(wetted) - g0(top));
    if (path_m * sin_angle < law_.layer_thickness_m) force += law_.layer_static_Pa * disc_area_;
  }
  return force;
}

}  // namespace soilpen
