// soilpen: the command line. It parses (CLI11), calls the subcommand, and maps errors to exit
// codes: 0 success, 2 bad input (parse errors, soilpen::InputError, std::invalid_argument),
// 1 numerical failure (soilpen::NumericalError) or any other error. Errors go to stderr,
// prefixed "soilpen: error: ".
#include <CLI/CLI.hpp>
#include <algorithm>
#include <exception>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "diagnose.hpp"
#include "fit.hpp"
#include "generate.hpp"
#include "plot.hpp"
#include "reliability.hpp"
#include "soilpen/errors.hpp"
#include "table.hpp"
#include "young.hpp"

#ifndef SOILPEN_VERSION
#define SOILPEN_VERSION "unknown"
#endif

namespace {

constexpr int kExitBadInput = 2;
constexpr int kExitFailure = 1;

/// The command line as typed, for provenance; arguments with shell-special characters quoted.
std::string command_line(int argc, char** argv) {
  std::string line;
  for (int i = 0; i < argc; ++i) {
    std::string arg = i == 0 ? std::string("soilpen") : std::string(argv[i]);
    const bool plain =
        !arg.empty() && arg.find_first_of(" \t\n'\"\\$`*?[]{}()<>|&;#~") == std::string::npos;
    if (!plain) {
      std::string quoted = "'";
      for (const char c : arg) {
        if (c == '\'') {
          quoted += "'\\''";
        } else if (c == '\n') {
          quoted += ' ';
        } else {
          quoted += c;
        }
      }
      arg = quoted + "'";
    }
    if (i > 0) line += ' ';
    line += arg;
  }
  return line;
}

int report(const char* message, int code) {
  std::cerr << "soilpen: error: " << message << "\n";
  return code;
}

// The options several subcommands share, defined once.
void add_soil_option(CLI::App* app, std::string& file) {
  app->add_option("--soil", file, "Soil TOML (default: <data>/soils/dry_loose_sand.toml)")
      ->type_name("FILE");
}

void add_imitator_option(CLI::App* app, std::string& file, const std::string& what = "") {
  app->add_option("--imitator", file,
                  "Imitator TOML" + what + " (default: <data>/imitators/trainer.toml)")
      ->type_name("FILE");
}

void add_format_option(CLI::App* app, std::string& format, std::vector<std::string> formats) {
  app->add_option("--format", format, "Output format")
      ->check(CLI::IsMember(std::move(formats)))
      ->capture_default_str();
}

}  // namespace

