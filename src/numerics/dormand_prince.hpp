// Internal: an explicit Dormand-Prince 5(4) integrator with its dense output and event
// location, for small non-stiff systems whose right-hand side and event functions are cheap
// enough that a general integrator's bookkeeping dominates (the cap's trajectory: on its 5
// states ARKODE's ERKStep spent ~70 % of a solve outside the right-hand side, in its vector
// operations, its Hermite interpolant and its root finding).
//
// The method: the FSAL pair of Dormand & Prince (1980, J. Comput. Appl. Math. 6:19), the
// fifth-order solution propagated (local extrapolation), the difference of the embedded
// pair as the error estimate, in the weighted RMS norm of the step's larger end values,
//     err = sqrt(mean_i ((y5_i - y4_i) / (atol_i + rtol max(|y0_i|, |y1_i|)))^2),
// a step accepted for err <= 1, the next one h 0.9 err^(-1/5) within [0.2 h, 4 h] (no
// growth right after a rejection). Dense output: the fourth-order continuous extension of
// Hairer, Norsett & Wanner (Solving ODEs I, 2nd ed., II.6, the coefficients of DOPRI5's
// CONTD5), free of extra evaluations.
// Events: the sign of each g_i(y) at a step's end against its start; where one changed, its
// root in the step by the Illinois method on g_i of the dense output, to a time tolerance of
// 100 ulp of (|t| + |h|) (as SUNDIALS' root finders); the step is cut at the earliest root,
// on the side where the sign has changed, and every g_i whose sign changed by then is
// reported with its direction (+1 rising, -1 falling). The state at the root is a step of
// the method from the step's start to it (the dense output's error, not the step's, would
// be the state's). A g_i exactly 0 at a step's start, or still on its old side at a
// restart on its root, counts from the next step's end.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "numerics/ode.hpp"
#include "soilpen/errors.hpp"

namespace soilpen::detail {

/// Rhs: int(const double* y, double* dydt), 0 on success (non-zero: the step is retried at a
/// quarter of its size). Roots: void(const double* y, double* g). Autonomous systems only.
template <int MaxDim, int MaxRoots, class Rhs, class Roots>
class DormandPrince {
 public:
  DormandPrince(int dimension, int root_count, Rhs rhs, Roots roots)
      : n_(dimension), root_count_(root_count), rhs_(rhs), roots_(roots) {}

  /// Starts at (t0, y0): tolerances, step bound and first step from options.
  void reset(double t0, const double* y0, const OdeOptions& options) {
    t_ = t0;
    std::copy(y0, y0 + n_, y_);
    rel_tol_ = options.rel_tol;
    for (int i = 0; i < n_; ++i)
      abs_tol_[i] = i < static_cast<int>(options.abs_tol.size()) ? options.abs_tol[i] : 1e-12;
    max_steps_ = options.max_steps;
    attempts_ = 0;
    evaluate(y_, f_);
    roots_(y_, g_);
    // A restart on a root the last step reported: a g_i still on its old side there (the
    // state at the root is the method's step to it, g_i's root the dense output's) has
    // been crossed all the same, and is not reported again.
    for (int i = 0; i < root_count_; ++i) {
      if (crossed_[i] != 0 && sign(g_[i]) == crossed_[i]) g_[i] = 0;
      crossed_[i] = 0;
    }
    h_ = options.initial_step > 0 ? options.initial_step : first_step();
  }

