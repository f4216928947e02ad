#include "soilpen/body/cap.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace soilpen {

const char* to_string(InitiationCriterion criterion) {
  return criterion == InitiationCriterion::stud_contact ? "stud_contact" : "cap_energy";
}

bool parse_criterion(std::string_view name, InitiationCriterion& out) {
  for (InitiationCriterion c : {InitiationCriterion::cap_energy, InitiationCriterion::stud_contact})
    if (name == to_string(c)) {
      out = c;
      return true;
    }
  return false;
}

double CapSpec::total_stroke_m() const {
  return zones[0].stroke_m + zones[1].stroke_m + zones[2].stroke_m;
}

double CapSpec::stud_travel_m() const {
  if (criterion == InitiationCriterion::stud_contact) return stud.gap_m;
  return stud_travel_threshold_m > 0 ? stud_travel_threshold_m : total_stroke_m();
}

const char* CapSpec::invalid_reason() const {
  auto finite_positive = [](double x) { return std::isfinite(x) && x > 0; };
  if (!finite_positive(face_diameter_m)) return "face diameter must be > 0";
  for (const CapZone& z : zones) {
    if (!finite_positive(z.thickness_m)) return "zone thickness must be > 0";
    if (!finite_positive(z.diameter_m)) return "zone diameter must be > 0";
    if (!finite_positive(z.stroke_m)) return "zone stroke must be > 0";
    if (!(std::isfinite(cut_depth_m) && cut_depth_m >= 0 && cut_depth_m < z.thickness_m))
      return "cut depth must be >= 0 and less than every zone thickness";
  }
  if (!finite_positive(collapse_coefficient)) return "collapse coefficient must be > 0";
  if (!finite_positive(yield_stress_Pa)) return "yield stress must be > 0";
  if (!(finite_positive(tangent_modulus_Pa) && finite_positive(youngs_modulus_Pa) &&
        tangent_modulus_Pa < youngs_modulus_Pa))
    return "tangent modulus must be > 0 and below Young's modulus";
  if (!(std::isfinite(representative_plastic_strain) && representative_plastic_strain >= 0))
    return "representative plastic strain must be >= 0";
  if (!finite_positive(cowper_symonds_D_per_s) || !finite_positive(cowper_symonds_q))
    return "Cowper-Symonds constants must be > 0";
  if (!(std::isfinite(friction_body_cap) && friction_body_cap >= 0 && friction_body_cap < 1))
    return "body-cap friction must be in [0, 1)";
  if (!(std::isfinite(energy_threshold_J) && energy_threshold_J >= 0))
    return "energy threshold must be >= 0";
  if (!(std::isfinite(stud_travel_threshold_m) && stud_travel_threshold_m >= 0 &&
        stud_travel_threshold_m <= total_stroke_m()))
    return "stud travel threshold must be in [0, total stroke]";
  if (!(std::isfinite(face_mass_kg) && face_mass_kg >= 0)) return "face mass must be >= 0";
  if (criterion == InitiationCriterion::stud_contact) {
    if (stud_travel_threshold_m != 0)
      return "stud travel threshold belongs to criterion cap_energy (stud_contact: the gap)";
    if (!finite_positive(stud.stud_mass_kg)) return "stud mass must be > 0";
    if (!(finite_positive(stud.gap_m) && stud.gap_m <= total_stroke_m()))
      return "stud gap must be > 0 and at most the total stroke";
    if (!finite_positive(stud.capsule_threshold_J)) return "capsule threshold must be > 0";
  }
  return nullptr;
}

CapCrushLaw::CapCrushLaw(const CapSpec& spec) : spec_(spec) {
  if (const char* why = spec.invalid_reason())
    throw std::invalid_argument(std::string("cap: ") + why);
  const double plastic_modulus = spec.youngs_modulus_Pa * spec.tangent_modulus_Pa /
                                 (spec.youngs_modulus_Pa - spec.tangent_modulus_Pa);
  flow_stress_ = spec.yield_stress_Pa + plastic_modulus * spec.representative_plastic_strain;
  double end = 0;
  for (int i = 0; i < 3; ++i) {
    const CapZone& z = spec.zones[i];
    const double ligament = z.thickness_m - spec.cut_depth_m;
    static_load_[i] = (1 + spec.friction_body_cap) * spec.collapse_coefficient * flow_stress_ *
                      std::pow(ligament, 1.5) * std::sqrt(z.diameter_m);
    end += z.stroke_m;
    zone_end_[i] = end;
    rate_scale_[i] = 1.0 / (2.0 * z.diameter_m * spec.cowper_symonds_D_per_s);  // 1/(4 R D)
  }
}

