#include "soilpen/diagnosis/noise.hpp"

#include <fmt/format.h>
#include <gsl/gsl_cdf.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "soilpen/numerics/optimize.hpp"

namespace soilpen {

void ReplicateTolerance::validate() const {
  const auto check = [](const char* field, double value) {
    if (!(std::isfinite(value) && value >= 0))
      throw std::invalid_argument(
          fmt::format("ReplicateTolerance.{}: expected a finite value >= 0, got {}", field, value));
  };
  check("velocity_rel", velocity_rel);
  check("angle_deg", angle_deg);
  check("other_rel", other_rel);
}

namespace {

bool close_rel(double x, double y, double rel) {
  if (std::isnan(x) || std::isnan(y)) return std::isnan(x) && std::isnan(y);
  const double scale = std::max(std::abs(x), std::abs(y));
  return scale < 1e-12 || std::abs(x - y) <= rel * scale;
}

bool same_conditions(const Observation& a, const Observation& b, const ReplicateTolerance& t) {
  if (!close_rel(a.velocity_mps, b.velocity_mps, t.velocity_rel)) return false;
  if (!(std::abs(a.angle_deg - b.angle_deg) <= t.angle_deg)) return false;
  if (!close_rel(a.mass_kg, b.mass_kg, t.other_rel)) return false;
  if (a.soil != b.soil) return false;
  for (const auto& [name, value] : a.covariates) {
    const auto it = b.covariates.find(name);
    if (it == b.covariates.end() || !close_rel(value, it->second, t.other_rel)) return false;
  }
  return true;
}

}  // namespace

std::vector<std::vector<std::size_t>> replicate_groups(const ObservationSet& set,
                                                       const ReplicateTolerance& tolerance) {
  tolerance.validate();
  std::vector<std::vector<std::size_t>> groups;
  for (std::size_t i = 0; i < set.rows.size(); ++i) {
    bool placed = false;
    for (auto& g : groups) {
      if (same_conditions(set.rows[g.front()], set.rows[i], tolerance)) {
        g.push_back(i);
        placed = true;
        break;
      }
    }
    if (!placed) groups.push_back({i});
  }
  return groups;
}

double NoiseModel::sigma_m(double depth_m) const {
  return std::hypot(abs_m, rel * depth_m);
}

NoiseModel fit_replicate_noise(const std::vector<double>& depth_m,
                               const std::vector<std::vector<std::size_t>>& groups, bool fit_abs,
                               bool fit_rel) {
  if (!fit_abs && !fit_rel)
    throw std::invalid_argument("fit_replicate_noise: at least one of a, b must be fitted");
  struct Group {
    double n, mean, ss;
  };
  std::vector<Group> stats;
  int dof = 0;
  double max_depth = 0;
  for (const auto& g : groups) {
    for (const std::size_t i : g) max_depth = std::max(max_depth, std::abs(depth_m.at(i)));
    if (g.size() < 2) continue;
    double mean = 0;
    for (const std::size_t i : g) mean += depth_m[i];
    mean /= static_cast<double>(g.size());
    double ss = 0;
    for (const std::size_t i : g) ss += (depth_m[i] - mean) * (depth_m[i] - mean);
    stats.push_back({static_cast<double>(g.size()), mean, ss});
    dof += static_cast<int>(g.size()) - 1;
  }
  if (dof < 2) {
    throw std::invalid_argument(
        fmt::format("fit_replicate_noise: {} degrees of freedom of pure error (needs >= 2)", dof));
  }
  // A floor of 1e-9 m on sigma keeps the likelihood finite for identical replicates.
  const double floor2 = 1e-18;
  const auto minus2_log_l = [&](double a, double b) {
    double sum = 0;
    for (const Group& g : stats) {
      const double s2 = a * a + b * b * g.mean * g.mean + floor2;
      sum += (g.n - 1) * std::log(s2) + g.ss / s2;
    }
    return sum;
  };
  // Starts: all the pure error in one part. The pooled variance is its ML value then.
  double ss_all = 0, rel2 = 0;
  for (const Group& g : stats) {
    ss_all += g.ss;
    if (g.mean > 0) rel2 += g.ss / (g.mean * g.mean);
  }
  const double a0 = fit_abs ? std::sqrt(ss_all / dof) : 0;
  const double b0 = fit_rel ? std::sqrt(rel2 / dof) : 0;
  std::vector<FreeConstant> constants;
  const double a_high = std::max(max_depth, 1e-6);
  if (fit_abs) constants.push_back({"abs_m", std::min(a0, a_high), 0.0, a_high, 0.01});
  if (fit_rel) constants.push_back({"rel", std::min(b0, 1.0), 0.0, 1.0, 0.01});
  const auto unpack = [&](const std::vector<double>& x, double& a, double& b) {
    a = fit_abs ? x[0] : 0;
    b = fit_rel ? x[fit_abs ? 1 : 0] : 0;
  };
  OptimizerOptions opt;
  opt.global = GlobalMethod::direct_l;
  opt.global_evaluations = 200;
  opt.local_evaluations = 400;
  opt.local_xtol_rel = 1e-10;
  const OptimizationReport r = minimize(
      constants,
      [&](const std::vector<double>& x) {
        double a = 0, b = 0;
        unpack(x, a, b);
        return minus2_log_l(a, b);
      },
      opt);
  NoiseModel m;
  unpack(r.values, m.abs_m, m.rel);
  // The single-part starts are candidates too (the optimum may sit on a bound).
  if (fit_abs && minus2_log_l(a0, 0) < minus2_log_l(m.abs_m, m.rel)) {
    m.abs_m = a0;
    m.rel = 0;
  }
  if (fit_rel && minus2_log_l(0, b0) < minus2_log_l(m.abs_m, m.rel)) {
    m.abs_m = 0;
    m.rel = b0;
  }
  m.source = "replicates";
  m.groups = static_cast<int>(stats.size());
  m.pure_error_dof = dof;
  m.note = fmt::format(
      "maximum likelihood from the pure error of {} replicate groups ({} degrees of freedom): "
      "sigma^2 = ({:.3g} m)^2 + ({:.3g} depth)^2",
      m.groups, dof, m.abs_m, m.rel);
  return m;
}

LackOfFit replicate_f_test(const std::vector<double>& residual, const std::vector<double>& sigma,
                           const std::vector<std::vector<std::size_t>>& groups, int k) {
  LackOfFit out;
  const int n = static_cast<int>(residual.size());
  const int g_count = static_cast<int>(groups.size());
  const int dof_lof = g_count - k, dof_pe = n - g_count;
  if (dof_pe < 1) {
    out.note = "no replicates: no pure error to test against";
    return out;
  }
  if (dof_lof < 1) {
    out.note =
        fmt::format("{} distinct conditions for {} constants: no lack of fit to test", g_count, k);
    return out;
  }
  double rss = 0, ss_pe = 0;
  for (int i = 0; i < n; ++i) rss += std::pow(residual[i] / sigma[i], 2);
  for (const auto& g : groups) {
    double sw = 0, swe = 0;
    for (const std::size_t i : g) {
      const double w = 1 / (sigma[i] * sigma[i]);
      sw += w;
      swe += w * residual[i];
    }
    const double mean = swe / sw;
    for (const std::size_t i : g) ss_pe += std::pow((residual[i] - mean) / sigma[i], 2);
  }
  const double ss_lof = std::max(0.0, rss - ss_pe);
  out.test = "F";
  out.dof = dof_lof;
  out.dof2 = dof_pe;
  out.statistic =
      ss_pe > 0 ? (ss_lof / dof_lof) / (ss_pe / dof_pe) : std::numeric_limits<double>::infinity();
  out.p = std::isfinite(out.statistic) ? gsl_cdf_fdist_Q(out.statistic, dof_lof, dof_pe) : 0.0;
  return out;
}

LackOfFit chi2_test(const std::vector<double>& residual, const std::vector<double>& sigma, int k) {
  LackOfFit out;
  const int dof = static_cast<int>(residual.size()) - k;
  if (dof < 1) {
    out.note =
        fmt::format("{} values for {} constants: no lack of fit to test", residual.size(), k);
    return out;
  }
  double chi2 = 0;
  for (std::size_t i = 0; i < residual.size(); ++i) chi2 += std::pow(residual[i] / sigma[i], 2);
  out.test = "chi2";
  out.statistic = chi2;
  out.dof = dof;
  out.p = gsl_cdf_chisq_Q(chi2, dof);
  return out;
}

}  // namespace soilpen
