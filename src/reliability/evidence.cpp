// Test evidence combined with the prediction (reliability.hpp).
#include <gsl/gsl_cdf.h>

#include <cmath>
#include <stdexcept>

#include "methods_detail.hpp"
#include "soilpen/reliability/reliability.hpp"

namespace soilpen {

using namespace reliability_detail;

// ---------------------------------------------------------------------------------------
// Evidence
// ---------------------------------------------------------------------------------------

void EvidenceOptions::validate() const {
  check_option(trials > 0, "evidence: EvidenceOptions.trials", "> 0", trials);
  check_option(successes <= trials, "evidence: EvidenceOptions.successes",
               fmt::format("0 <= successes <= trials = {}", trials), successes);
  check_option(confidence > 0 && confidence < 1, "evidence: EvidenceOptions.confidence",
               "a probability in (0, 1)", confidence);
  check_option(std::isfinite(prior_weight) && prior_weight >= 0,
               "evidence: EvidenceOptions.prior_weight", "a finite weight >= 0 (pseudo-trials)",
               prior_weight);
}

bool EvidenceOptions::valid() const { return valid_options(*this); }

EvidenceResult combine_evidence(double model_p_failure, const EvidenceOptions& o) {
  o.validate();
  if (!(model_p_failure >= 0 && model_p_failure <= 1))
    throw std::invalid_argument("evidence: the model's P_f must be in [0, 1]");
  EvidenceResult e;
  e.successes = o.successes;
  e.trials = o.trials;
  e.confidence = o.confidence;
  const double s = static_cast<double>(o.successes), n = static_cast<double>(o.trials);
  const double f = n - s;
  const double alpha = 1 - o.confidence;
  // One-sided Clopper-Pearson: R_L = Beta^-1(alpha; s, f + 1); s = n gives alpha^(1/n).
  e.reliability_lower_bound = o.successes == 0 ? 0.0 : beta_quantile(alpha, s, f + 1);
  const double r_model = 1 - model_p_failure;
  e.prior_a = 1 + o.prior_weight * r_model;
  e.prior_b = 1 + o.prior_weight * model_p_failure;
  e.posterior_a = e.prior_a + s;
  e.posterior_b = e.prior_b + f;
  e.posterior_mean = e.posterior_a / (e.posterior_a + e.posterior_b);
  e.posterior_lower_bound = beta_quantile(alpha, e.posterior_a, e.posterior_b);
  // P(X <= f), X ~ Binomial(n, P_f): a record at least this good under the model.
  e.record_probability =
      gsl_cdf_binomial_P(static_cast<unsigned>(f), model_p_failure, static_cast<unsigned>(n));
  e.contradicts_model = e.record_probability < alpha;
  return e;
}

}  // namespace soilpen
