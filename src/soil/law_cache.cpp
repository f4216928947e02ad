#include "soilpen/soil/law_cache.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string_view>

#include "soilpen/errors.hpp"
#include "soilpen/io/io.hpp"

namespace soilpen {

namespace {

using nlohmann::json;

constexpr const char* kFormat = "soilpen law cache 1";

std::string hex(double x) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%a", x);
  return buffer;
}

json law_to_json(const ResistanceLaw& law) {
  return {{"static_Pa", law.static_Pa},
          {"inertial_B", law.inertial_B},
          {"linear_Pa_s_per_m", law.linear_Pa_s_per_m},
          {"density_kg_m3", law.density_kg_m3},
          {"static_gradient_Pa_per_m", law.static_gradient_Pa_per_m},
          {"layer_thickness_m", law.layer_thickness_m},
          {"layer_static_Pa", law.layer_static_Pa}};
}

json to_json(const SoilLaw& s) {
  json j{{"law", law_to_json(s.law)}, {"from_override", s.from_override}};
  if (s.hydrostat) j["hydrostat"] = hydrostat_fit_json(*s.hydrostat);
  if (s.cavity) {
    json points = json::array();
    for (const CavityPoint& p : s.cavity->points)
      points.push_back(
          {p.velocity_mps, p.radial_stress_Pa, p.front_speed_mps, p.wall_strain, p.regime});
    j["cavity"] = {{"elastic_wave_speed_mps", s.cavity->elastic_wave_speed_mps},
                   {"points", points}};
  }
  if (s.fit) {
    j["fit"] = {{"law", law_to_json(s.fit->law)},
                {"rms_relative_error", s.fit->rms_relative_error},
                {"max_relative_error", s.fit->max_relative_error},
                {"points", s.fit->points},
                {"with_linear_term", s.fit->with_linear_term}};
  }
  return j;
}

// A finite double (a NaN or infinity is written as null and fails here).
double number(const json& j, const char* key) {
  const double x = j.at(key).get<double>();
  if (!std::isfinite(x)) throw std::runtime_error("non-finite");
  return x;
}

ResistanceLaw law_from_json(const json& j) {
  ResistanceLaw law;
  law.static_Pa = number(j, "static_Pa");
  law.inertial_B = number(j, "inertial_B");
  law.linear_Pa_s_per_m = number(j, "linear_Pa_s_per_m");
  law.density_kg_m3 = number(j, "density_kg_m3");
  law.static_gradient_Pa_per_m = number(j, "static_gradient_Pa_per_m");
  law.layer_thickness_m = number(j, "layer_thickness_m");
  law.layer_static_Pa = number(j, "layer_static_Pa");
  if (!law.valid()) throw std::runtime_error("invalid law");
  return law;
}

// Throws (anything) when the entry is not a complete, valid derived law.
SoilLaw from_json(const json& j) {
  SoilLaw s;
  s.law = law_from_json(j.at("law"));
  s.from_override = j.at("from_override").get<bool>();
  const json& h = j.at("hydrostat");
  HydrostatFit fit;
  fit.law.initial_modulus_Pa = number(h, "initial_modulus_Pa");
  fit.law.locking_strain = number(h, "locking_strain");
  fit.law.exponent = number(h, "exponent");
  if (!fit.law.valid()) throw std::runtime_error("invalid hydrostat");
  fit.rms_residual_Pa = number(h, "rms_residual_Pa");
  fit.max_abs_residual_Pa = number(h, "max_abs_residual_Pa");
  fit.max_data_strain = number(h, "max_data_strain");
  fit.modulus_at_max_data_Pa = number(h, "modulus_at_max_data_Pa");
  fit.evaluations = h.at("evaluations").get<int>();
  fit.nlopt_result = h.at("nlopt_result").get<std::string>();
  s.hydrostat = fit;
  const json& c = j.at("cavity");
  CavityExpansionTable table;
  table.elastic_wave_speed_mps = number(c, "elastic_wave_speed_mps");
  for (const json& p : c.at("points")) {
    if (p.size() != 5) throw std::runtime_error("bad point");
    CavityPoint point;
    point.velocity_mps = p.at(0).get<double>();
    point.radial_stress_Pa = p.at(1).get<double>();
    point.front_speed_mps = p.at(2).get<double>();
    point.wall_strain = p.at(3).get<double>();
    point.regime = p.at(4).get<std::string>();
    for (double x :
         {point.velocity_mps, point.radial_stress_Pa, point.front_speed_mps, point.wall_strain})
      if (!std::isfinite(x)) throw std::runtime_error("non-finite point");
    table.points.push_back(point);
  }
  if (table.points.empty()) throw std::runtime_error("empty table");
  s.cavity = table;
  const json& f = j.at("fit");
  ResistanceFit rf;
  rf.law = law_from_json(f.at("law"));
  rf.rms_relative_error = number(f, "rms_relative_error");
  rf.max_relative_error = number(f, "max_relative_error");
  rf.points = f.at("points").get<int>();
  rf.with_linear_term = f.at("with_linear_term").get<bool>();
  s.fit = rf;
  return s;
}

// Bound on an entry read: a derived law with its cavity-expansion table is some 10 kB.
constexpr std::uintmax_t kMaxEntryBytes = std::uintmax_t{4} << 20;

// The SHA-256 of an entry's content: its key text and its law, as written.
std::string content_sha256(const json& key, const json& soil_law) {
  return sha256_hex(json{{"key", key}, {"soil_law", soil_law}}.dump());
}

void note(const std::filesystem::path& entry, const std::string& what) {
  std::fprintf(stderr, "soilpen: note: law cache entry %s %s\n", entry.string().c_str(),
               what.c_str());
}

// The law of the entry when it can be used; otherwise nullopt, with a note on stderr for an
// entry that is there but unusable, and `writable` false when the path is not a regular file
// (a link, FIFO or device is never read, nor replaced).
std::optional<SoilLaw> read_entry(const std::filesystem::path& entry, const std::string& key,
                                  bool& writable) {
  std::optional<std::string> text;
  try {
    text = read_regular_file(entry, kMaxEntryBytes);
  } catch (const InputError& e) {
    std::error_code ec;
    writable = std::filesystem::is_regular_file(std::filesystem::symlink_status(entry, ec));
    note(entry,
         fmt::format("is not used ({}){}", e.expected(),
                     writable ? ": derived again and replaced" : ": derived, left as it is"));
    return std::nullopt;
  }
  if (!text) return std::nullopt;
  std::string why;
  try {
    const json j = json::parse(*text);
    if (!j.is_object() || !j.contains("key") || j["key"] != key) {
      why = "is not an entry of this key";
    } else if (!j.contains("content_sha256") ||
               j["content_sha256"] != content_sha256(j["key"], j.at("soil_law"))) {
      why = "fails its SHA-256 checksum (edited or damaged)";
    } else {
      try {
        return from_json(j.at("soil_law"));
      } catch (const std::exception&) {
        why = "holds invalid values";
      }
    }
  } catch (const std::exception&) {
    why = "is not a complete entry (not JSON, truncated or incomplete)";
  }
  note(entry, why + ": derived again and replaced");
  return std::nullopt;
}

}  // namespace

