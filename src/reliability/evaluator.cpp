// The thread evaluator and the pieces the methods share (methods_detail.hpp).
#include <gsl/gsl_cdf.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <stdexcept>
#include <string>

#include "methods_detail.hpp"
#include "numerics/worker_pool.hpp"
#include "soilpen/errors.hpp"
#include "soilpen/reliability/reliability.hpp"

namespace soilpen {

using namespace reliability_detail;

namespace reliability_detail {

Evaluation evaluate_one(const LimitStateFunction& g, std::span<const double> u) {
  Evaluation e;
  try {
    e.g = g(u);
    if (std::isnan(e.g)) {
      e.g = kMinusInf;
      e.error = "limit state returned NaN";
    }
  } catch (const NumericalError& err) {
    e.g = kMinusInf;
    e.error = err.what();
    if (e.error.empty()) e.error = "numerical failure";
  }
  return e;
}

double beta_quantile(double p, double a, double b) {
  double lo = 0, hi = 1;
  const bool upper = p > 0.5;
  const double q = 1 - p;
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;
    const bool below = upper ? gsl_cdf_beta_Q(mid, a, b) > q : gsl_cdf_beta_P(mid, a, b) < p;
    (below ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace reliability_detail

// ---------------------------------------------------------------------------------------
// Evaluators
// ---------------------------------------------------------------------------------------

ThreadEvaluator::ThreadEvaluator(int threads) : threads_(threads) {
  if (threads < 1) throw std::invalid_argument("threads: expected >= 1");
  pool_ = std::make_unique<detail::WorkerPool>(threads);
}

ThreadEvaluator::~ThreadEvaluator() = default;

std::vector<Evaluation> ThreadEvaluator::evaluate(std::uint64_t count, int dimension,
                                                  const PointFunction& point,
                                                  const LimitStateFunction& g) const {
  std::vector<Evaluation> out(count);
  // Chunks of up to 8 points from a shared counter, shrinking to 1 towards the end of the
  // batch (a quarter of the remainder per thread): balance within about one point's solve,
  // without changing what is computed (each result lands at its own index).
  constexpr std::uint64_t kMaxChunk = 8;
  const std::uint64_t share = 4 * static_cast<std::uint64_t>(threads_);
  std::atomic<std::uint64_t> next{0};
  std::exception_ptr error;
  std::atomic<bool> failed{false};
  const std::function<void()> work = [&] {
    std::vector<double> u(dimension);
    try {
      std::uint64_t begin = next.load(std::memory_order_relaxed);
      while (begin < count && !failed) {
        const std::uint64_t chunk =
            std::clamp<std::uint64_t>((count - begin) / share, 1, kMaxChunk);
        if (!next.compare_exchange_weak(begin, begin + chunk, std::memory_order_relaxed))
          continue;  // begin now holds the counter's current value
        for (std::uint64_t i = begin; i < begin + chunk; ++i) {
          point(i, u);
          out[i] = evaluate_one(g, u);
        }
        begin = next.load(std::memory_order_relaxed);
      }
    } catch (...) {  // anything but a NumericalError is a bug or bad input: stop and rethrow
      if (!failed.exchange(true)) error = std::current_exception();
    }
  };
  if (threads_ <= 1 || count <= 1) {
    work();
  } else {
    pool_->run(work);
  }
  if (error) std::rethrow_exception(error);
  return out;
}

}  // namespace soilpen
