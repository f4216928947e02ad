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
#include "penetration/depth_strength.hpp"
#include "soilpen/errors.hpp"

namespace soilpen {

bool ImpactConditions::valid() const {
  return std::isfinite(velocity_mps) && velocity_mps > 0 && std::isfinite(angle_deg) &&
         angle_deg > 0 && angle_deg <= 90;
}

bool TrajectoryOptions::valid() const {
  return std::isfinite(stop_velocity_mps) && stop_velocity_mps >= 0 && std::isfinite(t_max_s) &&
         t_max_s > 0 && std::isfinite(gravity_mps2) && gravity_mps2 >= 0 && rel_tol > 0 &&
         rel_tol <= 1e-4 && max_steps > 0 && std::isfinite(sample_rate_hz) &&
         sample_rate_hz >= 10 * filter.cfc && filter.valid() &&
         !(stop_when_cap_settled && record_history);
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

namespace {

// State: tip path z, body speed v, soil work W; with a cap also crush delta, cap energy E.
enum { kPath = 0, kSpeed = 1, kWork = 2, kCrush = 3, kCapEnergy = 4 };

// The cap coupled to the nose (cap.hpp): the face is a flat disc at the tip; the body's nose
// starts at the station where its radius is the face radius, (stroke - delta) behind the face.
struct CapCoupling {
  CapCrushLaw law;
  double face_area;
  double face_station;    // nose station behind the cap
  double body_disc_area;  // annulus of a flat tip not covered by the face
  double stroke;
  double stud_travel;              // crush at which the stud reaches the capsule
  double face_station_moments[3];  // load moments G_k at face_station (fixed)

  CapCoupling(const CapSpec& spec, const NoseGeometry& nose)
      : law(spec),
        face_area(0.25 * std::numbers::pi * spec.face_diameter_m * spec.face_diameter_m),
        face_station(nose.station_at_radius(0.5 * spec.face_diameter_m)),
        body_disc_area(face_station == 0 ? std::max(0.0, nose.tip_disc_area_m2() - face_area)
                                         : 0.0),
        stroke(spec.total_stroke_m()),
        stud_travel(spec.stud_travel_threshold_m > 0 ? spec.stud_travel_threshold_m
                                                     : spec.total_stroke_m()) {
    nose.load_moments(face_station, face_station_moments);
  }
};

struct CapForces {
  double crush_rate = 0;
  double face = 0;  // soil force on the face (= what the cap transmits)
  double body = 0;  // soil force on the body's nose
};

// Massless face: A_f sigma_n(v - v_c) = resistance(zone, v_c) while crushing (v_c > 0).
double crush_rate(const CapCoupling& cap, const ResistanceLaw& soil, int zone, double v,
                  double start = 0) {
  return cap.law.crush_rate(zone, cap.face_area, soil, v, start);
}

// The motion once the force depends on the speed alone, F = c0 + c1 v + c2 v^2 (v > 0, c2 > 0),
// with the drive g sin(theta) along the path:
//   dv/dt = -(gamma v^2 + beta v + alpha),  gamma = c2/m, beta = c1/m, alpha = c0/m - drive.
// With w = v + b, b = beta/(2 gamma), s = alpha/gamma - b^2 it is the Riccati equation
// dw/dt = -gamma (w^2 + s), solved by separation of variables (int dw/(w^2 + k^2) = atan(w/k)/k,
// int dw/(w^2 - k^2) = -atanh(k/w)/k). Its flow over a time tau is the Moebius map
//   w(tau) = (w0 - s T)/(1 + w0 T),  T = tan(gamma k tau)/k for s = k^2 > 0,
//                                    T = tanh(gamma k tau)/k for s = -k^2 < 0, T = gamma tau for s
//                                    = 0,
// (from tan/tanh(a - b) of atan(w/k) or atanh(k/w)) and the path gained is
//   z(tau) - z0 = [ln(1 + w0 T) - ln(1 + s T^2)/2]/gamma - b tau
// (1 + s T^2 = 1/cos^2 resp. 1/cosh^2 of gamma k tau; d/dtau of the bracket is gamma w). The
// speed w1 < w0 is reached when T = T1 = (w0 - w1)/(s + w0 w1), i.e. after
//   tau = atan(k T1)/(gamma k) (s > 0), atanh(k T1)/(gamma k) (s < 0, only if k T1 < 1: a
// terminal speed k >= w1 is never passed), T1/gamma (s = 0). Exact for every sign of s; the
// tan(x)/x-type ratios are evaluated by their series for small x, so s near 0 is stable.
class QuadraticTail {
 public:
  QuadraticTail(double c0, double c1, double c2, double mass, double drive)
      : gamma_(c2 / mass),
        b_(0.5 * c1 / c2),
        s_((c0 - mass * drive) / c2 - b_ * b_),
        k_(std::sqrt(std::abs(s_))) {}

  /// Whether the body slows down at speed v (the force exceeds the drive).
  bool decelerates(double v) const { return (v + b_) * (v + b_) + s_ > 0; }
  /// T(tau) of the flow map.
  double flow_parameter(double tau) const {
    const double x = gamma_ * k_ * tau, x2 = x * x;
    double ratio;  // tan(x)/x or tanh(x)/x
    if (std::abs(x) < 1e-3)
      ratio = s_ > 0 ? 1 + x2 * (1.0 / 3 + x2 * (2.0 / 15 + x2 * 17.0 / 315))
                     : 1 - x2 * (1.0 / 3 - x2 * (2.0 / 15 - x2 * 17.0 / 315));
    else
      ratio = (s_ > 0 ? std::tan(x) : std::tanh(x)) / x;
    return gamma_ * tau * ratio;
  }
  double speed_after(double v0, double T) const {
    const double w0 = v0 + b_;
    return (w0 - s_ * T) / (1 + w0 * T) - b_;
  }
  double path_gain(double v0, double T, double tau) const {
    return (std::log1p((v0 + b_) * T) - 0.5 * std::log1p(s_ * T * T)) / gamma_ - b_ * tau;
  }
  /// Time to slow from v0 to v1 < v0 (infinity if never); T1 receives its flow parameter.
  double time_to(double v0, double v1, double& T1) const {
    const double w0 = v0 + b_, w1 = v1 + b_;
    const double denominator = s_ + w0 * w1;
    if (!(w0 > w1) || !(denominator > 0)) return std::numeric_limits<double>::infinity();
    T1 = (w0 - w1) / denominator;
    const double y = k_ * T1, y2 = y * y;
    if (s_ < 0 && !(y < 1)) return std::numeric_limits<double>::infinity();
    double ratio;  // atan(y)/y or atanh(y)/y
    if (y < 1e-3)
      ratio = s_ > 0 ? 1 - y2 * (1.0 / 3 - y2 * (1.0 / 5 - y2 / 7))
                     : 1 + y2 * (1.0 / 3 + y2 * (1.0 / 5 + y2 / 7));
    else
      ratio = (s_ > 0 ? std::atan(y) : std::atanh(y)) / y;
    return T1 * ratio / gamma_;
  }

 private:
  double gamma_, b_, s_, k_;
};

}  // namespace

TrajectoryResult PenetrationModel::solve(const ImpactConditions& impact,
                                         const TrajectoryOptions& options) const {
  if (!impact.valid())
    throw std::invalid_argument("impact: expected velocity > 0 and angle in (0, 90] deg");
  if (!options.valid()) throw std::invalid_argument("TrajectoryOptions: invalid");
  if (options.stop_velocity_mps == 0 && !(law_.static_Pa > 0))
    throw std::invalid_argument(
        "stop velocity 0 needs a law with static strength (R > 0): without it the body never "
        "comes to rest");

  const double mass = imitator_.mass_kg;
  const double sin_angle = std::sin(impact.angle_deg * std::numbers::pi / 180);
  const double drive = options.gravity_mps2 * sin_angle;  // gravity along the path
  const double v_stop = options.stop_velocity_mps;
  const double nose_length = nose_.nose_length_m();

  std::optional<CapCoupling> cap;
  if (options.use_cap && imitator_.cap) cap.emplace(*imitator_.cap, nose_);
  const int n = cap ? 5 : 3;

  TrajectoryResult result;
  result.impact_velocity_mps = impact.velocity_mps;
  result.impact_angle_deg = impact.angle_deg;
  result.impact_energy_J = 0.5 * mass * impact.velocity_mps * impact.velocity_mps;

  // Cap mode: the zone being crushed (3: bottomed out), changed only at the zone-end roots,
  // so that the right-hand side is smooth between them. A trial step of the integrator that
  // carries the crush a little past the zone's end still sees this zone's (smooth) law;
  // taking the zone from the crush instead put the next zone's jump in the load inside the
  // step, and CVODE, which checks roots only after a successful step, cut its step by its
  // error test failures down to ~1e-13 s before it could cross the end (19 of the 86 steps
  // at 45 m/s went there).
  int zone_mode = 0;
  auto cap_zone = [&](double) { return zone_mode; };
  // Newton's first guess for the crush rate: the rate at the last step end, changed only
  // there, so that the right-hand side is a function of the state alone within a step (the
  // root is start-dependent at round-off, and the integrator's extra evaluations for its
  // interpolant, which the force sampling of a full solve asks for, must not change the
  // integration: stop_when_cap_settled takes no samples and reports the same cap values).
  double crush_guess = 0;
  auto cap_forces = [&](const double* y) {
    CapForces f;
    const double z = y[kPath], v = y[kSpeed], crush = y[kCrush];
    if (z < 0) return f;
    f.crush_rate = crush_rate(*cap, law_, cap_zone(crush), v, crush_guess);
    f.face = cap->face_area * law_.normal_stress(v - f.crush_rate);
    const double body_wet = z - (cap->stroke - crush);  // embedment behind the face station
    if (body_wet >= 0) {
      f.body = cap->body_disc_area * law_.normal_stress(v) +
               nose_.axial_force_between(law_, cap->face_station, cap->face_station_moments,
                                         std::min(nose_length, cap->face_station + body_wet), v);
    }
    return f;
  };
  // The depth-dependent static strength of the diagnosis's extensions (resistance_law.hpp),
  // rigid nose only.
  std::optional<DepthStaticForce> depth_terms;
  if (law_.has_depth_terms()) {
    if (cap) {
      throw std::invalid_argument(
          "a depth-dependent static strength (overburden, surface layer) is modelled for the "
          "rigid nose only: solve with use_cap = false");
    }
    depth_terms.emplace(nose_, law_);
  }
  auto nose_force = [&](double z, double v) {
    double f = force(z, v);
    if (depth_terms && v > 0) f += (*depth_terms)(z, sin_angle);
    return f;
  };
  auto total_force = [&](const double* y) {
    if (!cap) return nose_force(y[kPath], y[kSpeed]);
    const CapForces f = cap_forces(y);
    return f.face + f.body;
  };

  // Stopping at rest (v_stop = 0): the force law drops its static part at v = 0 (sigma_n = 0
  // for vn <= 0), so the right-hand side jumps there from -(F(0+)/m - drive) < 0 to +drive > 0
  // and no implicit Adams step can cross v = 0 (the corrector has no solution across a
  // sliding-mode jump): CVODE shrank its steps without end and hit the step bound. The body is
  // at rest there (the static strength holds it). So below v = 0 the right-hand side continues
  // the forces' limit v -> 0+ (continuous across v = 0), the integrator steps over v = 0 and
  // locates the root g0 = v; nothing past that root is used. Rigid nose only: with the cap
  // the face may still crush as v -> 0+ (R A_f above the zone's static load), so that limit
  // is not a continuous continuation of the coupled rates (and the sweep's cap runs stop).
  const bool extend_past_rest = v_stop == 0 && !cap;
  auto rhs = [&](double, const double* y_in, double* dy) -> int {
    double y_rest[5];
    const double* y = y_in;
    if (extend_past_rest && !(y_in[kSpeed] > 0)) {
      std::copy(y_in, y_in + n, y_rest);
      y_rest[kSpeed] = std::numeric_limits<double>::min();
      y = y_rest;
    }
    if (!cap) {
      const double f = nose_force(y[kPath], y[kSpeed]);
      dy[kPath] = y_in[kSpeed];
      dy[kSpeed] = -f / mass + drive;
      dy[kWork] = f * y_in[kSpeed];
      return 0;
    }
    const CapForces f = cap_forces(y);
    const double v = y_in[kSpeed], face_speed = v - f.crush_rate;
    dy[kPath] = face_speed;
    dy[kSpeed] = -(f.face + f.body) / mass + drive;
    dy[kWork] = f.face * face_speed + f.body * v;
    dy[kCrush] = f.crush_rate;
    dy[kCapEnergy] = f.face * f.crush_rate;
    return 0;
  };
  // Roots: 0 stop velocity; 1 full embedment of the nose (kink). With a cap: 2-4 the ends of
  // the zones (the last is bottoming out); 5 crushing starts/stops (kink); 6 the body's nose
  // touches the soil (kink); 7 the stud reaches the capsule.
  auto roots = [&](double, const double* y, double* g) {
    g[0] = y[kSpeed] - v_stop;
    if (!cap) {
      g[1] = y[kPath] - nose_length;
      return;
    }
    const double crush = y[kCrush];
    const double body_wet = y[kPath] - (cap->stroke - crush);
    g[1] = body_wet - (nose_length - cap->face_station);
    for (int i = 0; i < 3; ++i) g[2 + i] = crush - cap->law.zone_end_m(i);
    const int zone = cap_zone(crush);
    g[5] = zone < 3 ? cap->face_area * law_.normal_stress(y[kSpeed]) -
                          cap->law.static_resistance_zone(zone)
                    : -1.0;
    g[6] = body_wet;
    g[7] = crush - cap->stud_travel;
  };

  // The rigid nose: CVODE's Adams method (two events, a long smooth entry). With the cap:
  // ARKODE's Dormand-Prince 5(4), which restarts at full order after each of the cap's
  // events (up to six: zone ends, crush start/stop, body contact, stud, full embedment),
  // where CVODE's Adams method climbs back from order 1 over ~10 steps each (callgrind, the
  // settled solves of the reliability's default spec at 35 m/s: 42 -> 9.5 steps and
  // 0.545 M -> 0.37 M instructions per sample before the cheaper crush-rate root; the full
  // solves at 35/45/57 m/s 49/53/50 -> 11/12/10 steps).
  thread_local detail::OdeSolver rigid_solver(3, 2, detail::OdeMethod::cvode_adams);
  thread_local detail::OdeSolver cap_solver(5, 8, detail::OdeMethod::arkode_erk_dormand_prince);
  detail::OdeSolver& solver = cap ? cap_solver : rigid_solver;
  detail::OdeOptions ode;
  ode.rel_tol = options.rel_tol;
  // Absolute floors: 1 nm, 1 nm/s, 1e-9 of the impact energy (the start from z = 0, W = 0
  // needs a floor; a tighter one only costs steps); the crush to 1e-12 m.
  const double energy_floor = 1e-9 * std::max(1.0, result.impact_energy_J);
  ode.abs_tol = {1e-9, 1e-9, energy_floor, 1e-12, energy_floor};
  double y0[5] = {0.0, impact.velocity_mps, 0.0, 0.0, 0.0};

  // Fixed-rate samples for the CFC filter (and the history).
  const double dt = 1.0 / options.sample_rate_hz;
  std::vector<double> t_samples, path_samples, speed_samples, force_samples;
  std::vector<double> face_samples, crush_samples, cap_energy_samples;
  if (!(cap && options.stop_when_cap_settled)) {
    // The grid up to t_max and the stop sample (growing by push_back costs ~8 reallocations
    // of each history at the default 20 ms and 10 kHz).
    const auto expected = static_cast<std::size_t>(std::min(options.t_max_s / dt, 1e6)) + 2;
    for (auto* h : {&t_samples, &path_samples, &speed_samples, &force_samples})
      h->reserve(expected);
    if (cap)
      for (auto* h : {&face_samples, &crush_samples, &cap_energy_samples}) h->reserve(expected);
  }
  CapResult cap_result;
  auto record = [&](double t, const double* y) {
    t_samples.push_back(t);
    path_samples.push_back(y[kPath]);
    speed_samples.push_back(y[kSpeed]);
    if (cap) {
      const CapForces f = cap_forces(y);
      force_samples.push_back(f.face + f.body);
      face_samples.push_back(f.face);
      crush_samples.push_back(y[kCrush]);
      cap_energy_samples.push_back(y[kCapEnergy]);
    } else {
      force_samples.push_back(nose_force(y[kPath], y[kSpeed]));
    }
  };
  auto note_face_peak = [&](double t, double path, double face) {
    if (face > cap_result.peak_face_force_N) {
      cap_result.peak_face_force_N = face;
      cap_result.peak_face_force_time_s = t;
      cap_result.peak_face_force_path_m = path;
    }
  };
  record(0.0, y0);
  double peak = force_samples.back();
  if (cap) note_face_peak(0.0, y0[kPath], face_samples.back());

  double t = 0;
  bool off_grid_stop_sample = false;
  double y_end[5] = {y0[0], y0[1], y0[2], y0[3], y0[4]};
  StopReason reason = StopReason::t_max;

  // The cap's settling point (TrajectoryOptions::stop_when_cap_settled): the first step end
  // from which the cap provably can no longer crush (the proof is in trajectory.hpp). Its
  // crush and energy are the cap's final values in the full solve too, so that both report
  // them bit-identically (the state there is constant to round-off from then on anyway).
  const bool stop_when_settled = cap && options.stop_when_cap_settled;
  bool cap_settled = false;
  double settled_crush = 0, settled_energy = 0;
  auto check_cap_settled = [&](const double* y) {
    if (!cap || cap_settled) return false;
    const int zone = cap_zone(y[kCrush]);
    if (zone < 3 &&
        cap->face_area * law_.normal_stress(y[kSpeed]) > cap->law.static_resistance_zone(zone))
      return false;  // still crushing
    // The least force of every later state: the stop velocity (its limit v -> 0+ for a stop
    // at rest), the nose wetted as now; the cap does not crush at that speed either.
    double y_low[5];
    std::copy(y, y + n, y_low);
    y_low[kSpeed] = std::max(v_stop, std::numeric_limits<double>::min());
    const CapForces low = cap_forces(y_low);
    if (!(low.face + low.body > mass * drive)) return false;
    cap_settled = true;
    settled_crush = y[kCrush];
    settled_energy = y[kCapEnergy];
    return true;
  };

  // The closed-form tail (QuadraticTail): from a state where the nose is fully embedded and
  // a cap no longer crushes, the force is c0 + c1 v + c2 v^2 with the coefficients below
  // (the same sums as force() and cap_forces() there), the body decelerates, so the speed
  // falls monotonically and no event but the stop (or t_max) can occur: a cap whose static
  // load the face force is below stays below it. `embedded_now`/`uncrushing_now` say that
  // the root of that condition was just located (its value is zero to round-off there).
  auto try_closed_form_tail = [&](double t0, double* y, bool embedded_now, bool uncrushing_now) {
    // Not with depth terms: the static force then changes with depth after entry.
    if (!options.closed_form_tail || !(law_.inertial_B > 0) || depth_terms) return false;
    double area = 0;  // flat area loaded with sigma_n(v) at full speed
    double g[3];      // load moments of the wetted nose surface
    if (cap) {
      const double body_wet = y[kPath] - (cap->stroke - y[kCrush]);
      if (!embedded_now && !(body_wet >= nose_length - cap->face_station)) return false;
      const int zone = cap_zone(y[kCrush]);
      if (!uncrushing_now && zone < 3 &&
          cap->face_area * law_.normal_stress(y[kSpeed]) > cap->law.static_resistance_zone(zone))
        return false;
      double g_from[3];
      nose_.load_moments(cap->face_station, g_from);
      nose_.load_moments(nose_length, g);
      if (!(nose_length > cap->face_station))
        g[0] = g[1] = g[2] = g_from[0] = g_from[1] = g_from[2] = 0;
      for (int k = 0; k < 3; ++k) g[k] -= g_from[k];
      area = cap->face_area + cap->body_disc_area;
    } else {
      if (!embedded_now && !(y[kPath] >= nose_length)) return false;
      nose_.load_moments(nose_length, g);
      area = nose_.tip_disc_area_m2();
    }
    const double c0 = law_.static_Pa * (area + g[0]);
    const double c1 = law_.linear_Pa_s_per_m * (area + g[1]);
    const double c2 = law_.inertial_B * law_.density_kg_m3 * (area + g[2]);
    const QuadraticTail tail(c0, c1, c2, mass, drive);
    const double v0 = y[kSpeed], z0 = y[kPath], w0 = y[kWork];
    if (!(c2 > 0) || !(v0 > v_stop) || !tail.decelerates(v0)) return false;
    double T_stop = 0;
    const double tau_stop = tail.time_to(v0, v_stop, T_stop);
    const bool stops = t0 + tau_stop <= options.t_max_s;
    const double t1 = stops ? t0 + tau_stop : options.t_max_s;
    // The soil work from the work-energy identity F v = m (drive - dv/dt) v (exact here).
    auto fill = [&](double v, double z, double* out) {
      std::copy(y, y + n, out);
      out[kPath] = z;
      out[kSpeed] = v;
      out[kWork] = w0 + mass * drive * (z - z0) + 0.5 * mass * (v0 - v) * (v0 + v);
    };
    // Samples on the grid in (t0, t1]: the first from t0, then the flow map over dt.
    double ts = dt * static_cast<double>(t_samples.size());
    if (ts <= t1) {
      double tau = ts - t0;
      double T = tail.flow_parameter(tau);
      double v = tail.speed_after(v0, T), z = z0 + tail.path_gain(v0, T, tau);
      const double T_dt = tail.flow_parameter(dt);
      double ys[5];
      while (true) {
        fill(v, z, ys);
        record(ts, ys);
        if (cap) note_face_peak(ts, ys[kPath], face_samples.back());
        ts = dt * static_cast<double>(t_samples.size());
        if (!(ts <= t1)) break;
        z += tail.path_gain(v, T_dt, dt);
        v = tail.speed_after(v, T_dt);
      }
    }
    const double tau1 = t1 - t0;
    const double T1 = stops ? T_stop : tail.flow_parameter(tau1);
    const double v1 = stops ? v_stop : tail.speed_after(v0, T1);
    double y1[5];
    fill(v1, z0 + tail.path_gain(v0, T1, tau1), y1);
    std::copy(y1, y1 + n, y);
    t = t1;
    reason =
        !stops ? StopReason::t_max : (v_stop > 0 ? StopReason::stop_velocity : StopReason::at_rest);
    return true;
  };

  if (impact.velocity_mps <= v_stop) {
    reason = StopReason::stop_velocity;
  } else if (check_cap_settled(y0) && stop_when_settled) {
    reason = StopReason::cap_settled;  // the face force never reaches the first zone's load
  } else {
    long steps = 0;
    // A flat nose without a cap is fully embedded at once: the whole run in closed form.
    bool done = try_closed_form_tail(0.0, y_end, false, false), tail_done = done;
    if (!done) {
      // With the cap the face meets the soil at full speed: the crush starts at once from
      // zero, and the integrator's own first-step estimate, ruled by the absolute floor of the
      // crush (1e-12 m) against its rate (~10 m/s), is ~1e-14 s, from which the step grows
      // by at most 100x per step (7 steps to reach the first zone's scale). A hundredth of
      // the time the face takes to cross the first zone at impact speed is a step on which
      // the rates change little; the error test rejects and shrinks it if not.
      detail::OdeOptions first = ode;
      if (cap) first.initial_step = 0.01 * cap->law.spec().zones[0].stroke_m / impact.velocity_mps;
      solver.reset(0.0, y0, rhs, roots, first);
    }
    while (!done) {
      if (++steps > options.max_steps)
        throw NumericalError("trajectory: more than " + std::to_string(options.max_steps) +
                             " integrator steps before a stop event");
      const auto step = solver.step(options.t_max_s);
      // Samples inside (t, step.t] from the integrator's interpolant.
      double ys[5];
      for (double ts = dt * static_cast<double>(t_samples.size());
           !stop_when_settled && ts <= step.t; ts += dt) {
        solver.interpolate(ts, ys);
        record(ts, ys);
        if (cap) note_face_peak(ts, ys[kPath], face_samples.back());
      }
      t = step.t;
      const double* y = solver.state();
      if (cap) {
        const CapForces f = cap_forces(y);
        if (f.crush_rate > 0) crush_guess = f.crush_rate;
        peak = std::max(peak, f.face + f.body);
        note_face_peak(t, y[kPath], f.face);
      } else {
        peak = std::max(peak, nose_force(y[kPath], y[kSpeed]));
      }
      if (step.root_found && step.root_direction[0] != 0) {
        reason = v_stop > 0 ? StopReason::stop_velocity : StopReason::at_rest;
        done = true;
      } else if (step.stop_time_reached || t >= options.t_max_s) {
        reason = StopReason::t_max;
        done = true;
      } else if (step.root_found) {
        std::copy(y, y + n, y_end);
        if (cap && step.root_direction[7] > 0 && !cap_result.stud_reached_capsule) {
          // The crush rate just before the stud meets the capsule (in the zone ending here).
          const int zone = std::min(2, std::max(0, cap->law.zone_at(y_end[kCrush] - 1e-15)));
          cap_result.stud_velocity_mps = crush_rate(*cap, law_, zone, y_end[kSpeed]);
          cap_result.stud_reached_capsule = true;
        }
        if (cap) {
          // Snap the crush onto a zone end it has just reached, so that the next zone's law
          // applies from here on (and the root is not found again a hair later).
          for (int i = 0; i < 3; ++i)
            if (step.root_direction[2 + i] > 0)
              y_end[kCrush] = std::max(y_end[kCrush], cap->law.zone_end_m(i) * (1 + 1e-14));
          if (step.root_direction[4] > 0) y_end[kCrush] = cap->stroke;
          const int previous_zone = zone_mode;
          zone_mode =
              std::max(zone_mode, step.root_direction[4] > 0 ? 3 : cap->law.zone_at(y_end[kCrush]));
          // Crushing ends when the soil force on the face falls below the zone's static load
          // (inside a zone, or at the end of one because the next is stronger), or when the
          // cap bottoms out: the body's travel then is where the cap was done.
          const bool stops_at_zone_end = zone_mode != previous_zone && zone_mode < 3 &&
                                         cap->face_area * law_.normal_stress(y_end[kSpeed]) <=
                                             cap->law.static_resistance_zone(zone_mode);
          if (step.root_direction[5] < 0 || step.root_direction[4] > 0 || stops_at_zone_end)
            cap_result.crush_complete_at_depth_m = (y_end[kPath] + y_end[kCrush]) * sin_angle;
        }
        if (check_cap_settled(y_end) && stop_when_settled) {
          reason = StopReason::cap_settled;
          done = tail_done = true;  // y_end is the final state (as after the tail)
          break;
        }
        if (try_closed_form_tail(t, y_end, step.root_direction[1] > 0,
                                 cap && step.root_direction[5] < 0)) {
          done = tail_done = true;
          break;
        }
        // A kink or a jump in the force law: restart the integrator here. CVODE (rigid nose,
        // full embedment): its multistep history restarts at order 1, and half the last step
        // is a good first one (the solution is as smooth on this side). Dormand-Prince (cap):
        // a one-step method at full order on a right-hand side that is smooth from here on
        // (the zone is a mode changed only here), so the last step size is as good a first
        // one after a zone end as after a kink (the integrator's estimate, ~1e-8 s, cost ~3
        // steps per restart).
        detail::OdeOptions restart = ode;
        restart.initial_step = (cap ? 1.0 : 0.5) * solver.last_step();
        if (cap) {  // the crush rate jumps at a zone end: Newton's first guess from here
          const double rate = cap_forces(y_end).crush_rate;
          if (rate > 0) crush_guess = rate;
        }
        solver.reset(t, y_end, rhs, roots, restart);
      } else if (check_cap_settled(y) && stop_when_settled) {
        reason = StopReason::cap_settled;
        done = true;
      }
    }
    if (!tail_done) std::copy(solver.state(), solver.state() + n, y_end);
    result.steps = steps;
    // The last sample: the stop itself, unless it falls on the sampling grid.
    if (reason == StopReason::at_rest) y_end[kSpeed] = 0;  // the root, not its round-off
    if (!stop_when_settled && t > t_samples.back() + 1e-6 * dt) {
      record(t, y_end);
      // At rest the soil still holds the body with its static strength: the force's limit
      // as v -> 0+, not the zero of v = 0 exactly.
      if (reason == StopReason::at_rest) {
        double y_rest[5];
        std::copy(y_end, y_end + 5, y_rest);
        y_rest[kSpeed] = std::numeric_limits<double>::min();
        force_samples.back() = total_force(y_rest);
      }
      off_grid_stop_sample = true;
    }
  }

  const double crush_end = cap ? y_end[kCrush] : 0.0;
  // The cap's final values: from its settling point when there was one.
  const double cap_crush = cap_settled ? settled_crush : crush_end;
  if (cap && cap_forces(y_end).crush_rate > 0)  // still crushing when the run ended
    cap_result.crush_complete_at_depth_m = (y_end[kPath] + crush_end) * sin_angle;
  result.time_s = t;
  result.path_m = y_end[kPath];
  result.depth_m = result.path_m * sin_angle;
  result.final_velocity_mps = y_end[kSpeed];
  result.final_kinetic_energy_J = 0.5 * mass * y_end[kSpeed] * y_end[kSpeed];
  result.soil_work_J = y_end[kWork];
  result.gravity_work_J = mass * drive * (result.path_m + crush_end);  // the body's travel
  const double cap_energy = cap ? y_end[kCapEnergy] : 0.0;
  result.energy_balance_rel_error =
      std::abs(result.impact_energy_J + result.gravity_work_J - result.soil_work_J - cap_energy -
               result.final_kinetic_energy_J) /
      result.impact_energy_J;
  result.stop_reason = reason;

  // CFC filter on the uniformly sampled forces (without an off-grid stop sample).
  const std::size_t uniform_count = force_samples.size() - (off_grid_stop_sample ? 1 : 0);
  auto filter_uniform = [&](const std::vector<double>& samples) {
    return cfc_filter(std::span<const double>(samples.data(), uniform_count), dt, options.filter);
  };
  const std::vector<double> filtered =
      stop_when_settled ? std::vector<double>{} : filter_uniform(force_samples);
  for (double f : force_samples) peak = std::max(peak, f);
  result.peak_force_N = peak;
  result.peak_force_filtered_N =
      filtered.empty() ? 0.0 : *std::max_element(filtered.begin(), filtered.end());
  std::vector<double> face_filtered;
  if (cap) {
    if (!stop_when_settled) face_filtered = filter_uniform(face_samples);
    const CapSpec& spec = cap->law.spec();
    const double energy = cap_settled ? settled_energy : cap_energy;
    cap_result.energy_J = energy;
    cap_result.energy_fraction = energy / result.impact_energy_J;
    cap_result.crush_m = cap_crush;
    cap_result.stud_displacement_m = cap_crush;
    cap_result.criterion_energy_J = energy;
    cap_result.energy_threshold_J = spec.energy_threshold_J;
    cap_result.margin_J = cap_result.criterion_energy_J - cap_result.energy_threshold_J;
    cap_result.initiated = cap_result.margin_J >= 0 && (spec.stud_travel_threshold_m == 0 ||
                                                        cap_crush >= spec.stud_travel_threshold_m);
    result.cap = cap_result;
  }
  if (options.record_history) {
    result.history.reserve(force_samples.size());
    for (std::size_t i = 0; i < force_samples.size(); ++i) {
      const double f = force_samples[i];
      const double filtered_f = i < filtered.size() ? filtered[i] : filtered.back();
      TrajectorySample sample{t_samples[i],     path_samples[i],   path_samples[i] * sin_angle,
                              speed_samples[i], -f / mass + drive, f,
                              filtered_f};
      if (cap) {
        sample.cap_force_N = face_samples[i];
        sample.cap_force_filtered_N =
            i < face_filtered.size() ? face_filtered[i] : face_filtered.back();
        sample.cap_crush_m = crush_samples[i];
        sample.cap_energy_J = cap_energy_samples[i];
      }
      result.history.push_back(sample);
    }
  }
  return result;
}

}  // namespace soilpen
