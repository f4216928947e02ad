// SAE J211-1 (rev. 2007) Appendix C / ISO 6487 CFC filter and a linear resampler.
#include "soilpen/penetration/filter.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <span>
#include <stdexcept>
#include <string>

#include "numerics/option_check.hpp"

namespace soilpen {

namespace {

void require_finite_positive(double value, const char* what) {
  if (!std::isfinite(value) || value <= 0) {
    throw std::invalid_argument(std::string(what) + " must be finite and > 0, got " +
                                std::to_string(value));
  }
}

void require_all_finite(std::span<const double> values, const char* what) {
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) {
      throw std::invalid_argument(std::string(what) + " has a non-finite value at index " +
                                  std::to_string(i));
    }
  }
}

// One pass of the J211 biquad over [first, last) (forward or reverse iterators), in place,
// started from steady state at `level` (as if that value had been applied forever).
//
// The biquad's DC gain is exactly 1 (a0 + a1 + a2 = 1 - b1 - b2 = 4 wa^2 / (1 + sqrt2 wa +
// wa^2)), so filtering x is the same as filtering the deviation d = x - level from a zero
// state and adding level back. Working on the deviation makes a constant input come out
// bit-for-bit constant, which the direct form with y[-1] = y[-2] = level does not quite
// achieve in floating point (the poles sit close to z = 1 and amplify rounding); it also
// means that leading samples equal to `level` leave the state exactly zero, so a pass may
// skip them.
// On `count` samples from `first`, `stride` +1 (forwards) or -1 (backwards): a raw pointer
// walk, with the coefficients in locals (a reverse iterator cost the loop ~10 instructions a
// sample more).
void biquad_pass_from_steady_state(double* first, std::ptrdiff_t count, std::ptrdiff_t stride,
                                   double level, const CfcCoefficients& c) {
  const double a0 = c.a0, a1 = c.a1, a2 = c.a2, b1 = c.b1, b2 = c.b2;
  double x1 = 0, x2 = 0;  // previous two input deviations
  double y1 = 0, y2 = 0;  // previous two output deviations
  for (double* sample = first; count > 0; --count, sample += stride) {
    const double x0 = *sample - level;
    const double y0 = a0 * x0 + a1 * x1 + a2 * x2 + b1 * y1 + b2 * y2;
    x2 = x1;
    x1 = x0;
    y2 = y1;
    y1 = y0;
    *sample = y0 + level;
  }
}

}  // namespace

CfcCoefficients cfc_coefficients(double cfc, double dt_s) {
  require_finite_positive(cfc, "CFC");
  require_finite_positive(dt_s, "sample period");

  // J211-1 Appendix C: the design frequency is 2.0775 x CFC, pre-warped for the bilinear
  // transform by wa = tan(wd T / 2); tan diverges at wd T / 2 = pi/2 (design frequency at
  // Nyquist), so coarser sampling has no valid filter.
  const double wd = 2 * std::numbers::pi * cfc * 2.0775;
  const double half_angle = wd * dt_s / 2;
  if (!(half_angle < std::numbers::pi / 2)) {
    throw std::invalid_argument("sampling too coarse for CFC " + std::to_string(cfc) +
                                ": need wd*T/2 < pi/2, got " + std::to_string(half_angle));
  }
  const double wa = std::sin(half_angle) / std::cos(half_angle);
  const double wa2 = wa * wa;
  const double denominator = 1 + std::numbers::sqrt2 * wa + wa2;

  CfcCoefficients c{};
  c.a0 = wa2 / denominator;
  c.a1 = 2 * c.a0;
  c.a2 = c.a0;
  c.b1 = -2 * (wa2 - 1) / denominator;
  c.b2 = (-1 + std::numbers::sqrt2 * wa - wa2) / denominator;
  return c;
}

void CfcFilterOptions::validate() const {
  constexpr std::string_view type = "CfcFilterOptions";
  detail::require_option(std::isfinite(cfc) && cfc > 0, type, "cfc", cfc, "a finite class > 0 Hz");
  detail::require_option(std::isfinite(pad_s) && pad_s >= 0, type, "pad_s", pad_s,
                         "finite and >= 0 s");
}

bool CfcFilterOptions::valid() const {
  return detail::valid_options(*this);
}

std::vector<double> cfc_filter(std::span<const double> signal, double dt_s,
                               const CfcFilterOptions& options) {
  options.validate();
  const CfcCoefficients coefficients = cfc_coefficients(options.cfc, dt_s);
  require_all_finite(signal, "signal");
  if (signal.empty()) return {};

  // Pad each end with its end value so the filter sees a level continuing outside the record
  // instead of a jump to zero (J211-1 recommends >= 10 ms of pre/post data). Forward then
  // backward: the phase shifts cancel (zero phase) and the magnitude response is squared,
  // |H|^2 = 1 / (1 + (tan(w T/2) / wa)^4).
  // Only the signal and the trailing pad are stored: the forward pass from steady state at
  // the first value leaves the leading pad (all equal to it) exactly at that value, and the
  // backward pass's output over the leading pad is cut off, its last step, so neither pass
  // needs it (bit-identical to filtering the whole padded record).
  const auto pad_count = static_cast<std::size_t>(std::llround(options.pad_s / dt_s));
  std::vector<double> work;
  work.reserve(signal.size() + pad_count);
  work.insert(work.end(), signal.begin(), signal.end());
  work.insert(work.end(), pad_count, signal.back());
  const auto count = static_cast<std::ptrdiff_t>(work.size());
  biquad_pass_from_steady_state(work.data(), count, 1, signal.front(), coefficients);
  biquad_pass_from_steady_state(work.data() + count - 1, count, -1, work.back(), coefficients);
  work.resize(signal.size());
  return work;
}

std::vector<double> resample_uniform(const std::vector<double>& t, const std::vector<double>& x,
                                     double dt_s) {
  require_finite_positive(dt_s, "resample period");
  if (t.size() != x.size()) {
    throw std::invalid_argument("resample_uniform: t and x differ in length");
  }
  if (t.empty()) {
    throw std::invalid_argument("resample_uniform: no samples");
  }
  require_all_finite(t, "t");
  require_all_finite(x, "x");
  for (std::size_t i = 1; i < t.size(); ++i) {
    if (!(t[i] > t[i - 1])) {
      throw std::invalid_argument("resample_uniform: t must be strictly increasing at index " +
                                  std::to_string(i));
    }
  }

  // Samples at t0 + k dt for k = 0..n-1 with t0 + (n-1) dt <= t_last. The small relative
  // slack keeps t_last itself when the span is a whole number of periods up to rounding.
  const double t_first = t.front();
  const double t_last = t.back();
  const double periods = (t_last - t_first) / dt_s;
  const auto sample_count = static_cast<std::size_t>(std::floor(periods * (1 + 1e-12) + 1e-9)) + 1;

  std::vector<double> resampled;
  resampled.reserve(sample_count);
  std::size_t segment = 0;  // t[segment] <= time <= t[segment + 1]
  for (std::size_t k = 0; k < sample_count; ++k) {
    // Computed from k, not accumulated, so the grid does not drift.
    const double time = std::min(t_first + static_cast<double>(k) * dt_s, t_last);
    while (segment + 2 < t.size() && t[segment + 1] < time) ++segment;
    if (t.size() == 1) {
      resampled.push_back(x.front());
      continue;
    }
    const double fraction = (time - t[segment]) / (t[segment + 1] - t[segment]);
    resampled.push_back(x[segment] + fraction * (x[segment + 1] - x[segment]));
  }
  return resampled;
}

}  // namespace soilpen
