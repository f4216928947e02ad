// Tests for the SAE J211-1 / ISO 6487 CFC filter and the uniform resampler.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numbers>
#include <span>
#include <stdexcept>
#include <vector>

#include "soilpen/penetration/filter.hpp"

namespace {

using soilpen::cfc_coefficients;
using soilpen::cfc_filter;
using soilpen::CfcFilterOptions;
using soilpen::resample_uniform;

constexpr double kSampleRate_Hz = 100e3;
constexpr double kDt_s = 1 / kSampleRate_Hz;
constexpr double kCfc = 300;

// Two-pass steady-state gain measured on a 1 s sinusoid: RMS ratio over the middle half,
// far (>= 250 ms) from both ends where the padding and start-up transients live. Because the
// filter is zero phase the steady-state output is the input times a real gain, so the ratio
// does not depend on whether the window holds a whole number of periods.
double measured_gain_dB(double frequency_Hz, double sample_rate_Hz = kSampleRate_Hz,
                        double cfc = kCfc) {
  const double dt = 1 / sample_rate_Hz;
  const auto count = static_cast<std::size_t>(sample_rate_Hz);
  std::vector<double> input(count);
  for (std::size_t i = 0; i < count; ++i) {
    input[i] = std::sin(2 * std::numbers::pi * frequency_Hz * static_cast<double>(i) * dt);
  }
  const std::vector<double> output = cfc_filter(input, dt, {.cfc = cfc, .pad_s = 0.010});
  double input_power = 0, output_power = 0;
  for (std::size_t i = count / 4; i < 3 * count / 4; ++i) {
    input_power += input[i] * input[i];
    output_power += output[i] * output[i];
  }
  return 10 * std::log10(output_power / input_power);
}

// Exact two-pass response of the bilinear-transformed Butterworth biquad:
// |H(f)|^2 = 1 / (1 + (tan(pi f T) / tan(pi 2.0775 CFC T))^4), applied twice (forward and
// backward), so the gain in dB is -20 log10(1 + r^4).
double analytic_gain_dB(double frequency_Hz, double sample_rate_Hz = kSampleRate_Hz,
                        double cfc = kCfc) {
  const double dt = 1 / sample_rate_Hz;
  const double ratio = std::tan(std::numbers::pi * frequency_Hz * dt) /
                       std::tan(std::numbers::pi * 2.0775 * cfc * dt);
  return -20 * std::log10(1 + std::pow(ratio, 4));
}

std::vector<double> gaussian_pulse(std::size_t count, std::size_t centre, double sigma_s) {
  std::vector<double> pulse(count);
  for (std::size_t i = 0; i < count; ++i) {
    const double u = (static_cast<double>(i) - static_cast<double>(centre)) * kDt_s / sigma_s;
    pulse[i] = std::exp(-0.5 * u * u);
  }
  return pulse;
}

// Lag (in samples, positive = output delayed) maximising sum_i input[i] output[i + lag].
long best_correlation_lag(const std::vector<double>& input, const std::vector<double>& output,
                          long max_lag) {
  long best_lag = 0;
  double best_sum = -std::numeric_limits<double>::infinity();
  const auto count = static_cast<long>(input.size());
  for (long lag = -max_lag; lag <= max_lag; ++lag) {
    double sum = 0;
    for (long i = std::max(0L, -lag); i < std::min(count, count - lag); ++i) {
      sum += input[static_cast<std::size_t>(i)] * output[static_cast<std::size_t>(i + lag)];
    }
    if (sum > best_sum) {
      best_sum = sum;
      best_lag = lag;
    }
  }
  return best_lag;
}

// A causal (forward-only) run of the same biquad from rest: the control that shows the
// zero-phase test would notice a missing backward pass.
std::vector<double> single_forward_pass(const std::vector<double>& input) {
  const auto c = cfc_coefficients(kCfc, kDt_s);
  std::vector<double> output(input.size());
  double x1 = 0, x2 = 0, y1 = 0, y2 = 0;
  for (std::size_t i = 0; i < input.size(); ++i) {
    output[i] = c.a0 * input[i] + c.a1 * x1 + c.a2 * x2 + c.b1 * y1 + c.b2 * y2;
    x2 = x1;
    x1 = input[i];
    y2 = y1;
    y1 = output[i];
  }
  return output;
}

std::size_t peak_index(const std::vector<double>& values) {
  return static_cast<std::size_t>(std::max_element(values.begin(), values.end()) - values.begin());
}

// ---------------------------------------------------------------- coefficients

TEST(CfcCoefficients, MatchesJ211ReferenceForCfc300At100kHz) {
  // Reference values for CFC 300 sampled at 100 kHz (J211-1 Appendix C formulas).
  const auto c = cfc_coefficients(300, 1e-5);
  EXPECT_NEAR(c.a0, 3.730006e-4, 3.730006e-4 * 2e-7);  // reference has 7 significant digits
  EXPECT_DOUBLE_EQ(c.a1, 2 * c.a0);
  EXPECT_DOUBLE_EQ(c.a2, c.a0);
  EXPECT_NEAR(c.b1, 1.94463305, 1.94463305 * 1e-8);
  EXPECT_NEAR(c.b2, -0.94612505, 0.94612505 * 1e-8);
}

TEST(CfcCoefficients, DcGainIsOne) {
  // a0 + a1 + a2 = 1 - b1 - b2 = 4 wa^2 / (1 + sqrt2 wa + wa^2) analytically, so the sum of
  // all five coefficients is 1 to rounding. (The ratio (a0 + a1 + a2) / (1 - b1 - b2) is a
  // poor check: 1 - b1 - b2 ~ 4 wa^2 cancels catastrophically, 6e-12 off at dt = 1 us.)
  for (double dt : {1e-6, 1e-5, 1e-4}) {
    const auto c = cfc_coefficients(kCfc, dt);
    EXPECT_NEAR(c.a0 + c.a1 + c.a2 + c.b1 + c.b2, 1.0, 1e-15) << "dt = " << dt;
  }
}

// ---------------------------------------------------------------- frequency response

TEST(CfcFilter, GainAtCfcIsAboutMinus0p44dB) {
  // Butterworth-squared: -20 log10(1 + 2.0775^-4) = -0.454 dB for fs >> CFC; the bilinear
  // warping brings it to -0.437 dB at 10 kHz. Both are within the nominal -0.44 +- 0.05 dB.
  const double at_100kHz = measured_gain_dB(kCfc);
  EXPECT_NEAR(at_100kHz, -0.44, 0.05);
  EXPECT_NEAR(at_100kHz, -0.454, 0.001);
  EXPECT_NEAR(measured_gain_dB(kCfc, 10e3), -0.44, 0.05);
}

TEST(CfcFilter, GainNear1p67CfcIsAboutMinus3dB) {
  // 1.67 CFC is the J211 -3 dB frequency F_H; the filter gives -3.03 dB there.
  const double gain = measured_gain_dB(1.67 * kCfc);
  EXPECT_NEAR(gain, -3.0, 0.3);
  EXPECT_NEAR(gain, -3.030, 0.001);
}

TEST(CfcFilter, GainAt3p33CfcIsAboutMinus18dB) {
  // -17.62 dB at 100 kHz; -18.25 dB at 10 kHz, where the warping steepens the roll-off.
  const double at_100kHz = measured_gain_dB(3.33 * kCfc);
  EXPECT_NEAR(at_100kHz, -18.0, 1.5);
  EXPECT_NEAR(at_100kHz, -17.624, 0.001);
  EXPECT_NEAR(measured_gain_dB(3.33 * kCfc, 10e3), -18.0, 1.5);
}

TEST(CfcFilter, GainMatchesSquaredButterworthResponse) {
  // The measurement agrees with the closed-form response across the band and for two rates,
  // so the nominal checks above are not passing by coincidence.
  for (double sample_rate : {10e3, 100e3}) {
    for (double ratio : {0.1, 0.5, 1.0, 1.67, 2.0775, 3.33, 5.0}) {
      EXPECT_NEAR(measured_gain_dB(ratio * kCfc, sample_rate),
                  analytic_gain_dB(ratio * kCfc, sample_rate), 0.002)
          << "f = " << ratio << " CFC, fs = " << sample_rate;
    }
  }
}

// ---------------------------------------------------------------- phase

TEST(CfcFilter, SymmetricPulseKeepsPeakIndexAndZeroLag) {
  constexpr std::size_t kCount = 4001;
  constexpr std::size_t kCentre = 2000;
  const std::vector<double> pulse = gaussian_pulse(kCount, kCentre, 0.2e-3);

  const std::vector<double> filtered = cfc_filter(pulse, kDt_s);
  EXPECT_EQ(peak_index(filtered), kCentre);
  EXPECT_EQ(best_correlation_lag(pulse, filtered, 200), 0);
  EXPECT_LT(filtered[kCentre], 1.0);  // it did low-pass the pulse
  for (std::size_t k = 1; k < 500; ++k) {
    EXPECT_NEAR(filtered[kCentre - k], filtered[kCentre + k], 1e-12) << "offset " << k;
  }

  // Control: one causal pass delays the pulse by the group delay, ~sqrt2 / wd = 0.36 ms.
  const std::vector<double> causal = single_forward_pass(pulse);
  EXPECT_GT(peak_index(causal), kCentre + 20);
  EXPECT_GT(best_correlation_lag(pulse, causal, 200), 20);
}

// ---------------------------------------------------------------- steps and levels

TEST(CfcFilter, ConstantInputIsReturnedExactly) {
  for (double level : {0.0, 1.0, -3.7, 2.5e6}) {
    const std::vector<double> constant(5000, level);
    const std::vector<double> filtered = cfc_filter(constant, kDt_s);
    ASSERT_EQ(filtered.size(), constant.size());
    for (double value : filtered) {
      ASSERT_NEAR(value, level, 1e-12 * std::max(1.0, std::abs(level)));
    }
  }
}

TEST(CfcFilter, StepSettlesWithSmallSymmetricOvershoot) {
  constexpr std::size_t kCount = 20000;
  constexpr std::size_t kStep = 10000;
  std::vector<double> step(kCount, 0.0);
  std::fill(step.begin() + kStep, step.end(), 1.0);

  const std::vector<double> filtered = cfc_filter(step, kDt_s);
  const double overshoot = *std::max_element(filtered.begin(), filtered.end()) - 1.0;
  const double preshoot = -*std::min_element(filtered.begin(), filtered.end());
  // Measured 3.352 % for the forward-backward 2-pole Butterworth (one causal pass: 4.3 %).
  EXPECT_GT(overshoot, 0.030);
  EXPECT_LT(overshoot, 0.037);
  // Zero phase makes the ringing before the step mirror the ringing after it.
  EXPECT_NEAR(preshoot, overshoot, 1e-9);

  // Within 0.1 % from 5 ms after the step (measured: 2.2 ms for CFC 300), and at the level.
  const auto settled_from = kStep + static_cast<std::size_t>(5e-3 / kDt_s);
  for (std::size_t i = settled_from; i < kCount; ++i) {
    ASSERT_NEAR(filtered[i], 1.0, 1e-3) << "sample " << i;
  }
  EXPECT_NEAR(filtered.back(), 1.0, 1e-9);
  EXPECT_NEAR(filtered.front(), 0.0, 1e-9);
}

TEST(CfcFilter, NonzeroEndsAreNotPulledTowardZero) {
  // A record starting at 2 and ending at -1 with a smooth transition in between: the
  // padding and the steady-state start of each pass keep both end levels, where a filter started
  // from a zero state would sag towards zero at the ends.
  constexpr std::size_t kCount = 6000;
  std::vector<double> signal(kCount);
  for (std::size_t i = 0; i < kCount; ++i) {
    signal[i] = 0.5 + 1.5 * std::cos(std::numbers::pi * static_cast<double>(i) / (kCount - 1));
  }
  const std::vector<double> filtered = cfc_filter(signal, kDt_s);
  EXPECT_NEAR(filtered.front(), 2.0, 1e-4);
  EXPECT_NEAR(filtered.back(), -1.0, 1e-4);
}

TEST(CfcFilter, EmptySignalGivesEmptyResult) {
  EXPECT_TRUE(cfc_filter(std::vector<double>{}, kDt_s).empty());
  EXPECT_TRUE(cfc_filter(std::span<const double>{}, kDt_s).empty());
}

TEST(CfcFilter, RejectsBadArguments) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();

