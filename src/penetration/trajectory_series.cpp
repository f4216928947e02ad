// The rigid nose's entry on the straight path without a general ODE integrator
// (TrajectoryIntegrator::series, trajectory.hpp). Along the path z, with u = v^2,
//     du/dz = -(2/m) (a(z) + c(z) sqrt(u) + b(z) u) + 2 g sin(theta),
//     a = R (A + G0), c = C (A + G1), b = B rho (A + G2)
// (A the tip disc's area, G_k the nose's load moments, nose.hpp), the work dW/dz = F and the
// time dt/dz = 1/sqrt(u). On each of the nose's coarse pieces (NoseGeometry::coarse_pieces,
// a few polynomials of degree <= 15 over runs of the load-moment table, within 1e-12 of the
// moments) a, b, c are polynomials and the solution is analytic inside a piece: each step
// (one piece, or a part of it) is the Taylor series of u, w = sqrt(u),
// 1/w, W and t in s = (z - z0)/H, by the recurrences (n >= 0, S the series of H F (2/m))
//     S_n = alpha_n + sum_j beta_j u_(n-j) + sum_j gamma_j w_(n-j),
//     u_(n+1) = (delta [n = 0] - S_n)/(n + 1),   W_(n+1) = (m/2) S_n/(n + 1),
//     w_n = (u_n - sum_(j=1..n-1) w_j w_(n-j))/(2 w_0),   r_n = -r_0 sum_(j=1..n) w_j r_(n-j),
//     t_(n+1) = H r_n/(n + 1)
// (alpha, beta, gamma the s-coefficients of (2H/m) a, b, c; delta = 2 H g sin(theta)). With
// C = 0 the equation for u is linear and its series is the integrating-factor solution
// u = exp(-P) (u0 + int exp(P) q) expanded; with C != 0 the same recurrence carries the
// square root. The series is summed until two successive terms of u and of t are below
// 1e-3 rel_tol of the step's values (the error estimate); a step whose series has not
// converged by kMaxTerms terms is halved (the piece's polynomial then shifted and scaled).
// W + (m/2) u - m g sin(theta) z is constant term by term, so the energy balance holds to
// round-off. The stop, t_max and the fixed-rate samples are the roots of the series'
// polynomials in s. The step ends at the last knot, full embedment, where the closed-form
// tail (tail.cpp) or CVODE takes over.
// Not used (CVODE instead) with depth-dependent strength, whose static force is not a
// polynomial on the pieces, and for a stop at rest (stop velocity 0): u -> 0 is a branch
// point of sqrt(u), where the series cannot reach the stop.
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
  double u[kMaxTerms + 1], w[kMaxTerms + 1], r[kMaxTerms + 1], t[kMaxTerms + 1];
  double work[kMaxTerms + 1];
  double force[kMaxTerms + 1];  // F(s), terms - 1 coefficients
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

// An s in [0, s_hi] where the polynomial c reaches `target`, given that its values at the
// ends bracket it: Newton's method kept inside the bracket (bisection when it leaves it).
// `increasing`: the caller knows that c(s_hi) >= c(0) (the time along a step), which saves
// evaluating both ends.
double polynomial_root(const double* c, int terms, double target, double s_guess, double s_hi = 1.0,
                       bool increasing = false) {
  const double sign = increasing || horner(c, terms, s_hi) >= horner(c, terms, 0.0) ? 1.0 : -1.0;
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

// The largest value of the polynomial f on [0, s_end]: at an end, or where f' = 0 inside
// (f' > 0 at 0 and < 0 at s_end).
double polynomial_max(const double* f, int terms, double s_end) {
  double peak = std::max(f[0], horner(f, terms, s_end));
  double d[kMaxTerms];
  for (int n = 1; n < terms; ++n) d[n - 1] = n * f[n];
  if (terms > 1 && d[0] > 0 && horner(d, terms - 1, s_end) < 0)
    peak = std::max(peak, horner(f, terms, polynomial_root(d, terms - 1, 0.0, 0.5 * s_end, s_end)));
  return peak;
}

}  // namespace

// The force along a step is a polynomial: its true maximum there, not only at the step ends.
void TrajectorySolve::note_series_peak(const double* force, int terms, double s_end) {
  peak_ = std::max(peak_, polynomial_max(force, terms, s_end));
}

bool TrajectorySolve::series_applies() const {
  // Not at rest (stop velocity 0): u -> 0 is a branch point of sqrt(u) the series cannot
  // reach, and a stop inside the entry is found only after the steps up to it (on a
  // hemisphere's many tip pieces, several times CVODE's whole run).
  return options_.integrator == TrajectoryIntegrator::series && !cap_ && !depth_terms_ &&
         nose_.moment_pieces() > 0 && v_stop_ > 0;
}

