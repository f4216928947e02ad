// The 1-D trajectory's ODE: the forces on the nose and the cap, the right-hand side and the
// event functions (trajectory_solve.hpp).
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "penetration/trajectory_solve.hpp"

namespace soilpen::trajectory_detail {

CapCoupling::CapCoupling(const CapSpec& spec, const NoseGeometry& nose, double mass)
    : law(spec),
      face_area(0.25 * std::numbers::pi * spec.face_diameter_m * spec.face_diameter_m),
      face_station(nose.station_at_radius(0.5 * spec.face_diameter_m)),
      body_disc_area(face_station == 0 ? std::max(0.0, nose.tip_disc_area_m2() - face_area) : 0.0),
      stroke(spec.total_stroke_m()),
      stud_travel(spec.stud_travel_m()),
      face_mass(spec.face_mass_kg),
      body_mass(mass - spec.face_mass_kg),
      reduced_mass(spec.face_mass_kg * (mass - spec.face_mass_kg) / mass) {
  nose.load_moments(face_station, face_station_moments);
}

double crush_rate(const CapCoupling& cap, const ResistanceLaw& soil, int zone, double v,
                  double start) {
  return cap.law.crush_rate(zone, cap.face_area, soil, v, start);
}

// Cap mode: the zone being crushed (zone_mode_) is changed only at the zone-end roots, so
// that the right-hand side is smooth between them. A trial step of the integrator that
// carries the crush a little past the zone's end still sees this zone's (smooth) law;
// taking the zone from the crush instead put the next zone's jump in the load inside the
// step, and CVODE, which checks roots only after a successful step, cut its step by its
// error test failures down to ~1e-13 s before it could cross the end (19 of the 86 steps
// at 45 m/s went there).
// Newton's first guess for the crush rate (crush_guess_) is the rate at the last step end,
// changed only there, so that the right-hand side is a function of the state alone within a
// step (the root is start-dependent at round-off, and the integrator's extra evaluations for
// its interpolant, which the force sampling of a full solve asks for, must not change the
// integration: stop_when_cap_settled takes no samples and reports the same cap values).
CapForces TrajectorySolve::cap_forces(const double* y, double guess, double* rate_slope) const {
  CapForces f;
  const double z = y[kPath], v = y[kSpeed], crush = y[kCrush];
  if (z < 0) return f;
  if (cap_->inertial()) {
    // The face slides at u < v on the crushing wall, or moves with the body (u = v).
    const double u = face_sliding_ ? y[kFaceSpeed] : v;
    f.crush_rate = face_sliding_ ? v - u : 0.0;
    f.face = cap_->face_area * law_.normal_stress(u);
  } else {
    if (rate_slope) {
      f.crush_rate = cap_->law.crush_rate(zone_mode_, cap_->face_area, law_, v, guess, rate_slope);
    } else {
      CrushRateCache& cache = crush_cache_;
      if (!(cache.zone == zone_mode_ && cache.v == v && cache.guess == guess))
        cache = {zone_mode_, v, guess, crush_rate(*cap_, law_, zone_mode_, v, guess)};
      f.crush_rate = cache.rate;
    }
    f.face = cap_->face_area * law_.normal_stress(v - f.crush_rate);
  }
  const double body_wet = z - (cap_->stroke - crush);  // embedment behind the face station
  if (body_wet >= 0) {
    f.body = cap_->body_disc_area * law_.normal_stress(v) +
             nose_.axial_force_between(law_, cap_->face_station, cap_->face_station_moments,
                                       std::min(nose_length_, cap_->face_station + body_wet), v);
  }
  if (cap_->inertial()) {
    // Sliding: the wall's crush resistance R(v_c) (v_c <= 0 only inside a trial step past the
    // stop root: the static load). Together: N, from m_f (dv/dt - g_s) = N - A_f sigma_n(v)
    // with M dv/dt = -(A_f sigma_n(v) + F_nose) + M g_s.
    // Inside a trial step past the stop root (v_c < 0) the law continues as an odd function,
    // R = 2 P_s - R(-v_c): continuous and increasing through v_c = 0, so that the implicit
    // integrator's Newton iteration sees no kink there.
    const double rate = f.crush_rate;
    f.wall = !face_sliding_ ? f.face - cap_->face_mass * (f.face + f.body) / mass_
             : rate >= 0    ? cap_->law.resistance(zone_mode_, rate)
                            : 2 * cap_->law.static_resistance_zone(zone_mode_) -
                               cap_->law.resistance(zone_mode_, -rate);
  }
  return f;
}

// The rigid nose's force, with the depth-dependent static strength of the diagnosis's
// extensions (resistance_law.hpp) when the law has them.
double TrajectorySolve::nose_force(double z, double v) const {
  double f = nose_.axial_force_fast(law_, z, v);
  if (depth_terms_ && v > 0) f += (*depth_terms_)(z, sin_angle_);
  return f;
}

double TrajectorySolve::total_force(const double* y) const {
  if (!cap_) return nose_force(y[kPath], y[kSpeed]);
  const CapForces f = cap_forces(y);
  return f.face + f.body;
}

// Stopping at rest (v_stop = 0): the force law drops its static part at v = 0 (sigma_n = 0
// for vn <= 0), so the right-hand side jumps there from -(F(0+)/m - drive) < 0 to +drive > 0:
// v = 0 attracts from both sides (a sliding mode, the body held by the static strength). No
// implicit Adams step can cross it (the corrector has no solution across the jump): CVODE
// shrank its steps without end and hit the step bound. An explicit Runge-Kutta step (the cap's
// Dormand-Prince) does not cross it either: its stages past v = 0 see +drive and pull the step
// end back to v > 0, so g0 = v never changes sign at a step end and the steps chatter at the
// velocity's absolute tolerance (1e-9 m/s) until the step bound (the safe S2-S6 cap at
// R = 1e4 Pa, B = 1, C = 1e6 Pa s/m, 10 m/s, 90 deg: > 20000 steps after reaching 1e-9 m/s
// in 125). So below v = 0 the right-hand side continues the forces' limit v -> 0+
// (continuous across v = 0), the integrator steps over v = 0 and locates the root g0 = v;
// nothing past that root is used. With the cap this limit is continuous only while the cap
// does not crush as v -> 0+: bottomed out, or A_f R at most the current zone's static load
// (crush rate 0 near v = 0, so the coupled rates are the rigid ones). When A_f R exceeds it
// the face would stop in the soil while the body crushes the cap at its full speed as
// v -> 0+ (the crush rate tends to v, the face force jumps), no continuous continuation;
// the zone mode changes only at events, so the choice is fixed within a step.
bool TrajectorySolve::continues_past_rest() const {
  if (!extend_past_rest_) return false;
  if (!cap_ || zone_mode_ >= 3) return true;
  return cap_->face_area * law_.normal_stress(std::numeric_limits<double>::min()) <=
         cap_->law.static_resistance_zone(zone_mode_);
}

int TrajectorySolve::rhs(const double* y_in, double* dy) const {
  double y_rest[kMaxState];
  const double* y = y_in;
  if (!(y_in[kSpeed] > 0) && continues_past_rest()) {
    std::copy(y_in, y_in + n_, y_rest);
    y_rest[kSpeed] = std::numeric_limits<double>::min();
    y = y_rest;
  }
  if (!cap_) {
    const double f = nose_force(y[kPath], y[kSpeed]);
    dy[kPath] = y_in[kSpeed];
    dy[kSpeed] = -f / mass_ + drive_;
    dy[kWork] = f * y_in[kSpeed];
    return 0;
  }
  if (cap_->inertial()) {
    inertial_rhs(y, dy);
    return 0;
  }
  CapForces f;
  if (own_stepper_) {
    double slope = 0;
    f = cap_forces(y, stage_guess_ + stage_slope_ * (y[kSpeed] - stage_speed_), &slope);
    if (f.crush_rate > 0) {
      stage_guess_ = f.crush_rate;
      stage_speed_ = y[kSpeed];
      stage_slope_ = slope;
    }
  } else {
    f = cap_forces(y, crush_guess_);
  }
  const double v = y_in[kSpeed], face_speed = v - f.crush_rate;
  dy[kPath] = face_speed;
  dy[kSpeed] = -(f.face + f.body) / mass_ + drive_;
  dy[kWork] = f.face * face_speed + f.body * v;
  dy[kCrush] = f.crush_rate;
  dy[kCapEnergy] = f.face * f.crush_rate;
  return 0;
}

// The inertial face (cap.hpp): sliding, the face and the body each under its own forces, the
// wall's R between them; together, one rigid body. The soil work counts each force at the
// speed of the surface it acts on, E_cap the wall's R at the crush rate.
void TrajectorySolve::inertial_rhs(const double* y, double* dy) const {
  const CapForces f = cap_forces(y);
  const double v = y[kSpeed];
  if (face_sliding_) {
    const double u = y[kFaceSpeed], rate = v - u;
    dy[kPath] = u;
    dy[kSpeed] = -(f.wall + f.body) / cap_->body_mass + drive_;
    dy[kWork] = f.face * u + f.body * v;
    dy[kCrush] = rate;
    dy[kCapEnergy] = f.wall * rate;
    dy[kFaceSpeed] = (f.wall - f.face) / cap_->face_mass + drive_;
    return;
  }
  dy[kPath] = v;
  dy[kSpeed] = -(f.face + f.body) / mass_ + drive_;
  dy[kWork] = (f.face + f.body) * v;
  dy[kCrush] = 0;
  dy[kCapEnergy] = 0;
  dy[kFaceSpeed] = dy[kSpeed];
}

// Roots: 0 stop velocity; 1 full embedment of the nose (kink). With a cap: 2-4 the ends of
// the zones (the last is bottoming out); 5 crushing starts/stops (kink); 6 the body's nose
// touches the soil (kink); 7 the stud reaches the capsule.
void TrajectorySolve::roots(const double* y, double* g) const {
  g[0] = y[kSpeed] - v_stop_;
  if (!cap_) {
    g[1] = y[kPath] - nose_length_;
    return;
  }
  const double crush = y[kCrush];
  const double body_wet = y[kPath] - (cap_->stroke - crush);
  g[1] = body_wet - (nose_length_ - cap_->face_station);
  for (int i = 0; i < 3; ++i) g[2 + i] = crush - cap_->law.zone_end_m(i);
  const int zone = zone_mode_;
  if (cap_->inertial()) {
    // Sliding: the crush rate falls to the stick rate; together: the wall's N reaches the
    // load at the stick rate. Below it the crush creeps at the quasi-static rate of
    // R(v_c) = N, so close to the static load that the rate, under the state's tolerance
    // (~1e-6 m/s on v - u), cannot be resolved, and the creep (v_c -> 0 with dR/dv_c ~
    // v_c^(1/q - 1) unbounded) is stiff without end; it crushes at most 0.1 mm/s x the time
    // the wall's N stays within R(0.1 mm/s) of the static load, 2 um over 20 ms.
    g[5] = zone >= 3 ? -1.0
           : face_sliding_
               ? y[kSpeed] - y[kFaceSpeed] - CapCoupling::stick_rate
               : cap_forces(y).wall - cap_->law.resistance(zone, CapCoupling::stick_rate);
  } else {
    g[5] = zone < 3 ? cap_->face_area * law_.normal_stress(y[kSpeed]) -
                          cap_->law.static_resistance_zone(zone)
                    : -1.0;
  }
  g[6] = body_wet;
  g[7] = crush - cap_->stud_travel;
}

detail::OdeRhs TrajectorySolve::rhs_function() const {
  return [this](double, const double* y, double* dy) { return rhs(y, dy); };
}

detail::OdeRoots TrajectorySolve::roots_function() const {
  return [this](double, const double* y, double* g) { roots(y, g); };
}

// The rigid nose: CVODE's Adams method (two events, a long smooth entry). With the cap
// (TrajectoryIntegrator::cvode, the reference; the default is CapStepper, the same pair):
// ARKODE's Dormand-Prince 5(4), which restarts at full order after each of the cap's
// events (up to six: zone ends, crush start/stop, body contact, stud, full embedment),
// where CVODE's Adams method climbs back from order 1 over ~10 steps each (callgrind, the
// settled solves of the reliability's default spec at 35 m/s: 42 -> 9.5 steps and
// 0.545 M -> 0.37 M instructions per sample before the cheaper crush-rate root; the full
// solves at 35/45/57 m/s 49/53/50 -> 11/12/10 steps). One of each per thread, reused.
detail::OdeSolver& TrajectorySolve::solver() const {
  thread_local detail::OdeSolver rigid_solver(3, 2, detail::OdeMethod::cvode_adams);
  thread_local detail::OdeSolver cap_solver(5, 8, detail::OdeMethod::arkode_erk_dormand_prince);
  thread_local detail::OdeSolver face_solver(6, 8, detail::OdeMethod::cvode_bdf);
  if (!cap_) return rigid_solver;
  return cap_->inertial() ? face_solver : cap_solver;
}

}  // namespace soilpen::trajectory_detail
