// Crude Monte Carlo and the Clopper-Pearson interval (reliability.hpp).
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "methods_detail.hpp"
#include "soilpen/reliability/reliability.hpp"
#include "soilpen/reliability/uncertainty.hpp"

namespace soilpen {

using namespace reliability_detail;

// ---------------------------------------------------------------------------------------
// Crude Monte Carlo
// ---------------------------------------------------------------------------------------

void MonteCarloOptions::validate() const {
  check_option(max_samples > 0, "MonteCarloOptions.max_samples", "> 0", max_samples);
  check_option(batch > 0, "MonteCarloOptions.batch", "> 0", batch);
  check_option(std::isfinite(target_cov) && target_cov >= 0, "MonteCarloOptions.target_cov",
               "a finite CoV >= 0 (0: none)", target_cov);
  check_option(confidence > 0 && confidence < 1, "MonteCarloOptions.confidence",
               "a probability in (0, 1)", confidence);
}

bool MonteCarloOptions::valid() const { return valid_options(*this); }

void clopper_pearson(std::uint64_t k, std::uint64_t n, double confidence, double& low,
                     double& high) {
  if (n == 0 || k > n) throw std::invalid_argument("clopper_pearson: need 0 <= k <= n, n > 0");
  const double a = 0.5 * (1 - confidence);
  const double kd = static_cast<double>(k), nd = static_cast<double>(n);
  low = k == 0 ? 0.0 : beta_quantile(a, kd, nd - kd + 1);
  high = k == n ? 1.0 : beta_quantile(1 - a, kd + 1, nd - kd);
}

MonteCarloResult crude_monte_carlo(int dimension, const LimitStateFunction& g,
                                   const Evaluator& evaluator, const MonteCarloOptions& options,
                                   const MonteCarloState* resume,
                                   const std::function<void(const MonteCarloState&)>& on_batch,
                                   const ProgressFunction& progress) {
  options.validate();
  MonteCarloResult result;
  if (resume) result.state = *resume;
  MonteCarloState& s = result.state;
  const PhiloxStream stream(options.seed, kStreamMonteCarlo);
  auto cov_of = [](const MonteCarloState& st) {
    if (st.failures == 0) return std::numeric_limits<double>::infinity();
    const double p = static_cast<double>(st.failures) / static_cast<double>(st.samples);
    return std::sqrt((1 - p) / (static_cast<double>(st.samples) * p));
  };
  auto done = [&] {
    return s.samples >= options.max_samples ||
           (options.target_cov > 0 && cov_of(s) <= options.target_cov);
  };
  while (!done()) {
    const std::uint64_t first = s.samples;
    const std::uint64_t count = std::min(options.batch, options.max_samples - first);
    const auto values = evaluator.evaluate(
        count, dimension,
        [&](std::uint64_t i, std::span<double> u) { stream.normals(first + i, u); }, g);
    result.model_calls += count;
    for (std::uint64_t i = 0; i < count; ++i) {
      if (values[i].g < 0) ++s.failures;
      if (!values[i].ok()) {
        SolverFailure f{first + i, std::vector<double>(dimension), values[i].error};
        stream.normals(first + i, f.u);
        s.solver_failures.push_back(std::move(f));
      }
    }
    s.samples += count;
    if (on_batch) on_batch(s);
    if (progress)
      progress(s.samples, options.max_samples,
               static_cast<double>(s.failures) / static_cast<double>(s.samples));
  }
  result.p_failure = static_cast<double>(s.failures) / static_cast<double>(s.samples);
  clopper_pearson(s.failures, s.samples, options.confidence, result.ci_low, result.ci_high);
  result.cov = cov_of(s);
  result.reached_target_cov = options.target_cov > 0 && result.cov <= options.target_cov;
  return result;
}

}  // namespace soilpen
