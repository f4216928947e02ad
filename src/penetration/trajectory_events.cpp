// The 1-D trajectory's integration loop: steps, the events (zone ends, crush start and stop,
// stud, full embedment, stop), the restarts and the cap's settling point
// (trajectory_solve.hpp).
#include <algorithm>
#include <limits>
#include <string>

#include "penetration/trajectory_solve.hpp"
#include "soilpen/errors.hpp"

namespace soilpen::trajectory_detail {

// The cap's settling point (TrajectoryOptions::stop_when_cap_settled): the first step end
// from which the cap provably can no longer crush (the proof is in trajectory.hpp). Its
// crush and energy are the cap's final values in the full solve too, so that both report
// them bit-identically (the state there is constant to round-off from then on anyway).
bool TrajectorySolve::check_cap_settled(const double* y) {
  if (!cap_ || cap_settled_) return false;
  // An inertial face that slides still crushes; together, its wall carries at most
  // A_f sigma_n(v) (cap.hpp), so the massless face's test below is a bound for it too.
  if (face_sliding_) return false;
  const int zone = zone_mode_;
  if (zone < 3 &&
      cap_->face_area * law_.normal_stress(y[kSpeed]) > cap_->law.static_resistance_zone(zone))
    return false;  // still crushing
  // The least force of every later state: the stop velocity (its limit v -> 0+ for a stop
  // at rest), the nose wetted as now; the cap does not crush at that speed either.
  double y_low[kMaxState];
  std::copy(y, y + n_, y_low);
  y_low[kSpeed] = std::max(v_stop_, std::numeric_limits<double>::min());
  const CapForces low = cap_forces(y_low);
  if (!(low.face + low.body > mass_ * drive_)) return false;
  cap_settled_ = true;
  settled_crush_ = y[kCrush];
  settled_energy_ = y[kCapEnergy];
  return true;
}

// The inertial face's events (cap.hpp), after the zone's update. Bottoming out: the face,
// still sliding at v_c = v - u, strikes the body, a perfectly plastic impact: the common
// speed (M_b v + m_f u)/M conserves the momentum, and the kinetic energy lost,
// 1/2 m_f M_b/M v_c^2, is dissipated in the cap. The crush stops (v - u reaches 0): face and
// body move together from here at their common speed (equal to round-off). The crush starts
// (N reaches the static load): the face slides from here.
void TrajectorySolve::inertial_event(const detail::OdeStep& step) {
  double* y = y_end_;
  const double v = y[kSpeed], u = y[kFaceSpeed];
  // The plastic impact of face and body: the common speed, the loss to the cap.
  const auto stick = [&] {
    if (v > u) y[kCapEnergy] += 0.5 * cap_->reduced_mass * (v - u) * (v - u);
    y[kSpeed] = y[kFaceSpeed] = (cap_->body_mass * v + cap_->face_mass * u) / mass_;
    face_sliding_ = false;
  };
  if (zone_mode_ >= 3) {
    if (face_sliding_) stick();  // else bottomed out before: the face moves with the body
    return;
  }
  if (face_sliding_ && step.root_direction[5] < 0) {
    // The crush rate falls to the stick rate (roots()): the face sticks, a plastic impact at
    // that relative speed (its loss, ~1e-8 mu J, to the cap, so that the balance stays exact).
    // At v = u, d(v - u)/dt = (N - P_s) M/(m_f M_b): the face stays stuck while N is below the
    // wall's load at the stick rate, and slides again where it exceeds it.
    stick();
  } else if (!face_sliding_ && step.root_direction[5] > 0) {
    y[kFaceSpeed] = v;
    face_sliding_ = true;
  }
}

// The peak force and Newton's first crush-rate guess at a step end.
void TrajectorySolve::note_step_end(const double* y) {
  if (cap_) {
    const CapForces f = cap_forces(y);
    if (f.crush_rate > 0 && !cap_->inertial()) crush_guess_ = f.crush_rate;
    peak_ = std::max(peak_, f.face + f.body);
    note_face_peak(t_, y[kPath], f.face);
  } else {
    peak_ = std::max(peak_, nose_force(y[kPath], y[kSpeed]));
  }
}

void TrajectorySolve::integrate() {
  long steps = 0;
  // A flat nose without a cap is fully embedded at once: the whole run in closed form.
  bool done = try_closed_form_tail(0.0, y_end_, false, false), tail_done = done;
  // The rigid entry by series (trajectory_series.cpp), then the tail or CVODE from full
  // embedment on.
  bool from_embedment = false;
  if (!done && series_applies()) {
    const EntryEnd end = series_entry(steps);
    if (end == EntryEnd::stopped) {
      done = tail_done = true;
    } else if (end == EntryEnd::embedded) {
      done = tail_done = try_closed_form_tail(t_, y_end_, true, false);
      from_embedment = !done;
    }
  }
  if (!done) {
    // With the cap the face meets the soil at full speed: the crush starts at once from
    // zero, and the integrator's own first-step estimate, ruled by the absolute floor of the
    // crush (1e-12 m) against its rate (~10 m/s), is ~1e-14 s, from which the step grows
    // by at most 100x per step (7 steps to reach the first zone's scale). A hundredth of
    // the time the face takes to cross the first zone at impact speed is a step on which
    // the rates change little; the error test rejects and shrinks it if not.
    detail::OdeOptions first = ode_;
    if (cap_ && !from_embedment)
      first.initial_step = 0.01 * cap_->law.spec().zones[0].stroke_m / impact_.velocity_mps;
    const double t0 = from_embedment ? t_ : 0.0;
    const double* start = from_embedment ? y_end_ : y0_;
    if (own_cap_stepper()) {
      CapStepper stepper(n_, 8, RhsCall{this}, RootsCall{this});
      stepper.reset(t0, start, first);
      tail_done = step_loop(stepper, steps);
    } else {
      SundialsStepper stepper{solver(), *this};
      stepper.reset(t0, start, first);
      tail_done = step_loop(stepper, steps);
    }
  }
  result_.steps = steps;
  record_stop_sample();
}

template <class Stepper>
bool TrajectorySolve::step_loop(Stepper& stepper, long& steps) {
  while (true) {
    if (++steps > options_.max_steps)
      throw NumericalError("trajectory: more than " + std::to_string(options_.max_steps) +
                           " integrator steps before a stop event");
    const auto step = stepper.step(options_.t_max_s);
    sample_interpolant(stepper, step.t);
    t_ = step.t;
    const double* y = stepper.state();
    note_step_end(y);
    if (step.root_found && step.root_direction[0] != 0) {
      reason_ = v_stop_ > 0 ? StopReason::stop_velocity : StopReason::at_rest;
      break;
    } else if (step.stop_time_reached || t_ >= options_.t_max_s) {
      reason_ = StopReason::t_max;
      break;
    } else if (step.root_found) {
      if (on_event(step, y)) return true;  // y_end_ is the final state
      stepper.reset(t_, y_end_, restart_options(stepper.last_step()));
    } else if (check_cap_settled(y) && stop_when_settled_) {
      reason_ = StopReason::cap_settled;
      break;
    }
  }
  std::copy(stepper.state(), stepper.state() + n_, y_end_);
  return false;
}

// An event other than the stop at state y: the cap's bookkeeping, then the settled stop or
// the closed-form tail (true: the run is over, y_end_ final).
bool TrajectorySolve::on_event(const detail::OdeStep& step, const double* y) {
  std::copy(y, y + n_, y_end_);
  if (cap_ && step.root_direction[7] > 0 && !cap_result_.stud_reached_capsule) {
    // The crush rate just before the stud meets the capsule (in the zone ending here).
    const int zone = std::min(2, std::max(0, cap_->law.zone_at(y_end_[kCrush] - 1e-15)));
    cap_result_.stud_velocity_mps = cap_->inertial()
                                        ? y_end_[kSpeed] - y_end_[kFaceSpeed]
                                        : crush_rate(*cap_, law_, zone, y_end_[kSpeed]);
    cap_result_.stud_reached_capsule = true;
  }
  if (cap_) {
    // Snap the crush onto a zone end it has just reached, so that the next zone's law
    // applies from here on (and the root is not found again a hair later).
    // (CapStepper: onto it exactly, its state at the root is a step of the method, not
    // the interpolant whose root it is, and may be short of it or past it by the step's error.)
    for (int i = 0; i < 3; ++i)
      if (step.root_direction[2 + i] > 0) {
        const double end = cap_->law.zone_end_m(i) * (1 + 1e-14);
        y_end_[kCrush] = own_stepper_ ? end : std::max(y_end_[kCrush], end);
      }
    if (step.root_direction[4] > 0) y_end_[kCrush] = cap_->stroke;
    const int previous_zone = zone_mode_;
    zone_mode_ =
        std::max(zone_mode_, step.root_direction[4] > 0 ? 3 : cap_->law.zone_at(y_end_[kCrush]));
    // Crushing ends when the soil force on the face falls below the zone's static load
    // (inside a zone, or at the end of one because the next is stronger), or when the
    // cap bottoms out: the body's travel then is where the cap was done.
    if (cap_->inertial()) inertial_event(step);
    // (An inertial face slides on into the next zone: its stop is the root of v - u.)
    const bool stops_at_zone_end = !cap_->inertial() && zone_mode_ != previous_zone &&
                                   zone_mode_ < 3 &&
                                   cap_->face_area * law_.normal_stress(y_end_[kSpeed]) <=
                                       cap_->law.static_resistance_zone(zone_mode_);
    if (step.root_direction[5] < 0 || step.root_direction[4] > 0 || stops_at_zone_end)
      cap_result_.crush_complete_at_depth_m = (y_end_[kPath] + y_end_[kCrush]) * sin_angle_;
  }
  if (check_cap_settled(y_end_) && stop_when_settled_) {
    reason_ = StopReason::cap_settled;
    return true;
  }
  return try_closed_form_tail(t_, y_end_, step.root_direction[1] > 0,
                              cap_ && step.root_direction[5] < 0);
}

// A kink or a jump in the force law: restart the integrator at y_end_. CVODE (rigid nose,
// full embedment): its multistep history restarts at order 1, and half the last step
// is a good first one (the solution is as smooth on this side). Dormand-Prince (cap):
// a one-step method at full order on a right-hand side that is smooth from here on
// (the zone is a mode changed only here), so the last step size is as good a first
// one after a zone end as after a kink (the integrator's estimate, ~1e-8 s, cost ~3
// steps per restart).
detail::OdeOptions TrajectorySolve::restart_options(double last_step) {
  detail::OdeOptions restart = ode_;
  restart.initial_step = (cap_ ? 1.0 : 0.5) * last_step;
  if (cap_ && !cap_->inertial()) {  // the crush rate jumps at a zone end: Newton's guess
    double slope = 0;
    const double rate = own_stepper_ ? cap_forces(y_end_, crush_guess_, &slope).crush_rate
                                     : cap_forces(y_end_).crush_rate;
    if (rate > 0) {
      crush_guess_ = rate;
      stage_guess_ = rate;  // and the stages' guess, from the new zone's rate and slope
      stage_speed_ = y_end_[kSpeed];
      stage_slope_ = slope;
    }
  }
  return restart;
}

}  // namespace soilpen::trajectory_detail
