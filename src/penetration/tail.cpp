// The closed-form tail of the 1-D trajectory (tail.hpp): the flow map of the Riccati
// equation and its use from full embedment on (trajectory_solve.hpp).
#include "penetration/tail.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "penetration/sample_bound.hpp"
#include "penetration/trajectory_solve.hpp"

namespace soilpen::trajectory_detail {

QuadraticTail::QuadraticTail(double c0, double c1, double c2, double mass, double drive)
    : gamma_(c2 / mass),
      b_(0.5 * c1 / c2),
      alpha_over_gamma_((c0 - mass * drive) / c2),
      s_(alpha_over_gamma_ - b_ * b_),
      k_(std::sqrt(std::abs(s_))) {}

double QuadraticTail::flow_parameter(double tau) const {
  const double x = gamma_ * k_ * tau, x2 = x * x;
  double ratio;  // tan(x)/x or tanh(x)/x
  if (std::abs(x) < 1e-3)
    ratio = s_ > 0 ? 1 + x2 * (1.0 / 3 + x2 * (2.0 / 15 + x2 * 17.0 / 315))
                   : 1 - x2 * (1.0 / 3 - x2 * (2.0 / 15 - x2 * 17.0 / 315));
  else
    ratio = (s_ > 0 ? std::tan(x) : std::tanh(x)) / x;
  return gamma_ * tau * ratio;
}

double QuadraticTail::speed_after(double v0, double T) const {
  const double w0 = v0 + b_;
  return (w0 - s_ * T) / (1 + w0 * T) - b_;
}

double QuadraticTail::path_gain(double v0, double T, double tau) const {
  const double x = gamma_ * k_ * tau;
  if (s_ < 0 && x > 4) {  // saturation: the bounded form (tail.hpp)
    const double r = (v0 + b_) / k_;
    const double bounded = std::log((1 + r) + (1 - r) * std::exp(-2 * x)) - std::numbers::ln2;
    return -alpha_over_gamma_ / (k_ + b_) * tau + bounded / gamma_;
  }
  return (std::log1p((v0 + b_) * T) - 0.5 * std::log1p(s_ * T * T)) / gamma_ - b_ * tau;
}

double QuadraticTail::half_log(double T) const {
  return 0.5 * std::log1p(s_ * T * T);
}

// ln(1 + x) = 2 atanh(y), y = x/(2 + x), = 2 (y + y^3/3 + ... + y^9/9) to below 1e-18
// relative for |x| <= 0.02 (|y| <= 0.0102, the next term y^11/11); log1p otherwise. A step
// of the tail's sampling has x = (v + b) T ~ 1e-2 at 10 kHz, where libm's log1p costs three
// times this.
static double log1p_small(double x) {
  if (!(std::abs(x) <= 0.02)) return std::log1p(x);
  const double y = x / (2 + x), y2 = y * y;
  return 2 * y * (1 + y2 * (1.0 / 3 + y2 * (1.0 / 5 + y2 * (1.0 / 7 + y2 / 9))));
}

double QuadraticTail::path_gain(double v0, double T, double tau, double half_log) const {
  return (log1p_small((v0 + b_) * T) - half_log) / gamma_ - b_ * tau;
}

double QuadraticTail::time_to(double v0, double v1, double& T1) const {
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

// From a state where the nose is fully embedded and a cap no longer crushes, the force is
// c0 + c1 v + c2 v^2 with the coefficients below (the same sums as the nose force and
// cap_forces() there), the body decelerates, so the speed falls monotonically and no event
// but the stop (or t_max) can occur: a cap whose static load the face force is below stays
// below it. `embedded_now`/`uncrushing_now` say that the root of that condition was just
// located (its value is zero to round-off there).
bool TrajectorySolve::try_closed_form_tail(double t0, double* y, bool embedded_now,
                                           bool uncrushing_now) {
  // Not with depth terms: the static force then changes with depth after entry.
  if (!options_.closed_form_tail || !(law_.inertial_B > 0) || depth_terms_) return false;
  double area = 0;  // flat area loaded with sigma_n(v) at full speed
  double g[3];      // load moments of the wetted nose surface
  if (cap_) {
    // Inertial face: the face's speed is a state the tail does not carry; the integrator runs.
    if (cap_->inertial()) return false;
    const double body_wet = y[kPath] - (cap_->stroke - y[kCrush]);
    if (!embedded_now && !(body_wet >= nose_length_ - cap_->face_station)) return false;
    const int zone = zone_mode_;
    if (!uncrushing_now && zone < 3 &&
        cap_->face_area * law_.normal_stress(y[kSpeed]) > cap_->law.static_resistance_zone(zone))
      return false;
    double g_from[3];
    nose_.load_moments(cap_->face_station, g_from);
    nose_.load_moments(nose_length_, g);
    if (!(nose_length_ > cap_->face_station))
      g[0] = g[1] = g[2] = g_from[0] = g_from[1] = g_from[2] = 0;
    for (int k = 0; k < 3; ++k) g[k] -= g_from[k];
    area = cap_->face_area + cap_->body_disc_area;
  } else {
    if (!embedded_now && !(y[kPath] >= nose_length_)) return false;
    nose_.load_moments(nose_length_, g);
    area = nose_.tip_disc_area_m2();
  }
  const double c0 = law_.static_Pa * (area + g[0]);
  const double c1 = law_.linear_Pa_s_per_m * (area + g[1]);
  const double c2 = law_.inertial_B * law_.density_kg_m3 * (area + g[2]);
  const QuadraticTail tail(c0, c1, c2, mass_, drive_);
  const double v0 = y[kSpeed], z0 = y[kPath], w0 = y[kWork];
  if (!(c2 > 0) || !(v0 > v_stop_) || !tail.decelerates(v0)) return false;
  double T_stop = 0;
  const double tau_stop = tail.time_to(v0, v_stop_, T_stop);
  const bool stops = t0 + tau_stop <= options_.t_max_s;
  const double t1 = stops ? t0 + tau_stop : options_.t_max_s;
  // The soil work from the work-energy identity F v = m (drive - dv/dt) v (exact here).
  auto fill = [&](double v, double z, double* out) {
    std::copy(y, y + n_, out);
    out[kPath] = z;
    out[kSpeed] = v;
    out[kWork] = w0 + mass_ * drive_ * (z - z0) + 0.5 * mass_ * (v0 - v) * (v0 + v);
  };
  // Samples on the grid in (t0, t1]: the first from t0, then the flow map over dt.
  double ts = dt_ * static_cast<double>(t_samples_.size());
  // A settled cap solve records these samples too: they feed the face's peak force.
  if ((sampling_ || stop_when_settled_) && ts <= t1) {
    double tau = ts - t0;
    double T = tail.flow_parameter(tau);
    double v = tail.speed_after(v0, T), z = z0 + tail.path_gain(v0, T, tau);
    const double T_dt = tail.flow_parameter(dt_);
    // The step's ln(1 + s T^2)/2 once, not per sample; the rigid nose's force from the
    // same coefficients, not from the moment table (the same sums, full embedment).
    const bool saturates = tail.saturates(dt_);
    const double half_log = saturates ? 0.0 : tail.half_log(T_dt);
    auto advance = [&] {
      z += saturates ? tail.path_gain(v, T_dt, dt_) : tail.path_gain(v, T_dt, dt_, half_log);
      v = tail.speed_after(v, T_dt);
    };
    // The grid's last index in (t0, t1] is known, so the histories grow once and are
    // written in place (a push per sample and history cost ~20 instructions). `end`: one
    // past the last k with dt k <= t1 (dt k increases with k). The force is c0 + c1 v +
    // c2 v^2 (the same sums as the nose force and cap_forces() here), the cap's face force
    // A_f sigma_n(v) (not crushing), its crush and energy constant.
    const std::size_t first = t_samples_.size();
    std::size_t end = std::max(first + 1, static_cast<std::size_t>(t1 / dt_));
    while (end > first + 1 && !(dt_ * static_cast<double>(end - 1) <= t1)) --end;
    while (dt_ * static_cast<double>(end) <= t1) ++end;
    if (sampling_)
      detail::check_sample_bound(end - 1, options_.max_samples, options_.t_max_s,
                                 options_.sample_rate_hz);
    for (auto* h : {&t_samples_, &path_samples_, &speed_samples_, &force_samples_}) h->resize(end);
    if (cap_) {
      face_samples_.resize(end);
      crush_samples_.resize(end, y[kCrush]);
      cap_energy_samples_.resize(end, y[kCapEnergy]);
    }
    double *tp = t_samples_.data(), *zp = path_samples_.data(), *vp = speed_samples_.data(),
           *fp = force_samples_.data(), *face = cap_ ? face_samples_.data() : nullptr;
    for (std::size_t k = first;;) {
      tp[k] = ts;
      zp[k] = z;
      vp[k] = v;
      fp[k] = v > 0 ? c0 + c1 * v + c2 * v * v : 0.0;
      if (cap_) {
        face[k] = cap_->face_area * law_.normal_stress(v);
        note_face_peak(ts, z, face[k]);
      }
      if (++k == end) break;
      ts = dt_ * static_cast<double>(k);
      advance();
    }
  }
  const double tau1 = t1 - t0;
  const double T1 = stops ? T_stop : tail.flow_parameter(tau1);
  const double v1 = stops ? v_stop_ : tail.speed_after(v0, T1);
  double y1[kMaxState];
  fill(v1, z0 + tail.path_gain(v0, T1, tau1), y1);
  std::copy(y1, y1 + n_, y);
  t_ = t1;
  reason_ =
      !stops ? StopReason::t_max : (v_stop_ > 0 ? StopReason::stop_velocity : StopReason::at_rest);
  return true;
}

}  // namespace soilpen::trajectory_detail
