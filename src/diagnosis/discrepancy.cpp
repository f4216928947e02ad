// The diagnosis's selection (discrepancy.hpp): the depth noise, the baseline
// fit, every candidate warm-started at the baseline, the decision and the
// discriminating shots.
#include "soilpen/diagnosis/discrepancy.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine.hpp"
#include "numerics/option_check.hpp"
#include "soilpen/errors.hpp"

namespace soilpen {

using diagnosis_detail::depth_ratio;
using diagnosis_detail::Engine;
using diagnosis_detail::score;
using diagnosis_detail::trend;

namespace {

LeastSquaresProblem problem_for(const Engine& engine, const Candidate* candidate,
                                std::vector<FreeConstant> constants) {
  LeastSquaresProblem p;
  p.constants = std::move(constants);
  engine.observed(p.observed, p.sigma);
  p.predict = [&engine, candidate](const std::vector<double>& theta) {
    return engine.predict(candidate, theta);
  };
  return p;
}

/// What every candidate's fit shares: the data, the engine at the noise level,
/// the baseline's constants (bounds) and optimum, and the options.
struct FitContext {
  const ForwardSetup& setup;
  const DiagnosisData& data;
  const Engine& engine;
  const std::vector<FreeConstant>& baseline_constants;
  const std::vector<double>& theta0;
  const LeastSquaresOptions& baseline_options;
  const DiagnoseOptions& options;
};

/// Sets the starts of a candidate's constants (R, B, extension...): R and B
/// from the baseline, the extension's from candidate.starts(); with several
/// starts, the best of short local runs from each.
void warm_start(const FitContext& ctx, const Candidate& candidate, const LeastSquaresOptions& local,
                std::vector<FreeConstant>& constants) {
  // R and B start at the baseline's optimum, clamped into their bounds (the
  // scaled optimiser can return a bound plus a rounding error). A baseline
  // pinned at a bound of R or B is far from any good fit (the data need another
  // model), so the soil's own R and B are tried as a second start.
  std::vector<std::vector<double>> rb_starts;
  bool at_bound = false;
  std::vector<double> rb(2);
  for (std::size_t j = 0; j < 2; ++j) {
    const FreeConstant& c = constants[j];
    rb[j] = std::clamp(ctx.theta0[j], c.lower, c.upper);
    const double span = c.upper - c.lower;
    if (rb[j] - c.lower < 1e-6 * span || c.upper - rb[j] < 1e-6 * span) at_bound = true;
  }
  rb_starts.push_back(rb);
  if (at_bound) {
    rb_starts.push_back(
        {std::clamp(ctx.setup.law.static_Pa, constants[0].lower, constants[0].upper),
         std::clamp(ctx.setup.law.inertial_B, constants[1].lower, constants[1].upper)});
  }
  std::vector<std::vector<double>> starts;  // full vectors (R, B, extension...)
  for (const std::vector<double>& extra_start : candidate.starts(ctx.data, ctx.setup)) {
    for (const std::vector<double>& r : rb_starts) {
      std::vector<double> start = r;
      start.insert(start.end(), extra_start.begin(), extra_start.end());
      starts.push_back(std::move(start));
    }
  }
  if (starts.size() > 1) {
    // Several starts (a multimodal misfit): a short local run from each, then
    // the full polish from the best of them.
    LeastSquaresOptions scout = local;
    scout.optimizer.local_evaluations = std::max(20, ctx.options.local_evaluations / 5);
    const LeastSquaresProblem problem = problem_for(ctx.engine, &candidate, constants);
    double best_chi2 = std::numeric_limits<double>::infinity();
    std::vector<double> best_values;
    for (const std::vector<double>& start : starts) {
      for (std::size_t j = 0; j < start.size(); ++j) constants[j].initial = start[j];
      const OptimizationReport r = minimize(
          constants,
          [&](const std::vector<double>& theta) { return weighted_sum_of_squares(problem, theta); },
          scout.optimizer);
      if (r.objective < best_chi2) {
        best_chi2 = r.objective;
        best_values = r.values;
      }
    }
    for (std::size_t j = 0; j < constants.size(); ++j)
      constants[j].initial = std::clamp(best_values[j], constants[j].lower, constants[j].upper);
  } else if (!starts.empty()) {
    for (std::size_t j = 0; j < starts.front().size(); ++j)
      constants[j].initial = starts.front()[j];
  }
}

/// One candidate, warm-started at the baseline, local polish from each start; a
/// candidate that cannot be fitted is returned with its reason.
CandidateResult fit_candidate(const FitContext& ctx, const Candidate& candidate) {
  CandidateResult result;
  result.name = candidate.name();
  result.failure = candidate.not_applicable(ctx.data);
  if (!result.failure.empty()) return result;
  try {
    std::vector<FreeConstant> constants = ctx.baseline_constants;
    constants[0].initial = ctx.theta0[0];
    constants[1].initial = ctx.theta0[1];
    const std::vector<FreeConstant> extra = candidate.constants(ctx.data, ctx.setup);
    constants.insert(constants.end(), extra.begin(), extra.end());
    if (ctx.engine.residual_count() <= constants.size() + 1) {
      throw InputError(
          ctx.data.observations.file, 0, "",
          fmt::format("more data than the {} constants of '{}'", constants.size(), result.name));
    }
    LeastSquaresOptions local = ctx.baseline_options;
    local.optimizer.global = GlobalMethod::none;
    warm_start(ctx, candidate, local, constants);
    result.report = fit_least_squares(problem_for(ctx.engine, &candidate, constants), local);
    result.fitted = true;
    score(result, ctx.data.observations.rows.size());
    const std::vector<double>& theta = result.report.optimization.values;
    ShotModel probe;
    candidate.apply(std::vector<double>(theta.begin() + 2, theta.end()),
                    ctx.data.observations.rows.front(), probe);
    if (probe.planar) depth_ratio(ctx.setup, ctx.data, candidate, result);
    if (!extra.empty()) {
      const FittedConstant& size = result.report.constants[2 + candidate.size_index()];
      result.size_name = size.name;
      result.size = size.value;
      result.size_low = size.ci_low;
      result.size_high = size.ci_high;
    } else if (result.depth_ratio.computed) {
      // No constant of its own: the size is what the extension does to the depth.
      result.size_name = fmt::format("depth_ratio_at_{}_deg", result.depth_ratio.angle_deg);
      result.size = result.depth_ratio.value;
      result.size_low = result.depth_ratio.low;
      result.size_high = result.depth_ratio.high;
    }
  } catch (const NumericalError& e) {
    result.failure = std::string("the fit failed: ") + e.what();
  } catch (const InputError& e) {
    result.failure = e.what();
  }
  return result;
}

using Groups = std::vector<std::vector<std::size_t>>;

/// How a model's lack of fit is tested: "F" against the replicates' pure error, "chi2"
/// against a given sigma, "none" when the noise came from the baseline's own residuals.
std::string lack_of_fit_test(const NoiseModel& noise) {
  if (noise.source == "replicates") return "F";
  if (noise.source == "baseline_residuals") return "none";
  return "chi2";
}

/// The lack of fit, the standardised residual trends and the adequacy of a fitted model.
void assess(CandidateResult& r, const DiagnosisData& data, const std::vector<double>& sigma,
            const Groups& groups, const std::string& test, double adequacy_p) {
  const std::size_t n = data.observations.rows.size();
  std::vector<double> e(n), z(n), predicted(n);
  for (std::size_t i = 0; i < n; ++i) {
    e[i] = -r.report.residuals[i];
    z[i] = e[i] / sigma[i];
    predicted[i] = r.report.predicted[i];
  }
  if (test == "F") {
    r.lack_of_fit = replicate_f_test(e, sigma, groups, r.k);
  } else if (test == "chi2") {
    r.lack_of_fit = chi2_test(e, sigma, r.k);
  } else {
    r.lack_of_fit = LackOfFit{};
    r.lack_of_fit.note =
        "the depth noise was estimated from the baseline's residuals: no independent noise "
        "level to test the fit against";
  }
  r.trends = diagnosis_detail::residual_trends(data, z, predicted);
  r.structure.clear();
  for (const ResidualTrend& t : r.trends)
    if (t.p_holm < adequacy_p) r.structure.push_back(t.covariate);
  r.adequate = (!r.lack_of_fit.tested() || r.lack_of_fit.p >= adequacy_p) && r.structure.empty();
}

/// One line on a model's lack of fit and remaining trends.
std::string fit_text(const CandidateResult& r) {
  std::string text;
  if (r.lack_of_fit.tested()) {
    text = fmt::format("lack-of-fit {} p = {:.2g}", r.lack_of_fit.test, r.lack_of_fit.p);
  } else {
    text = "lack of fit not tested";
  }
  for (const ResidualTrend& t : r.trends) {
    if (std::find(r.structure.begin(), r.structure.end(), t.covariate) != r.structure.end())
      text += fmt::format(", trend with {} p = {:.2g} (Holm)", t.covariate, t.p_holm);
  }
  return text;
}

/// The decision (discrepancy.hpp): the best fitted candidate by BIC, named only when it
/// clearly beats the baseline and every rival and is adequate.
void decide(Diagnosis& out, const DiagnoseOptions& options) {
  for (std::size_t c = 0; c < out.candidates.size(); ++c) {
    if (!out.candidates[c].fitted) continue;
    if (out.best < 0 ||
        out.candidates[c].bic < out.candidates[static_cast<std::size_t>(out.best)].bic)
      out.best = static_cast<int>(c);
  }
  const CandidateResult& base = out.baseline;
  out.rmse_before_m = base.rmse_m;
  out.cv_rmse_before_m = base.cv_rmse_m;
  out.rmse_after_m = out.rmse_before_m;
  out.cv_rmse_after_m = out.cv_rmse_before_m;
  if (out.best < 0) {
    out.cause = base.adequate ? "none" : "unexplained";
    out.structure = base.structure;
    out.reason = base.adequate ? "no candidate could be fitted"
                               : fmt::format(
                                     "the baseline lacks fit ({}) and no candidate could "
                                     "be fitted",
                                     fit_text(base));
    return;
  }
  const CandidateResult& best = out.candidates[static_cast<std::size_t>(out.best)];
  const double gain_bic = base.bic - best.bic;
  const bool helps = gain_bic > options.baseline_margin_bic && best.cv_rmse_m < base.cv_rmse_m;
  std::vector<std::string> rivals;
  std::string rival_names;
  for (std::size_t c = 0; c < out.candidates.size(); ++c) {
    const CandidateResult& other = out.candidates[c];
    if (static_cast<int>(c) == out.best || !other.fitted) continue;
    if (other.bic - best.bic <= options.rival_margin_bic) {
      rivals.push_back(other.name);
      rival_names += fmt::format("{}{}{}", rival_names.empty() ? "" : ", ", other.name,
                                 other.adequate ? "" : " (not adequate)");
    }
  }
  const auto unexplained = [&](const CandidateResult& left) {
    out.cause = "unexplained";
    out.closest = best.name;
    out.closest_delta_bic = gain_bic;
    out.structure = left.structure;
  };
  if (!helps && base.adequate) {
    out.cause = "none";
    out.reason = fmt::format(
        "the best candidate, {}, improves BIC by {:.2f} (needs > {}) with a cross-validated "
        "RMSE of {:.4g} m against the baseline's {:.4g} m: the baseline explains the data "
        "within noise",
        best.name, gain_bic, options.baseline_margin_bic, best.cv_rmse_m, base.cv_rmse_m);
  } else if (!helps) {
    unexplained(base);
    out.reason = fmt::format(
        "the baseline lacks fit ({}) and no candidate improves it clearly: the closest, {}, "
        "gains Delta BIC {:.2f} (needs > {} with a lower cross-validated RMSE)",
        fit_text(base), best.name, gain_bic, options.baseline_margin_bic);
  } else if (!best.adequate) {
    unexplained(best);
    out.reason = fmt::format(
        "{} improves on the baseline by Delta BIC {:.2f} but its residuals still carry "
        "structure ({}): no candidate explains the data",
        best.name, gain_bic, fit_text(best));
    out.rmse_after_m = best.rmse_m;
    out.cv_rmse_after_m = best.cv_rmse_m;
  } else if (!rivals.empty()) {
    out.cause = "ambiguous";
    out.tied.push_back(best.name);
    out.tied.insert(out.tied.end(), rivals.begin(), rivals.end());
    out.reason = fmt::format(
        "{} beats the baseline by Delta BIC {:.2f} but not {} (within Delta BIC {}): the data "
        "cannot tell them apart",
        best.name, gain_bic, rival_names, options.rival_margin_bic);
    out.rmse_after_m = best.rmse_m;
    out.cv_rmse_after_m = best.cv_rmse_m;
  } else {
    out.cause = best.name;
    out.reason = fmt::format(
        "{} beats the baseline by Delta BIC {:.2f} (cross-validated RMSE {:.4g} -> {:.4g} m) "
        "and every other candidate by more than {}, and fits ({})",
        best.name, gain_bic, base.cv_rmse_m, best.cv_rmse_m, options.rival_margin_bic,
        fit_text(best));
    out.rmse_after_m = best.rmse_m;
    out.cv_rmse_after_m = best.cv_rmse_m;
  }
  out.gain_rel = out.rmse_before_m > 0 ? 1 - out.rmse_after_m / out.rmse_before_m : 0;
}

/// Discriminating shots between the two best fitted models (rivals when
/// ambiguous).
void suggest_shots(const ForwardSetup& setup, const DiagnosisData& data,
                   const std::vector<double>& depth_sigma,
                   const std::vector<std::unique_ptr<Candidate>>& candidates,
                   const DiagnoseOptions& options, Diagnosis& out) {
  const auto& rows = data.observations.rows;
  const std::size_t n_depths = rows.size();
  const CandidateResult& a = out.candidates[static_cast<std::size_t>(out.best)];
  const CandidateResult* b = &out.baseline;
  const Candidate* cb = nullptr;
  if (out.tied.size() > 1) {
    for (std::size_t c = 0; c < out.candidates.size(); ++c) {
      if (out.candidates[c].name == out.tied[1]) {
        b = &out.candidates[c];
        cb = candidates[c].get();
      }
    }
  }
  const Candidate* ca = candidates[static_cast<std::size_t>(out.best)].get();
  // Relative noise of the depths as measured, applied to the suggested shot's
  // depth.
  double rel = 0;
  for (std::size_t i = 0; i < n_depths; ++i) rel += depth_sigma[i] / rows[i].depth_m;
  rel /= static_cast<double>(n_depths);
  const Observation template_shot = rows.front();
  std::vector<SuggestedShot> shots;
  for (const double v : options.suggest_velocities_mps) {
    for (const double angle : options.suggest_angles_deg) {
      ObservationSet one;
      Observation o = template_shot;
      o.velocity_mps = v;
      o.angle_deg = angle;
      o.depth_m = 1;
      one.rows.push_back(o);
      DiagnosisData shot_data;
      shot_data.observations = one;
      const Engine e(setup, shot_data, {1.0});
      try {
        const double da = e.predict(ca, a.report.optimization.values).front();
        const double db = e.predict(cb, b->report.optimization.values).front();
        SuggestedShot s;
        s.velocity_mps = v;
        s.angle_deg = angle;
        s.quantity = "depth";
        s.separation = std::abs(da - db) / (rel * std::max(da, db));
        s.expected_delta_bic = s.separation * s.separation;
        shots.push_back(s);
      } catch (const NumericalError&) {
        // A shot the model cannot solve is not suggested.
      }
    }
  }
  std::sort(shots.begin(), shots.end(), [](const SuggestedShot& x, const SuggestedShot& y) {
    return x.separation > y.separation;
  });
  if (shots.size() > 3) shots.resize(3);
  out.suggested = std::move(shots);
}

/// The depth noise per shot (noise.hpp), recorded in out.noise_model: given in the options,
/// the file's sigma_m, the replicates' pure error (maximum likelihood), or - the last
/// resort - one sigma from a depth-only baseline fit, RSS / (n - 2). Modelled sigmas are
/// taken at each shot's group mean depth, so that the weights do not move with the fit.
std::vector<double> depth_noise(const ForwardSetup& setup, const DiagnosisData& data,
                                const DiagnoseOptions& options, const Groups& groups,
                                const std::vector<FreeConstant>& baseline_constants,
                                const LeastSquaresOptions& baseline_options, Diagnosis& out) {
  const auto& rows = data.observations.rows;
  const std::size_t n = rows.size();
  std::vector<double> depths(n), group_depth(n);
  for (std::size_t i = 0; i < n; ++i) depths[i] = rows[i].depth_m;
  int pure_dof = 0, replicate_groups = 0;
  for (const auto& g : groups) {
    double mean = 0;
    for (const std::size_t i : g) mean += depths[i];
    mean /= static_cast<double>(g.size());
    for (const std::size_t i : g) group_depth[i] = mean;
    pure_dof += static_cast<int>(g.size()) - 1;
    if (g.size() > 1) ++replicate_groups;
  }
  std::vector<double> sigma(n, 1.0);
  NoiseModel& model = out.noise_model;
  const bool given = !std::isnan(options.noise_abs_m) || !std::isnan(options.noise_rel);
  if (given) {
    model.source = "given";
    model.abs_m = std::isnan(options.noise_abs_m) ? 0.0 : options.noise_abs_m;
    model.rel = std::isnan(options.noise_rel) ? 0.0 : options.noise_rel;
    model.note =
        fmt::format("given: sigma^2 = ({:.3g} m)^2 + ({:.3g} depth)^2", model.abs_m, model.rel);
    for (std::size_t i = 0; i < n; ++i) sigma[i] = model.sigma_m(group_depth[i]);
  } else if (data.observations.has_sigma) {
    model.source = "sigma_m";
    model.abs_m = model.rel = std::numeric_limits<double>::quiet_NaN();
    for (std::size_t i = 0; i < n; ++i) sigma[i] = rows[i].sigma_m;
    model.note = "the file's sigma_m, per shot";
  } else if (pure_dof >= options.min_pure_error_dof) {
    model = fit_replicate_noise(depths, groups);
    for (std::size_t i = 0; i < n; ++i) sigma[i] = std::max(model.sigma_m(group_depth[i]), 1e-9);
  } else {
    DiagnosisData depths_only;
    depths_only.observations = data.observations;
    const Engine engine(setup, depths_only, sigma);
    const LeastSquaresReport r =
        fit_least_squares(problem_for(engine, nullptr, baseline_constants), baseline_options);
    double s = std::sqrt(r.chi2 / static_cast<double>(n - 2));
    if (!(s > 0)) s = 1e-6;  // an exact fit: tiny noise
    sigma.assign(n, s);
    model.source = "baseline_residuals";
    model.abs_m = s;
    model.rel = 0;
    model.note = fmt::format(
        "{} replicate groups give {} degrees of freedom of pure error (needs >= {}): one sigma, "
        "{:.4g} m, from the baseline's residuals, so the baseline's lack of fit is not tested",
        replicate_groups, pure_dof, options.min_pure_error_dof, s);
    out.notes.push_back(model.note);
  }
  model.groups = replicate_groups;
  model.pure_error_dof = pure_dof;
  double sum = 0;
  for (const double v : sigma) sum += v;
  out.depth_sigma_m = sum / static_cast<double>(n);
  out.depth_sigma_estimated = model.source == "replicates" || model.source == "baseline_residuals";
  // The fallback's sigma is the baseline fit's own, kept exactly.
  if (model.source == "baseline_residuals") out.depth_sigma_m = sigma.front();
  return sigma;
}

/// The discrepancy map (DiscrepancyMap) of the baseline's standardised depth residuals.
DiscrepancyMap discrepancy_map(const DiagnosisData& data, const Diagnosis& d,
                               const std::vector<double>& sigma, const DiagnoseOptions& options) {
  DiscrepancyMap map;
  map.kernel = options.map_kernel == GpKernel::matern52 ? "matern52" : "squared_exponential";
  const auto& rows = data.observations.rows;
  std::vector<std::vector<double>> x;
  std::vector<double> z;
  double v_lo = rows.front().velocity_mps, v_hi = v_lo;
  double a_lo = rows.front().angle_deg, a_hi = a_lo;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    x.push_back({rows[i].velocity_mps, rows[i].angle_deg});
    z.push_back(-d.baseline.report.residuals[i] / sigma[i]);
    map.misfit += z.back() * z.back();
    v_lo = std::min(v_lo, rows[i].velocity_mps);
    v_hi = std::max(v_hi, rows[i].velocity_mps);
    a_lo = std::min(a_lo, rows[i].angle_deg);
    a_hi = std::max(a_hi, rows[i].angle_deg);
  }
  try {
    GpOptions gp;
    gp.kernel = options.map_kernel;
    gp.fixed_noise_sd = 1;
    gp.seed = options.seed;
    const GpFit fit = fit_gp(x, z, gp);
    map.fitted = true;
    map.signal_sd = fit.hyper.signal_sd;
    map.length_velocity_mps = v_hi > v_lo ? fit.hyper.length[0] : 0;
    map.length_angle_deg = a_hi > a_lo ? fit.hyper.length[1] : 0;
    map.log_marginal_likelihood = fit.log_marginal_likelihood;
    double loo = 0;
    for (const double r : fit.loo_residual) loo += r * r;
    map.explained_fraction = map.misfit > 0 ? std::max(0.0, 1 - loo / map.misfit) : 0.0;
    int c = d.best;
    for (std::size_t k = 0; k < d.candidates.size(); ++k) {
      const std::string& name = d.candidates[k].name;
      if (name == d.cause || name == d.closest) c = static_cast<int>(k);
    }
    // A share of next to nothing is noise: only with at least 5 % of the misfit explainable.
    if (c >= 0 && map.explained_fraction >= 0.05) {
      const CandidateResult& cause = d.candidates[static_cast<std::size_t>(c)];
      double chi2 = 0;
      for (std::size_t i = 0; i < rows.size(); ++i)
        chi2 += std::pow(cause.report.residuals[i] / sigma[i], 2);
      map.cause = cause.name;
      map.cause_share = (map.misfit - chi2) / (map.misfit - loo);
    }
    const int nv = v_hi > v_lo ? options.map_velocities : 1;
    const int na = a_hi > a_lo ? options.map_angles : 1;
    for (int i = 0; i < nv; ++i)
      map.grid_velocity_mps.push_back(nv == 1 ? v_lo : v_lo + (v_hi - v_lo) * i / (nv - 1));
    for (int j = 0; j < na; ++j)
      map.grid_angle_deg.push_back(na == 1 ? a_lo : a_lo + (a_hi - a_lo) * j / (na - 1));
    for (const double v : map.grid_velocity_mps) {
      map.mean.emplace_back();
      for (const double a : map.grid_angle_deg) map.mean.back().push_back(fit.mean({v, a}));
    }
  } catch (const NumericalError& e) {
    map.fitted = false;
    map.note = e.what();
  }
  return map;
}

}  // namespace