  EXPECT_THROW(cfc_coefficients(0, kDt_s), std::invalid_argument);
  EXPECT_THROW(cfc_coefficients(-300, kDt_s), std::invalid_argument);
  EXPECT_THROW(cfc_coefficients(nan, kDt_s), std::invalid_argument);
  EXPECT_THROW(cfc_coefficients(kCfc, 0), std::invalid_argument);
  EXPECT_THROW(cfc_coefficients(kCfc, -kDt_s), std::invalid_argument);
  EXPECT_THROW(cfc_coefficients(kCfc, nan), std::invalid_argument);
  // wd T / 2 = pi/2 at T = 1 / (2 * 2.0775 * CFC) = 0.802 ms for CFC 300.
  EXPECT_NO_THROW(cfc_coefficients(kCfc, 0.7e-3));
  EXPECT_THROW(cfc_coefficients(kCfc, 0.9e-3), std::invalid_argument);
  EXPECT_THROW(cfc_coefficients(kCfc, 1e-2), std::invalid_argument);

  const std::vector<double> good(100, 1.0);
  EXPECT_THROW(cfc_filter(good, 0), std::invalid_argument);
  EXPECT_THROW(cfc_filter(good, -kDt_s), std::invalid_argument);
  EXPECT_THROW(cfc_filter(good, 1e-2), std::invalid_argument);
  EXPECT_THROW(cfc_filter(good, kDt_s, {.cfc = 0}), std::invalid_argument);
  EXPECT_THROW(cfc_filter(good, kDt_s, {.cfc = -60}), std::invalid_argument);
  EXPECT_THROW(cfc_filter(good, kDt_s, {.cfc = 300, .pad_s = -1e-3}), std::invalid_argument);
  EXPECT_THROW(cfc_filter(good, kDt_s, {.cfc = 300, .pad_s = inf}), std::invalid_argument);

