// Trajectory (1-D baseline): the rigid imitator moves along its impact direction on a
// straight path into the soil, decelerated by the nose force and driven by gravity,
//     m dv/dt = -F(z, v) + m g sin(theta),   dz/dt = v,   dW/dt = F v,
// z the path length of the tip below the surface, W the work done on the soil. Vertical
// depth = z sin(theta). The rigid entry (to full embedment) needs no general integrator: in z,
// dv/dz = -(a/v + c + b v)/m + g sin(theta)/v, a, b, c the nose's load moments times R, C,
// B rho, polynomials on each coarse piece of the moment table: one Taylor-series step per
// piece, the time t = int dz/v (TrajectoryIntegrator::series, trajectory_series.cpp).
// CVODE's Adams method where that does not apply and as the tests' reference
// (TrajectoryIntegrator::cvode); Dormand-Prince 5(4) with the cap: its events (zone
// ends, crush start and stop, body contact, stud, full embedment) each restart the
// integrator, and a one-step method restarts at full order where a multistep one restarts at
// order 1. Root-finding stops a run at the stop velocity (2.5 m/s by default, as in the
// study's FE runs) and restarts at full embedment's force kink; t_max bounds the time.
// From full embedment on (the cap no longer crushing) the force is c0 + c1 v + c2 v^2 and
// the rest of the run is the exact closed form (TrajectoryOptions::closed_form_tail). The
// cost per solve is measured by tools/instructions (bench/results/).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "soilpen/body/cap.hpp"
#include "soilpen/body/imitator.hpp"
#include "soilpen/body/nose.hpp"
#include "soilpen/penetration/filter.hpp"
#include "soilpen/soil/resistance_law.hpp"

