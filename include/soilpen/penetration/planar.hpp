// Planar model (3-DOF: horizontal x, vertical z, pitch theta) of the rigid imitator entering
// soil through a free surface (docs/physics.md, the planar model).
//
// Frame: x horizontal in the direction of flight, z vertical DOWN (depth), the ground z = 0.
// Body axis e = (cos theta, sin theta) points from the tail to the tip; theta is the pitch to
// the horizontal, positive nose-down (theta = impact angle at entry, 90 deg vertical); the
// in-plane normal n = (-sin theta, cos theta) = de/dtheta points to the underside. The body is
// a solid of revolution: the nose profile r(s) (s from the tip) followed by a cylinder of the
// calibre to the overall length. Equations of the centre of mass G and the pitch:
//     m dV/dt = F + m g z_hat,    I dw/dt = M,    d(theta)/dt = w,
//     dW/dt = sum over elements of sigma_n (vn + mu |V_t|) dA  (work done on the soil),
// F, M the resultant force and pitching moment about G of the soil stresses.
//
// Force law: the 1-D model's surface-element law on every element of nose AND body
// (Forrestal & Luk 1992 cavity expansion decoupled along the surface normals, as in Warren &
// Poormon 2001, Int. J. Impact Eng. 25:993, for oblique penetration): an element at outward
// normal N moving at V_P has normal speed vn = V_P . N and carries
//     sigma_n = R + B rho vn^2 + C vn   (vn > 0),   0 otherwise,
// normal to it, plus Coulomb friction mu sigma_n opposing its tangential slip V_t = V_P - vn N.
// The free surface: an element above the ground (z < 0) carries nothing. At oblique entry
// the underside wets first, which gives lift and a pitching moment from asymmetric wetting.
// Two regularisations keep the right-hand side continuous (needed by the integrator); both
// are exactly inactive in the axisymmetric case of the 1-D model (90 deg, no yaw):
//  * friction: mu sigma_n k(|V_t| / v_f) along V_t, k(x) = x (2 - x) for x < 1, 1 beyond
//    (Coulomb's direction is undefined at zero slip, e.g. on a flat face);
//  * static strength on the body (the cylinder, whose rings have no axial slope): R k(vn/v_e).
//    A cylinder ring's vn = (lateral speed) cos(psi) has no axial part, so without the ramp
//    its lateral resistance would jump from -2aR to +2aR per unit length as the lateral speed
//    changes sign (dry-friction-like stick); physically the static resistance is mobilised
//    over a small lateral displacement. On the nose the loaded arc moves continuously, and
//    the law is used unregularised, as in the 1-D model.
//
// Discretisation ("rings x sectors"): Gauss-Legendre sectors in the circumferential angle
// psi on [0, pi/2] and mirrored on [pi/2, pi] (the half psi < 0 by the symmetry of planar
// motion; the split is where the body's rings change from loaded to unloaded); on each sector's
// meridian, the wetted and loaded parts of each profile segment (tip disc, ogive arc, cone or
// table segments, cylinder) are found in closed form (depth and vn are linear in s on
// straight segments and sinusoids in the arc angle on an ogive), and each part is integrated
// by Gauss-Legendre rings. The wetting line is thus exact per sector: at 90 deg it is the
// 1-D model's cut s = embedment, and the sectors are exactly symmetric pairs, so the model
// reduces to the 1-D model (the tests check 1e-6 in depth) with no lateral drift at all.
//
// Not modelled: the detonator cap (the rigid nose alone, as the 1-D model with use_cap =
// false), the base of the body and its fins, cavity separation behind the shoulder (the
// cylinder carries load wherever it is wetted and moves into the soil), the crater.
#pragma once

#include <vector>

#include "soilpen/body/imitator.hpp"
#include "soilpen/penetration/trajectory.hpp"
#include "soilpen/soil/resistance_law.hpp"

