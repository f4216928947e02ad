#include "soilpen/penetration/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>

#include "numerics/ode.hpp"
#include "numerics/option_check.hpp"
#include "penetration/trajectory_solve.hpp"
#include "soilpen/errors.hpp"
#include "soilpen/penetration/invariants.hpp"

namespace soilpen {

bool ImpactConditions::valid() const {
  return std::isfinite(velocity_mps) && velocity_mps > 0 && std::isfinite(angle_deg) &&
         angle_deg > 0 && angle_deg <= 90;
}

void TrajectoryOptions::validate() const {
  constexpr std::string_view type = "TrajectoryOptions";
  detail::require_option(std::isfinite(stop_velocity_mps) && stop_velocity_mps >= 0, type,
                         "stop_velocity_mps", stop_velocity_mps, "finite and >= 0 m/s");
  detail::require_option(std::isfinite(t_max_s) && t_max_s > 0, type, "t_max_s", t_max_s,
                         "finite and > 0 s");
  detail::require_option(std::isfinite(gravity_mps2) && gravity_mps2 >= 0, type, "gravity_mps2",
                         gravity_mps2, "finite and >= 0 m/s^2");
  detail::require_option(rel_tol > 0 && rel_tol <= 1e-4, type, "rel_tol", rel_tol, "in (0, 1e-4]");
  detail::require_option(std::isfinite(abs_tol_scale) && abs_tol_scale > 0, type, "abs_tol_scale",
                         abs_tol_scale, "finite and > 0");
  detail::require_option(max_steps > 0, type, "max_steps", max_steps, "> 0");
  detail::require_option(max_samples >= 2, type, "max_samples", max_samples, ">= 2");
  filter.validate();
  // The range names the filter's class: formatted only when the check fails (validate() runs
  // on every solve).
  if (!(std::isfinite(sample_rate_hz) && sample_rate_hz >= 10 * filter.cfc))
    detail::require_option(false, type, "sample_rate_hz", sample_rate_hz,
                           fmt::format("finite and >= 10 x filter.cfc = {} Hz", 10 * filter.cfc));
  detail::require_option(!(stop_when_cap_settled && record_history), type, "stop_when_cap_settled",
                         stop_when_cap_settled,
                         "false when record_history is set (a settled stop keeps no history)");
  detail::require_option(sample_forces || !record_history, type, "sample_forces", sample_forces,
                         "true when record_history is set (the history is the samples)");
  detail::require_option(
      integrator == TrajectoryIntegrator::series || integrator == TrajectoryIntegrator::cvode, type,
      "integrator", static_cast<int>(integrator), "series (0) or cvode (1)");
}

bool TrajectoryOptions::valid() const {
  return detail::valid_options(*this);
}

const char* to_string(StopReason reason) {
  switch (reason) {
    case StopReason::stop_velocity:
      return "stop_velocity";
    case StopReason::at_rest:
      return "at_rest";
    case StopReason::t_max:
      return "t_max";
    case StopReason::cap_settled:
      return "cap_settled";
  }
  return "unknown";
}

PenetrationModel::PenetrationModel(const Imitator& imitator, const ResistanceLaw& law)
    : imitator_(imitator), law_(law), nose_(imitator) {
  if (!law_.valid()) throw std::invalid_argument("PenetrationModel: invalid resistance law");
  if (!(imitator_.mass_kg > 0)) throw std::invalid_argument("PenetrationModel: mass <= 0");
}

PenetrationModel PenetrationModel::with_law(const ResistanceLaw& law) const {
  if (!law.valid()) throw std::invalid_argument("PenetrationModel: invalid resistance law");
  PenetrationModel copy = *this;
  copy.law_ = law;
  return copy;
}

PenetrationModel PenetrationModel::with_imitator(const Imitator& imitator,
                                                 const ResistanceLaw& law) const {
  if (!nose_.same_shape(imitator))
    throw std::invalid_argument("PenetrationModel::with_imitator: another nose shape");
  if (!law.valid()) throw std::invalid_argument("PenetrationModel: invalid resistance law");
  if (!(imitator.mass_kg > 0)) throw std::invalid_argument("PenetrationModel: mass <= 0");
  return PenetrationModel(imitator, law, nose_.with_friction(imitator.friction_soil));
}

PenetrationModel::PenetrationModel(const Imitator& imitator, const ResistanceLaw& law,
                                   NoseGeometry nose)
    : imitator_(imitator), law_(law), nose_(std::move(nose)) {}

double PenetrationModel::force(double path_m, double speed_mps) const {
  return nose_.axial_force_fast(law_, path_m, speed_mps);
}

namespace trajectory_detail {

TrajectorySolve::TrajectorySolve(const PenetrationModel& model, const ImpactConditions& impact,
                                 const TrajectoryOptions& options)
    : law_(model.law()),
      nose_(model.nose()),
      impact_(impact),
      options_(options),
      mass_(model.imitator().mass_kg),
      sin_angle_(std::sin(impact.angle_deg * std::numbers::pi / 180)),
      drive_(options.gravity_mps2 * sin_angle_),  // gravity along the path
      v_stop_(options.stop_velocity_mps),
      nose_length_(model.nose().nose_length_m()) {
  if (!impact.valid())
    throw std::invalid_argument("impact: expected velocity > 0 and angle in (0, 90] deg");
  options.validate();
  if (options.stop_velocity_mps == 0 && !(law_.static_Pa > 0))
    throw std::invalid_argument(
        "stop velocity 0 needs a law with static strength (R > 0): without it the body never "
        "comes to rest");
  if (options.use_cap && model.imitator().cap) {
    if (!(model.imitator().cap->face_mass_kg < mass_))
      throw std::invalid_argument("cap: face mass must be below the imitator's mass");
    cap_.emplace(*model.imitator().cap, nose_, mass_);
  }
  n_ = !cap_ ? 3 : cap_->inertial() ? 6 : 5;
  own_stepper_ = own_cap_stepper();

  result_.impact_velocity_mps = impact.velocity_mps;
  result_.impact_angle_deg = impact.angle_deg;
  result_.impact_energy_J = 0.5 * mass_ * impact.velocity_mps * impact.velocity_mps;

  // The depth-dependent static strength of the diagnosis's extensions (resistance_law.hpp),
  // rigid nose only.
  if (law_.has_depth_terms()) {
    if (cap_) {
      throw std::invalid_argument(
          "a depth-dependent static strength (overburden, surface layer) is modelled for the "
          "rigid nose only: solve with use_cap = false");
    }
    depth_terms_.emplace(nose_, law_);
  }
  extend_past_rest_ = v_stop_ == 0;  // trajectory_rhs.cpp, TrajectorySolve::continues_past_rest
  stop_when_settled_ = cap_ && options.stop_when_cap_settled;
  sampling_ = !stop_when_settled_ && options.sample_forces;

  ode_.rel_tol = options.rel_tol;
  // Absolute floors: 1 nm, 1 nm/s, 1e-9 of the impact energy (the start from z = 0, W = 0
  // needs a floor; a tighter one only costs steps); the crush to 1e-12 m.
  const double energy_floor = 1e-9 * std::max(1.0, result_.impact_energy_J);
  ode_.abs_tol = {1e-9, 1e-9, energy_floor, 1e-12, energy_floor};
  y0_[kSpeed] = impact.velocity_mps;
  if (cap_ && cap_->inertial()) {
    ode_.abs_tol.push_back(1e-9);  // the face's speed, as the body's
    y0_[kFaceSpeed] = impact.velocity_mps;
    // The face meets the soil at the body's speed: it slides from the start when the wall's
    // share of the soil force exceeds the first zone's load at the stick rate (roots()).
    face_sliding_ = cap_forces(y0_).wall > cap_->law.resistance(0, CapCoupling::stick_rate);
  }
  for (double& tol : ode_.abs_tol) tol *= options.abs_tol_scale;

  // Fixed-rate samples for the CFC filter (and the history).
  dt_ = 1.0 / options.sample_rate_hz;
  reserve_samples();
  // The rigid nose without samples keeps no first sample either (its four vectors cost
  // more to allocate than a depth-only solve's set-up): only its force, the first peak.
  if (sampling_ || cap_) {
    record(0.0, y0_);
    peak_ = force_samples_.back();
  } else {
    peak_ = nose_force(y0_[kPath], y0_[kSpeed]);
  }
  if (cap_) note_face_peak(0.0, y0_[kPath], face_samples_.back());
  std::copy(y0_, y0_ + kMaxState, y_end_);
}

TrajectoryResult TrajectorySolve::run() {
  if (impact_.velocity_mps <= v_stop_) {
    reason_ = StopReason::stop_velocity;
  } else if (check_cap_settled(y0_) && stop_when_settled_) {
    reason_ = StopReason::cap_settled;  // the face force never reaches the first zone's load
  } else {
    integrate();
  }
  assemble();
  filter_and_history();
  ResultInvariants invariants;
  invariants.model = "trajectory";
  invariants.depth_m = result_.depth_m;
  invariants.path_m = result_.path_m;
  invariants.soil_work_J = result_.soil_work_J;
  invariants.impact_energy_J = result_.impact_energy_J;
  invariants.gravity_work_J = result_.gravity_work_J;
  invariants.energy_balance_rel_error = result_.energy_balance_rel_error;
  invariants.energy_tolerance = energy_tolerance_for(options_.rel_tol);
  invariants.path_samples = path_samples_;
  check_invariants(invariants);
  return std::move(result_);
}

}  // namespace trajectory_detail

TrajectoryResult PenetrationModel::solve(const ImpactConditions& impact,
                                         const TrajectoryOptions& options) const {
  return trajectory_detail::TrajectorySolve(*this, impact, options).run();
}

}  // namespace soilpen
