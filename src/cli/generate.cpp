#include "generate.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <filesystem>
#include <memory>
#include <ostream>
#include <stdexcept>

#include "common.hpp"
#include "soilpen/body/imitator.hpp"
#include "soilpen/diagnosis/discrepancy.hpp"
#include "soilpen/diagnosis/synthetic.hpp"
#include "soilpen/errors.hpp"
#include "soilpen/io/io.hpp"
#include "soilpen/soil/soil.hpp"
#include "soilpen/soil/soil_law.hpp"

#ifndef SOILPEN_VERSION
#define SOILPEN_VERSION "unknown"
#endif

namespace soilpen::cli {

namespace {

/// The CSV's comment lines, which echo the command line, file and soil names: control bytes
/// escaped, so that none can end a comment line and forge a row.
std::vector<std::string> printable_lines(std::vector<std::string> lines) {
  for (std::string& line : lines) line = printable(line);
  return lines;
}

}  // namespace

void run_generate(const GenerateArgs& args, std::ostream& out) {
  ShotDesign design{args.velocities_mps, args.angles_deg, args.replicates};
  validate_as_options(design, "ShotDesign",
                      {{"velocities_mps", "--velocities"},
                       {"angles_deg", "--angles"},
                       {"replicates", "--replicates"}});
  const DepthNoise noise{args.noise_relative, args.noise_absolute_m, args.seed};
  validate_as_options(noise, "DepthNoise",
                      {{"relative", "--noise-rel"}, {"absolute_m", "--noise-abs-m"}});
  if (!args.out_file.empty()) check_output_file("--out", args.out_file);
  HiddenEffect effect;
  if (!args.effect.empty()) {
    effect = HiddenEffect{args.effect, args.effect_values};
    make_candidate(args.effect);  // the name is checked (std::invalid_argument: exit 2)
  } else if (!args.effect_values.empty()) {
    bad_option("--values", "values only with --effect NAME", "values without an effect");
  }
  for (const double v : args.effect_values) {
    if (!std::isfinite(v)) bad_option("--values", "finite numbers", fmt::format("{}", v));
  }
  if (!(args.moisture_max >= 0 && std::isfinite(args.moisture_max)))
    bad_option("--moisture-max", "a value >= 0", fmt::format("{}", args.moisture_max));
  HistoryDesign histories;
  if (args.history_points != 0) {
    if (args.history_points < 3 || args.history_points > 10000)
      bad_option("--history-points", "3 to 10000 points", fmt::format("{}", args.history_points));
    if (args.history_dir.empty())
      bad_option("--history-dir", "a folder for the history CSVs (with --history-points)", "none");
    std::error_code ec;
    if (std::filesystem::exists(args.history_dir, ec) &&
        !std::filesystem::is_directory(args.history_dir, ec))
      bad_option("--history-dir", "a folder (an existing one or a new name) for the history CSVs",
                 fmt::format("'{}', which is not a folder", args.history_dir));
    if (!(args.history_noise_relative > 0 && args.history_noise_relative < 1))
      bad_option("--history-noise-rel", "a noise in (0, 1) of the history's peak",
                 fmt::format("{}", args.history_noise_relative));
    histories.enabled = true;
    histories.points = args.history_points;
    histories.noise_relative = args.history_noise_relative;
    bool known = false;
    for (const HistoryKind kind : {HistoryKind::force_vs_depth, HistoryKind::velocity_vs_time,
                                   HistoryKind::deceleration_vs_time}) {
      if (args.history_quantity == to_string(kind)) {
        histories.kind = kind;
        known = true;
      }
    }
    if (!known)
      bad_option("--history-quantity", "force_vs_depth, velocity_vs_time or deceleration_vs_time",
                 args.history_quantity);
  }
  const bool extended = !args.effect.empty() || histories.enabled || args.moisture_max > 0;
  if (extended && args.use_cap) {
    bad_option("--effect/--history-points/--moisture-max",
               "--no-cap as well: the hidden effects act on the rigid nose (discrepancy.hpp)",
               "a cap");
  }

  const std::string soil_file = soil_file_or_default(args.soil_file);
  const std::string imitator_file = imitator_file_or_default(args.imitator_file);
  const std::vector<NamedFile> inputs{{"--soil", soil_file}, {"--imitator", imitator_file}};
  refuse_overwriting_inputs({{"--out", args.out_file}}, inputs);
  const Soil soil = read_soil(soil_file);
  const Imitator imitator = read_imitator(imitator_file);
  const ResistanceLaw law = law_with_overrides(derive_soil_law(soil).law, args.static_Pa,
                                               args.inertial_B, args.linear_Pa_s_per_m);
  ForwardSetup setup{imitator, law, TrajectoryOptions{}, 1};
  setup.trajectory.use_cap = args.use_cap;
  const StopVelocity stop = resolve_stop_velocity(args.stop_velocity_mps, "", law);
  setup.trajectory.stop_velocity_mps = stop.mps;

  if (!args.effect.empty()) {
    // The count of values, and bounds that depend on the body (the centre of mass).
    const std::string why = make_candidate(args.effect)->effect_error(args.effect_values, setup);
    if (!why.empty()) throw std::invalid_argument("--values: " + why);
  }
  DiagnosisData data;
  if (extended) {
    data = generate_with_effect(setup, design, noise, effect, histories, args.moisture_max);
  } else {
    data.observations = generate_observations(setup, design, noise);
  }
  const ObservationSet& set = data.observations;
  std::string effect_line = "hidden effect: none";
  if (!args.effect.empty()) {
    effect_line =
        fmt::format("hidden effect: {} with constants {} ({})", args.effect,
                    fmt::join(args.effect_values, ", "), make_candidate(args.effect)->physics());
  }
  if (args.moisture_max > 0) {
    effect_line +=
        fmt::format("; moisture uniform in [0, {}] from the same seed", args.moisture_max);
  }
  const std::string provenance =
      "GENERATED by the soilpen model, not measured: " + args.command_line;
  // The histories first, so a failed write leaves no observations file naming them.
  if (!data.histories.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(args.history_dir, ec);
    if (ec)
      bad_option("--history-dir", "a folder that exists or can be made",
                 fmt::format("'{}' ({})", args.history_dir, ec.message()));
  }
  for (const ShotHistory& h : data.histories) {
    const std::filesystem::path file = std::filesystem::path(args.history_dir) / (h.shot + ".csv");
    refuse_overwriting_inputs({{"--history-dir", file.string()}}, inputs);
    write_file_atomically(
        file, shot_history_csv(
                  h, printable_lines({provenance, effect_line,
                                      fmt::format("noise: {} of the history's peak per point, "
                                                  "seed {} (the observations' stream)",
                                                  histories.noise_relative, noise.seed)})));
  }
  std::vector<std::string> header{
      provenance, effect_line,
      fmt::format("soilpen {}; soil {} ({}), imitator {} ({}), cap {}", SOILPEN_VERSION, soil.name,
                  recorded_input(soil_file), imitator.name, recorded_input(imitator_file),
                  args.use_cap && imitator.cap ? "on" : "off"),
      fmt::format("true law: static_Pa = {}, inertial_B = {}, linear_Pa_s_per_m = {}, "
                  "density_kg_m3 = {}",
                  law.static_Pa, law.inertial_B, law.linear_Pa_s_per_m, law.density_kg_m3),
      fmt::format("noise: depth (1 + {} z1) + {} m z2, z ~ N(0,1), seed {} (mt19937_64, "
                  "Box-Muller); sigma_m is that noise's standard deviation",
                  noise.relative, noise.absolute_m, noise.seed)};
  // The depths' convention travels with them (data/observations/README.md).
  if (!std::isnan(args.stop_velocity_mps))
    header.push_back(fmt::format("stop_velocity_mps = {}", stop.mps));
  const std::string csv = observations_csv(set, printable_lines(header));
  if (args.out_file.empty()) {
    out << csv;
  } else {
    write_file_atomically(args.out_file, csv);
    out << fmt::format("wrote {} generated observations to {}\n", set.rows.size(), args.out_file);
    if (!data.histories.empty()) {
      out << fmt::format("wrote {} generated histories to {}/<shot>.csv\n", data.histories.size(),
                         args.history_dir);
    }
  }
}

void add_generate(CLI::App& app, const Invocation& invocation) {
  struct Command {
    GenerateArgs args;
    bool no_cap = false;
  };
  const auto command = std::make_shared<Command>();
  GenerateArgs& a = command->args;
  CLI::App* sub = app.add_subcommand(
      "generate",
      "Generate an observations CSV from the model on a shot design with seeded Gaussian noise "
      "(labelled as generated; for tests, examples and planning).");
  add_soil_option(*sub, a.soil_file);
  add_imitator_option(*sub, a.imitator_file);
  add_option(*sub, "--velocities", a.velocities_mps, "Impact velocities, m/s")
      ->delimiter(',')
      ->capture_default_str()
      ->type_name("V[,V...]");
  add_option(*sub, "--angles", a.angles_deg, "Impact angles, degrees")
      ->delimiter(',')
      ->capture_default_str()
      ->type_name("DEG[,DEG...]");
  add_option(*sub, "--replicates", a.replicates, "Shots per velocity x angle")
      ->check(count_in(1, 1000000))
      ->capture_default_str();
  add_option(*sub, "--static-Pa", a.static_Pa, "Law constant R replacing the soil's");
  add_option(*sub, "--inertial-B", a.inertial_B, "Law constant B replacing the soil's");
  add_option(*sub, "--linear-Pa-s-per-m", a.linear_Pa_s_per_m,
             "Law constant C replacing the soil's");
  add_option(*sub, "--noise-rel", a.noise_relative, "Relative depth noise (sd)")
      ->capture_default_str();
  add_option(*sub, "--noise-abs-m", a.noise_absolute_m, "Absolute depth noise (sd), m")
      ->capture_default_str();
  add_option(*sub, "--seed", a.seed, "Seed of the noise")->capture_default_str();
  sub->add_flag("--no-cap", command->no_cap, "The rigid nose alone (no cap)");
  add_option(*sub, "--stop-velocity", a.stop_velocity_mps,
             "Speed at which the depth is taken, m/s (0: at rest; default 2.5), stated in "
             "the CSV when given")
      ->type_name("V");
  add_option(*sub, "--out", a.out_file, "CSV to write (default: stdout)")->type_name("FILE.csv");
  add_option(*sub, "--effect", a.effect,
             "A hidden effect: overburden, rate, oblique_rotation, surface_layer, "
             "moisture_cohesion or datum_offset (needs --no-cap)")
      ->type_name("NAME");
  add_option(*sub, "--values", a.effect_values,
             "The effect's constants (k; C_Pa_s_per_m; none; h_m,layer_Pa; "
             "c_Pa_per_moisture; d_m)")
      ->delimiter(',')
      ->type_name("V[,V...]");
  add_option(*sub, "--moisture-max", a.moisture_max,
             "Add a moisture covariate uniform in [0, MAX]");
  add_option(*sub, "--history-points", a.history_points,
             "Also one history of the first shot of each condition, with N points");
  add_option(*sub, "--history-quantity", a.history_quantity,
             "force_vs_depth, velocity_vs_time or deceleration_vs_time")
      ->capture_default_str();
  add_option(*sub, "--history-noise-rel", a.history_noise_relative,
             "History noise per point, fraction of its peak")
      ->capture_default_str();
  add_option(*sub, "--history-dir", a.history_dir, "Folder for the history CSVs (<shot>.csv)")
      ->type_name("DIR");
  sub->callback([command, &invocation] {
    command->args.use_cap = !command->no_cap;
    command->args.command_line = invocation.command_line;
    run_generate(command->args, invocation.out);
  });
}

}  // namespace soilpen::cli
