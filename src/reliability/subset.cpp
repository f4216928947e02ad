// Subset simulation (reliability.hpp).
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "methods_detail.hpp"
#include "soilpen/reliability/reliability.hpp"
#include "soilpen/reliability/uncertainty.hpp"

namespace soilpen {

using namespace reliability_detail;

// ---------------------------------------------------------------------------------------
// Subset simulation
// ---------------------------------------------------------------------------------------

void SubsetOptions::validate() const {
  check_option(p0 > 0 && p0 < 1, "SubsetOptions.p0", "a probability in (0, 1)", p0);
  const double length = 1 / p0;
  check_option(std::abs(length - std::round(length)) < 1e-9, "SubsetOptions.p0",
               "1/p0 an integer (the chain length)", p0);
  check_option(samples_per_level > 1, "SubsetOptions.samples_per_level", "> 1",
               samples_per_level);
  const double chains = static_cast<double>(samples_per_level) * p0;
  check_option(chains >= 1 && std::abs(chains - std::round(chains)) < 1e-9,
               "SubsetOptions.samples_per_level",
               fmt::format("N p0 an integer >= 1 (the chains; p0 = {})", p0), samples_per_level);
  check_option(max_levels >= 1, "SubsetOptions.max_levels", ">= 1", max_levels);
  check_option(proposal_width > 0, "SubsetOptions.proposal_width", "a half-width > 0",
               proposal_width);
}

bool SubsetOptions::valid() const { return valid_options(*this); }

SubsetResult subset_simulation(int d, const LimitStateFunction& g, const Evaluator& evaluator,
                               const SubsetOptions& options, const ProgressFunction& progress) {
  options.validate();
  const std::uint64_t n = options.samples_per_level;
  const std::uint64_t chains = static_cast<std::uint64_t>(std::llround(n * options.p0));
  const std::uint64_t length = n / chains;  // states per chain, the seed included
  SubsetResult r;

  // Level 0: direct Monte Carlo.
  const PhiloxStream start(options.seed, kStreamSubsetStart);
  const PhiloxStream moves(options.seed, kStreamSubsetChains);
  std::vector<std::vector<double>> points(n, std::vector<double>(d));
  std::vector<double> values(n);
  {
    const auto ev = evaluator.evaluate(
        n, d, [&](std::uint64_t i, std::span<double> u) { start.normals(i, u); }, g);
    r.model_calls += n;
    for (std::uint64_t i = 0; i < n; ++i) {
      start.normals(i, points[i]);
      values[i] = ev[i].g;
      if (!ev[i].ok()) r.solver_failures.push_back({i, points[i], ev[i].error});
    }
  }
  double p = 1, cov2 = 0;
  double acceptance = 0;
  // The correlation factor gamma of a level from the chain indicators (Au & Beck eq. 29);
  // chain c's states are at indices c*length .. c*length + length - 1.
  auto gamma_of = [&](const std::vector<char>& ind, double pj, bool from_chains) {
    if (!from_chains) return 0.0;
    double gamma = 0;
    const double r0 = pj * (1 - pj);
    if (!(r0 > 0)) return 0.0;
    for (std::uint64_t tau = 1; tau < length; ++tau) {
      double sum = 0;
      for (std::uint64_t c = 0; c < chains; ++c)
        for (std::uint64_t k = 0; k + tau < length; ++k)
          sum += ind[c * length + k] * ind[c * length + k + tau];
      const double rt = sum / static_cast<double>(n - tau * chains) - pj * pj;
      gamma += 2 * (1 - static_cast<double>(tau * chains) / static_cast<double>(n)) * rt / r0;
    }
    return std::max(0.0, gamma);
  };

  for (int level = 0;; ++level) {
    // Sort by g (stable on the index: ties keep the order, reproducibly).
    std::vector<std::uint64_t> order(n);
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(),
                     [&](std::uint64_t a, std::uint64_t b) { return values[a] < values[b]; });
    const double b = 0.5 * (values[order[chains - 1]] + values[order[chains]]);
    const bool last = !(b > 0) || level + 1 >= options.max_levels;
    const double threshold = last ? 0.0 : b;
    std::vector<char> ind(n);
    std::uint64_t below = 0;
    for (std::uint64_t i = 0; i < n; ++i) {
      ind[i] = values[i] < threshold || (threshold > 0 && values[i] == kMinusInf) ? 1 : 0;
      below += ind[i];
    }
    const double pj = last ? static_cast<double>(below) / static_cast<double>(n) : options.p0;
    const double gamma = gamma_of(ind, pj, level > 0);
    const double cj2 = pj > 0 ? (1 - pj) / (static_cast<double>(n) * pj) * (1 + gamma)
                              : std::numeric_limits<double>::infinity();
    r.levels.push_back({threshold, pj, std::sqrt(cj2), level > 0 ? acceptance : 0.0});
    p *= pj;
    cov2 += cj2;
    if (progress) progress(r.model_calls, 0, p);
    if (last) {
      r.reached_failure_domain = !(b > 0);
      break;
    }

    // Seeds: the N p0 lowest; chain c starts at seed c and makes length - 1 moves.
    std::vector<std::vector<double>> next_points(n, std::vector<double>(d));
    std::vector<double> next_values(n);
    for (std::uint64_t c = 0; c < chains; ++c) {
      next_points[c * length] = points[order[c]];
      next_values[c * length] = values[order[c]];
    }
    std::uint64_t accepted = 0;
    const double w = options.proposal_width;
    for (std::uint64_t k = 1; k < length; ++k) {
      // Candidate of chain c at step k: modified Metropolis, component by component, on the
      // standard normal target; counter (step k, level, chain c), 2d uniforms.
      auto candidate = [&](std::uint64_t c, std::span<double> out) {
        const std::vector<double>& cur = next_points[c * length + k - 1];
        std::vector<double> rnd(2 * d);
        moves.uniforms(k, rnd, static_cast<std::uint32_t>(level), static_cast<std::uint32_t>(c));
        for (int i = 0; i < d; ++i) {
          const double xi = cur[i] + w * (2 * rnd[i] - 1);
          const double ratio = std::exp(0.5 * (cur[i] * cur[i] - xi * xi));
          out[i] = rnd[d + i] < ratio ? xi : cur[i];
        }
      };
      // Chains whose candidate equals the current state need no evaluation; evaluating them
      // anyway keeps the batch simple and the call count an upper bound of the real need.
      std::vector<std::vector<double>> cand(chains, std::vector<double>(d));
      std::vector<char> moved(chains);
      for (std::uint64_t c = 0; c < chains; ++c) {
        candidate(c, cand[c]);
        moved[c] = cand[c] != next_points[c * length + k - 1];
      }
      std::vector<std::uint64_t> to_eval;
      for (std::uint64_t c = 0; c < chains; ++c)
        if (moved[c]) to_eval.push_back(c);
      const auto ev = evaluator.evaluate(
          to_eval.size(), d,
          [&](std::uint64_t i, std::span<double> u) {
            std::copy(cand[to_eval[i]].begin(), cand[to_eval[i]].end(), u.begin());
          },
          g);
      r.model_calls += to_eval.size();
      std::vector<char> stay(chains, 1);
      std::vector<double> cand_value(chains);
      for (std::size_t j = 0; j < to_eval.size(); ++j) {
        const std::uint64_t c = to_eval[j];
        if (!ev[j].ok())
          r.solver_failures.push_back(
              {(static_cast<std::uint64_t>(level + 1) << 40) | (c << 8) | k, cand[c], ev[j].error});
        if (ev[j].g <= b) {
          stay[c] = 0;
          cand_value[c] = ev[j].g;
        }
      }
      for (std::uint64_t c = 0; c < chains; ++c) {
        const std::uint64_t at = c * length + k;
        if (stay[c]) {
          next_points[at] = next_points[at - 1];
          next_values[at] = next_values[at - 1];
        } else {
          next_points[at] = cand[c];
          next_values[at] = cand_value[c];
          ++accepted;
        }
      }
    }
    acceptance = static_cast<double>(accepted) / static_cast<double>(chains * (length - 1));
    points.swap(next_points);
    values.swap(next_values);
  }
  r.p_failure = p;
  r.cov = std::sqrt(cov2);
  // Lognormal 95 % interval: ln P ~ N(ln P, ln(1 + cov^2)).
  const double s = std::sqrt(std::log1p(cov2));
  const double z = z_two_sided(0.95);
  r.ci_low = p * std::exp(-z * s);
  r.ci_high = std::min(1.0, p * std::exp(z * s));
  return r;
}

}  // namespace soilpen