// One step of length H from (z0, u0) on the coarse piece p: false when the series has not
// converged by kMaxTerms terms.
static bool build_series(const ResistanceLaw& law, double mass, double drive, double disc_area,
                         const NoseGeometry::CoarsePiece& p, double z0, double u0, double H,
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
  const double kappa = 2 * H / mass;
  const double kr = kappa * law.static_Pa, kb = kappa * law.inertial_B * law.density_kg_m3,
               kc = kappa * law.linear_Pa_s_per_m;
  double alpha[kDegree + 1], beta[kDegree + 1], gamma[kDegree + 1];
  for (int j = 0; j <= degree; ++j) {
    alpha[j] = kr * e[0][j];
    gamma[j] = kc * e[1][j];
    beta[j] = kb * e[2][j];
  }
  const bool linear = law.linear_Pa_s_per_m == 0;
  const double delta = 2 * H * drive;
  StepSeries& q = out;
  q.u[0] = u0;
  q.work[0] = 0;
  q.t[0] = 0;
  q.w[0] = std::sqrt(u0);
  q.r[0] = 1 / q.w[0];
  for (int n = 0; n < kMaxTerms; ++n) {
    if (n > 0) {
      double sum = 0;
      for (int j = 1; j < n; ++j) sum += q.w[j] * q.w[n - j];
      q.w[n] = (q.u[n] - sum) * 0.5 * q.r[0];
      sum = 0;
      for (int j = 1; j <= n; ++j) sum += q.w[j] * q.r[n - j];
      q.r[n] = -q.r[0] * sum;
    }
    double S = n <= degree ? alpha[n] : 0.0;
    const int top = std::min(degree, n);
    for (int j = 0; j <= top; ++j) S += beta[j] * q.u[n - j];
    if (!linear)
      for (int j = 0; j <= top; ++j) S += gamma[j] * q.w[n - j];
    q.force[n] = 0.5 * mass * S / H;
    const double inverse = 1.0 / (n + 1);
    q.u[n + 1] = ((n == 0 ? delta : 0.0) - S) * inverse;
    q.work[n + 1] = 0.5 * mass * S * inverse;
    q.t[n + 1] = H * q.r[n] * inverse;
    if (n + 1 >= kMinTerms && std::abs(q.u[n + 1]) + std::abs(q.u[n]) <= tol * std::abs(u0) &&
        std::abs(q.t[n + 1]) + std::abs(q.t[n]) <= tol * q.t[1]) {
      q.terms = n + 2;
      return std::isfinite(q.u[n + 1]) && std::isfinite(q.t[n + 1]);
    }
  }
  return false;
}

// The entry from z = 0 to full embedment. Returns `embedded` with (t_, y_end_) at z = L,
// `stopped` when the stop or t_max came first (reason_ set), `unsupported` when it cannot go
// on (a stop at rest inside the entry): the samples are then back to the first and the
// caller integrates the whole run with CVODE.
TrajectorySolve::EntryEnd TrajectorySolve::series_entry(long& steps) {
  const double tol = 1e-3 * options_.rel_tol;
  const double u_stop = v_stop_ * v_stop_;
  const double disc = nose_.tip_disc_area_m2();
  double z = 0, u = impact_.velocity_mps * impact_.velocity_mps, t = 0, work = 0;
  StepSeries q;
  auto unsupported = [&] {
    for (auto* h : {&t_samples_, &path_samples_, &speed_samples_, &force_samples_}) h->resize(1);
    peak_ = force_samples_.front();
    std::copy(y0_, y0_ + kMaxState, y_end_);
    steps = 0;
    return EntryEnd::unsupported;
  };
  auto state = [&](double s, double H, double* y) {
    y[kPath] = z + H * s;
    y[kSpeed] = std::sqrt(std::max(0.0, horner(q.u, q.terms, s)));
    y[kWork] = work + horner(q.work, q.terms, s);
  };
  for (const NoseGeometry::CoarsePiece& piece : nose_.coarse_pieces()) {
    const double s0 = piece.s0, s1 = piece.s1;
    double H = s1 - z;
    while (H > 0) {
      if (++steps > options_.max_steps)
        throw NumericalError("trajectory: more than " + std::to_string(options_.max_steps) +
                             " integrator steps before a stop event");
      if (!build_series(law_, mass_, drive_, disc, piece, z, u, H, tol, q)) {
        H *= 0.5;
        if (H < 1e-9 * (s1 - s0)) return unsupported();
        continue;
      }
      // Where the step ends: the stop, t_max or its end.
      double s_end = 1;
      StopReason reason = StopReason::t_max;
      bool ends = false;
      const double u_end = horner(q.u, q.terms, 1.0);
      if (u_end <= u_stop) {
        if (u_stop == 0) return unsupported();  // a stop at rest: the branch point of sqrt(u)
        s_end = polynomial_root(q.u, q.terms, u_stop, (u - u_stop) / (u - u_end));
        reason = StopReason::stop_velocity;
        ends = true;
      }
      if (t + horner(q.t, q.terms, s_end) > options_.t_max_s) {
        s_end = polynomial_root(q.t, q.terms, options_.t_max_s - t, 0.5 * s_end, 1.0, true);
        reason = StopReason::t_max;
        ends = true;
      }
      const double t_end = t + horner(q.t, q.terms, s_end);
      note_series_peak(q.force, q.terms - 1, s_end);
      double ys[3];
      for (double ts = dt_ * static_cast<double>(t_samples_.size()); sampling_ && ts <= t_end;
           ts += dt_) {
        state(polynomial_root(q.t, q.terms, ts - t, (ts - t) / (t_end - t) * s_end, 1.0, true), H,
              ys);
        record(ts, ys);
      }
      state(s_end, H, y_end_);
      if (ends) {
        if (reason == StopReason::stop_velocity) y_end_[kSpeed] = v_stop_;
        t_ = t_end;
        reason_ = reason;
        return EntryEnd::stopped;
      }
      z = (H == s1 - z) ? s1 : z + H;
      u = horner(q.u, q.terms, 1.0);
      work = y_end_[kWork];
      t = t_end;
      H = s1 - z;
    }
  }
  y_end_[kPath] = z;
  y_end_[kSpeed] = std::sqrt(u);
  y_end_[kWork] = work;
  t_ = t;
  return EntryEnd::embedded;
}

}  // namespace soilpen::trajectory_detail
