// Private to the 1-D trajectory: the closed-form motion once the soil force depends on the
// speed alone (trajectory.hpp, TrajectoryOptions::closed_form_tail).
#pragma once

namespace soilpen::trajectory_detail {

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
// Saturation (s < 0, x = gamma k tau large): 1 + s T^2 = 1 - tanh^2(x) cancels (its relative
// error is ~eps cosh^2(x); tanh rounds to 1 from x ~ 19 on, where the path went negative or
// NaN), so past x = 4 (where that error is 745 eps = 1.7e-13) the path is taken from the
// equivalent
//   ln(1 + w0 T) - ln(1 + s T^2)/2 = ln(cosh x + r sinh x)
//                                  = x - ln 2 + ln((1 + r) + (1 - r) e^{-2x}),   r = w0/k,
// in which every term is bounded, and x/gamma - b tau = (k - b) tau with the terminal speed
//   k - b = -(alpha/gamma)/(k + b)   (k^2 - b^2 = -alpha/gamma, no difference of k and b).
class QuadraticTail {
 public:
  QuadraticTail(double c0, double c1, double c2, double mass, double drive);

  /// Whether the body slows down at speed v (the force exceeds the drive).
  bool decelerates(double v) const { return (v + b_) * (v + b_) + s_ > 0; }
  /// T(tau) of the flow map.
  double flow_parameter(double tau) const;
  double speed_after(double v0, double T) const;
  double path_gain(double v0, double T, double tau) const;
  /// Stepping on a fixed time step tau (flow parameter T): whether path_gain takes its
  /// saturated form there, and else the part of it that is the same for every start,
  /// ln(1 + s T^2)/2, for path_gain(v0, T, tau, half_log) (the same value to round-off: one
  /// log fewer, the other by its series when small).
  bool saturates(double tau) const { return s_ < 0 && gamma_ * k_ * tau > 4; }
  double half_log(double T) const;
  double path_gain(double v0, double T, double tau, double half_log) const;
  /// Time to slow from v0 to v1 < v0 (infinity if never); T1 receives its flow parameter.
  double time_to(double v0, double v1, double& T1) const;

 private:
  double gamma_, b_, alpha_over_gamma_, s_, k_;
};

}  // namespace soilpen::trajectory_detail
