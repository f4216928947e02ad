// Detonator cap: a lumped crush model of the aluminium cap at the nose tip, and the study's
// energy-threshold initiation criterion.
//
// Geometry. The cap is a thin-walled cup ahead of the nose: a flat soil-facing face of
// diameter D_f, and a crushable wall of three zones (tip first), each with thickness t_i,
// mean diameter D_i and a crush stroke h_i; the total stroke h_1 + h_2 + h_3 is the cap's
// protrusion ahead of the nose station where the nose radius equals D_f/2. When it has
// bottomed out the face is flush with the nose, which then acts as a blunt nose with a flat
// tip of diameter D_f.
//
// Collapse load of zone i (thin-walled plastic folding, Alexander 1960, Q. J. Mech. Appl.
// Math. 13:10, in the form P = k sigma0 t^1.5 sqrt(D) with k calibrated):
//     P_i = k sigma0 (t_i - d_cut)^1.5 sqrt(D_i),
// the cuts of depth d_cut thinning the wall (assumption: the ligament carries the fold).
// sigma0 is the flow stress of the bilinear (*MAT_PLASTIC_KINEMATIC) aluminium at a
// representative plastic strain eps_r of the folds: sigma0 = sigma_y + E_p eps_r with the
// plastic modulus E_p = E E_t/(E - E_t) (sigma_y = 240 MPa, E_t = 1050 MPa from the study).
//
// Velocity dependence -- the mechanism chosen (the issue asks for one): a rigid-plastic cap
// crushed to its full stroke would absorb the same energy at every impact speed, yet the
// study finds the margin grows with velocity. The cap's flow stress is rate dependent: the
// Cowper-Symonds law sigma0_dyn = sigma0 (1 + (eps_dot/D)^(1/q)), with D = 6500 1/s, q = 4
// for aluminium alloys (Jones, Structural Impact, CUP 1989, Table 8.1), and the mean strain
// rate of axial folding of a tube eps_dot = V_crush/(4 R) (Abramowicz & Jones 1984, Int. J.
// Impact Eng. 2:179), R = D_i/2. Faster impacts crush faster, so the same stroke costs more
// energy. A zone whose (static) load the soil never reaches stays intact, which is how a
// slow impact into soft soil leaves the stud short.
//
// Friction. Body-cap friction mu_bc (0.15 in the study) adds mu_bc P to the resistance
// while the wall slides on the body during crushing (assumption: the normal force of the
// sliding contact is of the order of the collapse load). Cap-soil friction (0.4) acts on the
// nose surface through the imitator's friction coefficient.
//
// Dynamics (massless face, face_mass_kg = 0, the default). The face carries no inertia, so at
// every instant the soil force on the face balances what the cap transmits: A_f sigma_n(v -
// v_c) = (1 + mu_bc) P(delta, v_c) while it crushes at rate v_c = d(delta)/dt > 0; when A_f
// sigma_n(v) is below the static load of the current zone the cap does not crush and transmits
// A_f sigma_n(v). This keeps the ODE non-stiff (no face mass, no contact stiffness).
//
// Dynamics (inertial face, face_mass_kg = m_f > 0): the face and what rides on it ahead of the
// crushing wall is a rigid mass m_f with its own speed u, part of the imitator's mass M (the
// body behind the wall has M_b = M - m_f). While it crushes (v_c = v - u > 0)
//     m_f du/dt = -A_f sigma_n(u) + R(v_c) + m_f g_s,   M_b dv/dt = -R(v_c) - F_nose + M_b g_s,
// R = (1 + mu_bc) P_i (1 + (v_c/(4 R_i D))^(1/q)); when it does not, face and body move
// together and the wall carries N = A_f sigma_n(v) - m_f (A_f sigma_n(v) + F_nose)/M, which
// starts the crush when it exceeds the zone's static load. When the cap bottoms out with
// v_c > 0 the face strikes the body (perfectly plastic: common speed by momentum) and the
// lost 1/2 m_f M_b/M v_c^2 is dissipated in the cap (added to E_cap). Derivation and
// validity: docs/physics.md (the cap section).
//
// Criterion, one of two (InitiationCriterion):
//  - cap_energy (the default; the study's proposal): initiation when the energy dissipated
//    in the cap-soil interaction, E_cap = int (1 + mu_bc) P d(delta), reaches
//    energy_threshold_J; optionally also the stud (which follows the crush) travels at least
//    stud_travel_threshold_m.
//  - stud_contact (the study names the stud's contact with the detonator's capsule as what
//    initiates): the stud, a rigid mass m_s carried by the crushing wall, closes a gap g to
//    the capsule; when the crush reaches g it strikes the capsule at the crush rate
//    v_contact and delivers E_contact = 1/2 m_s v_contact^2 (StudContact); initiation when
//    E_contact reaches capsule_threshold_J. No contact (crush < g): no initiation. The stud
//    rides with the massless face, so its mass does not enter the trajectory; its energy is
//    an impact energy on the capsule, not part of the body's energy balance.
#pragma once