  std::vector<double> with_nan = good;
  with_nan[50] = nan;
  EXPECT_THROW(cfc_filter(with_nan, kDt_s), std::invalid_argument);
  std::vector<double> with_inf = good;
  with_inf[0] = inf;
  EXPECT_THROW(cfc_filter(with_inf, kDt_s), std::invalid_argument);
}

// ---------------------------------------------------------------- resampling

TEST(ResampleUniform, ReproducesLinearFunctionExactly) {
  // Irregular sample times; linear interpolation of a linear function is exact.
  const std::vector<double> t = {0.0, 0.013, 0.02, 0.051, 0.07, 0.0999, 0.1};
  std::vector<double> x;
  for (double time : t) x.push_back(3.0 - 20.0 * time);

  const double dt = 1e-3;
  const std::vector<double> resampled = resample_uniform(t, x, dt);
  ASSERT_EQ(resampled.size(), 101u);
  for (std::size_t k = 0; k < resampled.size(); ++k) {
    const double time = static_cast<double>(k) * dt;
    EXPECT_NEAR(resampled[k], 3.0 - 20.0 * time, 1e-12) << "k = " << k;
  }
  EXPECT_DOUBLE_EQ(resampled.front(), x.front());
  EXPECT_NEAR(resampled.back(), x.back(), 1e-12);
}

