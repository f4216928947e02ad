// `soilpen diagnose`: what the model gets wrong in measured data (discrepancy.hpp).
#include "diagnose.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <functional>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <utility>

#include "common.hpp"
#include "plot.hpp"
#include "soilpen/body/imitator.hpp"
#include "soilpen/diagnosis/discrepancy.hpp"
#include "soilpen/errors.hpp"
#include "soilpen/soil/soil.hpp"
#include "soilpen/soil/soil_law.hpp"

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

/// `--power --design FILE`: per cause, the smallest size the campaign detects.
void run_power(const DiagnoseArgs& args, const ForwardSetup& setup, const DiagnoseOptions& options,
               std::ostream& out) {
  const CampaignDesign design = read_campaign_design(args.design_file);
  if (args.repeats < 1 || args.repeats > 1000)
    bad_option("--repeats", "1 to 1000 repeats per size", fmt::format("{}", args.repeats));
  const bool progress = args.format == Format::text;
  const std::vector<PowerResult> results = power_analysis(
      setup, design, options.candidates, args.repeats, options,
      [&](const std::string& cause, double size, int tried, const std::string& answer) {
        if (progress) {
          std::cerr << fmt::format("soilpen diagnose --power: {} at {:g}, repeat {}: {}\n", cause,
                                   size, tried, answer);
        }
      });
  json causes = json::array();
  for (const PowerResult& r : results) {
    json sizes = json::array();
    for (std::size_t i = 0; i < r.sizes.size(); ++i) {
      sizes.push_back(json{{"size", r.sizes[i]}, {"named", r.named[i]}, {"tried", r.tried[i]}});
    }
    causes.push_back(json{{"cause", r.cause},
                          {"size_name", r.size_name},
                          {"smallest_detected", number_or_null(r.smallest_detected)},
                          {"needed", r.needed},
                          {"repeats", r.repeats},
                          {"sizes", std::move(sizes)}});
  }
  const json record{{"design", input_json(args.design_file)},
                    {"shots", design.shots.velocities_mps.size() * design.shots.angles_deg.size() *
                                  static_cast<std::size_t>(design.shots.replicates)},
                    {"depth_noise_rel", design.noise.relative},
                    {"depth_noise_abs_m", design.noise.absolute_m},
                    {"histories", design.histories.enabled},
                    {"seed", design.noise.seed},
                    {"rule",
                     "a size is detected when the cause is named in 9 of 10 repeats "
                     "(scaled); sizes run in increasing order up to the first detected"},
                    {"causes", std::move(causes)}};
  if (args.format == Format::json) {
    out << record.dump(2) << "\n";
    return;
  }
  out << fmt::format("soilpen diagnose --power: {} ({} shots, depth noise {} rel + {} m{})\n",
                     args.design_file, record["shots"].get<std::size_t>(), design.noise.relative,
                     design.noise.absolute_m, design.histories.enabled ? ", with histories" : "");
  out << fmt::format("  {:<18} {:<32} {:>16}  sizes tried (named/run)\n", "cause", "size",
                     "smallest found");
  for (const PowerResult& r : results) {
    std::string tried;
    for (std::size_t i = 0; i < r.sizes.size(); ++i)
      tried += fmt::format("{}{:g} ({}/{})", i ? ", " : "", r.sizes[i], r.named[i], r.tried[i]);
    out << fmt::format("  {:<18} {:<32} {:>16}  {}\n", r.cause, r.size_name,
                       std::isnan(r.smallest_detected) ? std::string("not found")
                                                       : fmt::format("{:g}", r.smallest_detected),
                       tried);
  }
  out << "  rule: " << record["rule"].get<std::string>() << "\n";
}

