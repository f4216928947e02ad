// Readers of the soil inputs: the soil TOML and its hydrostat CSV.
#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "io/toml_reader.hpp"
#include "soilpen/io/io.hpp"
#include "soilpen/soil/hydrostat.hpp"
#include "soilpen/soil/resistance_law.hpp"
#include "soilpen/soil/soil.hpp"

namespace soilpen {

namespace fs = std::filesystem;
using namespace io_detail;

HydrostatCurve read_hydrostat_csv(const fs::path& path, std::size_t max_points) {
  const CsvTable csv = read_csv(path, {"ln_volume_ratio", "pressure_MPa"});
  const std::size_t n = csv.rows.size();
  if (n > max_points) {
    throw InputError(csv.file, csv.line_numbers[max_points], "",
                     fmt::format("at most {} hydrostat points{}, got {}", max_points,
                                 max_points == 10 ? " (Mat 14 takes at most 10)" : "", n));
  }
  if (n < 2) {
    throw InputError(csv.file, csv.line_numbers.front(), "",
                     fmt::format("at least 2 hydrostat points, got {}", n));
  }
  const std::size_t jv = csv.column("ln_volume_ratio");
  const std::size_t jp = csv.column("pressure_MPa");

  HydrostatCurve curve;
  curve.source = path.string();
  for (std::size_t i = 0; i < n; ++i) {
    const int line = csv.line_numbers[i];
    const double lnv = csv.rows[i][jv];
    const double p = csv.rows[i][jp];
    if (lnv > 0) {
      throw InputError(
          csv.file, line, "ln_volume_ratio",
          fmt::format("ln(V/V0) <= 0 (Mat 14 sign, compression negative), got {}", lnv));
    }
    if (p < 0) {
      throw InputError(csv.file, line, "pressure_MPa",
                       fmt::format("a pressure >= 0 (compression positive), got {}", p));
    }
    if (i > 0) {
      const double lnv_prev = csv.rows[i - 1][jv];
      const double p_prev = csv.rows[i - 1][jp];
      if (!(lnv < lnv_prev)) {
        throw InputError(
            csv.file, line, "ln_volume_ratio",
            fmt::format("ln_volume_ratio strictly decreasing (compression increasing), got {} "
                        "after {}",
                        lnv, lnv_prev));
      }
      if (!(p > p_prev)) {
        throw InputError(
            csv.file, line, "pressure_MPa",
            fmt::format("pressure increasing with compression, got {} MPa after {} MPa", p,
                        p_prev));
      }
    }
    if (!std::isfinite(p * kMPa)) {  // e.g. 1e303 MPa: finite as read, infinite in Pa
      throw InputError(csv.file, line, "pressure_MPa",
                       fmt::format("a pressure finite in Pa (< 1.8e302 MPa), got {} MPa", p));
    }
    curve.ln_volume_ratio.push_back(lnv);
    curve.pressure_Pa.push_back(p * kMPa);
  }
  return curve;
}

Soil read_soil(const fs::path& path) {
  const toml::table root_table = parse_toml(path);
  const TableReader root(path.string(), root_table, "");
  root.reject_unknown_keys({"name", "mat14", "hydrostat", "resistance", "resistance_fit"});

  Soil soil;
  soil.source = path.string();
  soil.name = root.string("name", "a non-empty string");

  {
    const TableReader t = root.sub("mat14");
    t.reject_unknown_keys({"density_kg_m3", "shear_modulus_MPa", "bulk_unloading_MPa", "a0_MPa2",
                           "a1_MPa", "a2", "pressure_cutoff_MPa", "vcr", "ref"});
    Mat14Constants& m = soil.mat14;
    m.density_kg_m3 = t.number("density_kg_m3", "a finite number > 0 in kg/m^3", positive);
    m.shear_modulus_Pa =
        t.number("shear_modulus_MPa", "a finite number > 0 in MPa", positive, kMPa);
    m.bulk_unloading_Pa =
        t.number("bulk_unloading_MPa", "a finite number > 0 in MPa", positive, kMPa);
    m.a0_Pa2 = t.number("a0_MPa2", "a finite number >= 0 in MPa^2", non_negative, kMPa * kMPa);
    m.a1_Pa = t.number("a1_MPa", "a finite number in MPa", any_value, kMPa);
    m.a2 = t.number("a2", "a finite number >= 0 (dimensionless)", non_negative);
    m.pressure_cutoff_Pa =
        t.number("pressure_cutoff_MPa", "a finite number <= 0 in MPa (tension negative)",
                 non_positive, kMPa);
    m.vcr = t.number("vcr", "a finite number", any_value);
    m.ref = t.number("ref", "a finite number", any_value);
  }

  const toml::table* hydrostat = root.optional_table("hydrostat");
  if (hydrostat != nullptr) {
    const TableReader t = root.sub(*hydrostat, "hydrostat");
    t.reject_unknown_keys({"file"});
    const std::string file =
        t.string("file", "a CSV file name (relative to the soil file's folder)");
    soil.hydrostat = read_hydrostat_csv(path.parent_path() / fs::path(file));
  }

  const toml::table* resistance = root.optional_table("resistance");
  if (resistance != nullptr) {
    const TableReader t = root.sub(*resistance, "resistance");
    t.reject_unknown_keys({"static_Pa", "inertial_B", "linear_Pa_s_per_m"});
    ResistanceLaw law;
    law.static_Pa = t.number("static_Pa", "a finite number >= 0 in Pa", non_negative);
    law.inertial_B = t.number("inertial_B", "a finite number >= 0 (dimensionless)", non_negative);
    law.linear_Pa_s_per_m =
        t.optional_number("linear_Pa_s_per_m", "a finite number >= 0 in Pa s/m", non_negative, 0.0);
    law.density_kg_m3 = soil.mat14.density_kg_m3;
    if (!law.valid()) {
      throw InputError(path.string(), line_of(*resistance), "resistance",
                       "a valid resistance law (finite R, B, C >= 0)");
    }
    soil.resistance_override = law;
  }

  const toml::table* fit = root.optional_table("resistance_fit");
  if (fit != nullptr) {
    const TableReader t = root.sub(*fit, "resistance_fit");
    t.reject_unknown_keys({"velocity_range_mps"});
    ResistanceFitOptions options;
    if (t.find("velocity_range_mps") != nullptr) {
      const std::vector<double> range =
          read_number_array(t, "velocity_range_mps", "an array [low, high] of 2 wall speeds in m/s",
                            "a finite wall speed > 0 in m/s", positive, 2);
      options.velocity_low_mps = range[0];
      options.velocity_high_mps = range[1];
    }
    if (!options.valid()) {
      throw InputError(path.string(), line_of(*t.find("velocity_range_mps")),
                       "resistance_fit.velocity_range_mps",
                       fmt::format("[low, high] with 0 < low < high, got [{}, {}]",
                                   options.velocity_low_mps, options.velocity_high_mps));
    }
    soil.resistance_fit = options;
  }

  if (!soil.hydrostat && !soil.resistance_override) {
    throw InputError(path.string(), 0, "hydrostat",
                     "a [hydrostat] or a [resistance] table (the soil file has neither)");
  }
  return soil;
}

}  // namespace soilpen
