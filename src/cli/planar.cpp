// `soilpen simulate --model planar`: parses nothing itself (main.cpp does), calls the planar
// model per velocity and prints.
#include "planar.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common.hpp"
#include "soilpen/body/imitator.hpp"
#include "soilpen/errors.hpp"
#include "soilpen/io/io.hpp"
#include "soilpen/penetration/planar.hpp"
#include "soilpen/soil/soil.hpp"
#include "soilpen/soil/soil_law.hpp"

#ifndef SOILPEN_VERSION
#define SOILPEN_VERSION "unknown"
#endif

namespace soilpen::cli {

namespace {

using json = nlohmann::ordered_json;

constexpr const char* kCapNote =
    "not modelled in the planar model (the rigid nose alone; use --model 1d for the cap)";

std::string g6(double x, const char* unit = "") {
  std::string s = fmt::format("{:.6g}", x);
  if (*unit != '\0') s += fmt::format(" {}", unit);
  return s;
}

const char* exit_kind(const PlanarResult& r) {
  return r.broached ? "broached" : r.ricochet ? "ricochet" : "no";
}

json record_json(const PlanarResult& r, const ResistanceLaw& law, const std::string& soil,
                 const std::string& imitator, const PlanarOptions& options) {
  return json{{"model", "planar"},
              {"depth_m", r.depth_m},
              {"max_depth_m", r.max_depth_m},
              {"path_m", r.path_m},
              {"horizontal_m", r.horizontal_m},
              {"time_s", r.time_s},
              {"impact_velocity_mps", r.impact_velocity_mps},
              {"impact_angle_deg", r.impact_angle_deg},
              {"impact_energy_J", r.impact_energy_J},
              {"final_pitch_deg", r.final_pitch_deg},
              {"final_path_angle_deg", r.final_path_angle_deg},
              {"final_velocity_mps", r.final_velocity_mps},
              {"final_kinetic_energy_J", r.final_kinetic_energy_J},
              {"final_rotational_energy_J", r.final_rotational_energy_J},
              {"soil_work_J", r.soil_work_J},
              {"gravity_work_J", r.gravity_work_J},
              {"energy_balance_rel_error", r.energy_balance_rel_error},
              {"peak_force_N", r.peak_force_N},
              {"left_soil", r.left_soil},
              {"broached", r.broached},
              {"ricochet", r.ricochet},
              {"turned_upward", r.turned_upward},
              {"stop_reason", to_string(r.stop_reason)},
              {"steps", r.steps},
              {"mass",
               {{"mass_kg", r.mass.mass_kg},
                {"centre_of_mass_from_tip_m", r.mass.centre_of_mass_from_tip_m},
                {"pitch_inertia_kg_m2", r.mass.pitch_inertia_kg_m2},
                {"centre_of_mass", r.mass.centre_of_mass_given ? "given" : "uniform solid"},
                {"pitch_inertia", r.mass.pitch_inertia_given ? "given" : "uniform solid"}}},
              {"cap", kCapNote},
              {"law",
               {{"static_Pa", law.static_Pa},
                {"inertial_B", law.inertial_B},
                {"linear_Pa_s_per_m", law.linear_Pa_s_per_m},
                {"density_kg_m3", law.density_kg_m3}}},
              {"options",
               {{"sectors", options.sectors},
                {"rings", options.rings},
                {"stop_velocity_mps", options.stop_velocity_mps},
                {"t_max_s", options.t_max_s},
                {"rel_tol", options.rel_tol}}},
              {"soil_file", soil},
              {"imitator_file", imitator}};
}

std::string history_csv(const PlanarResult& r, const SimulateArgs& args, const std::string& soil,
                        const std::string& imitator) {
  std::string csv = printable(fmt::format("# soilpen {}: {} (soil {}, imitator {}; planar model)",
                                          SOILPEN_VERSION, args.command_line, soil, imitator)) +
                    "\n";
  csv +=
      "t_s,x_m,depth_m,pitch_deg,speed_mps,pitch_rate_rad_s,force_x_N,force_z_N,moment_N_m,"
      "path_m\n";
  for (std::size_t i = 0; i < r.history.size(); ++i) {
    const PlanarSample& s = r.history[i];
    const std::vector<double> row{
        s.t_s,       s.x_m,       s.depth_m,    s.pitch_deg, s.speed_mps, s.pitch_rate_rad_s,
        s.force_x_N, s.force_z_N, s.moment_N_m, s.path_m};
    for (const double x : row)
      if (!std::isfinite(x))
        throw NumericalError(fmt::format("history sample {} (t = {} s) is not finite", i, s.t_s));
    csv += fmt::format("{}\n", fmt::join(row, ","));
  }
  return csv;
}

}  // namespace

void run_simulate_planar(const SimulateArgs& args, std::ostream& out) {
  if (!(args.stop_velocity_mps > 0)) {
    bad_option("--stop-velocity",
               "a stop velocity > 0 m/s with --model planar (it stops on the speed of the "
               "centre of mass)",
               fmt::format("{}", args.stop_velocity_mps));
  }
  const std::string soil_file = soil_file_or_default(args.soil_file);
  const std::string imitator_file = imitator_file_or_default(args.imitator_file);
  const Soil soil = read_soil(soil_file);
  const Imitator imitator = read_imitator(imitator_file);
  const SoilLaw soil_law = derive_soil_law(soil);
  const PlanarModel model(imitator, soil_law.law);
  PlanarOptions options;
  options.stop_velocity_mps = args.stop_velocity_mps;
  options.t_max_s = args.t_max_s;
  options.record_history = !args.history_file.empty();

  std::vector<PlanarResult> results;
  json records = json::array();
  for (const double v : args.velocities_mps) {
    ImpactConditions impact;
    impact.velocity_mps = v;
    impact.angle_deg = args.angle_deg;
    PlanarResult r = model.solve(impact, options);
    json record = record_json(r, soil_law.law, soil_file, imitator_file, options);
    require_finite(record, fmt::format("velocity {} m/s", v));
    records.push_back(std::move(record));
    results.push_back(std::move(r));
  }
  if (!args.history_file.empty())
    write_file_atomically(args.history_file,
                          history_csv(results.front(), args, soil_file, imitator_file));

  if (args.format == Format::json) {
    out << (records.size() == 1 ? records.front() : records).dump(2) << "\n";
    return;
  }
  const MassProperties& mp = model.mass();
  out << fmt::format("model     planar (3-DOF: x, z, pitch)\n");
  out << fmt::format("soil      {} ({})\n", soil.name, soil_file);
  out << fmt::format("imitator  {} ({}, {} kg, {} mm)\n", imitator.name, imitator_file,
                     g6(imitator.mass_kg), g6(imitator.diameter_m * 1e3));
  out << fmt::format(
      "mass      centre of mass {} mm from the tip ({}), pitch inertia {} kg m^2 ({})\n",
      g6(mp.centre_of_mass_from_tip_m * 1e3), mp.centre_of_mass_given ? "given" : "uniform solid",
      g6(mp.pitch_inertia_kg_m2), mp.pitch_inertia_given ? "given" : "uniform solid");
  const ResistanceLaw& law = soil_law.law;
  out << fmt::format("law       R = {} Pa, B = {}, C = {} Pa s/m, rho = {} kg/m^3\n",
                     g6(law.static_Pa), g6(law.inertial_B), g6(law.linear_Pa_s_per_m),
                     g6(law.density_kg_m3));
  out << fmt::format("stop at   {} or t = {}\n", g6(args.stop_velocity_mps, "m/s"),
                     g6(args.t_max_s * 1e3, "ms"));
  out << fmt::format("cap       {}\n", kCapNote);
  for (const PlanarResult& r : results) {
    out << fmt::format("\nimpact {} at {} deg\n", g6(r.impact_velocity_mps, "m/s"),
                       g6(r.impact_angle_deg));
    out << fmt::format("  depth            {} (deepest {})\n", g6(r.depth_m, "m"),
                       g6(r.max_depth_m, "m"));
    out << fmt::format("  path             {} (horizontal {})\n", g6(r.path_m, "m"),
                       g6(r.horizontal_m, "m"));
    out << fmt::format("  time             {}\n", g6(r.time_s * 1e3, "ms"));
    out << fmt::format("  final pitch      {} deg (path {} deg, speed {})\n", g6(r.final_pitch_deg),
                       g6(r.final_path_angle_deg), g6(r.final_velocity_mps, "m/s"));
    out << fmt::format("  left the soil    {}{}\n", exit_kind(r),
                       r.turned_upward ? " (the path turned upward)" : "");
    out << fmt::format("  stop reason      {}\n", to_string(r.stop_reason));
    out << fmt::format("  soil work        {} of {} (energy balance error {})\n",
                       g6(r.soil_work_J, "J"), g6(r.impact_energy_J, "J"),
                       g6(r.energy_balance_rel_error));
  }
  if (!args.history_file.empty())
    out << fmt::format("\nhistory: {} ({} samples)\n", args.history_file,
                       results.front().history.size());
}

}  // namespace soilpen::cli