/// The residuals before and after against each covariate, drawn to `plot`.
void draw_residuals(const PlotTarget& plot, const DiagnoseArgs& args, const DiagnosisData& data,
                    const Diagnosis& d) {
  ResidualPage page;
  page.title = fmt::format("soilpen diagnose: {} - cause {}", args.data_file, d.cause);
  page.command_line = args.command_line;
  const CandidateResult* after =
      d.best >= 0 ? &d.candidates[static_cast<std::size_t>(d.best)] : &d.baseline;
  page.after_label = d.best >= 0 ? "with " + after->name : "baseline";
  const auto& rows = data.observations.rows;
  std::vector<std::pair<std::string, std::function<double(std::size_t)>>> covariates{
      {"impact velocity (m/s)", [&](std::size_t i) { return rows[i].velocity_mps; }},
      {"impact angle (deg)", [&](std::size_t i) { return rows[i].angle_deg; }},
      {"predicted depth, baseline (m)",
       [&](std::size_t i) { return d.baseline.report.predicted[i]; }}};
  for (const std::string& name : data.observations.covariate_names) {
    covariates.emplace_back(name,
                            [&rows, name](std::size_t i) { return rows[i].covariates.at(name); });
  }
  for (const auto& [name, x] : covariates) {
    ResidualPanel panel;
    panel.covariate = name;
    for (std::size_t i = 0; i < rows.size(); ++i) {
      panel.x.push_back(x(i));
      panel.before.push_back(-d.baseline.report.residuals[i]);
      panel.after.push_back(-after->report.residuals[i]);
    }
    page.panels.push_back(std::move(panel));
  }
  write_residual_plot(plot, page, std::cerr);
}

/// The diagnosis record (JSON output, the text output's source).
json diagnosis_json(const DiagnoseArgs& args, const Diagnosis& d) {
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
  return record;
}