int CapCrushLaw::zone_at(double crush_m) const {
  for (int i = 0; i < 3; ++i)
    if (crush_m < zone_end_[i]) return i;
  return 3;
}

double CapCrushLaw::static_resistance_zone(int zone) const {
  return zone >= 0 && zone < 3 ? static_load_[zone] : 0.0;
}

double CapCrushLaw::resistance(int zone, double crush_rate) const {
  if (zone < 0 || zone >= 3) return 0;
  if (!(crush_rate > 0)) return static_load_[zone];
  const double x = crush_rate * rate_scale_[zone];
  // q = 4 (aluminium) and q = 2 by square roots: same value (to the last bit or so), several
  // times cheaper than pow, and this is inside the crush-rate root of every right-hand side.
  const double q = spec_.cowper_symonds_q;
  const double factor = q == 4   ? std::sqrt(std::sqrt(x))
                        : q == 2 ? std::sqrt(x)
                                 : std::pow(x, 1 / q);
  return static_load_[zone] * (1 + factor);
}

// h(vc) = A sigma_n(v - vc) - P(vc) is decreasing, h(0) > 0, h(v) < 0: safeguarded Newton,
// a step that leaves the bracket [lo, hi] kept by the signs of h replaced by bisection, run
// until the step is below 4 ulp or h is below one rounding of its two terms,
// eps (A sigma_n + P) (the root then is as exact as h can be evaluated), so that the result is a
// smooth function of v for the integrator (a root stopped at a looser tolerance jitters there).
// Without the second test the iteration went on, when the rounding noise of h made the Newton steps
// larger than 4 ulp near the root, by bisections down to the last bit: 5-30 iterations instead of 3
// (a third of a Monte Carlo sample's instructions were here). The bracket is updated before the
// safeguard is applied, so a bisection step is a real step (not the point just evaluated).
double CapCrushLaw::crush_rate(int zone, double face_area, const ResistanceLaw& soil, double v,
                               double start, double* rate_slope) const {
  if (rate_slope) *rate_slope = 0;
  if (zone < 0 || zone >= 3 || !(v > 0)) return 0;
  const double p_static = static_load_[zone];
  if (face_area * soil.normal_stress(v) <= p_static) return 0;
  const double rho_b2 = 2 * soil.inertial_B * soil.density_kg_m3;
  const double inv_q = 1.0 / spec_.cowper_symonds_q;
  double lo = 0, hi = v;
  double vc = start > 0 && start < v ? start : 0.5 * v;
  for (int it = 0; it < 200; ++it) {
    const double p = resistance(zone, vc);
    const double face = face_area * soil.normal_stress(v - vc);
    const double value = face - p;
    // h' = -A sigma_n'(v - vc) - P'(vc), P' = (P - P_s)/(q vc) for Cowper-Symonds.
    const double dp = (p - p_static) * inv_q / vc;
    const double face_slope = face_area * (rho_b2 * (v - vc) + soil.linear_Pa_s_per_m);
    const double slope = -face_slope - dp;
    const auto done = [&](double root) {
      if (rate_slope) *rate_slope = face_slope / (face_slope + dp);
      return root;
    };
    if (std::abs(value) <= std::numeric_limits<double>::epsilon() * (face + p)) return done(vc);
    (value > 0 ? lo : hi) = vc;
    double next = vc - value / slope;
    const bool newton = next > lo && next < hi;
    if (!newton) next = 0.5 * (lo + hi);
    const double step = std::abs(next - vc);
    if (step <= 4 * std::numeric_limits<double>::epsilon() * vc) return done(next);
    // A Newton step below 1e-8 of both vc and the face speed v - vc: the next iterate's
    // error, ~ (h''/2h') step^2 with |h''/h'| ~ 1/vc (the Cowper-Symonds power) or
    // 1/(v - vc) (the soil's quadratic law, where a large static strength leaves the face
    // a vanishing speed), is ~1e-16 of both, the root to its last bits without another
    // evaluation (one of the 3-5 a call took).
    if (newton && step <= 1e-8 * std::min(vc, v - vc)) return done(next);
    vc = next;
  }
  return vc;  // 200 bisections would have reached the last bit long before
}

}  // namespace soilpen
