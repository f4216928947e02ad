// `soilpen fit hydrostat|penetration|force`: a fit of model constants to data through the
// fitting core (include/soilpen/fitting/fit.hpp), its JSON record (constants with standard errors
// and intervals, correlation, RMSE, the data file's path and SHA-256, the model options, the
// command, version and time) written atomically, and a summary.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "common.hpp"
#include "fit.hpp"
#include "soilpen/body/imitator.hpp"
#include "soilpen/fitting/fit.hpp"
#include "soilpen/fitting/observations.hpp"
#include "soilpen/io/io.hpp"
#include "soilpen/soil/hydrostat.hpp"
#include "soilpen/soil/soil.hpp"
#include "soilpen/soil/soil_law.hpp"

#ifndef SOILPEN_VERSION
#define SOILPEN_VERSION "unknown"
#endif

namespace soilpen::cli {

using json = nlohmann::ordered_json;

namespace {

const char* target_name(FitTarget target) {
  switch (target) {
    case FitTarget::hydrostat:
      return "hydrostat";
    case FitTarget::penetration:
      return "penetration";
    case FitTarget::force:
      return "force";
  }
  return "?";
}

void validate(const FitDataArgs& args) {
  if (args.data_file.empty()) bad_option("--data", "a data file", "none");
  if (args.global_evaluations == 0 || args.global_evaluations < -1) {
    bad_option("--global-evals", "an evaluation budget > 0",
               fmt::format("{}", args.global_evaluations));
  }
  if (args.local_evaluations < -1) {
    bad_option("--local-evals", "an evaluation budget >= 0",
               fmt::format("{}", args.local_evaluations));
  }
  if (args.bootstrap < 0)
    bad_option("--bootstrap", "a number of resamples >= 0", fmt::format("{}", args.bootstrap));
  if (args.threads < 1 || args.threads > 256) {
    bad_option("--threads", "a thread count in 1..256", fmt::format("{}", args.threads));
  }
  if (args.target == FitTarget::force) {
    if (!std::isfinite(args.velocity_mps) || !(args.velocity_mps > 0)) {
      bad_option("--velocity", "the shot's impact velocity > 0 m/s",
                 fmt::format("{}", args.velocity_mps));
    }
    if (!std::isfinite(args.angle_deg) || !(args.angle_deg > 0 && args.angle_deg <= 90)) {
      bad_option("--angle", "the shot's impact angle in (0, 90] degrees",
                 fmt::format("{}", args.angle_deg));
    }
  }
  if (args.target != FitTarget::hydrostat && args.free.empty()) {
    bad_option("--free", "at least one constant to fit", "none");
  }
}

/// The files the fit reads, for refuse_overwriting_inputs.
std::vector<NamedFile> input_files(const FitDataArgs& args) {
  std::vector<NamedFile> inputs{{"--data", args.data_file}};
  if (args.target != FitTarget::hydrostat) {
    inputs.push_back({"--soil", soil_file_or_default(args.soil_file)});
    inputs.push_back({"--imitator", imitator_file_or_default(args.imitator_file)});
  }
  return inputs;
}

/// --free names with their default bounds, then the --bound overrides.
std::vector<FreeConstant> free_constants(const FitDataArgs& args, const ResistanceLaw& law,
                                         const Imitator& imitator) {
  std::vector<FreeConstant> constants;
  for (const std::string& name : args.free) {
    const auto& names = model_constant_names();
    if (std::find(names.begin(), names.end(), name) == names.end()) {
      bad_option("--free", "constants from static_Pa, inertial_B, linear_Pa_s_per_m, friction_soil",
                 "'" + name + "'");
    }
    for (const FreeConstant& c : constants) {
      if (c.name == name) bad_option("--free", "each constant once", "'" + name + "' twice");
    }
    constants.push_back(default_free_constant(name, law, imitator));
  }
  for (const std::string& bound : args.bounds) {
    const auto eq = bound.find('=');
    const auto colon = bound.find(':', eq == std::string::npos ? 0 : eq);
    if (eq == std::string::npos || colon == std::string::npos) {
      bad_option("--bound", "NAME=LOWER:UPPER", "'" + bound + "'");
    }
    const std::string name = bound.substr(0, eq);
    const auto it = std::find_if(constants.begin(), constants.end(),
                                 [&](const FreeConstant& c) { return c.name == name; });
    if (it == constants.end())
      bad_option("--bound", "a constant named in --free", "'" + name + "'");
    try {
      std::size_t used_lo = 0, used_hi = 0;
      const std::string lo_text = bound.substr(eq + 1, colon - eq - 1);
      const std::string hi_text = bound.substr(colon + 1);
      it->lower = std::stod(lo_text, &used_lo);
      it->upper = std::stod(hi_text, &used_hi);
      if (used_lo != lo_text.size() || used_hi != hi_text.size()) throw std::invalid_argument("");
    } catch (const std::exception&) {
      bad_option("--bound", "NAME=LOWER:UPPER with numbers", "'" + bound + "'");
    }
    if (!(std::isfinite(it->lower) && std::isfinite(it->upper) && it->lower < it->upper)) {
      bad_option("--bound", "finite bounds with LOWER < UPPER", "'" + bound + "'");
    }
    it->initial = std::clamp(it->initial, it->lower, it->upper);
  }
  return constants;
}

LeastSquaresOptions fit_options(const FitDataArgs& args) {
  LeastSquaresOptions options;
  OptimizerOptions& opt = options.optimizer;
  opt.global = parse_global_method(args.global);
  opt.local = parse_local_method(args.local);
  opt.seed = args.seed;
  if (args.target == FitTarget::hydrostat) {
    // As the soil law's own hydrostat fit (fit_hydrostat): cheap model, tight polish.
    opt.global_evaluations = 3000;
    opt.local_evaluations = 20000;
    opt.local_xtol_rel = 1e-12;
    opt.local_ftol_abs = 1e-20;
  } else {
    opt.global_evaluations = 120;
    opt.local_evaluations = 300;
    opt.local_xtol_rel = 1e-9;
  }
  if (args.global_evaluations > 0) opt.global_evaluations = args.global_evaluations;
  if (args.local_evaluations >= 0) opt.local_evaluations = args.local_evaluations;
  if (!opt.valid()) {
    bad_option("--local-evals", "a local budget > 0 when --global is none",
               fmt::format("{}", opt.local_evaluations));
  }
  options.bootstrap_samples = args.bootstrap;
  options.bootstrap_seed = args.seed;
  return options;
}

json constants_json(const LeastSquaresReport& report) {
  json out = json::array();
  for (const FittedConstant& c : report.constants) {
    json item = fitted_constant_json(c);
    item["ci_low"] = number_or_null(c.ci_low);
    item["ci_high"] = number_or_null(c.ci_high);
    item["lower_bound"] = c.lower_bound;
    item["upper_bound"] = c.upper_bound;
    item["at_bound"] = c.at_bound;
    if (report.bootstrap_samples > 0) {
      item["bootstrap_sd"] = c.bootstrap_sd;
      item["bootstrap_low"] = c.bootstrap_low;
      item["bootstrap_high"] = c.bootstrap_high;
    }
    out.push_back(std::move(item));
  }
  return out;
}

json matrix_json(const std::vector<std::vector<double>>& m) {
  json out = json::array();
  for (const auto& row : m) {
    json r = json::array();
    for (const double x : row) r.push_back(number_or_null(x));
    out.push_back(std::move(r));
  }
  return out;
}

json law_json(const ResistanceLaw& law) {
  return json{{"static_Pa", law.static_Pa},
              {"inertial_B", law.inertial_B},
              {"linear_Pa_s_per_m", law.linear_Pa_s_per_m},
              {"density_kg_m3", law.density_kg_m3}};
}

void print_summary(std::ostream& out, const json& record, const LeastSquaresReport& report,
                   const char* unit, const std::string& out_file) {
  out << fmt::format("soilpen fit {}: {}\n", record["kind"].get<std::string>(),
                     record["data"]["path"].get<std::string>());
  out << fmt::format("  data      {} rows, sha256 {}\n", report.n,
                     record["data"]["sha256"].get<std::string>());
  const json& opt = record["optimizer"];
  out << fmt::format(
      "  optimizer {} ({} evals, {}) then {} ({} evals, {}); seed {}\n",
      opt["global"].get<std::string>(), report.optimization.global_evaluations,
      report.optimization.global_result.empty() ? "-" : report.optimization.global_result,
      opt["local"].get<std::string>(), report.optimization.local_evaluations,
      report.optimization.local_result.empty() ? "-" : report.optimization.local_result,
      opt["seed"].get<std::uint32_t>());
  out << fmt::format("  fit       RMSE {:.6g} {}, chi2 {:.6g}, n = {}, p = {}, cond(J) {:.3g}\n\n",
                     report.rmse, unit, report.chi2, report.n, report.p, report.jacobian_condition);
  const bool boot = report.bootstrap_samples > 0;
  out << fmt::format("  {:<20} {:>13} {:>11} {:>27}", "constant", "value", "std error",
                     "95 % interval (Wald)");
  if (boot) out << fmt::format(" {:>27}", fmt::format("bootstrap ({})", report.bootstrap_samples));
  out << "\n";
  for (const FittedConstant& c : report.constants) {
    const std::string se =
        std::isfinite(c.standard_error) ? fmt::format("{:.4g}", c.standard_error) : "undefined";
    const std::string ci = std::isfinite(c.standard_error)
                               ? fmt::format("[{:.5g}, {:.5g}]", c.ci_low, c.ci_high)
                               : "not identifiable";
    out << fmt::format("  {:<20} {:>13.7g} {:>11} {:>27}", c.name, c.value, se, ci);
    if (boot)
      out << fmt::format(" {:>27}",
                         fmt::format("[{:.5g}, {:.5g}]", c.bootstrap_low, c.bootstrap_high));
    out << "\n";
  }
  if (report.p > 1) {
    out << "\n  correlation\n";
    for (int j = 0; j < report.p; ++j) {
      out << fmt::format("  {:<20}", report.constants[static_cast<std::size_t>(j)].name);
      for (int k = 0; k < report.p; ++k) {
        const double r =
            report.correlation[static_cast<std::size_t>(j)][static_cast<std::size_t>(k)];
        out << (std::isfinite(r) ? fmt::format(" {:>8.4f}", r) : fmt::format(" {:>8}", "-"));
      }
      out << "\n";
    }
  }
  if (!report.warnings.empty()) {
    out << "\n";
    for (const std::string& w : report.warnings) out << "  warning: " << w << "\n";
  }
  out << fmt::format("\nrecord: {}\n", out_file);
}

}  // namespace

std::string default_data_fit_file(FitTarget target, const std::string& data_file) {
  return (std::filesystem::path(default_fits_dir()) /
          fmt::format("{}_{}.json", target_name(target),
                      std::filesystem::path(data_file).stem().string()))
      .string();
}

namespace {

/// The record's opening keys: what it is, by which program and command, and its provenance.
json record_head(const FitDataArgs& args) {
  return json{{"kind", target_name(args.target)},
              {"soilpen_version", SOILPEN_VERSION},
              {"created_utc", utc_timestamp()},
              {"command", args.command_line},
              {"provenance", fmt::format("fitted by soilpen {} to the data file below; the "
                                         "constants are only as good as those data",
                                         SOILPEN_VERSION)}};
}

}  // namespace

void run_fit_data(const FitDataArgs& args, std::ostream& out) {
  validate(args);
  const std::string out_file =
      args.out_file.empty() ? default_data_fit_file(args.target, args.data_file) : args.out_file;
  check_output_file("--out", out_file);
  refuse_overwriting_inputs({{"--out", out_file}}, input_files(args));
  LeastSquaresOptions options = fit_options(args);

  json record = record_head(args);
  json data = input_json(args.data_file);
  LeastSquaresReport report;
  // A literal, not a std::string: GCC 12 warns falsely (-Wrestrict) on assigning "N".
  const char* unit = "";
  json model, result_extra;

  if (args.target == FitTarget::hydrostat) {
    // Compression test data: no Mat 14 limit on the number of points.
    const HydrostatCurve curve = read_hydrostat_csv(args.data_file, 100000);
    const LeastSquaresProblem problem = hydrostat_problem(curve);
    if (curve.pressure_Pa.size() <= problem.constants.size()) {
      throw InputError(args.data_file, 0, "",
                       fmt::format("more rows than the {} free constants, got {}",
                                   problem.constants.size(), curve.pressure_Pa.size()));
    }
    data["rows"] = curve.pressure_Pa.size();
    report = fit_least_squares(problem, options);
    unit = "Pa";
    const HydrostatLaw law = hydrostat_law_from(report.optimization.values);
    const double max_strain = -curve.ln_volume_ratio.back();
    model = json{{"law", "p = K0 e / (1 - e/e_lock)^m, e = -ln(V/V0)"},
                 {"sigma_Pa", problem.sigma.front()}};
    result_extra =
        json{{"hydrostat", json{{"initial_modulus_Pa", law.initial_modulus_Pa},
                                {"locking_strain", law.locking_strain},
                                {"exponent", law.exponent},
                                {"max_data_strain", max_strain},
                                {"modulus_at_max_data_Pa", law.tangent_modulus(max_strain)}}}};
    json residuals = json::array();
    for (std::size_t i = 0; i < report.residuals.size(); ++i)
      residuals.push_back(
          json{{"observed", curve.pressure_Pa[i]}, {"predicted", report.predicted[i]}});
    result_extra["residuals"] = std::move(residuals);
  } else {
    const std::string soil_file = soil_file_or_default(args.soil_file);
    const std::string imitator_file = imitator_file_or_default(args.imitator_file);
    const Soil soil = read_soil(soil_file);
    const Imitator imitator = read_imitator(imitator_file);
    const SoilLaw soil_law = derive_soil_law(soil);
    ForwardSetup setup{imitator, soil_law.law, TrajectoryOptions{}, args.threads};
    setup.trajectory.use_cap = args.use_cap;
    const auto stop = resolve_stop_velocity(args.stop_velocity_mps, args.data_file, soil_law.law);
    setup.trajectory.stop_velocity_mps = stop.mps;
    const std::vector<FreeConstant> constants = free_constants(args, soil_law.law, imitator);
    record["inputs"] =
        json{{"soil", input_json(soil_file)}, {"imitator", input_json(imitator_file)}};
    model = json{{"base_law", law_json(soil_law.law)},
                 {"base_law_source", soil_law.from_override ? "override" : "derived"},
                 {"friction_soil_base", imitator.friction_soil},
                 {"use_cap", args.use_cap && imitator.cap.has_value()},
                 {"stop_velocity_mps", setup.trajectory.stop_velocity_mps},
                 {"stop_velocity_source", stop.source},
                 {"t_max_s", setup.trajectory.t_max_s},
                 {"rel_tol", setup.trajectory.rel_tol}};
    LeastSquaresProblem problem;
    std::vector<int> lines;
    if (args.target == FitTarget::penetration) {
      const ObservationSet observations = read_observations(args.data_file);
      if (observations.rows.size() <= constants.size()) {
        throw InputError(args.data_file, 0, "",
                         fmt::format("more rows than the {} free constants, got {}",
                                     constants.size(), observations.rows.size()));
      }
      for (const Observation& o : observations.rows) lines.push_back(o.line);
      data["rows"] = observations.rows.size();
      data["sigma_from_file"] = observations.has_sigma;
      problem = penetration_problem(setup, observations, constants);
      unit = "m";
    } else {
      const ForceHistory history = read_force_history(args.data_file);
      if (history.force_N.size() <= constants.size()) {
        throw InputError(args.data_file, 0, "",
                         fmt::format("more rows than the {} free constants, got {}",
                                     constants.size(), history.force_N.size()));
      }
      data["rows"] = history.force_N.size();
      data["against"] = history.t_s.empty() ? "depth_m" : "t_s";
      data["cfc_filtered"] = args.filter_data && !history.t_s.empty();
      model["impact"] = json{{"velocity_mps", args.velocity_mps}, {"angle_deg", args.angle_deg}};
      model["cfc"] = setup.trajectory.filter.cfc;
      problem = force_problem(setup, history, {args.velocity_mps, args.angle_deg}, constants,
                              args.filter_data);
      unit = "N";
    }
    report = fit_least_squares(problem, options);
    ResistanceLaw law = soil_law.law;
    Imitator fitted = imitator;
    for (std::size_t j = 0; j < constants.size(); ++j)
      set_model_constant(constants[j].name, report.optimization.values[j], law, fitted);
    result_extra = json{{"law", law_json(law)}};
    if (std::find(args.free.begin(), args.free.end(), "friction_soil") != args.free.end())
      result_extra["friction_soil"] = fitted.friction_soil;
    if (args.target == FitTarget::penetration) {
      json residuals = json::array();
      for (std::size_t i = 0; i < report.residuals.size(); ++i) {
        residuals.push_back(json{{"line", lines[i]},
                                 {"observed_m", problem.observed[i]},
                                 {"predicted_m", report.predicted[i]}});
      }
      result_extra["residuals"] = std::move(residuals);
    }
  }

  record["data"] = std::move(data);
  record["model"] = std::move(model);
  record["optimizer"] = json{{"global", to_string(options.optimizer.global)},
                             {"local", to_string(options.optimizer.local)},
                             {"seed", options.optimizer.seed},
                             {"global_budget", options.optimizer.global_evaluations},
                             {"local_budget", options.optimizer.local_evaluations},
                             {"evaluations", report.optimization.evaluations},
                             {"global_result", report.optimization.global_result},
                             {"local_result", report.optimization.local_result},
                             {"objective", report.optimization.objective}};
  record["constants"] = constants_json(report);
  record["correlation"] = matrix_json(report.correlation);
  record["rmse"] = report.rmse;
  record["rmse_unit"] = unit;
  record["chi2"] = report.chi2;
  record["n"] = report.n;
  record["p"] = report.p;
  record["jacobian_condition"] = number_or_null(report.jacobian_condition);
  record["identifiable"] = report.identifiable;
  record["warnings"] = report.warnings;
  record["bootstrap"] =
      json{{"samples", report.bootstrap_samples}, {"seed", report.bootstrap_seed}};
  for (auto& [key, value] : result_extra.items()) record[key] = value;
  require_finite(record, "");
  write_file_atomically(out_file, record.dump(2) + "\n");

  if (args.format == Format::json) {
    out << record.dump(2) << "\n";
    return;
  }
  print_summary(out, record, report, unit, out_file);
}

void add_fit_data_targets(CLI::App& fit, const Invocation& invocation) {
  // One registration for the three data fits: they share their options.
  struct Command {
    FitDataArgs args;
    std::string format = "text";
    bool no_cap = false;
    bool no_filter = false;
  };
  const auto add_target = [&](FitTarget target, const char* name, const std::string& description,
                              const std::string& data_help) {
    const auto command = std::make_shared<Command>();
    command->args.target = target;
    CLI::App* sub = fit.add_subcommand(name, description);
    FitDataArgs& a = command->args;
    add_option(*sub, "--data", a.data_file, data_help)->required()->type_name("CSV");
    add_option(*sub, "--out", a.out_file,
               "Record to write, in an existing folder (default: <fits>/" + std::string(name) +
                   "_<data file stem>.json; <fits>: " + kDefaultFitsDirHelp + ")")
        ->type_name("FILE.json");
    if (target != FitTarget::hydrostat) {
      add_soil_option(*sub, a.soil_file);
      add_imitator_option(*sub, a.imitator_file);
      add_option(*sub, "--free", a.free,
                 "Constants to fit: static_Pa, inertial_B, linear_Pa_s_per_m, friction_soil")
          ->delimiter(',')
          ->capture_default_str()
          ->type_name("NAME[,NAME...]");
      add_option(*sub, "--bound", a.bounds,
                 "Bounds of a free constant, overriding the default (repeatable)")
          ->type_name("NAME=LO:HI");
      add_option(*sub, "--threads", a.threads, "Threads for the model's solves (1..256)")
          ->capture_default_str()
          ->type_name("T");
      sub->add_flag("--no-cap", command->no_cap, "The rigid nose alone (no cap)");
      sub->add_option("--stop-velocity", a.stop_velocity_mps,
                      "Speed at which the model's depth is taken, m/s (0: at rest; default: "
                      "the data file's `# stop_velocity_mps`, else 2.5)")
          ->type_name("V");
    }
    add_option(*sub, "--global", a.global, "Global stage: direct_l, crs2_lm, mlsl_lds or none")
        ->capture_default_str();
    add_option(*sub, "--local", a.local, "Local polish: bobyqa, cobyla, neldermead or sbplx")
        ->capture_default_str();
    add_option(*sub, "--global-evals", a.global_evaluations,
               "Evaluation budget of the global stage (default: the target's)")
        ->check(count_in(1, 100000000))
        ->type_name("N");
    add_option(*sub, "--local-evals", a.local_evaluations,
               "Evaluation budget of the local polish (default: the target's)")
        ->type_name("N");
    add_option(*sub, "--seed", a.seed, "Seed of the global stage and of the bootstrap")
        ->capture_default_str()
        ->type_name("N");
    add_option(*sub, "--bootstrap", a.bootstrap,
               "Bootstrap resamples (case resampling, warm-started refits; 0: none)")
        ->capture_default_str()
        ->type_name("N");
    add_format_option(*sub, command->format, {"text", "json"});
    if (target == FitTarget::force) {
      add_option(*sub, "--velocity", a.velocity_mps, "The shot's impact velocity, m/s")
          ->required()
          ->type_name("V");
      add_option(*sub, "--angle", a.angle_deg, "The shot's impact angle, degrees")
          ->required()
          ->type_name("DEG");
      sub->add_flag("--no-filter", command->no_filter,
                    "Compare the history unfiltered (it is already filtered)");
    }
    sub->callback([command, &invocation] {
      FitDataArgs& args = command->args;
      args.format = parse_format(command->format, "--format");
      args.use_cap = !command->no_cap;
      args.filter_data = !command->no_filter;
      args.command_line = invocation.command_line;
      run_fit_data(args, invocation.out);
    });
  };
  add_target(FitTarget::hydrostat, "hydrostat",
             "Fit the locking hydrostat p = K0 e / (1 - e/e_lock)^m to compression data.",
             "Compression data: ln_volume_ratio, pressure_MPa");
  add_target(FitTarget::penetration, "penetration",
             "Fit resistance-law constants (and optionally friction) to observed depths.",
             "Observations: velocity_mps, angle_deg, depth_m [, sigma_m, mass_kg, soil, ...]");
  add_target(FitTarget::force, "force",
             "Fit resistance-law constants to a contact-force history (t or depth, force), both "
             "filtered with the same CFC filter before comparison.",
             "Force history: t_s and/or depth_m, force_N [, sigma_N]");
}

}  // namespace soilpen::cli
