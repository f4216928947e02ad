// `soilpen diagnose`: what the model gets wrong in measured data (discrepancy.hpp).
#include "diagnose.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <ostream>

#include "common.hpp"
#include "soilpen/discrepancy.hpp"
#include "soilpen/imitator.hpp"
#include "soilpen/io.hpp"
#include "soilpen/soil.hpp"
#include "soilpen/soil_law.hpp"

namespace soilpen::cli {

using json = nlohmann::ordered_json;

namespace {

json candidate_json(const CandidateResult& c) {
  json j{{"name", c.name}, {"fitted", c.fitted}};
  if (!c.fitted) {
    j["failure"] = c.failure;
    return j;
  }
  j["k"] = c.k;
  j["rss"] = c.chi2;
  j["aicc"] = c.aicc;
  j["bic"] = c.bic;
  j["rmse_m"] = c.rmse_m;
  j["cv_rmse_m"] = c.cv_rmse_m;
  if (!c.size_name.empty()) {
    j["size"] = json{{"parameter", c.size_name},
                     {"estimate", c.size},
                     {"ci_low", number_or_null(c.size_low)},
                     {"ci_high", number_or_null(c.size_high)}};
  }
  json constants = json::array();
  for (const FittedConstant& f : c.report.constants) constants.push_back(fitted_constant_json(f));
  j["constants"] = std::move(constants);
  j["warnings"] = c.report.warnings;
  return j;
}

}  // namespace

void run_diagnose(const DiagnoseArgs& args, std::ostream& out) {
  if (args.data_file.empty()) bad_option("--data", "an observations CSV", "none");
  if (args.threads < 1 || args.threads > 256)
    bad_option("--threads", "a thread count in 1..256", fmt::format("{}", args.threads));
  DiagnoseOptions options;
  if (!args.candidates.empty()) options.candidates = args.candidates;
  options.suggest = args.suggest;
  options.seed = args.seed;
  for (const std::string& name : options.candidates) make_candidate(name);  // names checked

  const std::string soil_file = soil_file_or_default(args.soil_file);
  const std::string imitator_file = imitator_file_or_default(args.imitator_file);
  const Soil soil = read_soil(soil_file);
  const Imitator imitator = read_imitator(imitator_file);
  ObservationSet observations = read_observations(args.data_file);
  std::vector<ShotHistory> histories;
  for (const std::string& file : args.history_files) histories.push_back(read_shot_history(file));
  const DiagnosisData data = link_histories(std::move(observations), std::move(histories));
  // The rigid nose: the depth-dependent extensions act on the nose surface (discrepancy.hpp).
  ForwardSetup setup{imitator, derive_soil_law(soil).law, TrajectoryOptions{}, args.threads};
  setup.trajectory.use_cap = false;

  const Diagnosis d = diagnose(setup, data, options);

  json candidates = json::array();
  for (const CandidateResult& c : d.candidates) candidates.push_back(candidate_json(c));
  json trends = json::array();
  for (const ResidualTrend& t : d.residual_trends) {
    trends.push_back(json{{"covariate", t.covariate}, {"slope", t.slope}, {"p_value", t.p_value}});
  }
  json effect = nullptr;
  if (d.best >= 0 && d.cause != "none") {
    const CandidateResult& b = d.candidates[static_cast<std::size_t>(d.best)];
    effect = json{{"cause", b.name},
                  {"parameter", b.size_name},
                  {"estimate", b.size},
                  {"ci_low", number_or_null(b.size_low)},
                  {"ci_high", number_or_null(b.size_high)}};
  }
  json suggested = json::array();
  for (const SuggestedShot& s : d.suggested) {
    suggested.push_back(json{{"velocity_mps", s.velocity_mps},
                             {"angle_deg", s.angle_deg},
                             {"quantity", s.quantity},
                             {"separation_sigma", s.separation},
                             {"expected_delta_bic", s.expected_delta_bic}});
  }
  json record{{"data", input_json(args.data_file)},
              {"cause", d.cause},
              {"tied", d.tied},
              {"reason", d.reason},
              {"effect", effect},
              {"rmse_before_m", d.rmse_before_m},
              {"rmse_after_m", d.rmse_after_m},
              {"cv_rmse_before_m", d.cv_rmse_before_m},
              {"cv_rmse_after_m", d.cv_rmse_after_m},
              {"gain_rel", d.gain_rel},
              {"depth_sigma_m", d.depth_sigma_m},
              {"depth_sigma_estimated", d.depth_sigma_estimated},
              {"n_depths", d.n_depths},
              {"n_history_points", d.n_history_points},
              {"baseline", candidate_json(d.baseline)},
              {"candidates", std::move(candidates)},
              {"residual_trends", std::move(trends)},
              {"decision_rule", d.decision_rule},
              {"suggested_experiment", std::move(suggested)}};
  require_finite(record, "");
  if (args.format == Format::json) {
    out << record.dump(2) << "\n";
    return;
  }
  out << fmt::format("soilpen diagnose: {} ({} depths, {} history points)\n", args.data_file,
                     d.n_depths, d.n_history_points);
  out << fmt::format("  depth noise {:.4g} m ({})\n\n", d.depth_sigma_m,
                     d.depth_sigma_estimated ? "estimated from the baseline's residuals"
                                             : "from the file's sigma_m");
  out << fmt::format("  cause: {}{}\n", d.cause,
                     d.tied.empty() ? "" : " (" + fmt::format("{}", fmt::join(d.tied, ", ")) + ")");
  out << "  " << d.reason << "\n";
  if (!effect.is_null()) {
    out << fmt::format("  effect: {} = {:.5g} (95 % interval {:.5g} .. {:.5g})\n",
                       effect["parameter"].get<std::string>(), effect["estimate"].get<double>(),
                       d.candidates[static_cast<std::size_t>(d.best)].size_low,
                       d.candidates[static_cast<std::size_t>(d.best)].size_high);
  }
  out << fmt::format(
      "  RMSE {:.4g} -> {:.4g} m, cross-validated {:.4g} -> {:.4g} m (gain {:.1f} %)\n\n",
      d.rmse_before_m, d.rmse_after_m, d.cv_rmse_before_m, d.cv_rmse_after_m, 100 * d.gain_rel);
  out << fmt::format("  {:<18} {:>3} {:>12} {:>12} {:>12} {:>12}  {}\n", "candidate", "k", "chi2",
                     "AICc", "BIC", "cv RMSE m", "size");
  const auto row = [&](const CandidateResult& c) {
    if (!c.fitted) {
      out << fmt::format("  {:<18} not fitted: {}\n", c.name, c.failure);
      return;
    }
    out << fmt::format("  {:<18} {:>3} {:>12.5g} {:>12.5g} {:>12.5g} {:>12.5g}  {}\n", c.name, c.k,
                       c.chi2, c.aicc, c.bic, c.cv_rmse_m,
                       c.size_name.empty() ? "" : fmt::format("{} = {:.4g}", c.size_name, c.size));
  };
  row(d.baseline);
  for (const CandidateResult& c : d.candidates) row(c);
  out << "\n  residual trends (baseline, observed - predicted)\n";
  for (const ResidualTrend& t : d.residual_trends)
    out << fmt::format("    {:<20} slope {:>12.4g}  p = {:.3g}\n", t.covariate, t.slope, t.p_value);
  if (!d.suggested.empty()) {
    out << "\n  shots that would separate the rivals best\n";
    for (const SuggestedShot& s : d.suggested) {
      out << fmt::format(
          "    {:>5.4g} m/s at {:>4.4g} deg ({}): {:.2f} sigma apart, Delta BIC ~ {:.1f} per "
          "shot\n",
          s.velocity_mps, s.angle_deg, s.quantity, s.separation, s.expected_delta_bic);
    }
  }
  out << "\n  decision rule: " << d.decision_rule << "\n";
}

}  // namespace soilpen::cli
