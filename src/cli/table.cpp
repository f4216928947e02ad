#include "table.hpp"

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <memory>
#include <nlohmann/json.hpp>
#include <ostream>
#include <stdexcept>

#include "common.hpp"
#include "soilpen/errors.hpp"
#include "soilpen/flight/table.hpp"
#include "soilpen/flight/table_record.hpp"
#include "soilpen/io/io.hpp"
#include "soilpen/reliability/reliability.hpp"
#include "soilpen/reliability/uncertainty.hpp"

namespace soilpen::cli {

namespace {

using json = nlohmann::json;

/// A text cell of the CSV: quoted, an inner quote doubled (RFC 4180), control bytes escaped
/// (printable), so that a soil or charge name cannot break or forge a row.
std::string csv_text(const std::string& text) {
  std::string cell = "\"";
  for (const char c : printable(text)) cell += c == '"' ? std::string("\"\"") : std::string(1, c);
  return cell + "\"";
}

struct Column {
  const char* header;  // text/md header, with the unit
  const char* key;     // JSON/CSV key, SI suffix
};

// One place for the columns: every format prints the same ones in the same order.
const std::vector<Column> kColumns = {
    {"soil", "soil"},
    {"charge", "charge"},
    {"v0 m/s", "muzzle_velocity_mps"},
    {"angle deg", "firing_angle_deg"},
    {"range m", "range_m"},
    {"flight s", "flight_time_s"},
    {"v_imp m/s", "impact_velocity_mps"},
    {"imp. angle deg", "impact_angle_deg"},
    {"depth m", "depth_m"},
    {"path m", "path_m"},
    {"peak F CFC kN", "peak_force_filtered_N"},
    {"cap E J", "cap_energy_J"},
    {"margin J", "margin_J"},
    {"initiated", "initiated"},
};

// With --compare young: Young's path (along the path, like soilpen's), S and N used, and
// whether the case is inside Young's range (path >= 3 calibres).
const std::vector<Column> kYoungColumns = {
    {"Young path m", "young_path_m"},
    {"S", "young_s_number"},
    {"N", "young_nose_coefficient"},
    {"Young valid", "young_valid"},
};

// A cell as text: numbers with a precision that suits the quantity.
std::string cell(const json& r, const std::string& key) {
  const json& v = r.at(key);
  if (v.is_null()) return "-";
  if (v.is_boolean()) return v.get<bool>() ? "yes" : "no";
  if (v.is_string()) return v.get<std::string>();
  const double x = v.get<double>();
  if (key == "peak_force_filtered_N") return fmt::format("{:.2f}", x / 1000);
  if (key == "depth_m" || key == "path_m" || key == "flight_time_s" || key == "young_path_m")
    return fmt::format("{:.4f}", x);
  if (key == "cap_energy_J" || key == "criterion_energy_J" || key == "margin_J" ||
      key == "p_initiation" || key == "young_nose_coefficient")
    return fmt::format("{:.3f}", x);
  return fmt::format("{:.2f}", x);
}

// P(initiation) per row: crude Monte Carlo of the cap limit state with the spec's scatter
// centred on the row's impact velocity, angle and soil density; the soil law and imitator
// are the row's (the spec's soil and imitator files are not used here).
void add_initiation_probability(const TableArgs& args, const Imitator& imitator,
                                const std::vector<Soil>& soils, const std::vector<TableRow>& rows,
                                json& records, std::vector<Column>& columns) {
  if (!args.use_cap) throw std::invalid_argument("--spec: needs the cap (drop --no-cap)");
  if (args.spec_samples < 1)
    throw std::invalid_argument("--spec-samples: expected a sample count >= 1");
  if (args.threads < 1) throw std::invalid_argument("--threads: expected >= 1");
  const UncertaintySpec spec = read_uncertainty_spec(args.spec_file);
  const ThreadEvaluator evaluator(args.threads);
  MonteCarloOptions mc;
  mc.seed = args.seed;
  mc.max_samples = args.spec_samples;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const TableRow& row = rows[i];
    const Soil* soil = nullptr;
    for (const Soil& s : soils)
      if (s.source == row.soil_file && s.name == row.soil) soil = &s;
    const ResistanceLaw& law = cached_soil_law(*soil).law;
    const CapLimitState g =
        CapLimitState(spec, imitator, law)
            .recentred({row.flight.impact_velocity_mps, row.flight.impact_angle_deg},
                       law.density_kg_m3);
    const MonteCarloResult r = crude_monte_carlo(
        g.dimension(), [&g](std::span<const double> u) { return g(u); }, evaluator, mc);
    records[i]["p_initiation"] = 1 - r.p_failure;
    records[i]["p_initiation_ci_low"] = 1 - r.ci_high;
    records[i]["p_initiation_ci_high"] = 1 - r.ci_low;
    records[i]["spec_samples"] = r.state.samples;
    records[i]["spec_solver_failures"] = r.state.solver_failures.size();
  }
  columns.push_back({"P(init)", "p_initiation"});
}

}  // namespace