TEST(ResampleUniform, SampleCountCoversFirstToLastInclusive) {
  const std::vector<double> values = {1.0, 2.0};
  // Whole number of periods: both ends included, also when (t1 - t0) / dt rounds just low
  // (0.3 / 0.1 = 2.9999999999999996 in doubles).
  EXPECT_EQ(resample_uniform({0.0, 1.0}, values, 0.1).size(), 11u);
  EXPECT_EQ(resample_uniform({0.0, 0.3}, values, 0.1).size(), 4u);
  // Not a whole number: stop at the last grid point before t_last.
  EXPECT_EQ(resample_uniform({0.0, 1.05}, values, 0.1).size(), 11u);
  EXPECT_EQ(resample_uniform({0.5, 0.55}, values, 0.1).size(), 1u);
  // A single sample resamples to itself.
  const std::vector<double> single = resample_uniform({2.0}, {7.0}, 0.1);
  ASSERT_EQ(single.size(), 1u);
  EXPECT_DOUBLE_EQ(single.front(), 7.0);
}

TEST(ResampleUniform, RejectsBadArguments) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(resample_uniform({0.0, 1.0}, {1.0, 2.0}, 0), std::invalid_argument);
  EXPECT_THROW(resample_uniform({0.0, 1.0}, {1.0, 2.0}, -0.1), std::invalid_argument);
  EXPECT_THROW(resample_uniform({0.0, 1.0}, {1.0}, 0.1), std::invalid_argument);
  EXPECT_THROW(resample_uniform({}, {}, 0.1), std::invalid_argument);
  EXPECT_THROW(resample_uniform({0.0, 1.0, 1.0}, {1.0, 2.0, 3.0}, 0.1), std::invalid_argument);
  EXPECT_THROW(resample_uniform({1.0, 0.0}, {1.0, 2.0}, 0.1), std::invalid_argument);
  EXPECT_THROW(resample_uniform({0.0, nan}, {1.0, 2.0}, 0.1), std::invalid_argument);
  EXPECT_THROW(resample_uniform({0.0, 1.0}, {1.0, nan}, 0.1), std::invalid_argument);
}

}  // namespace
