// Trajectory (1-D baseline): the rigid imitator moves along its impact direction on a
// straight path into the soil, decelerated by the nose force and driven by gravity,
//     m dv/dt = -F(z, v) + m g sin(theta),   dz/dt = v,   dW/dt = F v,
// z the path length of the tip below the surface, W the work done on the soil. Vertical
// depth = z sin(theta). Integrated with SUNDIALS CVODE; root-finding stops it at the stop
// velocity (2.5 m/s by default, as in the study's FE runs), and restarts the integrator at
// the force kink where the nose becomes fully embedded. t_max bounds the physical time.
// From full embedment on (the cap no longer crushing) the force is c0 + c1 v + c2 v^2 and
// the rest of the run is the exact closed form (TrajectoryOptions::closed_form_tail), so
// CVODE integrates only the entry (and the crush): ~55 steps rigid, ~83 with the cap at
// 45 m/s, 80 deg; 0.86 M / 1.75 M instructions per solve (callgrind), about 105 / 240 us on
// the idle 2-core EPYC scaled from the 262 / 683 us measured before (README, Benchmarks).
// CVODE's Adams method was measured faster than ARKODE's ERK (Verner 8(5,6)) here at equal
// accuracy: 117 vs 138 steps and 206 vs 405 us per solve at rel_tol 1e-8 (45 m/s, 80 deg,
// whole run, before the closed-form tail).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "soilpen/cap.hpp"
#include "soilpen/filter.hpp"
#include "soilpen/imitator.hpp"
#include "soilpen/nose.hpp"
#include "soilpen/resistance_law.hpp"

namespace soilpen {

struct ImpactConditions {
  double velocity_mps = 45;
  double angle_deg = 80;  ///< impact angle to the horizontal, in (0, 90]
  bool valid() const;
};

struct TrajectoryOptions {
  double stop_velocity_mps = 2.5;  ///< 0 allowed only when the law has static strength
  double t_max_s = 0.020;
  double gravity_mps2 = 9.80665;
  double rel_tol = 1e-9;
  long max_steps = 100000;  ///< bound on integrator steps per solve (never hang)
  /// Fixed rate of the force history for the CFC filter: 10 kHz is 33 x CFC 300 (J211 asks
  /// for >= 10 x CFC); the filter's coefficients are computed for the rate used.
  double sample_rate_hz = 10e3;
  CfcFilterOptions filter;
  bool record_history = false;  ///< keep the sampled history in the result
  bool use_cap = true;          ///< false: the rigid nose alone, even if a cap is given
  /// Once the nose is fully embedded (and a cap no longer crushes) the force depends on the
  /// speed alone, F = c0 + c1 v + c2 v^2, and the rest of the run has an exact closed form
  /// (used when c2 > 0 and the body decelerates there). false: CVODE integrates the whole
  /// run (the tests compare the two).
  bool closed_form_tail = true;
  bool valid() const;
};

enum class StopReason { stop_velocity, at_rest, t_max };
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
  double criterion_energy_J = 0;  ///< the quantity compared with the threshold (E_cap)
  double energy_threshold_J = 0;
  double margin_J = 0;  ///< criterion - threshold
  bool initiated = false;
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
  /// Throws std::invalid_argument for invalid conditions/options, NumericalError when the
  /// integrator fails or the step bound is hit.
  TrajectoryResult solve(const ImpactConditions& impact,
                         const TrajectoryOptions& options = {}) const;

  const Imitator& imitator() const { return imitator_; }
  const ResistanceLaw& law() const { return law_; }
  const NoseGeometry& nose() const { return nose_; }
  /// Axial soil force at path embedment z and speed v (the ODE's force).
  double force(double path_m, double speed_mps) const;

 private:
  Imitator imitator_;
  ResistanceLaw law_;
  NoseGeometry nose_;
};

}  // namespace soilpen
