// `soilpen law`: the soil's resistance law, its constants and how it was derived (hydrostat
// fit, cavity-expansion table, fit quality), as text or JSON.
#include "law.hpp"

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <memory>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>

#include "common.hpp"
#include "soilpen/io/io.hpp"
#include "soilpen/soil/cavity_expansion.hpp"
#include "soilpen/soil/hydrostat.hpp"
#include "soilpen/soil/law_cache.hpp"
#include "soilpen/soil/resistance_law.hpp"
#include "soilpen/soil/soil.hpp"
#include "soilpen/soil/soil_law.hpp"

namespace soilpen::cli {

using json = nlohmann::ordered_json;

namespace {

json fit_range_json(const FitRangeReport& report) {
  json errors = json::array();
  for (const FitErrorBand& band : report.bands)
    errors.push_back(json{{"regime", band.regime},
                          {"range", band.inside ? "inside" : "outside"},
                          {"points", band.points},
                          {"rms_relative_error", band.rms_relative_error},
                          {"max_relative_error", band.max_relative_error}});
  return json{{"velocity_range_mps", {report.velocity_low_mps, report.velocity_high_mps}},
              {"from_soil_file", report.from_soil_file},
              {"errors", std::move(errors)}};
}

json law_report_json(const SoilLaw& soil_law, const std::string& soil,
                     const FitRangeReport& range) {
  json j{{"soil", soil}, {"law", law_json(soil_law)}};
  if (soil_law.from_override) return j;
  if (soil_law.fit) {
    const ResistanceFit& f = *soil_law.fit;
    j["resistance_fit"] = json{{"rms_relative_error", f.rms_relative_error},
                               {"max_relative_error", f.max_relative_error},
                               {"points", f.points},
                               {"with_linear_term", f.with_linear_term}};
    j["fit_range"] = fit_range_json(range);
  }
  if (soil_law.hydrostat) j["hydrostat"] = hydrostat_fit_json(*soil_law.hydrostat);
  if (soil_law.cavity) {
    const CavityExpansionTable& c = *soil_law.cavity;
    json table = json::array();
    for (const CavityPoint& p : c.points) {
      table.push_back(json{{"velocity_mps", p.velocity_mps},
                           {"radial_stress_Pa", p.radial_stress_Pa},
                           {"law_stress_Pa", soil_law.law.normal_stress(p.velocity_mps)},
                           {"front_speed_mps", p.front_speed_mps},
                           {"wall_strain", p.wall_strain},
                           {"regime", p.regime}});
    }
    j["cavity_expansion"] =
        json{{"elastic_wave_speed_mps", c.elastic_wave_speed_mps}, {"table", std::move(table)}};
  }
  return j;
}

void print_law_text(std::ostream& out, const SoilLaw& soil_law, const Soil& soil,
                    const std::string& soil_file, const FitRangeReport& range) {
  const ResistanceLaw& law = soil_law.law;
  out << fmt::format("soil: {} ({})\n", soil.name, soil_file);
  out << "resistance law  sigma_n = R + B rho vn^2 + C vn"
      << (soil_law.from_override ? "  [override from the soil file]\n"
                                 : "  [derived by cavity expansion]\n");
  TextBlock l;
  l.row("R (static)", num(law.static_Pa, "Pa"));
  l.row("B (inertial)", num(law.inertial_B));
  l.row("C (linear)", num(law.linear_Pa_s_per_m, "Pa s/m"));
  l.row("rho", num(law.density_kg_m3, "kg/m^3"));
  l.print(out, "  ");
  if (soil_law.from_override) return;

  if (soil_law.fit) {
    const ResistanceFit& f = *soil_law.fit;
    out << "resistance fit\n";
    TextBlock b;
    b.row("rms relative error", num(f.rms_relative_error));
    b.row("max relative error", num(f.max_relative_error));
    b.row("points", fmt::format("{}", f.points));
    b.row("linear term fitted", f.with_linear_term ? "yes" : "no");
    b.print(out, "  ");
    out << fmt::format("fit error by regime, range {}..{} m/s ({})\n", num(range.velocity_low_mps),
                       num(range.velocity_high_mps),
                       range.from_soil_file ? "[resistance_fit] of the soil file, fitted there"
                                            : "default: the trainer's; fitted on the whole table");
    TextBlock e;
    for (const FitErrorBand& band : range.bands)
      e.row(fmt::format("{} {}", band.regime, band.inside ? "inside" : "outside"),
            fmt::format("rms {}, max {} ({} points)", num(band.rms_relative_error),
                        num(band.max_relative_error), band.points));
    e.print(out, "  ");
  }
  if (soil_law.hydrostat) {
    const HydrostatFit& h = *soil_law.hydrostat;
    out << "hydrostat fit  p = K0 e / (1 - e/e_lock)^m\n";
    TextBlock b;
    b.row("K0 (initial modulus)", num(h.law.initial_modulus_Pa * 1e-6, "MPa"));
    b.row("e_lock (locking strain)", num(h.law.locking_strain));
    b.row("m (exponent)", num(h.law.exponent));
    b.row("rms residual", num(h.rms_residual_Pa, "Pa"));
    b.row("max residual", num(h.max_abs_residual_Pa, "Pa"));
    b.row("modulus at last point",
          fmt::format("{} (strain {:.6g})", num(h.modulus_at_max_data_Pa * 1e-6, "MPa"),
                      h.max_data_strain));
    b.row("NLopt result", fmt::format("{} ({} evaluations)", h.nlopt_result, h.evaluations));
    b.print(out, "  ");
  }
  if (soil_law.cavity) {
    const CavityExpansionTable& c = *soil_law.cavity;
    out << fmt::format("cavity expansion sigma_r(V)  (elastic wave speed {})\n",
                       num(c.elastic_wave_speed_mps, "m/s"));
    out << fmt::format("  {:>8}  {:>12}  {:>12}  {:>9}  {:>10}  {}\n", "V m/s", "sigma_r MPa",
                       "law MPa", "rel. err", "front m/s", "regime");
    for (const CavityPoint& p : c.points) {
      const double fitted = law.normal_stress(p.velocity_mps);
      const std::string rel =
          p.radial_stress_Pa != 0
              ? fmt::format("{:>9.2e}", (fitted - p.radial_stress_Pa) / p.radial_stress_Pa)
              : fmt::format("{:>9}", "-");
      out << fmt::format("  {:>8.3f}  {:>12.6g}  {:>12.6g}  {}  {:>10.4g}  {}\n", p.velocity_mps,
                         p.radial_stress_Pa * 1e-6, fitted * 1e-6, rel, p.front_speed_mps,
                         p.regime);
    }
  }
}

}  // namespace

void run_law(const LawArgs& args, std::ostream& out) {
  const std::string soil_file = soil_file_or_default(args.soil_file);
  const Soil soil = read_soil(soil_file);
  const SoilLaw soil_law = derive_soil_law_cached(soil);
  const FitRangeReport range = fit_range_report(soil, soil_law);
  const json report = law_report_json(soil_law, soil_file, range);
  require_finite(report, "");
  if (args.format == Format::json) {
    out << report.dump(2) << "\n";
    return;
  }
  print_law_text(out, soil_law, soil, soil_file, range);
}

void add_law(CLI::App& app, const Invocation& invocation) {
  struct Command {
    LawArgs args;
    std::string format = "text";
  };
  const auto command = std::make_shared<Command>();
  CLI::App* sub = app.add_subcommand(
      "law",
      "The soil's resistance law sigma_n = R + B rho vn^2 + C vn: its constants, the hydrostat "
      "fit, the cavity-expansion table sigma_r(V) and the fit quality.");
  add_soil_option(*sub, command->args.soil_file);
  add_format_option(*sub, command->format, {"text", "json"});
  sub->callback([command, &invocation] {
    command->args.format = parse_format(command->format, "--format");
    run_law(command->args, invocation.out);
  });
}

}  // namespace soilpen::cli