#include <array>
#include <string_view>

#include "soilpen/soil/resistance_law.hpp"

namespace soilpen {

struct CapZone {
  double thickness_m = 0.8e-3;
  double diameter_m = 0.030;
  double stroke_m = 0.6e-3;
};

enum class InitiationCriterion { cap_energy, stud_contact };
/// "cap_energy" | "stud_contact" (the [cap] key criterion and the JSON key of the results).
const char* to_string(InitiationCriterion criterion);
/// The criterion named `name`; false when the name is none of them.
bool parse_criterion(std::string_view name, InitiationCriterion& out);

/// The stud-capsule criterion: a stud of mass stud_mass_kg closes gap_m to the capsule as the
/// cap crushes, and initiates it when 1/2 m_s v_contact^2 reaches capsule_threshold_J.
struct StudContact {
  double stud_mass_kg = 0;
  double gap_m = 0;
  double capsule_threshold_J = 0;
  /// E_contact = 1/2 m_s v_contact^2 at contact speed v_contact (the crush rate at crush g).
  double contact_energy_J(double contact_speed_mps) const {
    return 0.5 * stud_mass_kg * contact_speed_mps * contact_speed_mps;
  }
};

struct CapSpec {
  double face_diameter_m = 0.030;
  std::array<CapZone, 3> zones{};  ///< in crush order, tip first
  double cut_depth_m = 0;
  double collapse_coefficient = 6.0;  ///< k in P = k sigma0 t^1.5 sqrt(D) (calibrated)
  double yield_stress_Pa = 240e6;
  double tangent_modulus_Pa = 1050e6;
  double youngs_modulus_Pa = 70e9;
  double representative_plastic_strain = 0.1;
  double cowper_symonds_D_per_s = 6500;
  double cowper_symonds_q = 4;
  double friction_body_cap = 0.15;
  double energy_threshold_J = 5.0;
  double stud_travel_threshold_m = 0;  ///< 0: energy criterion only
  InitiationCriterion criterion = InitiationCriterion::cap_energy;
  StudContact stud{};  ///< used with criterion stud_contact only
  /// Mass of the face ahead of the crushing wall (the [cap] key face_mass_g); 0: the massless
  /// face, whose crush rate is set by the quasi-static balance.
  double face_mass_kg = 0;

  double total_stroke_m() const;
  /// The threshold of the criterion in use: energy_threshold_J or stud.capsule_threshold_J.
  double initiation_threshold_J() const {
    return criterion == InitiationCriterion::stud_contact ? stud.capsule_threshold_J
                                                          : energy_threshold_J;
  }
  /// The crush at which the stud meets the capsule: the gap (stud_contact), else the stud
  /// travel threshold, else the total stroke.
  double stud_travel_m() const;
  /// nullptr when valid, else what is wrong (for error messages).
  const char* invalid_reason() const;
  bool valid() const { return invalid_reason() == nullptr; }
};

/// The cap's crush resistance (collapse load plus body-cap friction) as a function of crush
/// and crush rate: one evaluating function, per the zone the crush is in.
class CapCrushLaw {
 public:
  explicit CapCrushLaw(const CapSpec& spec);

  /// Zone index (0, 1, 2) at crush delta, 3 when bottomed out.
  int zone_at(double crush_m) const;
  /// Static resistance (1 + mu_bc) P_i of the zone at crush delta (0 beyond the stroke).
  double static_resistance(double crush_m) const {
    return static_resistance_zone(zone_at(crush_m));
  }
  double static_resistance_zone(int zone) const;
  /// Dynamic resistance at crush rate v_c >= 0 (Cowper-Symonds factor).
  double resistance(int zone, double crush_rate_mps) const;
  /// Crush rate v_c of the massless face of area A_f on soil `soil` at body speed v: the root
  /// of A_f sigma_n(v - v_c) = resistance(zone, v_c) in (0, v), 0 when A_f sigma_n(v) does
  /// not exceed the zone's static resistance (or zone 3). Converged to the last bits (a
  /// smooth function of v, whatever the first guess `start`, e.g. the previous rate).
  /// With rate_slope: also d(v_c)/dv there, A_f sigma_n'/(A_f sigma_n' + P'(v_c)) (0 where
  /// v_c is 0), from the last Newton iterate: a first guess at a nearby speed.
  double crush_rate(int zone, double face_area_m2, const ResistanceLaw& soil, double speed_mps,
                    double start = 0, double* rate_slope = nullptr) const;
  /// Crush at the end of zone i (cumulative stroke).
  double zone_end_m(int zone) const { return zone_end_[zone]; }
  double flow_stress_Pa() const { return flow_stress_; }
  const CapSpec& spec() const { return spec_; }

 private:
  CapSpec spec_;
  double flow_stress_;
  std::array<double, 3> static_load_{};  // (1 + mu_bc) P_i
  std::array<double, 3> zone_end_{};
  std::array<double, 3> rate_scale_{};  // 1/(4 R_i D)
};

}  // namespace soilpen
