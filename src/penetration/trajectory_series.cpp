// The rigid nose's entry on the straight path without a general ODE integrator
// (TrajectoryIntegrator::series, trajectory.hpp). Along the path z the speed w obeys
//     dw/dz = -(a(z)/w + c(z) + b(z) w)/m + g sin(theta)/w,
//     a = R (A + G0), c = C (A + G1), b = B rho (A + G2)
// (A the tip disc's area, G_k the nose's load moments, nose.hpp) and the time dt/dz = 1/w.
// On each of the nose's coarse pieces (NoseGeometry::coarse_pieces, a few polynomials of
// degree <= 15 over runs of the load-moment table, within 1e-12 of the moments) a, b, c are
// polynomials and the solution is analytic inside a piece: each step (one piece, or a part
// of it) is the Taylor series of w, r = 1/w and t in s = (z - z0)/H, by the recurrences
// (n >= 0)
//     r_n = -r_0 sum_(j=1..n) w_j r_(n-j),
//     w_(n+1) = -(sum_j alpha'_j r_(n-j) + gamma_n + sum_j beta_j w_(n-j))/(n + 1),
//     t_(n+1) = H r_n/(n + 1)
// (alpha', gamma, beta the s-coefficients of (H/m) a, c, b, the drive folded into alpha':
// alpha'_0 = (H/m) a_0 - H g sin(theta)). Two convolutions a term (r, and the nose's
// polynomial of degree <= 15 with w; a third with r under static strength), where the same
// series in u = w^2 needs the square root's and the reciprocal's besides. The series is
// summed until two successive terms of w (to 1e-3 rel_tol/2 of w_0: u's relative error is
// twice w's) and of t (to 1e-3 rel_tol of the step's time) are below those bounds (the
// error estimate); a step whose series has not converged by kMaxTerms terms is halved (the
// piece's polynomial then shifted and scaled).
// The soil work is the work-energy identity W = W_0 + (m/2)(w_0^2 - w^2) + m g sin(theta)
// (z - z_0), exact for the motion the series describes, so the energy balance holds to
// round-off; the force along a step is F = m (g sin(theta) - w dw/dz), from the same series
// (its peak). The stop, t_max and the fixed-rate samples are the roots of the series'
// polynomials in s; a sample's speed is a Horner sum of w there. The step ends at the last
// knot, full embedment, where the closed-form tail (tail.cpp) or CVODE takes over.
// Not used (CVODE instead) with depth-dependent strength, whose static force is not a
// polynomial on the pieces, and for a stop at rest (stop velocity 0): w -> 0 is a pole of
// r = 1/w, where the series cannot reach the stop.
#include <algorithm>
#include <cmath>
#include <string>

#include "penetration/trajectory_solve.hpp"
#include "soilpen/errors.hpp"