namespace soilpen {

/// Mass, centre of mass and pitch inertia of the rigid body. From the imitator file
/// (`centre_of_mass_from_tip_mm`, `pitch_inertia_kg_m2`) where given; otherwise derived for a
/// uniform solid of the body's shape (nose profile + cylinder of the calibre to length_m):
///     s_c = int pi r^2 s ds / V,   I = (m / V) int pi r^2 (r^2 / 4 + (s - s_c)^2) ds.
struct MassProperties {
  double mass_kg = 0;
  double centre_of_mass_from_tip_m = 0;
  double pitch_inertia_kg_m2 = 0;  ///< about the transverse axis through the centre of mass
  bool centre_of_mass_given = false;
  bool pitch_inertia_given = false;
};
/// Throws std::invalid_argument if the shape is invalid or length_m < the nose length.
MassProperties mass_properties(const Imitator& imitator);

/// The integrator: CVODE Adams (variable order up to 12, fixed-point iterations) is the
/// fastest for smooth non-stiff motion; CVODE BDF (order <= 5, Newton with a dense
/// difference-quotient Jacobian) for soils with static strength, where the body's lateral
/// static resistance, ramped in over static_onset_speed_mps, is a stiff damping (time
/// constant m v_e / (2 a R L_wet), ~3 us for R = 0.6 MPa and v_e = 0.01 m/s) that would
/// limit Adams' step (measured: 5470 Adams vs 880 BDF steps at 45 deg, 45 m/s).
/// BDF runs at a tenth of rel_tol so that its energy balance matches Adams' (~1e-7).
/// automatic: BDF when the law has static strength (R > 0), Adams otherwise.
enum class PlanarIntegrator { automatic, adams, bdf };

struct PlanarOptions {
  int sectors = 8;  ///< nodes in psi on [0, pi], even: Gauss-Legendre on each half (>= 2)
  int rings = 6;    ///< Gauss-Legendre nodes per wetted part of a profile segment (>= 2)
  double static_onset_speed_mps = 0.01;   ///< v_e: ramp of R on the cylinder (> 0)
  double friction_slip_speed_mps = 0.01;  ///< v_f: friction ramp at small slip (> 0)
  double stop_velocity_mps = 2.5;         ///< speed of the centre of mass (> 0)
  double t_max_s = 0.020;
  double gravity_mps2 = 9.80665;
  double rel_tol = 1e-8;  ///< Adams at this, BDF at a tenth: depth to ~1e-7, energy ~1e-8
  /// Multiplies the absolute tolerances: positions and path 1e-9 m, pitch 1e-10 rad, speeds
  /// 1e-9 m/s, pitch rate 1e-8 rad/s, work 1e-9 of the impact energy (> 0).
  double abs_tol_scale = 1;
  long max_steps = 200000;       ///< bound on integrator steps per solve (never hang)
  double sample_rate_hz = 10e3;  ///< history rate (when recorded)
  /// Bound on the history's samples (>= 2; 2e6 is 200 s at 10 kHz, 80 bytes a sample): a
  /// recorded run that has not stopped when it is reached fails with std::invalid_argument
  /// (exit code 2) naming t_max_s (--t-max) and the bound. No effect without record_history.
  long max_samples = 2000000;
  bool record_history = false;
  /// false: no fixed-rate force samples and no force at the step ends, so peak_force_N is
  /// 0, for callers that read the depth, path, time or energies only (the diagnosis); the
  /// trajectory is the same to the bit (the samples only read the integrator's output).
  /// Not together with record_history.
  bool sample_forces = true;
  PlanarIntegrator integrator = PlanarIntegrator::automatic;
  /// Throws std::invalid_argument naming the first field out of its range (and the range).
  void validate() const;
  bool valid() const;  ///< validate() as a bool
};

enum class PlanarStop {
  stop_velocity,  ///< the centre of mass slowed to stop_velocity_mps in the soil
  t_max,
  left_soil,  ///< the body came out through the surface (broach or ricochet)
};
const char* to_string(PlanarStop reason);

/// Pose and velocity of the body (the ODE state without the work and path).
struct PlanarState {
  double x_m = 0;  ///< tip, horizontal
  double z_m = 0;  ///< tip, depth below the surface
  double pitch_rad = 0;
  double u_mps = 0;  ///< centre of mass velocity, horizontal
  double w_mps = 0;  ///< centre of mass velocity, vertical (down positive)
  double pitch_rate_rad_s = 0;
};

/// Resultant soil load on the body at a state.
struct PlanarLoad {
  double force_x_N = 0;
  double force_z_N = 0;       ///< down positive: a lift is negative
  double force_axial_N = 0;   ///< along e (a resistance is negative)
  double force_normal_N = 0;  ///< along n (towards the underside)
  double moment_N_m = 0;      ///< about G, positive nose-down (d theta/dt > 0)
  double power_W = 0;         ///< rate of work done on the soil (>= 0)
  double wetted_area_m2 = 0;
};

struct PlanarSample {
  double t_s, x_m, depth_m, pitch_deg, speed_mps, pitch_rate_rad_s;
  double force_x_N, force_z_N, moment_N_m, path_m;
};

struct PlanarResult {
  double depth_m = 0;       ///< final vertical depth of the nose tip below the surface
  double max_depth_m = 0;   ///< deepest tip position along the way
  double path_m = 0;        ///< arc length of the tip's track
  double horizontal_m = 0;  ///< horizontal travel of the tip
  double time_s = 0;
  double impact_velocity_mps = 0;
  double impact_angle_deg = 0;
  double impact_energy_J = 0;
  double final_pitch_deg = 0;         ///< to the horizontal, nose-down positive
  double final_path_angle_deg = 0;    ///< of the centre of mass velocity, down positive
  double final_velocity_mps = 0;      ///< speed of the centre of mass
  double final_kinetic_energy_J = 0;  ///< translation + rotation
  double final_rotational_energy_J = 0;
  double soil_work_J = 0;
  double gravity_work_J = 0;
  /// |impact energy + gravity work - soil work - final kinetic energy| / impact energy
  double energy_balance_rel_error = 0;
  /// |F| at the step ends and on the sample_rate_hz grid (the same with and without the
  /// history)
  double peak_force_N = 0;  ///< 0 without PlanarOptions::sample_forces
  PlanarStop stop_reason = PlanarStop::stop_velocity;
  bool left_soil = false;      ///< came out through the surface
  bool broached = false;       ///< left the soil after having been fully below the surface
  bool ricochet = false;       ///< left the soil without ever being fully below it
  bool turned_upward = false;  ///< the tip's vertical velocity became negative in the soil
  long steps = 0;
  long load_evaluations = 0;  ///< right-hand side and output evaluations of the load
  MassProperties mass;
  std::vector<PlanarSample> history;  ///< at sample_rate_hz, when requested
};

/// The planar forward model. Cheap to copy; solve() is const and thread-safe (each thread
/// reuses its own CVODE solver).
class PlanarModel {
 public:
  /// Throws std::invalid_argument for an invalid law, mass or shape.
  PlanarModel(const Imitator& imitator, const ResistanceLaw& law);
  /// Impact at the first contact of the body with the surface, the velocity along the axis,
  /// no pitch rate. Throws std::invalid_argument for invalid conditions/options and
  /// NumericalError when the integrator fails or the step bound is hit. Every result is checked
  /// against the invariants of invariants.hpp (NumericalError naming the one violated).
  PlanarResult solve(const ImpactConditions& impact, const PlanarOptions& options = {}) const;

