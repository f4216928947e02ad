// Private to the forward models: the bound on the sampled history
// (TrajectoryOptions::max_samples, PlanarOptions::max_samples).
#pragma once

#include <fmt/format.h>

#include <cstddef>
#include <stdexcept>

namespace soilpen::detail {

/// Throws std::invalid_argument (exit code 2) when a run that already holds `count` samples
/// would take another one beyond `max_samples`, naming t_max (--t-max) and the bound.
inline void check_sample_bound(std::size_t count, long max_samples, double t_max_s,
                               double sample_rate_hz) {
  if (count < static_cast<std::size_t>(max_samples)) return;
  throw std::invalid_argument(fmt::format(
      "t_max_s (--t-max) = {:g} s: the run has not stopped after max_samples = {} samples of its "
      "history at {:g} Hz ({:g} s); expected a t_max_s (--t-max) of at most {:g} s, a higher "
      "stop velocity, or a larger max_samples",
      t_max_s, max_samples, sample_rate_hz, static_cast<double>(max_samples) / sample_rate_hz,
      static_cast<double>(max_samples - 1) / sample_rate_hz));
}

}  // namespace soilpen::detail
