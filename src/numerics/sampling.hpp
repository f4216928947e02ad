// Internal helpers shared by the fitting targets and the diagnosis: a parallel loop over
// independent solves, and linear interpolation of a model history at data abscissae.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <thread>
#include <vector>

namespace soilpen::detail {

/// Runs body(i) for i in [0, n) on up to `threads` threads. The indices are handed out in
/// order, one at a time, to whichever thread is free (the solves differ in cost by 10x, so
/// fixed blocks leave a thread idle): callers put the costliest first. Every index runs; the
/// exception of the lowest failing index is rethrown after all threads have joined, so the
/// outcome does not depend on the thread count when each body(i) writes only its own slot.
template <class Body>
void parallel_for(std::size_t n, int threads, const Body& body) {
  const std::size_t workers =
      std::min<std::size_t>(static_cast<std::size_t>(std::max(threads, 1)), n);
  std::vector<std::exception_ptr> errors(n);
  std::atomic<std::size_t> next{0};
  const auto run = [&] {
    for (std::size_t i = next++; i < n; i = next++) {
      try {
        body(i);
      } catch (...) {
        errors[i] = std::current_exception();
      }
    }
  };
  std::vector<std::thread> pool;
  for (std::size_t w = 1; w < workers; ++w) pool.emplace_back(run);
  run();
  for (auto& t : pool) t.join();
  for (const auto& e : errors) {
    if (e) std::rethrow_exception(e);
  }
}

/// Linear interpolation of y(x) at q (x non-decreasing), held at the end values outside
/// [x.front(), x.back()]: a model that stops before the data end keeps its last value, so a
/// misfit stays continuous in the constants as the stop moves past a data point.
inline double interpolate_clamped(const std::vector<double>& x, const std::vector<double>& y,
                                  double q) {
  if (x.empty()) return 0;
  if (q <= x.front()) return y.front();
  if (q >= x.back()) return y.back();
  const auto k = static_cast<std::size_t>(std::upper_bound(x.begin(), x.end(), q) - x.begin());
  const double span = x[k] - x[k - 1];
  if (span <= 0) return y[k];
  const double w = (q - x[k - 1]) / span;
  return (1 - w) * y[k - 1] + w * y[k];
}

}  // namespace soilpen::detail