void DiagnoseOptions::validate() const {
  const auto fail = [](const char* field, const std::string& expected, const std::string& got) {
    throw std::invalid_argument(
        fmt::format("DiagnoseOptions.{}: expected {}, got {}", field, expected, got));
  };
  for (const std::string& name : candidates) make_candidate(name);  // names the known causes
  if (!(baseline_margin_bic > 0))
    fail("baseline_margin_bic", "> 0", fmt::format("{}", baseline_margin_bic));
  if (!(rival_margin_bic > 0)) fail("rival_margin_bic", "> 0", fmt::format("{}", rival_margin_bic));
  if (baseline_global_evaluations <= 0)
    fail("baseline_global_evaluations", "> 0", fmt::format("{}", baseline_global_evaluations));
  if (local_evaluations <= 0)
    fail("local_evaluations", "> 0", fmt::format("{}", local_evaluations));
  if (suggest_velocities_mps.empty())
    fail("suggest_velocities_mps", "at least one velocity", "none");
  if (suggest_angles_deg.empty()) fail("suggest_angles_deg", "at least one angle", "none");
  if (!(adequacy_p > 0 && adequacy_p < 1))
    fail("adequacy_p", "a value in (0, 1)", fmt::format("{}", adequacy_p));
  if (!std::isnan(noise_abs_m) && !(std::isfinite(noise_abs_m) && noise_abs_m >= 0))
    fail("noise_abs_m", "a finite value >= 0 m (NaN: not given)", fmt::format("{}", noise_abs_m));
  if (!std::isnan(noise_rel) && !(std::isfinite(noise_rel) && noise_rel >= 0 && noise_rel < 1))
    fail("noise_rel", "a value in [0, 1) (NaN: not given)", fmt::format("{}", noise_rel));
  const bool given = !std::isnan(noise_abs_m) || !std::isnan(noise_rel);
  if (given && !(noise_abs_m > 0 || noise_rel > 0))  // NaN compares false
    fail("noise_abs_m", "noise_abs_m or noise_rel > 0 when the noise is given", "both 0");
  if (min_pure_error_dof < 2)
    fail("min_pure_error_dof", ">= 2", fmt::format("{}", min_pure_error_dof));
  if (map_velocities < 2) fail("map_velocities", ">= 2", fmt::format("{}", map_velocities));
  if (map_angles < 2) fail("map_angles", ">= 2", fmt::format("{}", map_angles));
  replicate_tolerance.validate();
}