int main(int argc, char** argv) {
  using soilpen::cli::Format;

  CLI::App app{
      "soilpen: fast reduced-order model of a mortar-shaped training round (mine imitator) "
      "penetrating soil.",
      "soilpen"};
  app.set_version_flag("--version", std::string("soilpen ") + SOILPEN_VERSION);
  app.failure_message([](const CLI::App*, const CLI::Error& e) {
    return std::string("soilpen: error: ") + e.what() + "\nRun with --help for more information.\n";
  });
  // At most one subcommand; "none" is reported after parsing, so that an unknown subcommand
  // is named ("arguments were not expected: ...") rather than hidden behind "required".
  app.require_subcommand(0, 1);

  // ---- simulate --------------------------------------------------------------------------
  soilpen::cli::SimulateArgs sim_args;
  std::string sim_format = "text";
  CLI::App* simulate = app.add_subcommand(
      "simulate",
      "Penetration of the imitator into soil at given impact velocities and angle (1-D "
      "baseline, or the planar 3-DOF model with --model planar): depth, path, time, forces, "
      "energy balance.");
  simulate
      ->add_option("--velocity", sim_args.velocities_mps,
                   "Impact velocity in m/s (> 0); a comma-separated list solves each")
      ->required()
      ->delimiter(',')
      ->type_name("V[,V...]");
  simulate
      ->add_option("--angle", sim_args.angle_deg,
                   "Impact angle to the horizontal in degrees, in (0, 90]")
      ->required()
      ->type_name("DEG");
  add_soil_option(simulate, sim_args.soil_file);
  add_imitator_option(simulate, sim_args.imitator_file);
  simulate
      ->add_option("--stop-velocity", sim_args.stop_velocity_mps,
                   "Stop when the body slows to this speed in m/s (>= 0; 0 only for a soil with "
                   "static strength)")
      ->capture_default_str()
      ->type_name("V");
  simulate->add_option("--t-max", sim_args.t_max_s, "Bound on the physical time in s (> 0)")
      ->capture_default_str()
      ->type_name("S");
  simulate
      ->add_option("--history", sim_args.history_file,
                   "Write the time history (t, path, depth, v, a, force raw and CFC-filtered, "
                   "cap force, crush and energy) to this CSV; single velocity only")
      ->type_name("FILE.csv");
  std::string sim_plot;
  simulate
      ->add_option("--plot", sim_plot,
                   "Draw with gnuplot, one curve per velocity: contact force on the cap (raw and "
                   "CFC-filtered) and cap energy vs depth, velocity and depth vs time; the "
                   "extension picks SVG or PNG")
      ->type_name("FILE.svg|png");
  bool sim_no_cap = false;
  simulate->add_flag("--no-cap", sim_no_cap,
                     "Ignore the imitator's detonator cap ([cap] table): the rigid nose alone, "
                     "no cap outputs");
  simulate
      ->add_option("--fit", sim_args.fit_file,
                   "Use the resistance law (and friction) of a `soilpen fit penetration|force` "
                   "record instead of the soil's")
      ->type_name("FILE.json");
  add_format_option(simulate, sim_format, {"text", "json"});
  simulate
      ->add_option("--model", sim_args.model,
                   "1d: the straight-path baseline; planar: 3-DOF (x, z, pitch) with the free "
                   "surface, lift, pitching, broaching (the cap is not modelled there; no --plot)")
      ->check(CLI::IsMember({"1d", "planar"}))
      ->capture_default_str();
  soilpen::cli::add_young_options(simulate, sim_args.young);
  simulate
      ->add_option("--export-ode", sim_args.export_ode_file,
                   "Write the rigid 1-D problem (mass, law, nose load moments, stop rule) and "
                   "soilpen's answer as JSON for an independent solver; one velocity, --no-cap")
      ->type_name("FILE.json");

  // ---- law -------------------------------------------------------------------------------
  soilpen::cli::LawArgs law_args;
  std::string law_format = "text";
  CLI::App* law = app.add_subcommand(
      "law",
      "The soil's resistance law sigma_n = R + B rho vn^2 + C vn: its constants, the hydrostat "
      "fit, the cavity-expansion table sigma_r(V) and the fit quality.");
  add_soil_option(law, law_args.soil_file);
  add_format_option(law, law_format, {"text", "json"});

  // ---- fit -------------------------------------------------------------------------------
  // A group: `fit <target>`; cap is the first target (hydrostat, penetration, force to come).
  soilpen::cli::TableArgs table_args;
  CLI::App* table = app.add_subcommand(
      "table",
      "The charge x firing-angle (x soil) table: exterior ballistics to the ground, then the "
      "penetration with the cap at the impact speed and angle.");
  table
      ->add_option("--charges", table_args.charges_file,
                   "Charges TOML (default: <data>/charges.toml)")
      ->type_name("FILE");
  table
      ->add_option("--angles", table_args.angles_deg,
                   "Firing angles in degrees, in (0, 90), comma-separated")
      ->delimiter(',')
      ->capture_default_str()
      ->type_name("DEG[,DEG...]");
  table
      ->add_option("--soil", table_args.soil_files,
                   "Soil TOML(s); several give one block of rows each (default: "
                   "<data>/soils/dry_loose_sand.toml)")
      ->type_name("FILE ...");
  add_imitator_option(table, table_args.imitator_file);
  table
      ->add_option("--target-height-m", table_args.target_height_m,
                   "Height of the ground at the target relative to the muzzle, m")
      ->capture_default_str()
      ->type_name("H");
  table
      ->add_option("--spec", table_args.spec_file,
                   "Uncertainty spec: adds P(initiation) per row (crude Monte Carlo)")
      ->type_name("FILE");
  table->add_option("--spec-samples", table_args.spec_samples, "Samples per row for --spec")
      ->capture_default_str();
  table->add_option("--seed", table_args.seed, "Philox key for --spec")->capture_default_str();
  table->add_option("--threads", table_args.threads, "Threads for --spec")->capture_default_str();
  bool table_no_cap = false;
  table->add_flag("--no-cap", table_no_cap, "The rigid nose alone, no cap columns");
  add_format_option(table, table_args.format, {"text", "csv", "json", "md"});
  soilpen::cli::add_young_options(table, table_args.young);

  // ---- reliability (src/cli/reliability.cpp) ----------------------------------------------
  soilpen::cli::ReliabilityArgs rel_args;
  CLI::App* reliability = app.add_subcommand(
      "reliability",
      "P(initiation) of the cap under the random inputs of an uncertainty spec: crude Monte "
      "Carlo, FORM, importance sampling, subset simulation or Sobol indices; with field "
      "evidence. Same numbers for any --threads (and MPI ranks).");
  reliability
      ->add_option("--spec", rel_args.spec_file,
                   "Uncertainty spec TOML (default: <data>/uncertainty/trainer_default.toml)")
      ->type_name("FILE");
  reliability->add_option("--method", rel_args.method, "mc | form | is | subset | sobol")
      ->capture_default_str();
  reliability
      ->add_option("--samples", rel_args.samples,
                   "mc/is: sample limit (10000/2000); subset: per level (1000); sobol: N "
                   "(500, N (d + 2) calls)")
      ->type_name("N");
  reliability
      ->add_option("--target-cov", rel_args.target_cov,
                   "mc/is: stop when the CoV of P_f is at most X (checked per batch)")
      ->type_name("X");
  reliability->add_option("--threads", rel_args.threads, "Worker threads")->capture_default_str();
  reliability->add_option("--seed", rel_args.seed, "Philox key")->capture_default_str();
  reliability
      ->add_option("--evidence", rel_args.evidence, "Field record SUCCESSES/TRIALS, e.g. 100/100")
      ->type_name("S/N");
  reliability
      ->add_option("--prior-weight", rel_args.prior_weight,
                   "Pseudo-trials n0 of the model in the evidence prior")
      ->capture_default_str();
  reliability->add_flag(
      "--local-form", rel_args.local_form,
      "form, is: keep HL-RF's (local) design point; no search for a nearer failure point");
  reliability
      ->add_option("--checkpoint", rel_args.checkpoint,
                   "mc/is: save the tallies here after each batch; resume from it")
      ->type_name("FILE");
  reliability->add_flag(
      "--checkpoint-strict", rel_args.checkpoint_strict,
      "mc/is: refuse (exit 2) a checkpoint of another run instead of starting over");
  add_format_option(reliability, rel_args.format, {"text", "json"});

  CLI::App* fit = app.add_subcommand(
      "fit",
      "Fit model constants and write a JSON provenance record to the project's fits/ folder. "
      "Targets: cap, hydrostat, penetration, force.");
  fit->require_subcommand(0, 1);
  soilpen::cli::FitCapArgs fit_cap_args;
  std::string fit_cap_format = "text";
  CLI::App* fit_cap = fit->add_subcommand(
      "cap",
      "Calibrate the detonator cap's free constants (collapse coefficient, face diameter, zone "
      "strokes and thicknesses; the energy threshold follows) to the source study's results "
      "S1-S6 with NLopt (GN_CRS2_LM, seeded, then LN_BOBYQA); writes the record and prints a "
      "summary with a ready-to-paste [cap] table.");
  add_soil_option(fit_cap, fit_cap_args.soil_file);
  add_imitator_option(fit_cap, fit_cap_args.imitator_file, " with a [cap] table");
  fit_cap
      ->add_option("--out", fit_cap_args.out_file,
                   "Record to write, in an existing folder (default: " +
                       soilpen::cli::default_cap_fit_file() + ")")
      ->type_name("FILE.json");
  fit_cap
      ->add_option("--seed", fit_cap_args.options.seed,
                   "Seed of the global stage (nlopt::srand); the same seed gives the same fit")
      ->capture_default_str()
      ->type_name("N");
  fit_cap
      ->add_option("--global-evals", fit_cap_args.options.global_evaluations,
                   "Evaluation budget of the global stage GN_CRS2_LM (> 0)")
      ->capture_default_str()
      ->type_name("N");
  fit_cap
      ->add_option("--starts", fit_cap_args.options.starts,
                   "Independent starts, seeds --seed, --seed + 1, ...; the lowest objective is "
                   "kept (1 to 1000)")
      ->capture_default_str()
      ->type_name("N");
  fit_cap
      ->add_option("--local-evals", fit_cap_args.options.local_evaluations,
                   "Evaluation budget of the local polish LN_BOBYQA (>= 0; 0 skips it)")
      ->capture_default_str()
      ->type_name("N");
  fit_cap
      ->add_option("--s1-weight", fit_cap_args.options.s1_weight,
                   "Weight of S1 in the objective (S2-S6 weigh 1); S1 and S2 exclude each other "
                   "on the derived soil, 0.001 meets S2-S6 and leans towards S1")
      ->capture_default_str()
      ->type_name("W");
  fit_cap->add_flag("--interior-margins", fit_cap_args.options.interior_margins,
                    "Aim inside S2, S4, S5, S6 by a margin (robust, not met by round-off)");
  fit_cap->add_flag("--check", fit_cap_args.check_only,
                    "No fit, nothing written: evaluate S1-S6 for the imitator's [cap] as given, "
                    "with the massless-face ceiling of the cap energy per velocity");
  add_format_option(fit_cap, fit_cap_format, {"text", "json"});

  // fit hydrostat | penetration | force: the data fits, sharing their options.
  struct DataFitCommand {
    CLI::App* app;
    soilpen::cli::FitDataArgs args;
    std::string format = "text";
    bool no_cap = false;
    bool no_filter = false;
  };
  std::vector<std::unique_ptr<DataFitCommand>> data_fits;
  const auto add_data_fit = [&](soilpen::cli::FitTarget target, const char* name,
                                const std::string& description, const std::string& data_help) {
    auto command = std::make_unique<DataFitCommand>();
    command->args.target = target;
    CLI::App* sub = fit->add_subcommand(name, description);
    command->app = sub;
    soilpen::cli::FitDataArgs& a = command->args;
    sub->add_option("--data", a.data_file, data_help)->required()->type_name("CSV");
    sub->add_option("--out", a.out_file,
                    "Record to write, in an existing folder (default: <source>/fits/" +
                        std::string(name) + "_<data file stem>.json)")
        ->type_name("FILE.json");
    if (target != soilpen::cli::FitTarget::hydrostat) {
      add_soil_option(sub, a.soil_file);
      add_imitator_option(sub, a.imitator_file);
      sub->add_option("--free", a.free,
                      "Constants to fit: static_Pa, inertial_B, linear_Pa_s_per_m, friction_soil")
          ->delimiter(',')
          ->capture_default_str()
          ->type_name("NAME[,NAME...]");
      sub->add_option("--bound", a.bounds,
                      "Bounds of a free constant, overriding the default (repeatable)")
          ->type_name("NAME=LO:HI");
      sub->add_option("--threads", a.threads, "Threads for the model's solves (1..256)")
          ->capture_default_str()
          ->type_name("T");
      sub->add_flag("--no-cap", command->no_cap, "The rigid nose alone (no cap)");
    }
    sub->add_option("--global", a.global, "Global stage: direct_l, crs2_lm, mlsl_lds or none")
        ->capture_default_str();
    sub->add_option("--local", a.local, "Local polish: bobyqa, cobyla, neldermead or sbplx")
        ->capture_default_str();
    sub->add_option("--global-evals", a.global_evaluations,
                    "Evaluation budget of the global stage (default: the target's)")
        ->type_name("N");
    sub->add_option("--local-evals", a.local_evaluations,
                    "Evaluation budget of the local polish (default: the target's)")
        ->type_name("N");
    sub->add_option("--seed", a.seed, "Seed of the global stage and of the bootstrap")
        ->capture_default_str()
        ->type_name("N");
    sub->add_option("--bootstrap", a.bootstrap,
                    "Bootstrap resamples (case resampling, warm-started refits; 0: none)")
        ->capture_default_str()
        ->type_name("N");
    add_format_option(sub, command->format, {"text", "json"});
    data_fits.push_back(std::move(command));
    return data_fits.back().get();
  };
  add_data_fit(soilpen::cli::FitTarget::hydrostat, "hydrostat",
               "Fit the locking hydrostat p = K0 e / (1 - e/e_lock)^m to compression data.",
               "Compression data: ln_volume_ratio, pressure_MPa");
  add_data_fit(soilpen::cli::FitTarget::penetration, "penetration",
               "Fit resistance-law constants (and optionally friction) to observed depths.",
               "Observations: velocity_mps, angle_deg, depth_m [, sigma_m, mass_kg, soil, ...]");
  DataFitCommand* fit_force = add_data_fit(
      soilpen::cli::FitTarget::force, "force",
      "Fit resistance-law constants to a contact-force history (t or depth, force), both "
      "filtered with the same CFC filter before comparison.",
      "Force history: t_s and/or depth_m, force_N [, sigma_N]");
  fit_force->app
      ->add_option("--velocity", fit_force->args.velocity_mps, "The shot's impact velocity, m/s")
      ->required()
      ->type_name("V");
  fit_force->app
      ->add_option("--angle", fit_force->args.angle_deg, "The shot's impact angle, degrees")
      ->required()
      ->type_name("DEG");
  fit_force->app->add_flag("--no-filter", fit_force->no_filter,
                           "Compare the history unfiltered (it is already filtered)");

  // ---- generate --------------------------------------------------------------------------
  soilpen::cli::GenerateArgs gen_args;
  bool gen_no_cap = false;
  CLI::App* generate = app.add_subcommand(
      "generate",
      "Generate an observations CSV from the model on a shot design with seeded Gaussian noise "
      "(labelled as generated; for tests, examples and planning).");
  add_soil_option(generate, gen_args.soil_file);
  add_imitator_option(generate, gen_args.imitator_file);
  generate->add_option("--velocities", gen_args.velocities_mps, "Impact velocities, m/s")
      ->delimiter(',')
      ->capture_default_str()
      ->type_name("V[,V...]");
  generate->add_option("--angles", gen_args.angles_deg, "Impact angles, degrees")
      ->delimiter(',')
      ->capture_default_str()
      ->type_name("DEG[,DEG...]");
  generate->add_option("--replicates", gen_args.replicates, "Shots per velocity x angle")
      ->capture_default_str();
  generate->add_option("--static-Pa", gen_args.static_Pa, "Law constant R replacing the soil's");
  generate->add_option("--inertial-B", gen_args.inertial_B, "Law constant B replacing the soil's");
  generate->add_option("--linear-Pa-s-per-m", gen_args.linear_Pa_s_per_m,
                       "Law constant C replacing the soil's");
  generate->add_option("--noise-rel", gen_args.noise_relative, "Relative depth noise (sd)")
      ->capture_default_str();
  generate->add_option("--noise-abs-m", gen_args.noise_absolute_m, "Absolute depth noise (sd), m")
      ->capture_default_str();
  generate->add_option("--seed", gen_args.seed, "Seed of the noise")->capture_default_str();
  generate->add_flag("--no-cap", gen_no_cap, "The rigid nose alone (no cap)");
  generate->add_option("--out", gen_args.out_file, "CSV to write (default: stdout)")
      ->type_name("FILE.csv");
  generate
      ->add_option("--effect", gen_args.effect,
                   "A hidden effect: overburden, rate, oblique_rotation, surface_layer, "
                   "moisture_cohesion or datum_offset (needs --no-cap)")
      ->type_name("NAME");
  generate
      ->add_option("--values", gen_args.effect_values,
                   "The effect's constants (k; C_Pa_s_per_m; none; h_m,layer_Pa; "
                   "c_Pa_per_moisture; d_m)")
      ->delimiter(',')
      ->type_name("V[,V...]");
  generate->add_option("--moisture-max", gen_args.moisture_max,
                       "Add a moisture covariate uniform in [0, MAX]");
  generate->add_option("--history-points", gen_args.history_points,
                       "Also one history of the first shot of each condition, with N points");
  generate
      ->add_option("--history-quantity", gen_args.history_quantity,
                   "force_vs_depth, velocity_vs_time or deceleration_vs_time")
      ->capture_default_str();
  generate
      ->add_option("--history-noise-rel", gen_args.history_noise_relative,
                   "History noise per point, fraction of its peak")
      ->capture_default_str();
  generate
      ->add_option("--history-dir", gen_args.history_dir,
                   "Folder for the history CSVs (<shot>.csv)")
      ->type_name("DIR");

  // ---- diagnose --------------------------------------------------------------------------
  soilpen::cli::DiagnoseArgs diag_args;
  std::string diag_format = "text";
  CLI::App* diagnose = app.add_subcommand(
      "diagnose",
      "What the model gets wrong in measured data: fit the baseline, test the residuals, fit "
      "each candidate cause, rank them (AICc, BIC, cross-validated RMSE) and name the cause, "
      "`ambiguous` or `none`.");
  diagnose->add_option("--data", diag_args.data_file, "Observations CSV (not with --power)")
      ->type_name("CSV");
  diagnose
      ->add_option("--history", diag_args.history_files,
                   "Shot history CSVs (shot, depth_m/force_N/sigma_N or t_s/velocity_mps/"
                   "sigma_mps or t_s/deceleration_mps2/sigma_mps2)")
      ->type_name("CSV ...");
  diagnose
      ->add_option("--candidates", diag_args.candidates,
                   "Causes to try (default all: overburden, rate, oblique_rotation, "
                   "surface_layer, moisture_cohesion, datum_offset)")
      ->delimiter(',')
      ->type_name("NAME[,NAME...]");
  add_soil_option(diagnose, diag_args.soil_file);
  add_imitator_option(diagnose, diag_args.imitator_file);
  diagnose->add_flag("--suggest", diag_args.suggest,
                     "Suggest discriminating shots even when the answer is not ambiguous");
  diagnose->add_option("--threads", diag_args.threads, "Threads for the solves")
      ->capture_default_str();
  diagnose->add_option("--seed", diag_args.seed, "Seed of the baseline's global stage")
      ->capture_default_str();
  add_format_option(diagnose, diag_format, {"text", "json"});
  diagnose->add_option("--static-Pa", diag_args.static_Pa, "Start of R replacing the soil's");
  diagnose->add_option("--inertial-B", diag_args.inertial_B, "Start of B replacing the soil's");
  diagnose->add_option("--linear-Pa-s-per-m", diag_args.linear_Pa_s_per_m,
                       "Law constant C (held) replacing the soil's");
  diagnose->add_option("--t-max", diag_args.t_max_s, "Bound on the physical time in s (> 0)")
      ->capture_default_str();
  diagnose
      ->add_option("--plot", diag_args.plot_file,
                   "Draw the depth residuals before and after against each covariate")
      ->type_name("FILE.svg|png");
  diagnose->add_flag("--power", diag_args.power,
                     "Power analysis of a planned campaign (--design): per cause the smallest "
                     "size named in 9 of 10 repeats");
  diagnose->add_option("--design", diag_args.design_file, "Campaign design TOML for --power")
      ->type_name("TOML");
  diagnose->add_option("--repeats", diag_args.repeats, "Repeats per size for --power")
      ->capture_default_str();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : kExitBadInput;
  }

  try {
    if (simulate->parsed()) {
      sim_args.format = soilpen::cli::parse_format(sim_format, "--format");
      sim_args.use_cap = !sim_no_cap;
      sim_args.command_line = command_line(argc, argv);
      soilpen::cli::run_simulate(sim_args, std::cout, sim_plot);
    } else if (table->parsed()) {
      table_args.use_cap = !table_no_cap;
      soilpen::cli::run_table(table_args, std::cout);
    } else if (reliability->parsed()) {
      soilpen::cli::run_reliability(rel_args, std::cout);
    } else if (law->parsed()) {
      law_args.format = soilpen::cli::parse_format(law_format, "--format");
      soilpen::cli::run_law(law_args, std::cout);
    } else if (fit_cap->parsed()) {
      fit_cap_args.format = soilpen::cli::parse_format(fit_cap_format, "--format");
      fit_cap_args.command_line = command_line(argc, argv);
      soilpen::cli::run_fit_cap(fit_cap_args, std::cout);
    } else if (diagnose->parsed()) {
      diag_args.format = soilpen::cli::parse_format(diag_format, "--format");
      diag_args.command_line = command_line(argc, argv);
      soilpen::cli::run_diagnose(diag_args, std::cout);
    } else if (generate->parsed()) {
      gen_args.use_cap = !gen_no_cap;
      gen_args.command_line = command_line(argc, argv);
      soilpen::cli::run_generate(gen_args, std::cout);
    } else if (const auto it = std::find_if(data_fits.begin(), data_fits.end(),
                                            [](const auto& c) { return c->app->parsed(); });
               it != data_fits.end()) {
      DataFitCommand& c = **it;
      c.args.format = soilpen::cli::parse_format(c.format, "--format");
      c.args.use_cap = !c.no_cap;
      c.args.filter_data = !c.no_filter;
      c.args.command_line = command_line(argc, argv);
      soilpen::cli::run_fit_data(c.args, std::cout);
    } else if (fit->parsed()) {
      std::cerr << "soilpen: error: fit needs a target (cap, hydrostat, penetration, force)\n"
                << fit->help("soilpen");
      return kExitBadInput;
    } else {
      std::cerr << "soilpen: error: a subcommand is required (simulate, table, law or fit)\n"
                << "Run with --help for more information.\n";
      return kExitBadInput;
    }
    std::cout.flush();
    if (!std::cout) return report("could not write the output", kExitFailure);
    return 0;
  } catch (const soilpen::InputError& e) {
    return report(e.what(), kExitBadInput);
  } catch (const std::invalid_argument& e) {
    return report(e.what(), kExitBadInput);
  } catch (const soilpen::NumericalError& e) {
    return report((std::string("numerical failure: ") + e.what()).c_str(), kExitFailure);
  } catch (const std::exception& e) {
    return report(e.what(), kExitFailure);
  }
}