  /// The same body with another mass, centre of mass, pitch inertia or friction, and another
  /// law: bit-identical to PlanarModel(imitator, law), without rebuilding the surface segments
  /// and the volume moments (the diagnosis fits the centre of mass, so it re-targets one model
  /// per solve). Throws std::invalid_argument if the imitator's nose, diameter or length
  /// differ from this model's, or as the constructor.
  PlanarModel with(const Imitator& imitator, const ResistanceLaw& law) const;

  /// The soil load at a state (the ODE's force), with the options' discretisation.
  PlanarLoad load(const PlanarState& state, const PlanarOptions& options = {}) const;
  /// Depth of the deepest point of the body relative to the tip's depth, at pitch theta.
  double lowest_point_below_tip(double pitch_rad) const;

  const Imitator& imitator() const { return imitator_; }
  const ResistanceLaw& law() const { return law_; }
  const MassProperties& mass() const { return mass_; }

  /// The body's volume moments about the tip: V = int pi r^2 ds, S1 = int pi r^2 s ds,
  /// J = int pi r^2 (r^2/4 + s^2) ds (public for mass_properties).
  struct VolumeMoments {
    double volume_m3 = 0, first_m4 = 0, second_m5 = 0;
  };

  /// A meridian piece of the surface (public for the implementation's helpers).
  struct Segment {
    enum Kind { disc, straight, arc } kind;
    double t0, t1;              ///< parameter range: rho (disc), s (straight), phi (arc)
    double s0, r0;              ///< straight: start station and radius; r = r0 + slope (s - s0)
    double slope;               ///< straight: dr/ds
    double sec, sin_b, cos_b;   ///< straight: sqrt(1 + slope^2) and the slope angle's sin, cos
    double ro, offset, length;  ///< arc: ogive radius, Ro - a, nose length
    bool body;                  ///< the cylinder (regularised static term)
  };

 private:
  Imitator imitator_;
  ResistanceLaw law_;
  VolumeMoments moments_;
  MassProperties mass_;
  std::vector<Segment> segments_;
  double nose_length_ = 0;
};

}  // namespace soilpen