bool DiagnoseOptions::valid() const {
  return detail::valid_options(*this);
}

Diagnosis diagnose(const ForwardSetup& setup, const DiagnosisData& data,
                   const DiagnoseOptions& options) {
  options.validate();
  if (!setup.valid()) throw std::invalid_argument("diagnose: invalid forward setup");
  std::vector<std::unique_ptr<Candidate>> candidates;
  for (const std::string& name : options.candidates) candidates.push_back(make_candidate(name));
  const auto& rows = data.observations.rows;
  const std::size_t n_depths = rows.size();
  if (n_depths < 4) {
    throw InputError(data.observations.file, 0, "",
                     fmt::format("at least 4 observations for a diagnosis (the baseline has 2 "
                                 "free constants), got {}",
                                 n_depths));
  }
  Diagnosis out;
  out.n_depths = static_cast<int>(n_depths);
  for (const ShotHistory& h : data.histories) out.n_history_points += static_cast<int>(h.x.size());
  out.decision_rule = fmt::format(
      "a cause is named when it beats the baseline by Delta BIC > {} with a lower "
      "cross-validated RMSE and every other candidate by Delta BIC > {}, and is adequate (its "
      "lack-of-fit p and every Holm-corrected residual-trend p >= {}); `ambiguous` when it "
      "beats the baseline but not a rival; `unexplained` when the best candidate helps but is "
      "not adequate, or the baseline is not adequate and no candidate helps; otherwise `none`",
      options.baseline_margin_bic, options.rival_margin_bic, options.adequacy_p);

  const ResistanceLaw& base = setup.law;
  std::vector<FreeConstant> baseline_constants{
      default_free_constant("static_Pa", base, setup.imitator),
      default_free_constant("inertial_B", base, setup.imitator)};
  if (setup.trajectory.stop_velocity_mps == 0) {
    // At rest (stop velocity 0) the model needs static strength: without it the body never
    // comes to rest (the inertial term alone slows it like 1/t and its path grows like
    // ln t). R's lower bound is then 1 kPa.
    FreeConstant& r = baseline_constants[0];
    r.lower = std::max(r.lower, 1e3);
    r.initial = std::clamp(r.initial, r.lower, r.upper);
  }

  LeastSquaresOptions baseline_options;
  baseline_options.optimizer.global = GlobalMethod::direct_l;
  baseline_options.optimizer.global_evaluations = options.baseline_global_evaluations;
  baseline_options.optimizer.local_evaluations = options.local_evaluations;
  baseline_options.optimizer.local_xtol_rel = 1e-8;
  baseline_options.optimizer.seed = options.seed;

  const Groups groups = replicate_groups(data.observations, options.replicate_tolerance);
  const std::vector<double> depth_sigma =
      depth_noise(setup, data, options, groups, baseline_constants, baseline_options, out);
  const Engine engine(setup, data, depth_sigma);
  const std::string test = lack_of_fit_test(out.noise_model);

  // Baseline.
  out.baseline.name = "none";
  out.baseline.report =
      fit_least_squares(problem_for(engine, nullptr, baseline_constants), baseline_options);
  out.baseline.fitted = true;
  score(out.baseline, n_depths);
  assess(out.baseline, data, depth_sigma, groups, test, options.adequacy_p);
  const std::vector<double> theta0 = out.baseline.report.optimization.values;
  {
    std::vector<double> residual(n_depths), predicted(n_depths);
    for (std::size_t i = 0; i < n_depths; ++i) {
      residual[i] = -out.baseline.report.residuals[i];
      predicted[i] = out.baseline.report.predicted[i];
    }
    std::vector<std::string> skipped;
    out.residual_trends = diagnosis_detail::residual_trends(data, residual, predicted, &skipped);
    for (const std::string& name : skipped) {
      out.notes.push_back(fmt::format(
          "'{}' is the same for every shot: no residual trend against it is tested", name));
    }
  }

  const FitContext ctx{setup, data, engine, baseline_constants, theta0, baseline_options, options};
  for (const auto& candidate : candidates) {
    out.candidates.push_back(fit_candidate(ctx, *candidate));
    CandidateResult& r = out.candidates.back();
    if (r.fitted) assess(r, data, depth_sigma, groups, test, options.adequacy_p);
  }

  decide(out, options);
  if (options.discrepancy_map) out.map = discrepancy_map(data, out, depth_sigma, options);
  if ((out.cause == "ambiguous" || options.suggest) && out.best >= 0)
    suggest_shots(setup, data, depth_sigma, candidates, options, out);
  return out;
}

}  // namespace soilpen
