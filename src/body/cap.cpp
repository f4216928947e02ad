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

// In u = (vc/(4 R_i D))^(1/q), the Cowper-Symonds factor itself (vc = u^q/k, k = 1/(4 R_i D)),
//     h(u) = A sigma_n(v - u^q/k) - P_s (1 + u)
// is decreasing, h(0) > 0, h(u_max) < 0 at vc = v, and smooth at u = 0 (h' = -P_s there),
// where h(vc) has an infinite slope at vc = 0: near the onset of a crush (the face force
// just above a zone's static load) Newton in vc overshot below 0 and bisected, 5-8
// evaluations a call. Safeguarded Newton, a step that leaves the bracket [lo, hi] kept by
// the signs of h replaced by bisection, run until the step is below 4 ulp or h is below one
// rounding of its two terms, eps (A sigma_n + P) (the root then is as exact as h can be
// evaluated), so that the result is a smooth function of v for the integrator (a root
// stopped at a looser tolerance jitters there). The bracket is updated before the safeguard
// is applied, so a bisection step is a real step (not the point just evaluated).
double CapCrushLaw::crush_rate(int zone, double face_area, const ResistanceLaw& soil, double v,
                               double start, double* rate_slope) const {
  if (rate_slope) *rate_slope = 0;
  if (zone < 0 || zone >= 3 || !(v > 0)) return 0;
  const double p_static = static_load_[zone];
  if (face_area * soil.normal_stress(v) <= p_static) return 0;
  const double rho_b2 = 2 * soil.inertial_B * soil.density_kg_m3;
  const double q = spec_.cowper_symonds_q, k = rate_scale_[zone];
  // u = (vc k)^(1/q) and back, by square roots for q = 4 and 2 (as resistance()).
  const auto to_u = [q](double x) {
    return q == 4 ? std::sqrt(std::sqrt(x)) : q == 2 ? std::sqrt(x) : std::pow(x, 1 / q);
  };
  const auto to_vc = [q, k](double u) {
    const double u2 = u * u;
    return (q == 4 ? u2 * u2 : q == 2 ? u2 : std::pow(u, q)) / k;
  };
  double lo = 0, hi = to_u(v * k);
  double u = start > 0 && start < v ? to_u(start * k) : 0.5 * hi;
  double vc = to_vc(u);
  for (int it = 0; it < 200; ++it) {
    const double p = p_static * (1 + u);
    const double face = face_area * soil.normal_stress(v - vc);
    const double value = face - p;
    // h'(u) = -A sigma_n'(v - vc) dvc/du - P_s, dvc/du = q vc/u.
    const double face_slope = face_area * (rho_b2 * (v - vc) + soil.linear_Pa_s_per_m);
    const auto done = [&](double root) {
      // d(vc)/dv = A sigma_n'/(A sigma_n' + P'(vc)), P'(vc) = P_s u/(q vc).
      if (rate_slope) *rate_slope = face_slope / (face_slope + p_static * u / (q * vc));
      return root;
    };
    if (std::abs(value) <= std::numeric_limits<double>::epsilon() * (face + p)) return done(vc);
    const double slope = -face_slope * q * vc / u - p_static;
    (value > 0 ? lo : hi) = u;
    double next = u - value / slope;
    const bool newton = next > lo && next < hi;
    if (!newton) next = 0.5 * (lo + hi);
    const double step = std::abs(next - u);
    const double next_vc = to_vc(next);
    if (step <= 4 * std::numeric_limits<double>::epsilon() * u) return done(next_vc);
    // A Newton step below 1e-8 u (and below 1e-8 u (v - vc)/vc, for a face speed v - vc
    // far below vc): the next iterate's error, ~ (h''/2h') step^2 with |h''/h'| ~ 1/u, is
    // ~1e-16 of vc and of v - vc, the root to its last bits without another evaluation.
    if (newton && step <= 1e-8 * u * std::min(1.0, (v - vc) / vc)) return done(next_vc);
    u = next;
    vc = next_vc;
  }
  return vc;  // 200 bisections would have reached the last bit long before
}

}  // namespace soilpen
