// Importance sampling about the design point (reliability.hpp).
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "methods_detail.hpp"
#include "soilpen/reliability/reliability.hpp"
#include "soilpen/reliability/uncertainty.hpp"

namespace soilpen {

using namespace reliability_detail;

// ---------------------------------------------------------------------------------------
// Importance sampling
// ---------------------------------------------------------------------------------------

void ImportanceOptions::validate() const {
  check_option(max_samples > 0, "ImportanceOptions.max_samples", "> 0", max_samples);
  check_option(batch > 0, "ImportanceOptions.batch", "> 0", batch);
  check_option(std::isfinite(target_cov) && target_cov >= 0, "ImportanceOptions.target_cov",
               "a finite CoV >= 0 (0: none)", target_cov);
}

bool ImportanceOptions::valid() const { return valid_options(*this); }

ImportanceResult importance_sampling(int d, const LimitStateFunction& g, const Evaluator& evaluator,
                                     std::span<const double> centre,
                                     const ImportanceOptions& options,
                                     const ImportanceState* resume,
                                     const std::function<void(const ImportanceState&)>& on_batch,
                                     const ProgressFunction& progress) {
  options.validate();
  if (static_cast<int>(centre.size()) != d)
    throw std::invalid_argument("importance_sampling: centre has the wrong dimension");
  ImportanceResult r;
  if (resume) r.state = *resume;
  ImportanceState& s = r.state;
  const PhiloxStream stream(options.seed, kStreamImportance);
  const std::vector<double> c(centre.begin(), centre.end());
  const double half_cc = 0.5 * dot(c, c);
  auto sample = [&](std::uint64_t index, std::span<double> u) {
    stream.normals(index, u);
    for (int k = 0; k < d; ++k) u[k] += c[k];
  };
  auto estimate = [&](double& p, double& cov, double& se) {
    const double n = static_cast<double>(s.samples);
    p = s.sum_w / n;
    const double var = std::max(0.0, s.sum_w2 / n - p * p) / n;  // of the mean
    se = std::sqrt(var);
    cov = p > 0 ? se / p : std::numeric_limits<double>::infinity();
  };
  auto done = [&] {
    if (s.samples >= options.max_samples) return true;
    if (options.target_cov <= 0 || s.samples == 0) return false;
    double p, cov, se;
    estimate(p, cov, se);
    return cov <= options.target_cov;
  };
  std::vector<double> u(d);
  while (!done()) {
    const std::uint64_t first = s.samples;
    const std::uint64_t count = std::min(options.batch, options.max_samples - first);
    const auto values = evaluator.evaluate(
        count, d, [&](std::uint64_t i, std::span<double> p) { sample(first + i, p); }, g);
    r.model_calls += count;
    for (std::uint64_t i = 0; i < count; ++i) {  // in index order: the sums are reproducible
      if (!(values[i].g < 0)) continue;
      sample(first + i, u);
      const double w = std::exp(half_cc - dot(u, c));
      ++s.hits;
      s.sum_w += w;
      s.sum_w2 += w * w;
      if (!values[i].ok()) s.solver_failures.push_back({first + i, u, values[i].error});
    }
    s.samples += count;
    if (on_batch) on_batch(s);
    if (progress)
      progress(s.samples, options.max_samples, s.sum_w / static_cast<double>(s.samples));
  }
  double se;
  estimate(r.p_failure, r.cov, se);
  const double z = z_two_sided(0.95);
  r.ci_low = std::max(0.0, r.p_failure - z * se);
  r.ci_high = std::min(1.0, r.p_failure + z * se);
  r.reached_target_cov = options.target_cov > 0 && r.cov <= options.target_cov;
  return r;
}

}  // namespace soilpen
