// `soilpen diagnose`: what the model gets wrong in measured data (discrepancy.hpp).
#include "diagnose.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <CLI/CLI.hpp>
#include <algorithm>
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
#include "soilpen/io/io.hpp"
#include "soilpen/soil/soil.hpp"
#include "soilpen/soil/soil_law.hpp"

namespace soilpen::cli {

using json = nlohmann::ordered_json;

namespace {

json lack_of_fit_json(const LackOfFit& f) {
  json j{{"test", f.test},
         {"statistic", number_or_null(f.statistic)},
         {"dof", f.dof},
         {"p", number_or_null(f.p)}};
  if (f.test == "F") j["dof_pure_error"] = f.dof2;
  if (!f.note.empty()) j["note"] = f.note;
  return j;
}

json trends_json(const std::vector<ResidualTrend>& trends) {
  json out = json::array();
  for (const ResidualTrend& t : trends) {
    out.push_back(json{{"covariate", t.covariate},
                       {"slope", t.slope},
                       {"p_value", t.p_value},
                       {"p_holm", t.p_holm}});
  }
  return out;
}

json map_json(const DiscrepancyMap& m) {
  if (!m.fitted) return json{{"fitted", false}, {"note", m.note}};
  return json{{"fitted", true},
              {"quantity", "standardised baseline residual (observed - predicted) / sigma"},
              {"kernel", m.kernel},
              {"signal_sd", m.signal_sd},
              {"length_velocity_mps", m.length_velocity_mps},
              {"length_angle_deg", m.length_angle_deg},
              {"log_marginal_likelihood", m.log_marginal_likelihood},
              {"misfit", m.misfit},
              {"explained_fraction", m.explained_fraction},
              {"cause", m.cause.empty() ? json(nullptr) : json(m.cause)},
              {"cause_share", number_or_null(m.cause_share)},
              {"velocity_mps", m.grid_velocity_mps},
              {"angle_deg", m.grid_angle_deg},
              {"mean", m.mean}};
}

/// The planar model's depth over the straight model's, at one shot's conditions.
json depth_ratio_json(const DepthRatio& r) {
  return json{{"angle_deg", r.angle_deg},
              {"velocity_mps", r.velocity_mps},
              {"estimate", r.value},
              {"ci_low", number_or_null(r.low)},
              {"ci_high", number_or_null(r.high)}};
}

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
  if (c.depth_ratio.computed) j["depth_ratio"] = depth_ratio_json(c.depth_ratio);
  json constants = json::array();
  for (const FittedConstant& f : c.report.constants) constants.push_back(fitted_constant_json(f));
  j["constants"] = std::move(constants);
  j["warnings"] = c.report.warnings;
  j["lack_of_fit"] = lack_of_fit_json(c.lack_of_fit);
  j["adequate"] = c.adequate;
  j["structure"] = c.structure;
  j["residual_trends"] = trends_json(c.trends);
  return j;
}

/// `--power --design FILE`: per cause, the smallest size the campaign detects.
void run_power(const DiagnoseArgs& args, const ForwardSetup& setup, const DiagnoseOptions& options,
               std::ostream& out) {
  const CampaignDesign design = read_campaign_design(args.design_file);
  if (args.repeats < 1 || args.repeats > 1000)
    bad_option("--repeats", "1 to 1000 repeats per size", fmt::format("{}", args.repeats));
  // The oblique rotation is tried at the imitator's own centre of mass, which its file may
  // place outside the bounds the diagnosis fits it in.
  const std::vector<std::string>& tried = options.candidates;
  if (std::find(tried.begin(), tried.end(), "oblique_rotation") != tried.end()) {
    const std::unique_ptr<Candidate> oblique = make_candidate("oblique_rotation");
    const double own = default_power_sizes("oblique_rotation", setup).front();
    if (!oblique->effect_error({own}, setup).empty()) {
      const FreeConstant c = oblique->constants(DiagnosisData{}, setup).front();
      throw InputError(imitator_file_or_default(args.imitator_file), 0,
                       "centre_of_mass_from_tip_mm",
                       fmt::format("a centre of mass {:.6g} to {:.6g} mm from the tip (0.2 to 0.8 "
                                   "of length_mm) for the oblique_rotation power runs, got {:.6g}",
                                   1e3 * c.lower, 1e3 * c.upper, 1e3 * own));
    }
  }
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
  if (d.map.fitted) {
    MapPanel map;
    map.title =
        fmt::format("discrepancy map: GP mean of the baseline's residuals ({:.0f} % of the misfit)",
                    100 * d.map.explained_fraction);
    map.velocity = d.map.grid_velocity_mps;
    map.angle = d.map.grid_angle_deg;
    map.mean = d.map.mean;
    for (const Observation& o : rows) {
      map.shot_velocity.push_back(o.velocity_mps);
      map.shot_angle.push_back(o.angle_deg);
    }
    page.map = std::move(map);
  }
  write_residual_plot(plot, page, std::cerr);
}

/// The diagnosis record (JSON output, the text output's source).
json diagnosis_json(const DiagnoseArgs& args, const Diagnosis& d) {
  json candidates = json::array();
  for (const CandidateResult& c : d.candidates) candidates.push_back(candidate_json(c));
  json trends = trends_json(d.residual_trends);
  json effect = nullptr;
  if (d.best >= 0 && d.cause != "none") {
    const CandidateResult& b = d.candidates[static_cast<std::size_t>(d.best)];
    effect = json{{"cause", b.name},
                  {"parameter", b.size_name},
                  {"estimate", b.size},
                  {"ci_low", number_or_null(b.size_low)},
                  {"ci_high", number_or_null(b.size_high)}};
    if (b.depth_ratio.computed) effect["depth_ratio"] = depth_ratio_json(b.depth_ratio);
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
  record["closest"] = d.closest.empty()
                          ? json(nullptr)
                          : json{{"cause", d.closest}, {"delta_bic", d.closest_delta_bic}};
  record["structure"] = d.structure;
  const NoiseModel& nm = d.noise_model;
  record["noise_model"] = json{{"source", nm.source},
                               {"abs_m", number_or_null(nm.abs_m)},
                               {"rel", number_or_null(nm.rel)},
                               {"replicate_groups", nm.groups},
                               {"pure_error_dof", nm.pure_error_dof},
                               {"note", nm.note}};
  record["notes"] = d.notes;
  record["discrepancy_map"] = map_json(d.map);
  return record;
}

void print_diagnosis(std::ostream& out, const DiagnoseArgs& args, const Diagnosis& d,
                     const json& record) {
  out << fmt::format("soilpen diagnose: {} ({} depths, {} history points)\n", args.data_file,
                     d.n_depths, d.n_history_points);
  out << fmt::format("  stop velocity {} m/s{} ({})\n", record["stop_velocity_mps"].get<double>(),
                     record["stop_velocity_mps"].get<double>() == 0 ? ", depths at rest" : "",
                     record["stop_velocity_source"].get<std::string>());
  out << fmt::format("  depth noise {:.4g} m (mean): {}\n", d.depth_sigma_m, d.noise_model.note);
  for (const std::string& note : d.notes) out << "  note: " << note << "\n";
  out << "\n";
  out << fmt::format("  cause: {}{}\n", d.cause,
                     d.tied.empty() ? "" : " (" + fmt::format("{}", fmt::join(d.tied, ", ")) + ")");
  out << "  " << d.reason << "\n";
  if (!d.closest.empty()) {
    out << fmt::format("  closest: {} (Delta BIC {:.2f}); structure left in: {}\n", d.closest,
                       d.closest_delta_bic,
                       d.structure.empty() ? std::string("(lack of fit only)")
                                           : fmt::format("{}", fmt::join(d.structure, ", ")));
  }
  if (d.map.fitted) {
    out << fmt::format(
        "  discrepancy map: a smooth correction over (velocity, angle) explains "
        "{:.0f} % of the misfit",
        100 * d.map.explained_fraction);
    if (!d.map.cause.empty() && std::isfinite(d.map.cause_share))
      out << fmt::format("; {} recovers {:.0f} % of that", d.map.cause, 100 * d.map.cause_share);
    out << "\n";
  }
  if (!record["effect"].is_null()) {
    out << fmt::format("  effect: {} = {:.5g} (95 % interval {:.5g} .. {:.5g})\n",
                       record["effect"]["parameter"].get<std::string>(),
                       record["effect"]["estimate"].get<double>(),
                       d.candidates[static_cast<std::size_t>(d.best)].size_low,
                       d.candidates[static_cast<std::size_t>(d.best)].size_high);
    const DepthRatio& r = d.candidates[static_cast<std::size_t>(d.best)].depth_ratio;
    if (r.computed) {
      out << fmt::format(
          "  depth planar / straight at {:g} deg, {:.4g} m/s: {:.4g} (95 % interval {:.4g} .. "
          "{:.4g})\n",
          r.angle_deg, r.velocity_mps, r.value, r.low, r.high);
    }
  }
  out << fmt::format(
      "  RMSE {:.4g} -> {:.4g} m, cross-validated {:.4g} -> {:.4g} m (gain {:.1f} %)\n\n",
      d.rmse_before_m, d.rmse_after_m, d.cv_rmse_before_m, d.cv_rmse_after_m, 100 * d.gain_rel);
  out << fmt::format("  {:<18} {:>3} {:>12} {:>12} {:>12} {:>12} {:>9} {:>4}  {}\n", "candidate",
                     "k", "chi2", "AICc", "BIC", "cv RMSE m", "fit p", "ok", "size");
  const auto row = [&](const CandidateResult& c) {
    if (!c.fitted) {
      out << fmt::format("  {:<18} not fitted: {}\n", c.name, c.failure);
      return;
    }
    out << fmt::format("  {:<18} {:>3} {:>12.5g} {:>12.5g} {:>12.5g} {:>12.5g} {:>9} {:>4}  {}\n",
                       c.name, c.k, c.chi2, c.aicc, c.bic, c.cv_rmse_m,
                       c.lack_of_fit.tested() ? fmt::format("{:.2g}", c.lack_of_fit.p) : "-",
                       c.adequate ? "yes" : "no",
                       c.size_name.empty() ? "" : fmt::format("{} = {:.4g}", c.size_name, c.size));
  };
  row(d.baseline);
  for (const CandidateResult& c : d.candidates) row(c);
  out << "\n  residual trends (baseline, observed - predicted)\n";
  for (const ResidualTrend& t : d.residual_trends)
    out << fmt::format("    {:<20} slope {:>12.4g}  p = {:.3g} (Holm {:.3g})\n", t.covariate,
                       t.slope, t.p_value, t.p_holm);
  if (!d.suggested.empty()) {
    out << "\n  shots that would separate the rivals best\n";
    for (const SuggestedShot& s : d.suggested) {
      out << fmt::format(
          "    {:>5.4g} m/s at {:>4.4g} deg ({}): {:.2f} sigma apart, Delta BIC ~ {:.1f} per "
          "shot\n",
          s.velocity_mps, s.angle_deg, s.quantity, s.separation, s.expected_delta_bic);
    }
  }
  if (record.contains("confirm")) {
    const json& c = record["confirm"];
    out << fmt::format(
        "\n  confirm: {} data sets from the runner-up ({}) fit: '{}' given in {} "
        "(rate {:.2f})\n",
        c["runs"].get<int>(), c["runner_up"].get<std::string>(), c["answer"].get<std::string>(),
        c["same_answer"].get<int>(), c["error_rate"].get<double>());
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
  // A history given twice (under any spelling or link) would count its points twice.
  for (std::size_t i = 0; i < args.history_files.size(); ++i)
    for (std::size_t k = 0; k < i; ++k)
      if (args.history_files[k] == args.history_files[i] ||
          same_file(args.history_files[k], args.history_files[i]))
        bad_option("--history", "each history file once",
                   fmt::format("'{}' again (also given as '{}')", args.history_files[i],
                               args.history_files[k]));
  if (!(args.t_max_s > 0 && std::isfinite(args.t_max_s)))
    bad_option("--t-max", "a time > 0 in s", fmt::format("{}", args.t_max_s));
  DiagnoseOptions options;
  if (!args.candidates.empty()) options.candidates = args.candidates;
  options.suggest = args.suggest;
  options.seed = args.seed;
  options.noise_abs_m = args.noise_abs_m;
  options.noise_rel = args.noise_rel;
  if (!std::isnan(args.noise_abs_m) && !(std::isfinite(args.noise_abs_m) && args.noise_abs_m >= 0))
    bad_option("--noise-abs-m", "an absolute depth noise >= 0 in m",
               fmt::format("{}", args.noise_abs_m));
  if (!std::isnan(args.noise_rel) &&
      !(std::isfinite(args.noise_rel) && args.noise_rel >= 0 && args.noise_rel < 1))
    bad_option("--noise-rel", "a relative depth noise in [0, 1)",
               fmt::format("{}", args.noise_rel));
  if ((!std::isnan(args.noise_abs_m) || !std::isnan(args.noise_rel)) &&
      !(args.noise_abs_m > 0 || args.noise_rel > 0))
    bad_option("--noise-abs-m/--noise-rel", "a noise model with a part > 0", "0");
  if (args.confirm < 0 || args.confirm > 10000)
    bad_option("--confirm", "0 to 10000 bootstrap runs", fmt::format("{}", args.confirm));
  if (args.confirm > 0 && args.power)
    bad_option("--confirm", "a bootstrap of a diagnosis, not of --power",
               fmt::format("{}", args.confirm));
  for (const std::string& name : options.candidates) make_candidate(name);  // names checked
  std::optional<PlotTarget> plot;
  if (!args.plot_file.empty()) {
    if (args.power) bad_option("--plot", "a plot of a diagnosis, not of --power", args.plot_file);
    plot = prepare_plot(args.plot_file);
  }

  const std::string soil_file = soil_file_or_default(args.soil_file);
  const std::string imitator_file = imitator_file_or_default(args.imitator_file);
  std::vector<NamedFile> inputs{{"--data", args.data_file},
                                {"--design", args.design_file},
                                {"--soil", soil_file},
                                {"--imitator", imitator_file}};
  for (const std::string& file : args.history_files) inputs.push_back({"--history", file});
  refuse_overwriting_inputs({{"--plot", args.plot_file}}, inputs);
  const Soil soil = read_soil(soil_file);
  const Imitator imitator = read_imitator(imitator_file);
  // The rigid nose: the depth-dependent extensions act on the nose surface (discrepancy.hpp).
  ForwardSetup setup{imitator,
                     law_with_overrides(derive_soil_law(soil).law, args.static_Pa, args.inertial_B,
                                        args.linear_Pa_s_per_m),
                     TrajectoryOptions{}, args.threads};
  setup.trajectory.use_cap = false;
  setup.trajectory.t_max_s = args.t_max_s;
  const StopVelocity stop =
      resolve_stop_velocity(args.stop_velocity_mps, args.power ? "" : args.data_file, setup.law);
  setup.trajectory.stop_velocity_mps = stop.mps;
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
  json record = diagnosis_json(args, d);
  record["stop_velocity_mps"] = stop.mps;
  record["stop_velocity_source"] = stop.source;
  if (args.confirm > 0) {
    const Confirmation c = confirm_choice(setup, data, d, args.confirm, args.confirm_seed, options);
    record["confirm"] = json{{"runs", c.runs},
                             {"seed", c.seed},
                             {"answer", c.answer},
                             {"runner_up", c.runner_up},
                             {"same_answer", c.same_answer},
                             {"error_rate", c.error_rate},
                             {"answers", c.answers}};
  }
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
      "each candidate cause, rank them (AICc, BIC, cross-validated RMSE), test each for lack of "
      "fit and name the cause, `ambiguous`, `unexplained` or `none`.");
  add_option(*sub, "--data", a.data_file, "Observations CSV (not with --power)")->type_name("CSV");
  add_option(*sub, "--history", a.history_files,
             "Shot history CSVs (shot, depth_m/force_N/sigma_N or t_s/velocity_mps/"
             "sigma_mps or t_s/deceleration_mps2/sigma_mps2)")
      ->type_name("CSV ...");
  add_option(*sub, "--candidates", a.candidates,
             "Causes to try (default all: overburden, rate, oblique_rotation, "
             "surface_layer, moisture_cohesion, datum_offset)")
      ->delimiter(',')
      ->type_name("NAME[,NAME...]");
  add_soil_option(*sub, a.soil_file);
  add_imitator_option(*sub, a.imitator_file);
  sub->add_flag("--suggest", a.suggest,
                "Suggest discriminating shots even when the answer is not ambiguous");
  add_option(*sub, "--threads", a.threads, "Threads for the solves")->capture_default_str();
  add_option(*sub, "--seed", a.seed, "Seed of the baseline's global stage")->capture_default_str();
  add_format_option(*sub, command->format, {"text", "json"});
  add_option(*sub, "--static-Pa", a.static_Pa, "Start of R replacing the soil's");
  add_option(*sub, "--inertial-B", a.inertial_B, "Start of B replacing the soil's");
  add_option(*sub, "--linear-Pa-s-per-m", a.linear_Pa_s_per_m,
             "Law constant C (held) replacing the soil's");
  add_option(*sub, "--t-max", a.t_max_s, "Bound on the physical time in s (> 0)")
      ->capture_default_str();
  add_option(*sub, "--plot", a.plot_file,
             "Draw the depth residuals before and after against each covariate")
      ->type_name("FILE.svg|png");
  sub->add_flag("--power", a.power,
                "Power analysis of a planned campaign (--design): per cause the smallest "
                "size named in 9 of 10 repeats");
  add_option(*sub, "--design", a.design_file, "Campaign design TOML for --power")
      ->type_name("TOML");
  add_option(*sub, "--repeats", a.repeats, "Repeats per size for --power")
      ->check(count_in(1, 1000000))
      ->capture_default_str();
  add_option(*sub, "--noise-abs-m", a.noise_abs_m,
             "Depth noise model, absolute part a in m: sigma^2 = a^2 + (b depth)^2 "
             "(default: the file's sigma_m, else from the replicates)")
      ->type_name("A");
  add_option(*sub, "--noise-rel", a.noise_rel, "Depth noise model, relative part b")
      ->type_name("B");
  add_option(*sub, "--stop-velocity", a.stop_velocity_mps,
             "Speed at which the model's depth is taken, m/s (0: at rest; default: the data "
             "file's `# stop_velocity_mps`, else 2.5)")
      ->type_name("V");
  add_option(*sub, "--confirm", a.confirm,
             "Parametric bootstrap of the answer: N data sets from the runner-up's fit, "
             "diagnosed again (how often this answer comes anyway)")
      ->type_name("N");
  add_option(*sub, "--confirm-seed", a.confirm_seed, "Seed of --confirm")->capture_default_str();
  sub->callback([command, &invocation] {
    command->args.format = parse_format(command->format, "--format");
    command->args.command_line = invocation.command_line;
    run_diagnose(command->args, invocation.out);
  });
}

}  // namespace soilpen::cli