  /// One accepted step towards t_stop, not past it; cut at the earliest event in it.
  OdeStep step(double t_stop) {
    OdeStep result;
    bool rejected_last = false;
    while (true) {
      if (++attempts_ > max_steps_)
        throw NumericalError("Dormand-Prince: more than " + std::to_string(max_steps_) +
                             " step attempts");
      const bool to_stop = t_ + h_ >= t_stop;
      const double h = to_stop ? t_stop - t_ : h_;
      if (!(h > 16 * std::numeric_limits<double>::epsilon() * std::abs(t_)) || !(h > 0))
        throw NumericalError("Dormand-Prince: step size underflow at t = " + std::to_string(t_));
      double err = 0;
      if (!attempt(h, err)) {  // the right-hand side failed: retry smaller
        h_ = 0.25 * h;
        rejected_last = true;
        continue;
      }
      if (!(err <= 1)) {
        const double factor = std::isfinite(err) ? 0.9 * std::pow(err, -0.2) : 0.2;
        h_ = h * std::clamp(factor, 0.2, 0.9);
        rejected_last = true;
        continue;
      }
      // Accepted: the next step's size, the dense output, the events.
      const double factor = err > 0 ? 0.9 * std::pow(err, -0.2) : kMaxGrowth;
      const double next = h * std::clamp(factor, 0.2, rejected_last ? 1.0 : kMaxGrowth);
      t0_ = t_;
      last_h_ = dense_h_ = h;
      prepare_dense(h);
      double g1[MaxRoots];
      roots_(y1_, g1);
      double theta = 1;
      if (locate(g1, theta, result)) {
        // Cut at the root: the state there by a step of the method from the step's start
        // to the root (the dense output, of order 4, put a default cap's E_cap 1.8e-7 off
        // the reference at 100 m/s through the crush at its zone ends, whatever rel_tol),
        // and that shorter step's dense output for the samples up to it.
        if (theta < 1) {
          const double h_root = theta * h;
          double err_root = 0;
          if (attempt(h_root, err_root) && err_root <= 1) {
            prepare_dense(h_root);
            dense_h_ = h_root;
            accept_end(h_root);
          } else {  // the shorter step failed or missed the tolerance: the dense state
            dense(theta, y_);
            t_ = t0_ + h_root;
            evaluate(y_, f_);
          }
        } else {
          accept_end(h);
        }
        roots_(y_, g_);
        h_ = next;
        result.t = t_;
        result.root_found = true;
        return result;
      }
      accept_end(h);
      std::copy(g1, g1 + root_count_, g_);
      h_ = next;
      result.stop_time_reached = to_stop;
      if (to_stop) t_ = t_stop;
      result.t = t_;
      return result;
    }
  }

  const double* state() const { return y_; }
  /// The dense output of the last step at t in [t0, t0 + h].
  void interpolate(double t, double* out) const { dense((t - t0_) / dense_h_, out); }
  double last_step() const { return last_h_; }

 private:
  // The largest growth of the step: 4 (Hairer's DOPRI5: 10). On the cap's runs the error
  // estimate a step after an event or a crush start is far below its value one size later
  // (1e-8 at 1.1e-5 s, 60 at 1.1e-4 s at 45 m/s), and each overshoot cost 2-4 rejections:
  // callgrind, the default cap at 35/45/57 m/s, 80 deg: 26/24/24 -> 21/20/25 attempts a
  // full solve, 19/16/17 -> 13/14/15 a settled one.
  static constexpr double kMaxGrowth = 4;
  static constexpr double a21 = 1.0 / 5;
  static constexpr double a31 = 3.0 / 40, a32 = 9.0 / 40;
  static constexpr double a41 = 44.0 / 45, a42 = -56.0 / 15, a43 = 32.0 / 9;
  static constexpr double a51 = 19372.0 / 6561, a52 = -25360.0 / 2187, a53 = 64448.0 / 6561,
                          a54 = -212.0 / 729;
  static constexpr double a61 = 9017.0 / 3168, a62 = -355.0 / 33, a63 = 46732.0 / 5247,
                          a64 = 49.0 / 176, a65 = -5103.0 / 18656;
  static constexpr double a71 = 35.0 / 384, a73 = 500.0 / 1113, a74 = 125.0 / 192,
                          a75 = -2187.0 / 6784, a76 = 11.0 / 84;
  static constexpr double e1 = 71.0 / 57600, e3 = -71.0 / 16695, e4 = 71.0 / 1920,
                          e5 = -17253.0 / 339200, e6 = 22.0 / 525, e7 = -1.0 / 40;
  static constexpr double d1 = -12715105075.0 / 11282082432, d3 = 87487479700.0 / 32700410799,
                          d4 = -10690763975.0 / 1880347072, d5 = 701980252875.0 / 199316789632,
                          d6 = -1453857185.0 / 822651844, d7 = 69997945.0 / 29380423;