void print_diagnosis(std::ostream& out, const DiagnoseArgs& args, const Diagnosis& d,
                     const json& record) {
  out << fmt::format("soilpen diagnose: {} ({} depths, {} history points)\n", args.data_file,
                     d.n_depths, d.n_history_points);
  out << fmt::format("  depth noise {:.4g} m ({})\n\n", d.depth_sigma_m,
                     d.depth_sigma_estimated ? "estimated from the baseline's residuals"
                                             : "from the file's sigma_m");
  out << fmt::format("  cause: {}{}\n", d.cause,
                     d.tied.empty() ? "" : " (" + fmt::format("{}", fmt::join(d.tied, ", ")) + ")");
  out << "  " << d.reason << "\n";
  if (!record["effect"].is_null()) {
    out << fmt::format("  effect: {} = {:.5g} (95 % interval {:.5g} .. {:.5g})\n",
                       record["effect"]["parameter"].get<std::string>(),
                       record["effect"]["estimate"].get<double>(),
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

}  // namespace

void run_diagnose(const DiagnoseArgs& args, std::ostream& out) {
  if (args.power) {
    if (args.design_file.empty())
      bad_option("--design", "a campaign design TOML with --power", "none");
    if (!args.data_file.empty())
      bad_option("--data", "no data with --power (it generates its own)", args.data_file);
  } else if (args.data_file.empty()) {
    bad_option("--data", "an observations CSV", "none");
  }
  if (args.threads < 1 || args.threads > 256)
    bad_option("--threads", "a thread count in 1..256", fmt::format("{}", args.threads));
  if (!(args.t_max_s > 0 && std::isfinite(args.t_max_s)))
    bad_option("--t-max", "a time > 0 in s", fmt::format("{}", args.t_max_s));
  DiagnoseOptions options;
  if (!args.candidates.empty()) options.candidates = args.candidates;
  options.suggest = args.suggest;
  options.seed = args.seed;
  for (const std::string& name : options.candidates) make_candidate(name);  // names checked
  std::optional<PlotTarget> plot;
  if (!args.plot_file.empty()) {
    if (args.power) bad_option("--plot", "a plot of a diagnosis, not of --power", args.plot_file);
    plot = prepare_plot(args.plot_file);
  }

  const std::string soil_file = soil_file_or_default(args.soil_file);
  const std::string imitator_file = imitator_file_or_default(args.imitator_file);
  const Soil soil = read_soil(soil_file);
  const Imitator imitator = read_imitator(imitator_file);
  // The rigid nose: the depth-dependent extensions act on the nose surface (discrepancy.hpp).
  ForwardSetup setup{imitator,
                     law_with_overrides(derive_soil_law(soil).law, args.static_Pa, args.inertial_B,
                                        args.linear_Pa_s_per_m),
                     TrajectoryOptions{}, args.threads};
  setup.trajectory.use_cap = false;
  setup.trajectory.t_max_s = args.t_max_s;
  if (args.power) {
    run_power(args, setup, options, out);
    return;
  }
  ObservationSet observations = read_observations(args.data_file);
  std::vector<ShotHistory> histories;
  for (const std::string& file : args.history_files) histories.push_back(read_shot_history(file));
  const DiagnosisData data = link_histories(std::move(observations), std::move(histories));

  const Diagnosis d = diagnose(setup, data, options);
  if (plot) draw_residuals(*plot, args, data, d);
  const json record = diagnosis_json(args, d);
  require_finite(record, "");
  if (args.format == Format::json) {
    out << record.dump(2) << "\n";
    return;
  }
  print_diagnosis(out, args, d, record);
}

void add_diagnose(CLI::App& app, const Invocation& invocation) {
  struct Command {
    DiagnoseArgs args;
    std::string format = "text";
  };
  const auto command = std::make_shared<Command>();
  DiagnoseArgs& a = command->args;
  CLI::App* sub = app.add_subcommand(
      "diagnose",
      "What the model gets wrong in measured data: fit the baseline, test the residuals, fit "
      "each candidate cause, rank them (AICc, BIC, cross-validated RMSE) and name the cause, "
      "`ambiguous` or `none`.");
  sub->add_option("--data", a.data_file, "Observations CSV (not with --power)")->type_name("CSV");
  sub->add_option("--history", a.history_files,
                  "Shot history CSVs (shot, depth_m/force_N/sigma_N or t_s/velocity_mps/"
                  "sigma_mps or t_s/deceleration_mps2/sigma_mps2)")
      ->type_name("CSV ...");
  sub->add_option("--candidates", a.candidates,
                  "Causes to try (default all: overburden, rate, oblique_rotation, "
                  "surface_layer, moisture_cohesion, datum_offset)")
      ->delimiter(',')
      ->type_name("NAME[,NAME...]");
  add_soil_option(*sub, a.soil_file);
  add_imitator_option(*sub, a.imitator_file);
  sub->add_flag("--suggest", a.suggest,
                "Suggest discriminating shots even when the answer is not ambiguous");
  sub->add_option("--threads", a.threads, "Threads for the solves")->capture_default_str();
  sub->add_option("--seed", a.seed, "Seed of the baseline's global stage")->capture_default_str();
  add_format_option(*sub, command->format, {"text", "json"});
  sub->add_option("--static-Pa", a.static_Pa, "Start of R replacing the soil's");
  sub->add_option("--inertial-B", a.inertial_B, "Start of B replacing the soil's");
  sub->add_option("--linear-Pa-s-per-m", a.linear_Pa_s_per_m,
                  "Law constant C (held) replacing the soil's");
  sub->add_option("--t-max", a.t_max_s, "Bound on the physical time in s (> 0)")
      ->capture_default_str();
  sub->add_option("--plot", a.plot_file,
                  "Draw the depth residuals before and after against each covariate")
      ->type_name("FILE.svg|png");
  sub->add_flag("--power", a.power,
                "Power analysis of a planned campaign (--design): per cause the smallest "
                "size named in 9 of 10 repeats");
  sub->add_option("--design", a.design_file, "Campaign design TOML for --power")->type_name("TOML");
  sub->add_option("--repeats", a.repeats, "Repeats per size for --power")->capture_default_str();
  sub->callback([command, &invocation] {
    command->args.format = parse_format(command->format, "--format");
    command->args.command_line = invocation.command_line;
    run_diagnose(command->args, invocation.out);
  });
}

}  // namespace soilpen::cli
