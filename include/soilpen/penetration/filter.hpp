// SAE J211 / ISO 6487 channel-frequency-class (CFC) filter: a two-pole Butterworth low-pass
// run forward then backward (zero phase), on a uniformly sampled signal.
//   wd = 2 pi CFC 2.0775; wa = tan(wd T / 2);
//   a0 = wa^2/(1 + sqrt2 wa + wa^2); a1 = 2 a0; a2 = a0;
//   b1 = -2 (wa^2 - 1)/(1 + sqrt2 wa + wa^2); b2 = (-1 + sqrt2 wa - wa^2)/(1 + sqrt2 wa + wa^2);
//   y[n] = a0 x[n] + a1 x[n-1] + a2 x[n-2] + b1 y[n-1] + b2 y[n-2].
// Source: SAE J211-1 (rev. 2007) Appendix C; ISO 6487.
// Two-pass response: |H(f)|^2 = 1 / (1 + (tan(pi f T) / wa)^4), applied twice; for fs >> CFC
// that is -0.45 dB at f = CFC (-0.44 dB at fs = 10 kHz, CFC 300), -3.0 dB at 1.67 CFC and
// -17.6 dB at 3.33 CFC. Step response: 3.4 % overshoot and an equal pre-shoot (zero phase).
#pragma once

#include <span>
#include <vector>

namespace soilpen {

struct CfcCoefficients {
  double a0, a1, a2, b1, b2;
};

/// Coefficients for class `cfc` (Hz of the class, e.g. 300) at sample period `dt_s`.
/// Sampling at >= 10 x CFC is advisable. Throws std::invalid_argument unless cfc and dt_s
/// are finite and > 0 and wd*dt/2 < pi/2 (design frequency 2.0775 CFC below Nyquist).
CfcCoefficients cfc_coefficients(double cfc, double dt_s);

struct CfcFilterOptions {
  double cfc = 300;      ///< channel frequency class
  double pad_s = 0.010;  ///< padding at each end (J211 suggests >= 10 ms)
  /// Throws std::invalid_argument naming the field and its range unless cfc is finite and
  /// > 0 and pad_s finite and >= 0.
  void validate() const;
  bool valid() const;  ///< validate() as a bool
};

/// Filters a uniformly sampled signal (period dt_s). The ends are padded with the first and
/// last value for pad_s each before filtering, so a signal that starts or ends at a nonzero
/// level is not pulled towards zero; the padding is removed from the result. Each pass starts
/// from steady state at its first value, so a constant input comes back unchanged. Throws
/// std::invalid_argument on invalid options, dt_s <= 0, too coarse sampling (see
/// cfc_coefficients) or a non-finite sample. An empty signal gives an empty result.
std::vector<double> cfc_filter(std::span<const double> signal, double dt_s,
                               const CfcFilterOptions& options = {});

/// Resamples (t_i, x_i) (t strictly increasing) at a fixed period by linear interpolation, at
/// t_0 + k dt_s for every k with t_0 + k dt_s <= t_last (t_last included when the span is a
/// whole number of periods). Throws std::invalid_argument on dt_s <= 0, empty or mismatched
/// inputs, non-increasing t or non-finite values.
std::vector<double> resample_uniform(const std::vector<double>& t, const std::vector<double>& x,
                                     double dt_s);

}  // namespace soilpen
