// Readers of measured data: penetration observations, force and shot histories, fit records.
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "io/text.hpp"
#include "soilpen/fitting/fit.hpp"
#include "soilpen/fitting/observations.hpp"
#include "soilpen/io/io.hpp"

namespace soilpen {

namespace fs = std::filesystem;
using namespace io_detail;

ObservationSet read_observations(const fs::path& path) {
  const CsvTable csv = read_csv(path, {"velocity_mps", "angle_deg", "depth_m"}, {"soil", "shot"});
  ObservationSet set;
  set.file = csv.file;
  set.has_sigma = csv.has_column("sigma_m");
  const std::vector<std::string> known{"velocity_mps", "angle_deg", "depth_m", "sigma_m",
                                       "mass_kg"};
  std::vector<std::size_t> covariate_columns;
  for (std::size_t j = 0; j < csv.columns.size(); ++j) {
    const std::string& name = csv.columns[j];
    const bool text =
        std::find(csv.text_columns.begin(), csv.text_columns.end(), name) != csv.text_columns.end();
    if (text || std::find(known.begin(), known.end(), name) != known.end()) continue;
    covariate_columns.push_back(j);
    set.covariate_names.push_back(name);
  }
  const std::vector<std::string> soil = csv.text("soil");
  const std::vector<std::string> shot = csv.text("shot");
  for (std::size_t i = 0; i < csv.rows.size(); ++i) {
    const int line = csv.line_numbers[i];
    const auto cell = [&](const char* name) { return csv.rows[i][csv.column(name)]; };
    Observation o;
    o.line = line;
    o.velocity_mps = cell("velocity_mps");
    o.angle_deg = cell("angle_deg");
    o.depth_m = cell("depth_m");
    if (!(o.velocity_mps > 0)) {
      throw InputError(csv.file, line, "velocity_mps",
                       fmt::format("an impact velocity > 0 m/s, got {}", o.velocity_mps));
    }
    if (!(o.angle_deg > 0 && o.angle_deg <= 90)) {
      throw InputError(csv.file, line, "angle_deg",
                       fmt::format("an impact angle in (0, 90] degrees, got {}", o.angle_deg));
    }
    if (!(o.depth_m > 0)) {
      throw InputError(csv.file, line, "depth_m",
                       fmt::format("a penetration depth > 0 m, got {}", o.depth_m));
    }
    if (set.has_sigma) {
      o.sigma_m = cell("sigma_m");
      if (!(o.sigma_m > 0)) {
        throw InputError(csv.file, line, "sigma_m",
                         fmt::format("a standard deviation > 0 m, got {}", o.sigma_m));
      }
    }
    if (csv.has_column("mass_kg")) {
      o.mass_kg = cell("mass_kg");
      if (!(o.mass_kg > 0)) {
        throw InputError(csv.file, line, "mass_kg",
                         fmt::format("a mass > 0 kg, got {}", o.mass_kg));
      }
    }
    o.soil = soil[i];
    o.shot = shot[i];
    for (std::size_t k = 0; k < covariate_columns.size(); ++k) {
      o.covariates[set.covariate_names[k]] = csv.rows[i][covariate_columns[k]];
    }
    set.rows.push_back(std::move(o));
  }
  return set;
}

ForceHistory read_force_history(const fs::path& path) {
  const CsvTable csv = read_csv(path, {"force_N"});
  ForceHistory history;
  history.file = csv.file;
  const bool by_time = csv.has_column("t_s");
  const bool by_depth = csv.has_column("depth_m");
  if (!by_time && !by_depth) {
    throw InputError(csv.file, 0, "t_s",
                     fmt::format("a column 't_s' or 'depth_m' beside 'force_N' (found: {})",
                                 join(csv.columns, ", ")));
  }
  if (csv.rows.size() < 3) {
    throw InputError(csv.file, csv.line_numbers.back(), "",
                     fmt::format("at least 3 rows of a force history, got {}", csv.rows.size()));
  }
  const bool weighted = csv.has_column("sigma_N");
  for (std::size_t i = 0; i < csv.rows.size(); ++i) {
    const int line = csv.line_numbers[i];
    const auto cell = [&](const char* name) { return csv.rows[i][csv.column(name)]; };
    if (by_time) {
      const double t = cell("t_s");
      if (!(t >= 0))
        throw InputError(csv.file, line, "t_s", fmt::format("a time >= 0 s, got {}", t));
      if (i > 0 && !(t > history.t_s.back())) {
        throw InputError(
            csv.file, line, "t_s",
            fmt::format("strictly increasing times, got {} after {}", t, history.t_s.back()));
      }
      history.t_s.push_back(t);
    }
    if (by_depth) {
      const double z = cell("depth_m");
      if (i > 0 && !(z >= history.depth_m.back())) {
        throw InputError(
            csv.file, line, "depth_m",
            fmt::format("non-decreasing depths, got {} after {}", z, history.depth_m.back()));
      }
      history.depth_m.push_back(z);
    }
    history.force_N.push_back(cell("force_N"));
    if (weighted) {
      const double s = cell("sigma_N");
      if (!(s > 0)) {
        throw InputError(csv.file, line, "sigma_N",
                         fmt::format("a standard deviation > 0 N, got {}", s));
      }
      history.sigma_N.push_back(s);
    }
    history.lines.push_back(line);
  }
  return history;
}

const char* to_string(HistoryKind kind) {
  switch (kind) {
    case HistoryKind::force_vs_depth:
      return "force_vs_depth";
    case HistoryKind::velocity_vs_time:
      return "velocity_vs_time";
    case HistoryKind::deceleration_vs_time:
      return "deceleration_vs_time";
  }
  return "?";
}

ShotHistory read_shot_history(const fs::path& path) {
  const CsvTable csv = read_csv(path, {"shot"}, {"shot"});
  struct Layout {
    HistoryKind kind;
    const char *x, *y, *sigma;
  };
  const Layout layouts[] = {
      {HistoryKind::force_vs_depth, "depth_m", "force_N", "sigma_N"},
      {HistoryKind::velocity_vs_time, "t_s", "velocity_mps", "sigma_mps"},
      {HistoryKind::deceleration_vs_time, "t_s", "deceleration_mps2", "sigma_mps2"}};
  const Layout* layout = nullptr;
  for (const Layout& l : layouts) {
    if (csv.has_column(l.y)) layout = &l;
  }
  if (!layout) {
    throw InputError(csv.file, 0, "",
                     fmt::format("columns depth_m, force_N, sigma_N or t_s, velocity_mps, "
                                 "sigma_mps or t_s, deceleration_mps2, sigma_mps2 (found: {})",
                                 join(csv.columns, ", ")));
  }
  for (const char* column : {layout->x, layout->sigma}) {
    if (!csv.has_column(column)) {
      throw InputError(csv.file, 0, column,
                       fmt::format("a column '{}' beside '{}' (found: {})", column, layout->y,
                                   join(csv.columns, ", ")));
    }
  }
  if (csv.rows.size() < 3) {
    throw InputError(csv.file, csv.line_numbers.back(), "",
                     fmt::format("at least 3 rows of a history, got {}", csv.rows.size()));
  }
  ShotHistory history;
  history.file = csv.file;
  history.kind = layout->kind;
  const std::vector<std::string> shots = csv.text("shot");
  history.shot = shots.front();
  for (std::size_t i = 0; i < csv.rows.size(); ++i) {
    const int line = csv.line_numbers[i];
    if (shots[i] != history.shot || shots[i].empty()) {
      throw InputError(
          csv.file, line, "shot",
          fmt::format("one non-empty shot id throughout ('{}'), got '{}'", history.shot, shots[i]));
    }
    const double x = csv.rows[i][csv.column(layout->x)];
    const double s = csv.rows[i][csv.column(layout->sigma)];
    if (i > 0 && !(x > history.x.back())) {
      throw InputError(
          csv.file, line, layout->x,
          fmt::format("strictly increasing values, got {} after {}", x, history.x.back()));
    }
    if (!(s > 0)) {
      throw InputError(csv.file, line, layout->sigma,
                       fmt::format("a standard deviation > 0, got {}", s));
    }
    history.x.push_back(x);
    history.y.push_back(csv.rows[i][csv.column(layout->y)]);
    history.sigma.push_back(s);
  }
  return history;
}

FitRecord read_fit_record(const fs::path& path) {
  const std::string file = path.string();
  const std::string text = read_whole_file(path);
  nlohmann::json record;
  try {
    record = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(file, 0, "", fmt::format("a JSON fit record ({})", e.what()));
  }
  if (!record.is_object()) throw InputError(file, 0, "", "a JSON object (a fit record)");
  const auto kind = record.find("kind");
  if (kind == record.end() || !kind->is_string()) {
    throw InputError(file, 0, "kind", "a string naming the kind of fit");
  }
  FitRecord out;
  out.file = file;
  out.kind = kind->get<std::string>();
  if (out.kind != "penetration" && out.kind != "force") {
    throw InputError(file, 0, "kind",
                     fmt::format("a record of `soilpen fit penetration` or `fit force` (kind "
                                 "penetration or force), got '{}'",
                                 out.kind));
  }
  const auto law = record.find("law");
  if (law == record.end() || !law->is_object()) {
    throw InputError(file, 0, "law", "an object with the fitted resistance law");
  }
  const auto number = [&](const nlohmann::json& table, const std::string& key,
                          const std::string& where) {
    const auto it = table.find(key);
    if (it == table.end() || !it->is_number()) {
      throw InputError(file, 0, where + key, "a number");
    }
    return it->get<double>();
  };
  out.law.static_Pa = number(*law, "static_Pa", "law.");
  out.law.inertial_B = number(*law, "inertial_B", "law.");
  out.law.linear_Pa_s_per_m = number(*law, "linear_Pa_s_per_m", "law.");
  out.law.density_kg_m3 = number(*law, "density_kg_m3", "law.");
  if (!out.law.valid()) {
    throw InputError(file, 0, "law", "a valid law (R, B, C >= 0, density > 0, all finite)");
  }
  if (record.contains("friction_soil")) {
    const double mu = number(record, "friction_soil", "");
    if (!(mu >= 0 && mu <= 1)) throw InputError(file, 0, "friction_soil", "a value in [0, 1]");
    out.friction_soil = mu;
  }
  return out;
}

}  // namespace soilpen
