// The depth noise of a diagnosis, independent of the baseline where the data allow it, and
// the lack-of-fit tests against it.
//
// Noise model: sigma^2(depth) = a^2 + (b depth)^2 (an absolute and a relative part). It is
// given (a, b), read from the file's sigma_m, or estimated by maximum likelihood from the
// replicates' pure error: rows that share velocity, angle, mass and covariates (within the
// ReplicateTolerance) form a group g of n_g rows with weighted-free sum of squares
// SS_g = sum (y_i - mean_g)^2 about the group mean; SS_g / s_g^2 ~ chi2(n_g - 1) with
// s_g^2 = a^2 + b^2 mean_g^2, so the restricted log-likelihood maximised over a, b >= 0 is
//     -2 ln L = sum_g [(n_g - 1) ln s_g^2 + SS_g / s_g^2]
// (the group means profiled out; unbiased for s^2 in the one-group case). Without enough
// replicates the baseline's residuals give one sigma (RSS / (n - 2)), as a last resort: the
// baseline's lack of fit cannot then be tested.
//
// Lack of fit (Draper & Smith 1998, Applied Regression Analysis, 3rd ed., sec. 2.1): with
// weights w_i = 1 / sigma_i^2 and residuals e_i,
//     SS_pe = sum_g sum_{i in g} w_i (e_i - ebar_g)^2   (ebar_g the weighted group mean),
//     SS_lof = sum_i w_i e_i^2 - SS_pe,   F = (SS_lof / (G - k)) / (SS_pe / (n - G)),
// G the number of distinct conditions (singletons included), k the fitted constants; p from
// the F(G - k, n - G) distribution. Against a given sigma, chi2 = sum w_i e_i^2 against
// chi2(n - k).
#pragma once

#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "soilpen/fitting/observations.hpp"

namespace soilpen {

/// When two rows are replicates: velocities within `velocity_rel` of each other
/// (relative), angles within `angle_deg`, masses and every covariate within `other_rel`
/// (relative to the larger magnitude, or absolutely below 1e-12).
struct ReplicateTolerance {
  double velocity_rel = 0.005;
  double angle_deg = 0.25;
  double other_rel = 0.005;
  /// Throws std::invalid_argument naming the first wrong field.
  void validate() const;
};

/// Rows grouped by conditions (greedy, in file order: a row joins the first group whose
/// first row it matches). Every row is in exactly one group; singletons included.
std::vector<std::vector<std::size_t>> replicate_groups(const ObservationSet& set,
                                                       const ReplicateTolerance& tolerance);

struct NoiseModel {
  /// "given" (options), "sigma_m" (the file), "replicates" (pure error, maximum likelihood)
  /// or "baseline_residuals" (the last resort).
  std::string source = "given";
  double abs_m = 0;        ///< a
  double rel = 0;          ///< b
  int groups = 0;          ///< replicate groups of >= 2 rows
  int pure_error_dof = 0;  ///< sum over groups of (n_g - 1)
  std::string note;        ///< how it was obtained, in one sentence
  double sigma_m(double depth_m) const;
};

/// The maximum-likelihood (a, b) from the groups' pure error (header formula), bounded to
/// a in [0, max depth], b in [0, 1]. `fit_abs` / `fit_rel` false hold that part at 0. Needs
/// pure_error_dof >= 2; throws std::invalid_argument otherwise.
NoiseModel fit_replicate_noise(const std::vector<double>& depth_m,
                               const std::vector<std::vector<std::size_t>>& groups,
                               bool fit_abs = true, bool fit_rel = true);

struct LackOfFit {
  std::string test = "none";  ///< "F" (against pure error), "chi2" (against a given sigma), "none"
  double statistic = std::numeric_limits<double>::quiet_NaN();
  int dof = 0;   ///< of the lack of fit (F's numerator), or of chi2
  int dof2 = 0;  ///< of the pure error (F's denominator); 0 for chi2
  double p = std::numeric_limits<double>::quiet_NaN();  ///< upper tail; NaN when not tested
  std::string note;                                     ///< why not tested, when not
  bool tested() const { return test != "none"; }
};

/// The replicate F test of residuals e (observed - predicted) with sigmas, for a model of
/// k fitted constants (header formula). Not tested (with the reason) when G - k < 1 or
/// n - G < 1.
LackOfFit replicate_f_test(const std::vector<double>& residual, const std::vector<double>& sigma,
                           const std::vector<std::vector<std::size_t>>& groups, int k);

/// chi2 of residuals against their given sigmas, on n - k degrees of freedom.
LackOfFit chi2_test(const std::vector<double>& residual, const std::vector<double>& sigma, int k);

}  // namespace soilpen