void run_table(const TableArgs& args, std::ostream& out) {
  if (args.format != "text" && args.format != "csv" && args.format != "json" && args.format != "md")
    throw std::invalid_argument("--format: expected text, csv, json or md, got " + args.format);
  TableOptions options;
  options.firing_angles_deg = args.angles_deg;
  options.target_height_m = args.target_height_m;
  options.trajectory.use_cap = args.use_cap;
  validate_as_options(
      options, "TableOptions",
      {{"firing_angles_deg", "--angles"}, {"target_height_m", "--target-height-m"}});

  const std::string charges_file = args.charges_file.empty()
                                       ? (default_data_dir() / "charges.toml").string()
                                       : args.charges_file;
  const std::string imitator_file = imitator_file_or_default(args.imitator_file);
  std::vector<Soil> soils;
  if (args.soil_files.empty()) soils.push_back(read_soil(default_soil_file()));
  for (const std::string& f : args.soil_files) soils.push_back(read_soil(f));
  const Imitator imitator = read_imitator(imitator_file);
  const std::vector<Charge> charges = read_charges(charges_file);

  const YoungComparison young(args.young, imitator);
  std::vector<Column> columns = kColumns;
  // With the stud-capsule criterion the quantity compared with the threshold is not the cap
  // energy: a column for it beside the margin (under cap_energy it would repeat "cap E J").
  if (args.use_cap && imitator.cap && imitator.cap->criterion == InitiationCriterion::stud_contact)
    columns.insert(std::find_if(columns.begin(), columns.end(),
                                [](const Column& c) { return std::string(c.key) == "margin_J"; }),
                   Column{"stud E J", "criterion_energy_J"});
  if (args.young.enabled())
    columns.insert(columns.end(), kYoungColumns.begin(), kYoungColumns.end());

  const std::vector<TableRow> rows = charge_angle_table(soils, imitator, charges, options);
  json records = json::array();
  std::vector<std::string> soils_without_s;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const TableRow& row = rows[i];
    json r = table_record(row);
    if (args.young.enabled()) {
      // rows come soil by soil, charges x angles each
      const Soil& soil = soils.at(i / (charges.size() * args.angles_deg.size()));
      const auto e =
          young.estimate(soil, row.flight.impact_velocity_mps, row.flight.impact_angle_deg);
      if (!e && std::find(soils_without_s.begin(), soils_without_s.end(), soil.name) ==
                    soils_without_s.end())
        soils_without_s.push_back(soil.name);
      add_young_json(r, e);
    }
    records.push_back(std::move(r));
  }
  if (!args.spec_file.empty())
    add_initiation_probability(args, imitator, soils, rows, records, columns);

  if (args.format == "json") {
    out << records.dump(2) << "\n";
    return;
  }
  if (args.format == "csv") {
    for (std::size_t j = 0; j < columns.size(); ++j) out << (j ? "," : "") << columns[j].key;
    out << "\n";
    for (const json& r : records) {
      for (std::size_t j = 0; j < columns.size(); ++j) {
        const json& v = r.at(columns[j].key);
        out << (j ? "," : "");
        if (v.is_string())
          out << csv_text(v.get<std::string>());
        else if (v.is_null())
          out << "";
        else if (v.is_boolean())
          out << (v.get<bool>() ? "true" : "false");
        else
          out << fmt::format("{:.9g}", v.get<double>());
      }
      out << "\n";
    }
    return;
  }
  // Text and Markdown: aligned columns, units in the header.
  std::vector<std::vector<std::string>> cells;
  std::vector<std::size_t> width(columns.size());
  for (std::size_t j = 0; j < columns.size(); ++j) width[j] = std::string(columns[j].header).size();
  for (const json& r : records) {
    std::vector<std::string> line;
    for (std::size_t j = 0; j < columns.size(); ++j) {
      line.push_back(cell(r, columns[j].key));
      width[j] = std::max(width[j], line.back().size());
    }
    cells.push_back(std::move(line));
  }
  const bool md = args.format == "md";
  auto print_line = [&](const std::vector<std::string>& line) {
    if (md) out << "| ";
    for (std::size_t j = 0; j < line.size(); ++j) {
      const bool left = j < 2;
      out << (left ? fmt::format("{:<{}}", line[j], width[j])
                   : fmt::format("{:>{}}", line[j], width[j]));
      const bool last = j + 1 == line.size();
      out << (md ? (last ? " |" : " | ") : (last ? "" : "  "));
    }
    out << "\n";
  };
  std::vector<std::string> header;
  for (const Column& c : columns) header.push_back(c.header);
  print_line(header);
  if (md) {
    out << "|";
    for (std::size_t j = 0; j < columns.size(); ++j)
      out << (j < 2 ? ":" : "") << std::string(width[j] + 1, '-') << (j < 2 ? "" : ":") << "|";
    out << "\n";
  } else {
    std::size_t total = 0;
    for (std::size_t w : width) total += w + 2;
    out << std::string(total - 2, '-') << "\n";
  }
  for (const auto& line : cells) print_line(line);
  if (!md)
    out << fmt::format("imitator {}, charges {}, target height {} m{}\n", imitator_file,
                       charges_file, args.target_height_m, args.use_cap ? "" : ", no cap");
  if (!md && !args.spec_file.empty())
    out << fmt::format("P(init): crude Monte Carlo, {} samples per row, seed {}, spec {}\n",
                       args.spec_samples, args.seed, args.spec_file);
  if (!md && args.young.enabled()) {
    out << fmt::format(
        "Young (SAND97-2426): path along the impact direction at the impact speed and angle; "
        "S from {}, N = {:.3f}; valid = path >= {} calibres\n",
        young.s_file().empty() ? std::string("--young-s") : young.s_file(),
        young.nose_coefficient(), kYoungMinCalibres);
    for (const std::string& name : soils_without_s)
      out << fmt::format("Young: no S-number for soil '{}' (give --young-s)\n", name);
  }
}