namespace soilpen {

struct ImpactConditions {
  double velocity_mps = 45;
  double angle_deg = 80;  ///< impact angle to the horizontal, in (0, 90]
  bool valid() const;
};

/// How the straight path is integrated. With a massless cap face, series is the project's own
/// Dormand-Prince 5(4) with its event location (src/numerics/dormand_prince.hpp) and cvode
/// ARKODE's Dormand-Prince with SUNDIALS' root finding (the tests' reference); an inertial
/// face integrates with CVODE's BDF under both.
enum class TrajectoryIntegrator {
  /// Its entry (until full embedment) by Taylor series of v and 1/v in the path over the
  /// coarse pieces of the nose's load-moment table (src/penetration/trajectory_series.cpp), then
  /// the closed-form tail; CVODE where neither applies (depth-dependent strength, a run to
  /// rest, no inertial term or no deceleration after the entry).
  series,
  cvode,  ///< CVODE's Adams method throughout (the reference of the tests)
};

struct TrajectoryOptions {
  double stop_velocity_mps = 2.5;  ///< 0 allowed only when the law has static strength
  double t_max_s = 0.020;
  double gravity_mps2 = 9.80665;
  /// The integrator's relative tolerance, checked by the convergence study of
  /// TrajectoryConvergence.DefaultToleranceAgainstTightReference (trainer, dry sand, 80 deg,
  /// 35/45/57 m/s, with and without the cap, rel_tol 1e-6 ... 1e-12): at 1e-9 depth, soil work
  /// and cap energy are within 5.0e-9 of the rel_tol 1e-12 answer (rigid: 9.4e-10, its entry by
  /// series whatever the tolerance; required: 1e-6). The cap's runs at 1e-6 ... 1e-8 are within
  /// 6.4e-9 there too, in 13-17 steps instead of 17-18; not adopted, measured on these three
  /// cases only. CVODE, where the series does not apply, was measured before at 1e-8 (flips the
  /// knife-edge model choice of
  /// Diagnose.ADatumOffsetThatOverburdenMimicsIsAmbiguousWithASuggestion) and 1e-7 (energy
  /// balance 8.4e-7 at 35 m/s).
  double rel_tol = 1e-9;
  /// Multiplies the integrator's absolute floors (1 nm, 1 nm/s, 1e-9 of the impact energy
  /// for the soil work and the cap energy, 1e-12 m for the crush). A component is controlled
  /// to rel_tol or to its floor, whichever is larger, so a tight reference lowers both: a
  /// barely crushed cap (E_cap ~ 4 mJ) is otherwise resolved to its floor, ~1e-6 of itself.
  double abs_tol_scale = 1;
  long max_steps = 100000;  ///< bound on integrator steps per solve (never hang)
  /// Fixed rate of the force history for the CFC filter: 10 kHz is 33 x CFC 300 (J211 asks
  /// for >= 10 x CFC); the filter's coefficients are computed for the rate used.
  double sample_rate_hz = 10e3;
  CfcFilterOptions filter;
  /// Bound on the fixed-rate samples a solve keeps (>= 2): 2e6 is 200 s at 10 kHz, 32 bytes
  /// a sample (56 with the cap) and 88 more in the history when it is recorded. The samples
  /// feed the CFC-filtered peak force and the history; a run that has not stopped when the
  /// bound is reached fails with std::invalid_argument (exit code 2) naming t_max_s
  /// (--t-max) and the bound: decimating would break the filter's sampling requirement
  /// (>= 10 x CFC), and a run that long is a slow sinking at the terminal speed whose end
  /// state is wanted without a history. Not applied with stop_when_cap_settled, which keeps
  /// no history.
  long max_samples = 2000000;
  bool record_history = false;  ///< keep the sampled history in the result
  /// false: no fixed-rate force samples and no CFC filter (peak_force_filtered_N is 0 and
  /// the peak force comes from the step ends), for callers that read the depth, path, time
  /// or energies only (fits, diagnosis). Not together with record_history.
  bool sample_forces = true;
  TrajectoryIntegrator integrator = TrajectoryIntegrator::series;
  bool use_cap = true;  ///< false: the rigid nose alone, even if a cap is given
  /// Once the nose is fully embedded (and a cap no longer crushes) the force depends on the
  /// speed alone, F = c0 + c1 v + c2 v^2, and the rest of the run has an exact closed form
  /// (used when c2 > 0 and the body decelerates there). false: CVODE integrates the whole
  /// run (the tests compare the two).
  bool closed_form_tail = true;
  /// For limit states that read only the cap (the reliability's g = E_cap - threshold): end
  /// the solve (StopReason::cap_settled) at the first step end where the cap provably can no
  /// longer crush: it does not crush there (bottomed out, or the face force A_f sigma_n(v) is
  /// at most the current zone's static load) and the soil force at the stop velocity with the
  /// nose wetted as there, F(z, v_stop), exceeds the drive m g sin(theta). Every later force
  /// is at least that (sigma_n grows with the speed, the wetted nose with the path, every
  /// ring's load is >= 0), so the body only slows down from there, the face force never again
  /// reaches the zone's load and E_cap, the crush and the stud are final. A full solve
  /// reports its cap values from the same settling point, so these are bit-identical to it
  /// (TrajectoryCapSettled tests it). The force sampling, the CFC filter and the history are
  /// skipped: depth, path, time, work and the peak forces are those at the stop (the peaks
  /// from the step ends only; peak_force_filtered_N is 0). No effect without a cap.
  /// Not together with record_history.
  bool stop_when_cap_settled = false;
  /// Throws std::invalid_argument naming the first field out of its range (and the range).
  void validate() const;
  bool valid() const;  ///< validate() as a bool
};

/// cap_settled: only with TrajectoryOptions::stop_when_cap_settled.
enum class StopReason { stop_velocity, at_rest, t_max, cap_settled };
const char* to_string(StopReason reason);

struct TrajectorySample {
  double t_s, path_m, depth_m, velocity_mps, acceleration_mps2, force_N, force_filtered_N;
  double cap_force_N = 0;  ///< soil force on the cap face (0 without a cap)
  double cap_force_filtered_N = 0;
  double cap_crush_m = 0;
  double cap_energy_J = 0;
};

/// The cap's part of a result (present when the imitator has a cap and use_cap is set).
struct CapResult {
  double energy_J = 0;                   ///< E_cap = int (1 + mu_bc) P d(delta)
  double energy_fraction = 0;            ///< E_cap / impact energy
  double crush_m = 0;                    ///< final crush
  double crush_complete_at_depth_m = 0;  ///< vertical depth of the body when crushing ended
  double stud_displacement_m = 0;        ///< follows the crush
  double stud_velocity_mps = 0;          ///< crush rate when the stud reached the capsule
  bool stud_reached_capsule = false;
  double peak_face_force_N = 0;
  double peak_face_force_time_s = 0;
  double peak_face_force_path_m = 0;
  /// The quantity compared with the threshold: E_cap (cap_energy) or the stud's contact
  /// energy 1/2 m_s v_contact^2 (stud_contact, 0 without contact).
  double criterion_energy_J = 0;
  double energy_threshold_J = 0;  ///< the criterion's threshold (CapSpec::initiation_threshold_J)
  double margin_J = 0;            ///< criterion - threshold
  bool initiated = false;
  InitiationCriterion criterion = InitiationCriterion::cap_energy;
};

struct TrajectoryResult {
  double depth_m = 0;  ///< vertical depth of the nose tip below the undisturbed surface
  double path_m = 0;   ///< path of the nose tip (the cap face when there is a cap)
  double time_s = 0;
  double impact_velocity_mps = 0;
  double impact_angle_deg = 0;
  double impact_energy_J = 0;
  double soil_work_J = 0;
  double gravity_work_J = 0;
  double final_velocity_mps = 0;
  double final_kinetic_energy_J = 0;
  /// |impact energy + gravity work - soil work - final kinetic energy| / impact energy
  double energy_balance_rel_error = 0;
  double peak_force_N = 0;
  double peak_force_filtered_N = 0;
  StopReason stop_reason = StopReason::stop_velocity;
  long steps = 0;
  std::optional<CapResult> cap;           ///< with a cap
  std::vector<TrajectorySample> history;  ///< at sample_rate_hz, when requested
};

/// The forward model: imitator + resistance law -> trajectory. Cheap to copy; solve() is
/// const and thread-safe (each thread reuses its own CVODE solver and SUNContext).
class PenetrationModel {
 public:
  PenetrationModel(const Imitator& imitator, const ResistanceLaw& law);
  /// The same imitator and discretised nose with another law: a copy, far cheaper than a new
  /// model (building the nose's rings and moment table costs ~0.2 ms, a third of a solve),
  /// for fits that solve one imitator under many laws. Throws std::invalid_argument for an
  /// invalid law.
  PenetrationModel with_law(const ResistanceLaw& law) const;
  /// A model of another imitator with the same nose profile and diameter (mass, friction and
  /// cap may differ) under another law, bit-identical to PenetrationModel(imitator, law): the
  /// rings are reused and only the load-moment table is rebuilt when the friction differs
  /// (NoseGeometry::with_friction), for the Monte Carlo, which samples friction and cap.
  /// Throws std::invalid_argument for another nose shape, an invalid law or mass <= 0.
  PenetrationModel with_imitator(const Imitator& imitator, const ResistanceLaw& law) const;
  /// Throws std::invalid_argument for invalid conditions/options, NumericalError when the
  /// integrator fails or the step bound is hit. Every result is checked
  /// against the invariants of invariants.hpp (NumericalError naming the one violated).
  TrajectoryResult solve(const ImpactConditions& impact,
                         const TrajectoryOptions& options = {}) const;

  const Imitator& imitator() const { return imitator_; }
  const ResistanceLaw& law() const { return law_; }
  const NoseGeometry& nose() const { return nose_; }
  /// Axial soil force at path embedment z and speed v (the ODE's force).
  double force(double path_m, double speed_mps) const;

 private:
  PenetrationModel(const Imitator& imitator, const ResistanceLaw& law, NoseGeometry nose);
  Imitator imitator_;
  ResistanceLaw law_;
  NoseGeometry nose_;
};

}  // namespace soilpen