namespace soilpen::trajectory_detail {

namespace {

constexpr int kMaxTerms = 60;
constexpr int kMinTerms = 6;

// The Taylor coefficients of one step in s = (z - z0)/H in [0, 1].
struct StepSeries {
  int terms = 0;  // coefficients 0 .. terms - 1
  double w[kMaxTerms + 1], r[kMaxTerms + 1], t[kMaxTerms + 1];
};

double horner(const double* c, int terms, double s) {
  double value = c[terms - 1];
  for (int n = terms - 2; n >= 0; --n) value = value * s + c[n];
  return value;
}

double horner_derivative(const double* c, int terms, double s) {
  double value = 0;
  for (int n = terms - 1; n >= 1; --n) value = value * s + n * c[n];
  return value;
}

// The value and the derivative of the polynomial c at s in one pass.
double horner_with_derivative(const double* c, int terms, double s, double& derivative) {
  double value = c[terms - 1], slope = 0;
  for (int n = terms - 2; n >= 0; --n) {
    slope = slope * s + value;
    value = value * s + c[n];
  }
  derivative = slope;
  return value;
}

// An s in [0, s_hi] where the polynomial c reaches `target`, given that its values at the
// ends bracket it: Newton's method kept inside the bracket (bisection when it leaves it).
double polynomial_root(const double* c, int terms, double target, double s_guess,
                       double s_hi = 1.0) {
  const double sign = horner(c, terms, s_hi) >= horner(c, terms, 0.0) ? 1.0 : -1.0;
  double lo = 0, hi = s_hi, s = std::clamp(s_guess, 0.0, s_hi);
  for (int i = 0; i < 100; ++i) {
    const double residual = sign * (horner(c, terms, s) - target);
    if (residual == 0) return s;
    (residual > 0 ? hi : lo) = s;
    const double slope = sign * horner_derivative(c, terms, s);
    double next = slope > 0 ? s - residual / slope : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (std::abs(next - s) <= 1e-16 * std::max(1.0, s) || hi - lo <= 1e-16) return next;
    s = next;
  }
  return s;
}

// The s in [0, 1] where the step's time t(s) (increasing, t(0) = 0) reaches `target`, from
// a guess close to it (the previous sample's s advanced by its local rate): Newton's method
// on the value and slope of one Horner pass, kept inside [0, 1] (bisection when it leaves
// it). Quadratic convergence, e_(k+1) = K e_k^2 with K = t''/(2 t') (~0.03 on the trainer's
// steps): once a correction is below 1e-7 the next would be below ~1e-15 (1e-13 for K = 10),
// under the samples' needs by far, so that correction ends it.
// `slope` receives t'(s) at the last iterate, for the next sample's first guess.
double time_root(const double* t, int terms, double target, double s_guess, double& slope) {
  double lo = 0, hi = 1, s = std::clamp(s_guess, 0.0, 1.0);
  slope = 0;
  for (int i = 0; i < 100; ++i) {
    const double residual = horner_with_derivative(t, terms, s, slope) - target;
    if (residual == 0) return s;
    (residual > 0 ? hi : lo) = s;
    double next = slope > 0 ? s - residual / slope : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (std::abs(next - s) <= 1e-7 || hi - lo <= 1e-16) return next;
    s = next;
  }
  return s;
}

// The step's speed w(s) and its first three derivatives at s, in one Horner pass.
struct SpeedAt {
  double w, dw, d2w, d3w;
};

SpeedAt speed_at(const double* w, int terms, double s) {
  double value = w[terms - 1], d1 = 0, d2 = 0, d3 = 0;
  for (int n = terms - 2; n >= 0; --n) {
    d3 = d3 * s + d2;
    d2 = d2 * s + d1;
    d1 = d1 * s + value;
    value = value * s + w[n];
  }
  return {value, d1, 2 * d2, 6 * d3};
}

}  // namespace

bool TrajectorySolve::series_applies() const {
  // Not at rest (stop velocity 0): w -> 0 is a pole of 1/w the series cannot reach, and a
  // stop inside the entry is found only after the steps up to it (on a hemisphere's many
  // tip pieces, several times CVODE's whole run).
  return options_.integrator == TrajectoryIntegrator::series && !cap_ && !depth_terms_ &&
         nose_.moment_pieces() > 0 && v_stop_ > 0;
}

// One step of length H from (z0, w0) on the coarse piece p: false when the series has not
// converged by kMaxTerms terms.
static bool build_series(const ResistanceLaw& law, double mass, double drive, double disc_area,
                         const NoseGeometry::CoarsePiece& p, double z0, double w0, double H,
                         double tol, StepSeries& out) {
  // s-coefficients of A + G_k over the step: the piece's polynomial in t = t0 + rho s
  // (a Taylor shift by t0 by repeated synthetic division, then the scaling by rho).
  constexpr int kDegree = NoseGeometry::kCoarseDegree;
  const int degree = p.degree;
  const double h = p.s1 - p.s0, t0 = (z0 - p.s0) / h, rho = H / h;
  double e[3][kDegree + 1];
  for (int k = 0; k < 3; ++k) {
    std::copy(p.c[k], p.c[k] + degree + 1, e[k]);
    if (t0 != 0)
      for (int i = 0; i < degree; ++i)
        for (int j = degree - 1; j >= i; --j) e[k][j] += t0 * e[k][j + 1];
    double power = 1;
    if (rho != 1)
      for (int j = 1; j <= degree; ++j) e[k][j] *= (power *= rho);
    e[k][0] += disc_area;
  }
  const double kappa = H / mass;
  const double kr = kappa * law.static_Pa, kb = kappa * law.inertial_B * law.density_kg_m3,
               kc = kappa * law.linear_Pa_s_per_m;
  double alpha[kDegree + 1], beta[kDegree + 1], gamma[kDegree + 1];
  for (int j = 0; j <= degree; ++j) {
    alpha[j] = kr * e[0][j];
    gamma[j] = kc * e[1][j];
    beta[j] = kb * e[2][j];
  }
  alpha[0] -= H * drive;  // the drive g sin(theta)/w: a negative static force
  // Without static strength alpha' is the drive alone, a constant: one product, no sum.
  const int alpha_top = law.static_Pa == 0 ? 0 : degree;
  StepSeries& q = out;
  q.w[0] = w0;
  q.t[0] = 0;
  q.r[0] = 1 / w0;
  const double w_tol = 0.5 * tol * w0;
  for (int n = 0; n < kMaxTerms; ++n) {
    if (n > 0) {
      double sum = 0;
      for (int j = 1; j <= n; ++j) sum += q.w[j] * q.r[n - j];
      q.r[n] = -q.r[0] * sum;
    }
    double S = n <= degree ? gamma[n] : 0.0;
    for (int j = 0, top = std::min(degree, n); j <= top; ++j) S += beta[j] * q.w[n - j];
    for (int j = 0, top = std::min(alpha_top, n); j <= top; ++j) S += alpha[j] * q.r[n - j];
    const double inverse = 1.0 / (n + 1);
    q.w[n + 1] = -S * inverse;
    q.t[n + 1] = H * q.r[n] * inverse;
    if (n + 1 >= kMinTerms && std::abs(q.w[n + 1]) + std::abs(q.w[n]) <= w_tol &&
        std::abs(q.t[n + 1]) + std::abs(q.t[n]) <= tol * q.t[1]) {
      q.terms = n + 2;
      return std::isfinite(q.w[n + 1]) && std::isfinite(q.t[n + 1]);
    }
  }
  return false;
}

// The force along a step is F(s) = m (drive - w w'(s)/H), a polynomial there: its true
// maximum on [0, s_end], not only at the step ends. F at the ends, and F' = -(m/H) g with
// g = w'^2 + w w'', are Horner sums; a maximum inside (g < 0 at 0, > 0 at s_end) is the root
// of g, by Newton's method (g' = 3 w' w'' + w w''') kept inside the bracket. F is flat there:
// an error e in s moves the peak by ~F'' e^2, so a correction below 1e-8 ends it.
void TrajectorySolve::note_series_peak(const double* w, int terms, double H, double s_end) {
  const double scale = mass_ / H, base = mass_ * drive_;
  const SpeedAt end = speed_at(w, terms, s_end);
  const double f0 = base - scale * w[0] * w[1], f_end = base - scale * end.w * end.dw;
  peak_ = std::max({peak_, f0, f_end});
  const double g0 = w[1] * w[1] + 2 * w[0] * w[2], g_end = end.dw * end.dw + end.w * end.d2w;
  if (!(terms > 2 && g0 < 0 && g_end > 0)) return;
  double lo = 0, hi = s_end, s = s_end * g0 / (g0 - g_end);
  for (int i = 0; i < 100; ++i) {
    const SpeedAt at = speed_at(w, terms, s);
    const double g = at.dw * at.dw + at.w * at.d2w, slope = 3 * at.dw * at.d2w + at.w * at.d3w;
    (g > 0 ? hi : lo) = s;
    double next = slope > 0 ? s - g / slope : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    const bool done = g == 0 || std::abs(next - s) <= 1e-8 || hi - lo <= 1e-16;
    s = next;
    if (done) break;
  }
  const SpeedAt top = speed_at(w, terms, s);
  peak_ = std::max(peak_, base - scale * top.w * top.dw);
}

// The entry from z = 0 to full embedment. Returns `embedded` with (t_, y_end_) at z = L,
// `stopped` when the stop or t_max came first (reason_ set), `unsupported` when it cannot go
// on (a step whose series does not converge however short): the samples are then back to
// the first and the caller integrates the whole run with CVODE.
TrajectorySolve::EntryEnd TrajectorySolve::series_entry(long& steps) {
  const double tol = 1e-3 * options_.rel_tol;
  const double disc = nose_.tip_disc_area_m2();
  double z = 0, w = impact_.velocity_mps, t = 0, work = 0;
  StepSeries q;
  auto unsupported = [&] {
    if (sampling_)
      for (auto* h : {&t_samples_, &path_samples_, &speed_samples_, &force_samples_}) h->resize(1);
    peak_ = nose_force(y0_[kPath], y0_[kSpeed]);  // the first sample's force
    std::copy(y0_, y0_ + kMaxState, y_end_);
    steps = 0;
    return EntryEnd::unsupported;
  };
  // The state at s along the step of length H; the work from the work-energy identity.
  auto state = [&](double s, double H, double speed, double* y) {
    y[kPath] = z + H * s;
    y[kSpeed] = std::max(0.0, speed);
    y[kWork] = work + 0.5 * mass_ * (w - speed) * (w + speed) + mass_ * drive_ * H * s;
  };
  for (const NoseGeometry::CoarsePiece& piece : nose_.coarse_pieces()) {
    const double s0 = piece.s0, s1 = piece.s1;
    double H = s1 - z;
    while (H > 0) {
      if (++steps > options_.max_steps)
        throw NumericalError("trajectory: more than " + std::to_string(options_.max_steps) +
                             " integrator steps before a stop event");
      if (!build_series(law_, mass_, drive_, disc, piece, z, w, H, tol, q)) {
        H *= 0.5;
        if (H < 1e-9 * (s1 - s0)) return unsupported();
        continue;
      }
      // Where the step ends: the stop, t_max or its end.
      double s_end = 1;
      StopReason reason = StopReason::t_max;
      bool ends = false;
      double w_end = horner(q.w, q.terms, 1.0);
      if (w_end <= v_stop_) {
        s_end = polynomial_root(q.w, q.terms, v_stop_, (w - v_stop_) / (w - w_end));
        reason = StopReason::stop_velocity;
        ends = true;
      }
      if (t + horner(q.t, q.terms, s_end) > options_.t_max_s) {
        double slope;
        s_end = time_root(q.t, q.terms, options_.t_max_s - t, 0.5 * s_end, slope);
        reason = StopReason::t_max;
        ends = true;
      }
      const double t_end = t + horner(q.t, q.terms, s_end);
      note_series_peak(q.w, q.terms, H, s_end);
      // The samples on the grid inside the step: s from the time's polynomial, Newton's
      // first guess the last sample's s advanced by dt at its local rate 1/t'(s); the speed a
      // Horner sum of w; the force from the moment table, as everywhere else (the coarse
      // pieces are closer to the exact moments than the table, ~1e-10 of the largest, which
      // near the tip is 1e-7 of the force there).
      double guess = -1;
      for (double ts = dt_ * static_cast<double>(t_samples_.size()); sampling_ && ts <= t_end;
           ts += dt_) {
        double slope;
        const double s_sample = time_root(
            q.t, q.terms, ts - t, guess < 0 ? (ts - t) / (t_end - t) * s_end : guess, slope);
        const double path = z + H * s_sample;
        const double speed = std::max(0.0, horner(q.w, q.terms, s_sample));
        record_rigid(ts, path, speed, nose_force(path, speed));
        guess = s_sample + (slope > 0 ? dt_ / slope : dt_ / (t_end - t) * s_end);
      }
      if (ends && reason == StopReason::stop_velocity)
        w_end = v_stop_;
      else if (ends)
        w_end = horner(q.w, q.terms, s_end);
      state(s_end, H, w_end, y_end_);
      if (ends) {
        t_ = t_end;
        reason_ = reason;
        return EntryEnd::stopped;
      }
      z = (H == s1 - z) ? s1 : z + H;
      w = w_end;
      work = y_end_[kWork];
      t = t_end;
      H = s1 - z;
    }
  }
  y_end_[kPath] = z;
  y_end_[kSpeed] = w;
  y_end_[kWork] = work;
  t_ = t;
  return EntryEnd::embedded;
}

}  // namespace soilpen::trajectory_detail
