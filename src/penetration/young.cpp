#include "soilpen/penetration/young.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string_view>
#include <utility>

#include "numerics/option_check.hpp"

namespace soilpen {

void YoungInputs::validate() const {
  constexpr std::string_view type = "YoungInputs";
  const std::pair<const char*, double> fields[] = {{"s_number", s_number},
                                                   {"nose_coefficient", nose_coefficient},
                                                   {"mass_kg", mass_kg},
                                                   {"diameter_m", diameter_m}};
  for (const auto& [name, value] : fields)
    detail::require_option(std::isfinite(value) && value > 0, type, name, value,
                           "a finite value > 0");
}

bool YoungInputs::valid() const {
  return detail::valid_options(*this);
}

double young_nose_coefficient(const NoseProfile& nose, double diameter_m) {
  if (!(std::isfinite(diameter_m) && diameter_m > 0))
    throw std::invalid_argument(fmt::format("Young: diameter must be > 0 m, got {}", diameter_m));
  switch (nose.shape) {
    case NoseShape::ogive:
      if (!(nose.crh >= 0.5))
        throw std::invalid_argument(
            fmt::format("Young: ogive CRH must be >= 0.5, got {}", nose.crh));
      return 0.18 * std::sqrt(nose.crh - 0.25) + 0.56;
    case NoseShape::hemisphere:
      return 0.18 * std::sqrt(0.5 - 0.25) + 0.56;  // the tangent ogive of CRH 1/2
    case NoseShape::cone:
      if (!(nose.cone_length_m > 0)) throw std::invalid_argument("Young: cone length must be > 0");
      return 0.25 * nose.cone_length_m / diameter_m + 0.56;
    case NoseShape::flat:
      return 0.56;
    case NoseShape::tabulated:
      break;
  }
  throw std::invalid_argument(
      "Young: the nose coefficient N is defined for ogive, hemisphere, cone and flat noses; a "
      "tabulated nose needs N given explicitly (--young-n)");
}

double young_mass_factor(double mass_kg) {
  return mass_kg < 182.0 ? 0.46 * std::pow(mass_kg, 0.15) : 1.0;
}

YoungEstimate young_estimate(const YoungInputs& inputs, double velocity_mps, double angle_deg) {
  if (!inputs.valid())
    throw std::invalid_argument(fmt::format(
        "Young: expected S, N, mass and diameter finite and > 0, got S = {}, N = {}, m = {} kg, "
        "d = {} m",
        inputs.s_number, inputs.nose_coefficient, inputs.mass_kg, inputs.diameter_m));
  if (!(std::isfinite(velocity_mps) && velocity_mps > 0))
    throw std::invalid_argument(
        fmt::format("Young: expected an impact speed > 0 m/s, got {}", velocity_mps));
  if (!(std::isfinite(angle_deg) && angle_deg > 0 && angle_deg <= 90))
    throw std::invalid_argument(
        fmt::format("Young: expected an impact angle in (0, 90] deg, got {}", angle_deg));

  YoungEstimate e;
  e.s_number = inputs.s_number;
  e.nose_coefficient = inputs.nose_coefficient;
  e.mass_factor = young_mass_factor(inputs.mass_kg);
  const double area = std::numbers::pi * inputs.diameter_m * inputs.diameter_m / 4;
  const double scale = inputs.s_number * inputs.nose_coefficient * e.mass_factor *
                       std::pow(inputs.mass_kg / area, 0.7);
  e.high_velocity_branch = velocity_mps >= kYoungBranchVelocity;
  e.path_m = e.high_velocity_branch
                 ? 0.000018 * scale * (velocity_mps - 30.5)
                 : 0.0008 * scale * std::log1p(2.15e-4 * velocity_mps * velocity_mps);
  e.depth_m = e.path_m * std::sin(angle_deg * std::numbers::pi / 180);
  e.calibres = e.path_m / inputs.diameter_m;
  e.valid = e.calibres >= kYoungMinCalibres;
  return e;
}

double young_s_number_for(const std::vector<YoungSoil>& table, const std::string& soil_name) {
  for (const YoungSoil& s : table)
    if (s.soil_name == soil_name) return s.s_number;
  return -1;
}

}  // namespace soilpen
