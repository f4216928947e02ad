// Pieces shared by the reliability methods (reliability.hpp), private to src/reliability/:
// the Philox streams of the methods, one point's evaluation, and small numerics.
#pragma once

#include <fmt/format.h>
#include <gsl/gsl_cdf.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <stdexcept>
#include <string_view>

#include "numerics/option_check.hpp"
#include "soilpen/reliability/reliability.hpp"

namespace soilpen::reliability_detail {

inline constexpr double kMinusInf = -std::numeric_limits<double>::infinity();

// Streams of the methods (the Philox key's second word).
enum : std::uint32_t {
  kStreamMonteCarlo = 0,
  kStreamImportance = 1,
  kStreamSubsetStart = 2,
  kStreamSubsetChains = 3,
  kStreamSobolA = 4,
  kStreamSobolB = 5,
  kStreamDesignSearch = 6,
};

using detail::check_option;
using detail::valid_options;

/// g(u), with a NaN or a NumericalError turned into g = -inf and the message (reliability.hpp).
Evaluation evaluate_one(const LimitStateFunction& g, std::span<const double> u);

inline double dot(std::span<const double> a, std::span<const double> b) {
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}

inline double z_two_sided(double confidence) {
  return gsl_cdf_ugaussian_Pinv(0.5 + 0.5 * confidence);
}

// Quantile of Beta(a, b) at lower-tail probability p by bisection on the cdf (GSL's
// gsl_cdf_beta_Pinv fails to converge for parameters of 1e5 and more): 200 halvings of
// [0, 1], or until the bracket stops shrinking in floating point. The upper tail is used
// where it holds the digits (p > 1/2).
double beta_quantile(double p, double a, double b);

}  // namespace soilpen::reliability_detail