void add_table(CLI::App& app, const Invocation& invocation) {
  struct Command {
    TableArgs args;
    bool no_cap = false;
  };
  const auto command = std::make_shared<Command>();
  TableArgs& a = command->args;
  CLI::App* sub = app.add_subcommand(
      "table",
      "The charge x firing-angle (x soil) table: exterior ballistics to the ground, then the "
      "penetration with the cap at the impact speed and angle.");
  add_option(*sub, "--charges", a.charges_file, "Charges TOML (default: <data>/charges.toml)")
      ->type_name("FILE");
  add_option(*sub, "--angles", a.angles_deg,
             "Firing angles in degrees, in (0, 90), comma-separated")
      ->delimiter(',')
      ->capture_default_str()
      ->type_name("DEG[,DEG...]");
  add_option(*sub, "--soil", a.soil_files,
             "Soil TOML(s); several give one block of rows each (default: "
             "<data>/soils/dry_loose_sand.toml)")
      ->type_name("FILE ...");
  add_imitator_option(*sub, a.imitator_file);
  add_option(*sub, "--target-height-m", a.target_height_m,
             "Height of the ground at the target relative to the muzzle, m")
      ->capture_default_str()
      ->type_name("H");
  add_option(*sub, "--spec", a.spec_file,
             "Uncertainty spec: adds P(initiation) per row (crude Monte Carlo)")
      ->type_name("FILE");
  add_option(*sub, "--spec-samples", a.spec_samples, "Samples per row for --spec")
      ->check(count_in(1, 100000000))
      ->capture_default_str();
  add_option(*sub, "--seed", a.seed, "Philox key for --spec")->capture_default_str();
  add_option(*sub, "--threads", a.threads, "Threads for --spec")->capture_default_str();
  sub->add_flag("--no-cap", command->no_cap, "The rigid nose alone, no cap columns");
  add_format_option(*sub, a.format, {"text", "csv", "json", "md"});
  add_young_options(sub, a.young);
  sub->callback([command, &invocation] {
    command->args.use_cap = !command->no_cap;
    run_table(command->args, invocation.out);
  });
}

}  // namespace soilpen::cli