  int evaluate(const double* y, double* dy) const { return rhs_(y, dy); }

  // The stages of a step of size h from (t_, y_, f_): y1_, k7_ (= f(y1_)) and the error.
  bool attempt(double h, double& err) {
    double s[MaxDim] = {};
    const int n = n_;
    for (int i = 0; i < n; ++i) s[i] = y_[i] + h * a21 * f_[i];
    if (evaluate(s, k2_)) return false;
    for (int i = 0; i < n; ++i) s[i] = y_[i] + h * (a31 * f_[i] + a32 * k2_[i]);
    if (evaluate(s, k3_)) return false;
    for (int i = 0; i < n; ++i) s[i] = y_[i] + h * (a41 * f_[i] + a42 * k2_[i] + a43 * k3_[i]);
    if (evaluate(s, k4_)) return false;
    for (int i = 0; i < n; ++i)
      s[i] = y_[i] + h * (a51 * f_[i] + a52 * k2_[i] + a53 * k3_[i] + a54 * k4_[i]);
    if (evaluate(s, k5_)) return false;
    for (int i = 0; i < n; ++i)
      s[i] = y_[i] + h * (a61 * f_[i] + a62 * k2_[i] + a63 * k3_[i] + a64 * k4_[i] + a65 * k5_[i]);
    if (evaluate(s, k6_)) return false;
    for (int i = 0; i < n; ++i)
      y1_[i] =
          y_[i] + h * (a71 * f_[i] + a73 * k3_[i] + a74 * k4_[i] + a75 * k5_[i] + a76 * k6_[i]);
    if (evaluate(y1_, k7_)) return false;
    double sum = 0;
    for (int i = 0; i < n; ++i) {
      const double e =
          h * (e1 * f_[i] + e3 * k3_[i] + e4 * k4_[i] + e5 * k5_[i] + e6 * k6_[i] + e7 * k7_[i]);
      const double scale = abs_tol_[i] + rel_tol_ * std::max(std::abs(y_[i]), std::abs(y1_[i]));
      const double r = e / scale;
      sum += r * r;
    }
    err = std::sqrt(sum / n);  // NaN: rejected by the caller's test, retried smaller
    return true;
  }

  void accept_end(double h) {
    std::copy(y1_, y1_ + n_, y_);
    std::copy(k7_, k7_ + n_, f_);  // first same as last
    t_ = t0_ + h;
  }

  // CONTD5's coefficients over the step just taken (y_, f_ still at its start).
  void prepare_dense(double h) {
    for (int i = 0; i < n_; ++i) {
      const double diff = y1_[i] - y_[i], b = h * f_[i] - diff;
      c0_[i] = y_[i];
      c1_[i] = diff;
      c2_[i] = b;
      c3_[i] = diff - h * k7_[i] - b;
      c4_[i] =
          h * (d1 * f_[i] + d3 * k3_[i] + d4 * k4_[i] + d5 * k5_[i] + d6 * k6_[i] + d7 * k7_[i]);
    }
  }

  void dense(double theta, double* out) const {
    const double theta1 = 1 - theta;
    for (int i = 0; i < n_; ++i)
      out[i] = c0_[i] + theta * (c1_[i] + theta1 * (c2_[i] + theta * (c3_[i] + theta1 * c4_[i])));
  }

  static int sign(double x) { return x > 0 ? 1 : x < 0 ? -1 : 0; }

