// The diagnosis's selection (discrepancy.hpp): the depth noise, the baseline fit, every
// candidate warm-started at the baseline, the decision and the discriminating shots.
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
#include "soilpen/errors.hpp"

namespace soilpen {

using diagnosis_detail::derived_size;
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

/// What every candidate's fit shares: the data, the engine at the noise level, the baseline's
/// constants (bounds) and optimum, and the options.
struct FitContext {
  const ForwardSetup& setup;
  const DiagnosisData& data;
  const Engine& engine;
  const std::vector<FreeConstant>& baseline_constants;
  const std::vector<double>& theta0;
  const LeastSquaresOptions& baseline_options;
  const DiagnoseOptions& options;
};

/// Sets the starts of a candidate's constants (R, B, extension...): R and B from the
/// baseline, the extension's from candidate.starts(); with several starts, the best of
/// short local runs from each.
void warm_start(const FitContext& ctx, const Candidate& candidate, const LeastSquaresOptions& local,
                std::vector<FreeConstant>& constants) {
  // R and B start at the baseline's optimum, clamped into their bounds (the scaled
  // optimiser can return a bound plus a rounding error). A baseline pinned at a bound
  // of R or B is far from any good fit (the data need another model), so the soil's
  // own R and B are tried as a second start.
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
  for (const std::vector<double>& extra_start : candidate.starts(ctx.data, ctx.setup.law)) {
    for (const std::vector<double>& r : rb_starts) {
      std::vector<double> start = r;
      start.insert(start.end(), extra_start.begin(), extra_start.end());
      starts.push_back(std::move(start));
    }
  }
  if (starts.size() > 1) {
    // Several starts (a multimodal misfit): a short local run from each, then the
    // full polish from the best of them.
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

/// One candidate, warm-started at the baseline, local polish from each start; a candidate
/// that cannot be fitted is returned with its reason.
CandidateResult fit_candidate(const FitContext& ctx, const Candidate& candidate) {
  CandidateResult result;
  result.name = candidate.name();
  result.failure = candidate.not_applicable(ctx.data);
  if (!result.failure.empty()) return result;
  try {
    std::vector<FreeConstant> constants = ctx.baseline_constants;
    constants[0].initial = ctx.theta0[0];
    constants[1].initial = ctx.theta0[1];
    const std::vector<FreeConstant> extra = candidate.constants(ctx.data, ctx.setup.law);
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
    if (extra.empty()) {
      derived_size(ctx.setup, ctx.data, candidate, result);
    } else {
      const FittedConstant& size = result.report.constants[2 + candidate.size_index()];
      result.size_name = size.name;
      result.size = size.value;
      result.size_low = size.ci_low;
      result.size_high = size.ci_high;
    }
  } catch (const NumericalError& e) {
    result.failure = std::string("the fit failed: ") + e.what();
  } catch (const InputError& e) {
    result.failure = e.what();
  }
  return result;
}

/// Residual trends of the baseline's depths (observed - predicted) against velocity, angle,
/// predicted depth and every covariate of the file.
std::vector<ResidualTrend> baseline_trends(const DiagnosisData& data,
                                           const CandidateResult& baseline) {
  const auto& rows = data.observations.rows;
  const std::size_t n_depths = rows.size();
  std::vector<ResidualTrend> trends;
  std::vector<double> residual, velocity, angle, predicted;
  for (std::size_t i = 0; i < n_depths; ++i) {
    residual.push_back(-baseline.report.residuals[i]);
    velocity.push_back(rows[i].velocity_mps);
    angle.push_back(rows[i].angle_deg);
    predicted.push_back(baseline.report.predicted[i]);
  }
  trends.push_back(trend("velocity_mps", velocity, residual));
  trends.push_back(trend("angle_deg", angle, residual));
  trends.push_back(trend("predicted_depth_m", predicted, residual));
  for (const std::string& name : data.observations.covariate_names) {
    std::vector<double> x;
    for (const Observation& o : rows) x.push_back(o.covariates.at(name));
    trends.push_back(trend(name, x, residual));
  }
  return trends;
}

/// The decision: the best fitted candidate by BIC against the baseline's and its rivals'.
void decide(Diagnosis& out, const DiagnoseOptions& options) {
  for (std::size_t c = 0; c < out.candidates.size(); ++c) {
    if (!out.candidates[c].fitted) continue;
    if (out.best < 0 ||
        out.candidates[c].bic < out.candidates[static_cast<std::size_t>(out.best)].bic)
      out.best = static_cast<int>(c);
  }
  out.rmse_before_m = out.baseline.rmse_m;
  out.cv_rmse_before_m = out.baseline.cv_rmse_m;
  out.rmse_after_m = out.rmse_before_m;
  out.cv_rmse_after_m = out.cv_rmse_before_m;
  if (out.best >= 0) {
    const CandidateResult& best = out.candidates[static_cast<std::size_t>(out.best)];
    const double gain_bic = out.baseline.bic - best.bic;
    const bool beats_baseline =
        gain_bic > options.baseline_margin_bic && best.cv_rmse_m < out.baseline.cv_rmse_m;
    std::vector<std::string> rivals;
    for (std::size_t c = 0; c < out.candidates.size(); ++c) {
      const CandidateResult& other = out.candidates[c];
      if (static_cast<int>(c) == out.best || !other.fitted) continue;
      if (other.bic - best.bic <= options.rival_margin_bic) rivals.push_back(other.name);
    }
    if (!beats_baseline) {
      out.cause = "none";
      out.reason = fmt::format(
          "the best candidate, {}, improves BIC by {:.2f} (needs > {}) with a cross-validated "
          "RMSE of {:.4g} m against the baseline's {:.4g} m: the baseline explains the data "
          "within noise",
          best.name, gain_bic, options.baseline_margin_bic, best.cv_rmse_m, out.baseline.cv_rmse_m);
    } else if (!rivals.empty()) {
      out.cause = "ambiguous";
      out.tied.push_back(best.name);
      out.tied.insert(out.tied.end(), rivals.begin(), rivals.end());
      std::string names;
      for (const auto& r : rivals) names += (names.empty() ? "" : ", ") + r;
      out.reason = fmt::format(
          "{} beats the baseline by Delta BIC {:.2f} but not {} (within Delta BIC {}): the data "
          "cannot tell them apart",
          best.name, gain_bic, names, options.rival_margin_bic);
      out.rmse_after_m = best.rmse_m;
      out.cv_rmse_after_m = best.cv_rmse_m;
    } else {
      out.cause = best.name;
      out.reason = fmt::format(
          "{} beats the baseline by Delta BIC {:.2f} (cross-validated RMSE {:.4g} -> {:.4g} m) "
          "and every other candidate by more than {}",
          best.name, gain_bic, out.baseline.cv_rmse_m, best.cv_rmse_m, options.rival_margin_bic);
      out.rmse_after_m = best.rmse_m;
      out.cv_rmse_after_m = best.cv_rmse_m;
    }
  } else {
    out.reason = "no candidate could be fitted";
  }
  out.gain_rel = out.rmse_before_m > 0 ? 1 - out.rmse_after_m / out.rmse_before_m : 0;
}

/// Discriminating shots between the two best fitted models (rivals when ambiguous).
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
  // Relative noise of the depths as measured, applied to the suggested shot's depth.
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
}

bool DiagnoseOptions::valid() const {
  try {
    validate();
    return true;
  } catch (const std::invalid_argument&) {
    return false;
  }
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
      "cross-validated RMSE and every other candidate by Delta BIC > {}; `ambiguous` when it "
      "beats the baseline but not a rival; otherwise `none`",
      options.baseline_margin_bic, options.rival_margin_bic);

  const ResistanceLaw& base = setup.law;
  std::vector<FreeConstant> baseline_constants{
      default_free_constant("static_Pa", base, setup.imitator),
      default_free_constant("inertial_B", base, setup.imitator)};

  // The depth noise: as given, or estimated from a depth-only baseline fit.
  std::vector<double> depth_sigma(n_depths, 1.0);
  if (data.observations.has_sigma) {
    for (std::size_t i = 0; i < n_depths; ++i) depth_sigma[i] = rows[i].sigma_m;
    double sum = 0;
    for (const double s : depth_sigma) sum += s;
    out.depth_sigma_m = sum / static_cast<double>(n_depths);
  }
  LeastSquaresOptions baseline_options;
  baseline_options.optimizer.global = GlobalMethod::direct_l;
  baseline_options.optimizer.global_evaluations = options.baseline_global_evaluations;
  baseline_options.optimizer.local_evaluations = options.local_evaluations;
  baseline_options.optimizer.local_xtol_rel = 1e-8;
  baseline_options.optimizer.seed = options.seed;

  if (!data.observations.has_sigma) {
    DiagnosisData depths_only;
    depths_only.observations = data.observations;
    const Engine engine(setup, depths_only, depth_sigma);
    const LeastSquaresReport r =
        fit_least_squares(problem_for(engine, nullptr, baseline_constants), baseline_options);
    out.depth_sigma_m = std::sqrt(r.chi2 / static_cast<double>(n_depths - 2));
    out.depth_sigma_estimated = true;
    if (!(out.depth_sigma_m > 0)) out.depth_sigma_m = 1e-6;  // an exact fit: tiny noise
    depth_sigma.assign(n_depths, out.depth_sigma_m);
  }
  const Engine engine(setup, data, depth_sigma);

  // Baseline.
  out.baseline.name = "none";
  out.baseline.report =
      fit_least_squares(problem_for(engine, nullptr, baseline_constants), baseline_options);
  out.baseline.fitted = true;
  score(out.baseline, n_depths);
  const std::vector<double> theta0 = out.baseline.report.optimization.values;
  out.residual_trends = baseline_trends(data, out.baseline);

  const FitContext ctx{setup, data, engine, baseline_constants, theta0, baseline_options, options};
  for (const auto& candidate : candidates) out.candidates.push_back(fit_candidate(ctx, *candidate));

  decide(out, options);
  if ((out.cause == "ambiguous" || options.suggest) && out.best >= 0)
    suggest_shots(setup, data, depth_sigma, candidates, options, out);
  return out;
}

}  // namespace soilpen
