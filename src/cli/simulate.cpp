// `soilpen simulate`: its options, validation of the arguments, calls into the library, and
// output as an aligned text block or JSON (stable keys, SI units in the key names).
#include "simulate.hpp"

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <ostream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "common.hpp"
#include "planar.hpp"
#include "plot.hpp"
#include "soilpen/body/imitator.hpp"
#include "soilpen/body/nose.hpp"
#include "soilpen/errors.hpp"
#include "soilpen/fitting/fit.hpp"
#include "soilpen/io/io.hpp"
#include "soilpen/penetration/result_json.hpp"
#include "soilpen/penetration/trajectory.hpp"
#include "soilpen/soil/cavity_expansion.hpp"
#include "soilpen/soil/hydrostat.hpp"
#include "soilpen/soil/law_cache.hpp"
#include "soilpen/soil/resistance_law.hpp"
#include "soilpen/soil/soil.hpp"
#include "soilpen/soil/soil_law.hpp"

#ifndef SOILPEN_VERSION
#define SOILPEN_VERSION "unknown"
#endif

namespace soilpen::cli {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

namespace {

std::string law_summary(const SoilLaw& soil_law) {
  const ResistanceLaw& law = soil_law.law;
  return fmt::format("R = {:.6g} Pa, B = {:.6g}, C = {:.6g} Pa s/m, rho = {:.6g} kg/m^3 ({})",
                     law.static_Pa, law.inertial_B, law.linear_Pa_s_per_m, law.density_kg_m3,
                     soil_law.from_override ? "override" : "derived");
}

// ---------------------------------------------------------------------------------------
// simulate
// ---------------------------------------------------------------------------------------

void validate_simulate(const SimulateArgs& args) {
  if (args.velocities_mps.empty()) {
    bad_option("--velocity", "at least one impact velocity in m/s", "none");
  }
  for (const double v : args.velocities_mps) {
    if (!std::isfinite(v) || !(v > 0)) {
      bad_option("--velocity", "a finite impact velocity > 0 m/s", fmt::format("{}", v));
    }
  }
  if (!std::isfinite(args.angle_deg) || !(args.angle_deg > 0) || !(args.angle_deg <= 90)) {
    bad_option("--angle", "a finite impact angle to the horizontal in (0, 90] degrees",
               fmt::format("{}", args.angle_deg));
  }
  if (!std::isfinite(args.stop_velocity_mps) || !(args.stop_velocity_mps >= 0)) {
    bad_option("--stop-velocity", "a finite stop velocity >= 0 m/s",
               fmt::format("{}", args.stop_velocity_mps));
  }
  if (!std::isfinite(args.t_max_s) || !(args.t_max_s > 0)) {
    bad_option("--t-max", "a finite time limit > 0 s", fmt::format("{}", args.t_max_s));
  }
  if (!args.export_ode_file.empty() && (args.velocities_mps.size() != 1 || args.use_cap)) {
    bad_option("--export-ode",
               "a single --velocity and --no-cap (the exported problem is the rigid nose's ODE)",
               fmt::format("{} velocities{}", args.velocities_mps.size(),
                           args.use_cap ? " with the cap" : ""));
  }
  if (!args.history_file.empty() && args.velocities_mps.size() != 1) {
    bad_option("--history", "a single --velocity (one history file per run)",
               fmt::format("{} velocities", args.velocities_mps.size()));
  }
}

void print_cap_text(std::ostream& out, const TrajectoryResult& r, const std::string& no_cap) {
  if (!r.cap) {
    out << fmt::format("  cap  {}\n", no_cap);
    return;
  }
  const CapResult& c = *r.cap;
  out << "  cap\n";
  TextBlock b;
  b.row("cap energy", num(c.energy_J, "J"));
  b.row("cap energy fraction", num(c.energy_fraction, "(of impact energy)"));
  b.row("cap crush", num(c.crush_m * 1e3, "mm"));
  b.row("crush complete at depth", num(c.crush_complete_at_depth_m, "m"));
  b.row("stud displacement", num(c.stud_displacement_m * 1e3, "mm"));
  b.row("stud velocity", num(c.stud_velocity_mps, "m/s"));
  b.row("peak face force", num(c.peak_face_force_N * 1e-3, "kN"));
  b.row("criterion", c.criterion == InitiationCriterion::stud_contact
                         ? "stud_contact (1/2 m_stud v_contact^2 >= threshold)"
                         : "cap_energy (cap energy >= threshold)");
  b.row("stud reached capsule", c.stud_reached_capsule ? "yes" : "no");
  b.row("criterion energy", num(c.criterion_energy_J, "J"));
  b.row(c.criterion == InitiationCriterion::stud_contact ? "capsule threshold" : "energy threshold",
        num(c.energy_threshold_J, "J"));
  b.row("margin", num(c.margin_J, "J"));
  b.row("initiated", c.initiated ? "yes" : "no");
  b.print(out, "    ");
}

void print_result_text(std::ostream& out, const TrajectoryResult& r) {
  TextBlock b;
  b.row("impact velocity", num(r.impact_velocity_mps, "m/s"));
  b.row("impact angle", num(r.impact_angle_deg, "deg"));
  b.row("depth (vertical)", num(r.depth_m, "m"));
  b.row("path length", num(r.path_m, "m"));
  b.row("time", num(r.time_s * 1e3, "ms"));
  b.row("final velocity", num(r.final_velocity_mps, "m/s"));
  b.row("stop reason", to_string(r.stop_reason));
  b.row("peak force", num(r.peak_force_N * 1e-3, "kN"));
  b.row("peak force (CFC filtered)", num(r.peak_force_filtered_N * 1e-3, "kN"));
  b.row("impact energy", num(r.impact_energy_J, "J"));
  b.row("soil work", num(r.soil_work_J, "J"));
  b.row("gravity work", num(r.gravity_work_J, "J"));
  b.row("final kinetic energy", num(r.final_kinetic_energy_J, "J"));
  b.row("energy balance error", num(r.energy_balance_rel_error, "(relative)"));
  b.print(out, "  ");
}

void print_young_text(std::ostream& out, const TrajectoryResult& r, const YoungEstimate& e) {
  out << "  Young (SAND97-2426, peer estimate)\n";
  TextBlock b;
  b.row("path", fmt::format("{} ({:.3g} calibres; soilpen/Young {:.3g})", num(e.path_m, "m"),
                            e.calibres, r.path_m / e.path_m));
  b.row("depth (vertical)", num(e.depth_m, "m"));
  b.row("S-number", num(e.s_number));
  b.row("nose coefficient N", num(e.nose_coefficient));
  b.row("mass factor K", num(e.mass_factor));
  b.row("branch",
        e.high_velocity_branch ? "high velocity (V >= 61 m/s)" : "low velocity (V < 61 m/s)");
  b.row("valid",
        e.valid ? fmt::format("yes (path >= {} calibres)", kYoungMinCalibres)
                : fmt::format("no (path < {} calibres: outside Young's range)", kYoungMinCalibres));
  b.print(out, "    ");
}

// The rigid 1-D problem as data, so that another solver can integrate the same ODE:
//   m dv/dt = -F(z, v) + m g sin(theta),  dz/dt = v,  stop at v = v_stop or t = t_max,
//   F(z, v) = R G0(z) + B rho v^2 G2(z) + C v G1(z)   (v > 0; 0 otherwise),
// with the nose's cumulative load moments G_k (nose.hpp) sampled on a uniform grid over the
// nose length (constant beyond it: full embedment), exactly the force soilpen integrates
// (NoseGeometry::axial_force_fast, evaluated with unit laws).
json ode_export_json(const PenetrationModel& model, const ImpactConditions& impact,
                     const TrajectoryOptions& options, const TrajectoryResult& r) {
  const NoseGeometry& nose = model.nose();
  const double length = nose.nose_length_m();
  constexpr int kIntervals = 4000;
  auto unit = [](double R, double B, double C) {
    ResistanceLaw l;
    l.static_Pa = R;
    l.inertial_B = B;
    l.linear_Pa_s_per_m = C;
    l.density_kg_m3 = 1;
    return l;
  };
  const ResistanceLaw l0 = unit(1, 0, 0), l1 = unit(0, 0, 1), l2 = unit(0, 1, 0);
  json z = json::array(), g0 = json::array(), g1 = json::array(), g2 = json::array();
  for (int i = 0; i <= kIntervals; ++i) {
    const double zi = length * i / kIntervals;
    z.push_back(zi);
    g0.push_back(nose.axial_force_fast(l0, zi, 1.0));
    g1.push_back(nose.axial_force_fast(l1, zi, 1.0));
    g2.push_back(nose.axial_force_fast(l2, zi, 1.0));
  }
  const ResistanceLaw& law = model.law();
  return json{{"problem",
               "soilpen rigid 1-D penetration: m dv/dt = -F(z,v) + m g_path, dz/dt = v; "
               "F = R G0(z) + B rho v^2 G2(z) + C v G1(z) for v > 0; G_k constant beyond "
               "nose_length_m; stop at v = stop_velocity_mps or t = t_max_s"},
              {"mass_kg", model.imitator().mass_kg},
              {"gravity_along_path_mps2",
               options.gravity_mps2 * std::sin(impact.angle_deg * std::numbers::pi / 180)},
              {"impact_velocity_mps", impact.velocity_mps},
              {"impact_angle_deg", impact.angle_deg},
              {"stop_velocity_mps", options.stop_velocity_mps},
              {"t_max_s", options.t_max_s},
              {"law", json{{"static_Pa", law.static_Pa},
                           {"inertial_B", law.inertial_B},
                           {"linear_Pa_s_per_m", law.linear_Pa_s_per_m},
                           {"density_kg_m3", law.density_kg_m3}}},
              {"nose_length_m", length},
              {"moments", json{{"z_m", std::move(z)},
                               {"G0_m2", std::move(g0)},
                               {"G1_m2", std::move(g1)},
                               {"G2_m2", std::move(g2)}}},
              {"soilpen", json{{"path_m", r.path_m},
                               {"depth_m", r.depth_m},
                               {"time_s", r.time_s},
                               {"final_velocity_mps", r.final_velocity_mps},
                               {"stop_reason", to_string(r.stop_reason)},
                               {"steps", r.steps},
                               {"rel_tol", options.rel_tol}}}};
}

std::string history_csv(const TrajectoryResult& r, const SimulateArgs& args,
                        const std::string& soil, const std::string& imitator) {
  std::string csv = printable(fmt::format("# soilpen {}: {} (soil {}, imitator {})",
                                          SOILPEN_VERSION, args.command_line, soil, imitator)) +
                    "\n";
  // The cap columns are always present (0 without a cap or with --no-cap).
  csv +=
      "t_s,path_m,depth_m,velocity_mps,acceleration_mps2,force_N,force_filtered_N,"
      "cap_force_N,cap_force_filtered_N,cap_crush_m,cap_energy_J\n";
  for (std::size_t i = 0; i < r.history.size(); ++i) {
    const TrajectorySample& s = r.history[i];
    for (const double x : {s.t_s, s.path_m, s.depth_m, s.velocity_mps, s.acceleration_mps2,
                           s.force_N, s.force_filtered_N, s.cap_force_N, s.cap_force_filtered_N,
                           s.cap_crush_m, s.cap_energy_J}) {
      if (!std::isfinite(x)) {
        throw NumericalError(fmt::format("history sample {} (t = {} s) is not finite", i, s.t_s));
      }
    }
    csv += fmt::format("{},{},{},{},{},{},{},{},{},{},{}\n", s.t_s, s.path_m, s.depth_m,
                       s.velocity_mps, s.acceleration_mps2, s.force_N, s.force_filtered_N,
                       s.cap_force_N, s.cap_force_filtered_N, s.cap_crush_m, s.cap_energy_J);
  }
  return csv;
}

}  // namespace

void run_simulate(const SimulateArgs& args, std::ostream& out) {
  run_simulate(args, out, "");
}

void run_simulate(const SimulateArgs& args, std::ostream& out, const std::string& plot_file) {
  validate_simulate(args);
  refuse_overwriting_inputs({{"--history", args.history_file},
                             {"--export-ode", args.export_ode_file},
                             {"--plot", plot_file}},
                            {{"--soil", soil_file_or_default(args.soil_file)},
                             {"--imitator", imitator_file_or_default(args.imitator_file)},
                             {"--fit", args.fit_file},
                             {"--young-file", args.young.s_file}});
  if (args.model == "planar") {
    if (!plot_file.empty()) bad_option("--plot", "no --plot with --model planar", plot_file);
    if (args.young.enabled())
      bad_option("--compare", "no --compare young with --model planar (1-D only)", "young");
    if (!args.export_ode_file.empty())
      bad_option("--export-ode", "no --export-ode with --model planar (1-D only)",
                 args.export_ode_file);
    run_simulate_planar(args, out);
    return;
  }
  if (args.model != "1d") bad_option("--model", "1d or planar", args.model);
  // Extension, gnuplot and folder are checked before anything is solved.
  const std::optional<PlotTarget> plot =
      plot_file.empty() ? std::nullopt : std::optional<PlotTarget>(prepare_plot(plot_file));
  const std::string soil_file = soil_file_or_default(args.soil_file);
  const std::string imitator_file = imitator_file_or_default(args.imitator_file);

  const Soil soil = read_soil(soil_file);
  Imitator imitator = read_imitator(imitator_file);
  SoilLaw soil_law;
  if (args.fit_file.empty()) {
    soil_law = derive_soil_law_cached(soil);
  } else {
    // A fitted record replaces the soil's law (and the friction, when it was fitted).
    const FitRecord fit = read_fit_record(args.fit_file);
    soil_law.law = fit.law;
    soil_law.from_override = true;
    if (fit.friction_soil) imitator.friction_soil = *fit.friction_soil;
  }
  require_finite(law_json(soil_law), "law");

  if (args.stop_velocity_mps == 0 && !(soil_law.law.static_Pa > 0)) {
    throw std::invalid_argument(fmt::format(
        "--stop-velocity: expected a stop velocity > 0 m/s for soil '{}' ({}): its resistance "
        "law has no static strength (R = {} Pa), so the body never comes to rest and a stop "
        "velocity of 0 would never be reached; use e.g. the default 2.5 m/s",
        soil.name, soil_file, soil_law.law.static_Pa));
  }

  const YoungComparison young(args.young, imitator);
  if (args.young.enabled() && !young.s_number(soil)) {
    bad_option(
        "--compare young",
        fmt::format("an S-number for soil '{}' in {} (or --young-s)", soil.name, young.s_file()),
        "none");
  }
  const PenetrationModel model(imitator, soil_law.law);
  TrajectoryOptions options;
  options.stop_velocity_mps = args.stop_velocity_mps;
  options.t_max_s = args.t_max_s;
  options.record_history = !args.history_file.empty() || plot.has_value();
  options.use_cap = args.use_cap;

  std::vector<TrajectoryResult> results;
  std::vector<YoungEstimate> young_estimates;
  json records = json::array();
  for (const double v : args.velocities_mps) {
    ImpactConditions impact;
    impact.velocity_mps = v;
    impact.angle_deg = args.angle_deg;
    TrajectoryResult r = model.solve(impact, options);
    json record = simulate_record(r, options, law_json(soil_law), soil_file, imitator_file);
    if (!args.fit_file.empty()) record["law"]["source"] = "fit record " + args.fit_file;
    if (args.young.enabled()) {
      const auto e = young.estimate(soil, v, args.angle_deg);
      add_young_json(record, e);
      young_estimates.push_back(*e);
    }
    require_finite(record, fmt::format("velocity {} m/s", v));
    records.push_back(std::move(record));
    results.push_back(std::move(r));
  }

  if (!args.export_ode_file.empty()) {
    ImpactConditions impact;
    impact.velocity_mps = args.velocities_mps.front();
    impact.angle_deg = args.angle_deg;
    const json problem = ode_export_json(model, impact, options, results.front());
    require_finite(problem, "export-ode");
    write_file_atomically(args.export_ode_file, problem.dump(1) + "\n");
  }
  if (!args.history_file.empty()) {
    write_file_atomically(args.history_file,
                          history_csv(results.front(), args, soil_file, imitator_file));
  }

  const std::string no_cap = !imitator.cap   ? "none (the imitator has no [cap] table)"
                             : !args.use_cap ? "off (--no-cap)"
                                             : "no cap result";
  if (plot) {
    PlotPage page;
    page.title = fmt::format("{} into {} at {}° (soilpen {})", imitator.name, soil.name,
                             num(args.angle_deg), SOILPEN_VERSION);
    page.no_cap_note = fmt::format("cap {}: no cap energy to plot", no_cap);
    page.cfc = options.filter.cfc;
    page.command_line = args.command_line;
    write_plot(*plot, page, results, std::cerr);
  }

  if (args.format == Format::json) {
    out << (records.size() == 1 ? records.front() : records).dump(2) << "\n";
    return;
  }
  TextBlock head;
  head.row("soil", fmt::format("{} ({})", soil.name, soil_file));
  head.row("imitator", fmt::format("{} ({}, {} kg, {} mm)", imitator.name, imitator_file,
                                   num(imitator.mass_kg), num(imitator.diameter_m * 1e3)));
  head.row("law", args.fit_file.empty()
                      ? law_summary(soil_law)
                      : law_summary(soil_law) + " from fit record " + args.fit_file);
  head.row("stop at", fmt::format("{} or t = {}", num(args.stop_velocity_mps, "m/s"),
                                  num(args.t_max_s * 1e3, "ms")));
  head.print(out);
  for (std::size_t i = 0; i < results.size(); ++i) {
    out << "\n";
    print_result_text(out, results[i]);
    print_cap_text(out, results[i], no_cap);
    if (args.young.enabled()) print_young_text(out, results[i], young_estimates[i]);
  }
  if (!args.history_file.empty()) {
    out << fmt::format("\nhistory: {} ({} samples)\n", args.history_file,
                       results.front().history.size());
  }
  if (plot) {
    out << fmt::format("{}plot: {} ({} {})\n", args.history_file.empty() ? "\n" : "", plot->file,
                       results.size(), results.size() == 1 ? "curve" : "curves");
  }
}

void add_simulate(CLI::App& app, const Invocation& invocation) {
  struct Command {
    SimulateArgs args;
    std::string format = "text";
    std::string plot;
    bool no_cap = false;
  };
  const auto command = std::make_shared<Command>();
  SimulateArgs& a = command->args;
  CLI::App* sub = app.add_subcommand(
      "simulate",
      "Penetration of the imitator into soil at given impact velocities and angle (1-D "
      "baseline, or the planar 3-DOF model with --model planar): depth, path, time, forces, "
      "energy balance.");
  add_option(*sub, "--velocity", a.velocities_mps,
             "Impact velocity in m/s (> 0); a comma-separated list solves each")
      ->required()
      ->delimiter(',')
      ->type_name("V[,V...]");
  add_option(*sub, "--angle", a.angle_deg, "Impact angle to the horizontal in degrees, in (0, 90]")
      ->required()
      ->type_name("DEG");
  add_soil_option(*sub, a.soil_file);
  add_imitator_option(*sub, a.imitator_file);
  add_option(*sub, "--stop-velocity", a.stop_velocity_mps,
             "Stop when the body slows to this speed in m/s (>= 0; 0 only for a soil with "
             "static strength)")
      ->capture_default_str()
      ->type_name("V");
  add_option(*sub, "--t-max", a.t_max_s, "Bound on the physical time in s (> 0)")
      ->capture_default_str()
      ->type_name("S");
  add_option(*sub, "--history", a.history_file,
             "Write the time history (t, path, depth, v, a, force raw and CFC-filtered, "
             "cap force, crush and energy) to this CSV; single velocity only")
      ->type_name("FILE.csv");
  add_option(*sub, "--plot", command->plot,
             "Draw with gnuplot, one curve per velocity: contact force on the cap (raw and "
             "CFC-filtered) and cap energy vs depth, velocity and depth vs time; the "
             "extension picks SVG or PNG")
      ->type_name("FILE.svg|png");
  sub->add_flag("--no-cap", command->no_cap,
                "Ignore the imitator's detonator cap ([cap] table): the rigid nose alone, "
                "no cap outputs");
  add_option(*sub, "--fit", a.fit_file,
             "Use the resistance law (and friction) of a `soilpen fit penetration|force` "
             "record instead of the soil's")
      ->type_name("FILE.json");
  add_format_option(*sub, command->format, {"text", "json"});
  add_option(*sub, "--model", a.model,
             "1d: the straight-path baseline; planar: 3-DOF (x, z, pitch) with the free "
             "surface, lift, pitching, broaching (the cap is not modelled there; no --plot)")
      ->check(CLI::IsMember({"1d", "planar"}))
      ->capture_default_str();
  add_young_options(sub, a.young);
  add_option(*sub, "--export-ode", a.export_ode_file,
             "Write the rigid 1-D problem (mass, law, nose load moments, stop rule) and "
             "soilpen's answer as JSON for an independent solver; one velocity, --no-cap")
      ->type_name("FILE.json");
  sub->callback([command, &invocation] {
    SimulateArgs& args = command->args;
    args.format = parse_format(command->format, "--format");
    args.use_cap = !command->no_cap;
    args.command_line = invocation.command_line;
    run_simulate(args, invocation.out, command->plot);
  });
}

}  // namespace soilpen::cli