  // The earliest root in the step just taken (g at its start in g_, at its end in g1): true
  // and theta (its fraction of the step), result.root_direction filled, when there is one.
  bool locate(const double* g1, double& theta, OdeStep& result) {
    double best = 2;
    const double ttol =
        100 * std::numeric_limits<double>::epsilon() * (std::abs(t0_) + std::abs(last_h_));
    const double theta_tol = ttol / last_h_;
    double y[MaxDim], g[MaxRoots];
    for (int i = 0; i < root_count_; ++i) {
      const int s0 = sign(g_[i]);
      if (s0 == 0 || sign(g1[i]) == s0) continue;
      double lo = 0, hi = 1, glo = g_[i], ghi = g1[i];
      if (best < 1) {  // only a root before the earliest so far
        dense(best, y);
        roots_(y, g);
        if (sign(g[i]) == s0) continue;
        hi = best;
        ghi = g[i];
      }
      int side = 0;  // the side kept last time (Illinois: halve the other's value on repeat)
      for (int it = 0; it < 200 && hi - lo > theta_tol && ghi != 0; ++it) {
        double mid = hi - ghi * (hi - lo) / (ghi - glo);
        const double margin = 0.1 * theta_tol;
        if (!(mid > lo + margin && mid < hi - margin)) mid = 0.5 * (lo + hi);
        dense(mid, y);
        roots_(y, g);
        const double gm = g[i];
        if (sign(gm) == s0) {
          lo = mid;
          glo = gm;
          if (side == -1) ghi *= 0.5;
          side = -1;
        } else {
          hi = mid;
          ghi = gm;
          if (side == 1) glo *= 0.5;
          side = 1;
        }
      }
      best = hi;
    }
    if (!(best <= 1)) return false;
    theta = best;
    double gb[MaxRoots];
    if (best < 1) {
      dense(best, y);
      roots_(y, gb);
    } else {
      std::copy(g1, g1 + root_count_, gb);
    }
    result.root_direction.assign(static_cast<std::size_t>(root_count_), 0);
    for (int i = 0; i < root_count_; ++i) {
      const int s0 = sign(g_[i]);
      if (s0 != 0 && sign(gb[i]) != s0) {
        result.root_direction[i] = s0 < 0 ? 1 : -1;
        crossed_[i] = s0;
      }
    }
    return true;
  }

  // A first step when none is given: 1 % of the ratio of the state's weighted norm to its
  // rate's (Hairer's starting guess without its second-derivative refinement).
  double first_step() const {
    double d0 = 0, d1 = 0;
    for (int i = 0; i < n_; ++i) {
      const double scale = abs_tol_[i] + rel_tol_ * std::abs(y_[i]);
      d0 += (y_[i] / scale) * (y_[i] / scale);
      d1 += (f_[i] / scale) * (f_[i] / scale);
    }
    return d0 > 1e-10 && d1 > 1e-10 ? 0.01 * std::sqrt(d0 / d1) : 1e-6;
  }

  int n_, root_count_;
  Rhs rhs_;
  Roots roots_;
  double t_ = 0, t0_ = 0, h_ = 0, last_h_ = 0, dense_h_ = 0, rel_tol_ = 0;
  long max_steps_ = 0, attempts_ = 0;
  double y_[MaxDim] = {}, f_[MaxDim] = {}, g_[MaxRoots] = {}, abs_tol_[MaxDim] = {};
  int crossed_[MaxRoots] = {};  // the old sign of each root the last step reported, else 0
  double y1_[MaxDim] = {}, k2_[MaxDim] = {}, k3_[MaxDim] = {}, k4_[MaxDim] = {}, k5_[MaxDim] = {},
         k6_[MaxDim] = {}, k7_[MaxDim] = {};
  double c0_[MaxDim] = {}, c1_[MaxDim] = {}, c2_[MaxDim] = {}, c3_[MaxDim] = {}, c4_[MaxDim] = {};
};

}  // namespace soilpen::detail