std::optional<std::filesystem::path> default_law_cache_dir() {
  if (const char* flag = std::getenv("SOILPEN_LAW_CACHE")) {
    const std::string_view f(flag);
    if (f == "off" || f == "0") return std::nullopt;
  }
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg)
    return std::filesystem::path(xdg) / "soilpen";
  if (const char* home = std::getenv("HOME"); home && *home)
    return std::filesystem::path(home) / ".cache" / "soilpen";
  return std::nullopt;
}

std::string law_cache_key_text(const Soil& soil, const SoilLawOptions& options) {
  const std::string program = program_identity();
  if (program.empty() || !soil.hydrostat) return "";
  std::string soil_hash, hydrostat_hash;
  try {
    soil_hash = soil.source.empty() ? "-" : sha256_file(soil.source);
    const std::string& h = soil.hydrostat->source;
    hydrostat_hash = h.empty() || h == soil.source ? "-" : sha256_file(h);
  } catch (const std::exception&) {
    return "";  // an input file that cannot be read again: not cached
  }
  const Mat14Constants& m = soil.mat14;
  // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) on `" " + std::string`.
  std::string key = kFormat;
  auto add = [&key](std::string_view separator, const std::string& piece) {
    key += separator;
    key += piece;
  };
  add("\nprogram ", program);
  add("\nsoil ", soil_hash);
  add("\nhydrostat ", hydrostat_hash);
  key += "\nmat14";
  for (double x : {m.density_kg_m3, m.shear_modulus_Pa, m.bulk_unloading_Pa, m.a0_Pa2, m.a1_Pa,
                   m.a2, m.pressure_cutoff_Pa, m.vcr, m.ref})
    add(" ", hex(x));
  key += "\ncurve";
  const HydrostatCurve& curve = *soil.hydrostat;
  for (std::size_t i = 0; i < curve.ln_volume_ratio.size(); ++i) {
    add(" ", hex(curve.ln_volume_ratio[i]));
    add(":", hex(i < curve.pressure_Pa.size() ? curve.pressure_Pa[i] : NAN));
  }
  const CavityExpansionOptions& c = options.cavity;
  add("\noptions ", hex(c.max_velocity_mps));
  add(" ", std::to_string(c.samples));
  add(" ", hex(c.rel_tol));
  add(" ", std::to_string(c.elastic_precursor));
  add(" ", std::to_string(c.rigid_plastic));
  add(" ", std::to_string(options.linear_term));
  if (const auto& fit = soil.resistance_fit) {
    add("\nresistance_fit ", hex(fit->velocity_low_mps));
    add(" ", hex(fit->velocity_high_mps));
    add(" ", std::to_string(fit->samples));
  }
  key += "\n";
  return key;
}

SoilLaw derive_soil_law_cached(const Soil& soil, const SoilLawOptions& options,
                               const std::optional<std::filesystem::path>& dir) {
  if (!dir || soil.resistance_override || !options.valid()) return derive_soil_law(soil, options);
  const std::string key = law_cache_key_text(soil, options);
  if (key.empty()) return derive_soil_law(soil, options);
  const std::filesystem::path entry = *dir / (sha256_hex(key) + ".json");
  bool writable = true;
  if (std::optional<SoilLaw> cached = read_entry(entry, key, writable)) return *cached;
  SoilLaw law = derive_soil_law(soil, options);
  if (!writable) return law;
  try {
    std::filesystem::create_directories(*dir);
    json j{{"key", key}, {"soil_law", to_json(law)}};
    j["content_sha256"] = content_sha256(j["key"], j["soil_law"]);
    write_file_atomically(entry, j.dump(1) + "\n");
  } catch (const std::exception&) {
    // a cache that cannot be written only costs the next run the derivation
  }
  return law;
}

}  // namespace soilpen
