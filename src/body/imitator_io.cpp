// Reader of the imitator TOML: body, nose profile, [cap] and [drag].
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
#include "soilpen/body/cap.hpp"
#include "soilpen/body/imitator.hpp"
#include "soilpen/body/nose.hpp"

namespace soilpen {

namespace fs = std::filesystem;
using namespace io_detail;

namespace {

std::optional<NoseShape> parse_shape(std::string_view s) {
  if (s == "ogive") return NoseShape::ogive;
  if (s == "cone") return NoseShape::cone;
  if (s == "hemisphere") return NoseShape::hemisphere;
  if (s == "flat") return NoseShape::flat;
  if (s == "tabulated") return NoseShape::tabulated;
  return std::nullopt;
}

std::vector<std::pair<double, double>> read_profile(const TableReader& nose, double radius_mm) {
  const std::string expected_array =
      "an array of [s, r] pairs in mm (s increasing from 0, r non-decreasing to the body "
      "radius)";
  const toml::node& node = nose.require("profile_mm", expected_array);
  const auto* array = node.as_array();
  if (array == nullptr) {
    nose.fail(line_of(node), "profile_mm",
              fmt::format("{}, got {}", expected_array, type_name(node)));
  }
  if (array->size() < 2) {
    nose.fail(line_of(node), "profile_mm",
              fmt::format("{}, with at least 2 points, got {}", expected_array, array->size()));
  }
  std::vector<std::pair<double, double>> table;
  table.reserve(array->size());
  for (std::size_t i = 0; i < array->size(); ++i) {
    const toml::node& element = *array->get(i);
    const std::string name = fmt::format("profile_mm[{}]", i);
    const int line = line_of(element) > 0 ? line_of(element) : line_of(node);
    const auto* pair = element.as_array();
    if (pair == nullptr || pair->size() != 2) {
      const std::string got = pair == nullptr ? std::string(type_name(element))
                                              : fmt::format("{} values", pair->size());
      nose.fail(line, name, fmt::format("a pair [s, r] of two numbers in mm, got {}", got));
    }
    const auto finite_mm = [&](const toml::node& v, const char* what) {
      const std::string expected = fmt::format("{} as a finite number in mm", what);
      return nose.number_from(v, name, expected, any_value, 1.0);
    };
    const double s = finite_mm(*pair->get(0), "s (axial distance from the tip)");
    const double r = finite_mm(*pair->get(1), "r (radius)");
    if (i == 0 && s != 0) nose.fail(line, name, fmt::format("s = 0 at the tip, got {}", s));
    if (r < 0) nose.fail(line, name, fmt::format("a radius r >= 0 mm, got {}", r));
    if (i > 0) {
      const auto [s_prev, r_prev] = table.back();
      if (!(s > s_prev)) {
        nose.fail(line, name,
                  fmt::format("s strictly increasing from the tip, got {} after {}", s, s_prev));
      }
      if (r < r_prev) {
        nose.fail(line, name,
                  fmt::format("r non-decreasing along the nose, got {} after {}", r, r_prev));
      }
    }
    table.emplace_back(s, r);
  }
  const double r_last = table.back().second;
  if (std::abs(r_last - radius_mm) > 1e-6) {
    const std::string name = fmt::format("profile_mm[{}]", table.size() - 1);
    const toml::node& last = *array->get(table.size() - 1);
    nose.fail(line_of(last) > 0 ? line_of(last) : line_of(node), name,
              fmt::format("the last radius to equal the body radius diameter_mm/2 = {} mm, got {}",
                          radius_mm, r_last));
  }
  for (auto& [s, r] : table) {
    s *= kMm;
    r *= kMm;
  }
  return table;
}

/// A per-zone array `name` of exactly three numbers (tip first); `ok` checks each entry in the
/// file's units. Errors name the entry (cap.zone_thickness_mm[2]) and its line.
template <typename Ok>
std::array<double, 3> read_zone_array(const TableReader& cap, std::string_view name,
                                      const std::string& expected_entry, Ok ok) {
  const std::vector<double> v = read_number_array(
      cap, name,
      fmt::format("an array of exactly 3 numbers, one per zone, tip first, each {}",
                  expected_entry),
      expected_entry, ok, 3);
  return {v[0], v[1], v[2]};
}

/// The [cap] table's criterion (cap.hpp): "cap_energy" (default) or "stud_contact", which
/// needs stud_mass_g, stud_gap_mm (at most the total stroke) and capsule_threshold_J. The stud
/// keys are checked whenever present; stud_travel_threshold_mm belongs to cap_energy.
void read_criterion(const TableReader& cap, CapSpec& spec, double total_stroke_mm) {
  const char* names = "one of \"cap_energy\", \"stud_contact\"";
  if (const toml::node* node = cap.find("criterion")) {
    const auto* name = node->as_string();
    if (name == nullptr)
      cap.fail(line_of(*node), "criterion", fmt::format("{}, got {}", names, type_name(*node)));
    if (!parse_criterion(name->get(), spec.criterion))
      cap.fail(line_of(*node), "criterion", fmt::format("{}, got '{}'", names, name->get()));
  }
  const bool stud = spec.criterion == InitiationCriterion::stud_contact;
  const auto read = [&](std::string_view key, const std::string& expected, auto ok, double scale) {
    const std::string what = expected + (stud ? "" : " (used with criterion = \"stud_contact\")");
    return stud ? cap.number(key, what + " for criterion = \"stud_contact\"", ok, scale)
                : cap.optional_number(key, what, ok, 0.0, scale);
  };
  spec.stud.stud_mass_kg = read("stud_mass_g", "a finite stud mass > 0 in g", positive, 1e-3);
  spec.stud.gap_m = read(
      "stud_gap_mm",
      fmt::format("a finite stud-capsule gap > 0 in mm, <= the total stroke {:g} mm",
                  total_stroke_mm),
      [total_stroke_mm](double v) { return v > 0 && v <= total_stroke_mm * (1 + 1e-12); }, kMm);
  spec.stud.gap_m = std::min(spec.stud.gap_m, spec.total_stroke_m());
  spec.stud.capsule_threshold_J =
      read("capsule_threshold_J", "a finite capsule initiation energy > 0 in J", positive, 1.0);
  if (stud && spec.stud_travel_threshold_m != 0) {
    cap.fail(line_of(*cap.find("stud_travel_threshold_mm")), "stud_travel_threshold_mm",
             "0 or absent with criterion = \"stud_contact\" (its stud travel is stud_gap_mm)");
  }
}

/// The [cap] table: the detonator cap's geometry, material and initiation criterion (see
/// include/soilpen/body/cap.hpp and data/imitators/README.md). Lengths in mm, stresses in MPa.
CapSpec read_cap(const TableReader& cap, double body_diameter_mm, double body_mass_kg) {
  cap.reject_unknown_keys({"face_diameter_mm",
                           "zone_thickness_mm",
                           "zone_diameter_mm",
                           "zone_stroke_mm",
                           "cut_depth_mm",
                           "collapse_coefficient",
                           "yield_stress_MPa",
                           "tangent_modulus_MPa",
                           "youngs_modulus_MPa",
                           "representative_plastic_strain",
                           "cowper_symonds_D_per_s",
                           "cowper_symonds_q",
                           "friction_body_cap",
                           "energy_threshold_J",
                           "stud_travel_threshold_mm",
                           "criterion",
                           "stud_mass_g",
                           "stud_gap_mm",
                           "capsule_threshold_J",
                           "face_mass_g"});
  const auto within_body = [body_diameter_mm](double v) { return v > 0 && v <= body_diameter_mm; };
  const std::string within_body_text = fmt::format(
      "a finite number > 0 in mm, <= the body diameter diameter_mm = {}", body_diameter_mm);

  CapSpec spec;
  spec.face_diameter_m = cap.number("face_diameter_mm", within_body_text, within_body, kMm);

  const std::array<double, 3> thickness_mm =
      read_zone_array(cap, "zone_thickness_mm", "a finite wall thickness > 0 in mm", positive);
  const std::array<double, 3> diameter_mm = read_zone_array(
      cap, "zone_diameter_mm",
      fmt::format("a finite mean diameter > 0 in mm, <= the body diameter {}", body_diameter_mm),
      within_body);
  const std::array<double, 3> stroke_mm =
      read_zone_array(cap, "zone_stroke_mm", "a finite crush stroke > 0 in mm", positive);
  for (std::size_t i = 0; i < 3; ++i) {
    spec.zones[i].thickness_m = thickness_mm[i] * kMm;
    spec.zones[i].diameter_m = diameter_mm[i] * kMm;
    spec.zones[i].stroke_m = stroke_mm[i] * kMm;
  }

  const double thinnest_mm = *std::min_element(thickness_mm.begin(), thickness_mm.end());
  spec.cut_depth_m = cap.number(
      "cut_depth_mm",
      fmt::format("a finite number >= 0 in mm, less than every zone thickness (thinnest {} mm)",
                  thinnest_mm),
      [thinnest_mm](double v) { return v >= 0 && v < thinnest_mm; }, kMm);
  spec.collapse_coefficient =
      cap.number("collapse_coefficient", "a finite number > 0 (dimensionless)", positive);
  spec.yield_stress_Pa =
      cap.number("yield_stress_MPa", "a finite number > 0 in MPa", positive, kMPa);
  const double tangent_MPa =
      cap.number("tangent_modulus_MPa", "a finite number > 0 in MPa", positive);
  spec.tangent_modulus_Pa = tangent_MPa * kMPa;
  spec.youngs_modulus_Pa = cap.number(
      "youngs_modulus_MPa",
      fmt::format("a finite number in MPa above the tangent modulus ({} MPa)", tangent_MPa),
      [tangent_MPa](double v) { return v > tangent_MPa; }, kMPa);
  spec.representative_plastic_strain = cap.number(
      "representative_plastic_strain", "a finite number >= 0 (dimensionless)", non_negative);
  spec.cowper_symonds_D_per_s =
      cap.number("cowper_symonds_D_per_s", "a finite number > 0 in 1/s", positive);
  spec.cowper_symonds_q =
      cap.number("cowper_symonds_q", "a finite number > 0 (dimensionless)", positive);
  spec.friction_body_cap = cap.number("friction_body_cap", "a finite number 0 <= mu < 1",
                                      [](double v) { return v >= 0 && v < 1; });
  spec.energy_threshold_J =
      cap.number("energy_threshold_J", "a finite number >= 0 in J", non_negative);
  const double total_stroke_mm = stroke_mm[0] + stroke_mm[1] + stroke_mm[2];
  const double stud_mm = cap.optional_number(
      "stud_travel_threshold_mm",
      fmt::format("a finite number >= 0 in mm, <= the total stroke {:g} mm", total_stroke_mm),
      [total_stroke_mm](double v) { return v >= 0 && v <= total_stroke_mm * (1 + 1e-12); }, 0.0);
  // Equal to the total stroke (to rounding) must stay within it after the conversion to m.
  spec.stud_travel_threshold_m = std::min(stud_mm * kMm, spec.total_stroke_m());
  read_criterion(cap, spec, total_stroke_mm);
  const double mass_g = body_mass_kg * 1e3;
  spec.face_mass_kg = cap.optional_number(
      "face_mass_g",
      fmt::format("a finite face mass >= 0 in g, below the imitator's mass_kg = {:g} kg (0: the "
                  "massless face)",
                  body_mass_kg),
      [mass_g](double v) { return v >= 0 && v < mass_g; }, 0.0, 1e-3);

  if (const char* why = spec.invalid_reason()) {
    throw InputError(cap.file(), cap.line(), "cap", fmt::format("a valid [cap] table ({})", why));
  }
  return spec;
}

/// The [drag] table: aerodynamic drag for the exterior ballistics
/// (include/soilpen/body/imitator.hpp, data/imitators/README.md). The reference area defaults to 0,
/// meaning the calibre's cross-section pi d^2/4.
DragSpec read_drag(const TableReader& drag) {
  drag.reject_unknown_keys({"drag_coefficient", "reference_area_mm2", "air_density_kg_m3"});
  DragSpec spec;
  spec.drag_coefficient = drag.number(
      "drag_coefficient", "a finite number >= 0 (dimensionless, referred to the reference area)",
      non_negative);
  spec.reference_area_m2 = drag.optional_number(
      "reference_area_mm2", "a finite number > 0 in mm^2 (omit it for the calibre's cross-section)",
      positive, 0.0, kMm * kMm);
  spec.air_density_kg_m3 =
      drag.number("air_density_kg_m3", "a finite number >= 0 in kg/m^3", non_negative);
  return spec;
}

// The nose must fit in the body: the planar model's body is the nose followed by a cylinder
// to the overall length, and the 1-D model's nose is wetted up to its full length. The key
// named is the one that sets the nose's length (crh, cone_length_mm, the last profile point;
// the shape for a hemisphere, whose nose is a radius long).
void check_nose_fits(const TableReader& root, const TableReader& nose, const Imitator& imitator) {
  const double nose_mm = NoseGeometry(imitator, 8).nose_length_m() / kMm;
  const double length_mm = imitator.length_m / kMm;
  if (nose_mm <= length_mm) return;
  std::string_view key = "shape";
  switch (imitator.nose.shape) {
    case NoseShape::ogive:
      key = "crh";
      break;
    case NoseShape::cone:
      key = "cone_length_mm";
      break;
    case NoseShape::tabulated:
      key = "profile_mm";
      break;
    case NoseShape::hemisphere:
    case NoseShape::flat:
      break;
  }
  const toml::node* node = nose.find(key);
  const toml::node* length_node = root.find("length_mm");
  int line = node ? line_of(*node) : nose.line();
  if (imitator.nose.shape == NoseShape::tabulated && node && node->as_array() &&
      !node->as_array()->empty())
    line = line_of(node->as_array()->back());
  nose.fail(line, key,
            fmt::format("a nose no longer than the body: the nose is {:g} mm long, the overall "
                        "length_mm = {:g} mm (line {})",
                        nose_mm, length_mm, length_node ? line_of(*length_node) : 0));
}

}  // namespace

Imitator read_imitator(const fs::path& path) {
  const toml::table root_table = parse_toml(path);
  const TableReader root(path.string(), root_table, "");
  root.reject_unknown_keys({"name", "mass_kg", "diameter_mm", "length_mm", "friction_soil",
                            "centre_of_mass_from_tip_mm", "pitch_inertia_kg_m2", "nose", "cap",
                            "drag"});

  Imitator imitator;
  imitator.source = path.string();
  imitator.name = root.string("name", "a non-empty string");
  imitator.mass_kg = root.number("mass_kg", "a finite number > 0 in kg", positive);
  const double diameter_mm = root.number("diameter_mm", "a finite number > 0 in mm", positive);
  imitator.diameter_m = diameter_mm * kMm;
  imitator.length_m = root.number("length_mm", "a finite number > 0 in mm", positive, kMm);
  imitator.friction_soil = root.number("friction_soil", "a finite number 0 <= mu < 1",
                                       [](double v) { return v >= 0 && v < 1; });
  // Optional mass properties for the planar model (omitted: a uniform solid, planar.hpp).
  const double length_mm = imitator.length_m / kMm;
  if (root.find("centre_of_mass_from_tip_mm") != nullptr) {
    imitator.centre_of_mass_from_tip_m = root.number(
        "centre_of_mass_from_tip_mm",
        fmt::format("a finite number in mm, 0 < value < length_mm = {:g}", length_mm),
        [length_mm](double v) { return v > 0 && v < length_mm; }, kMm);
  }
  if (root.find("pitch_inertia_kg_m2") != nullptr) {
    imitator.pitch_inertia_kg_m2 =
        root.number("pitch_inertia_kg_m2", "a finite number > 0 in kg m^2", positive);
  }

  const TableReader nose = root.sub("nose");
  const std::string shapes = "one of ogive, cone, hemisphere, flat, tabulated";
  const toml::node& shape_node = nose.require("shape", "a nose shape, " + shapes);
  const auto* shape_string = shape_node.as_string();
  if (shape_string == nullptr) {
    nose.fail(line_of(shape_node), "shape",
              fmt::format("{}, got {}", shapes, type_name(shape_node)));
  }
  const auto shape = parse_shape(shape_string->get());
  if (!shape) {
    nose.fail(line_of(shape_node), "shape",
              fmt::format("{}, got '{}'", shapes, shape_string->get()));
  }

  NoseProfile& profile = imitator.nose;
  profile.shape = *shape;
  profile.table.clear();
  switch (*shape) {
    case NoseShape::ogive:
      nose.reject_unknown_keys({"shape", "crh"});
      profile.crh = nose.number("crh", "a finite number >= 0.5 (ogive radius / calibre)",
                                [](double v) { return v >= 0.5; });
      break;
    case NoseShape::cone:
      nose.reject_unknown_keys({"shape", "cone_length_mm"});
      profile.cone_length_m =
          nose.number("cone_length_mm", "a finite number > 0 in mm", positive, kMm);
      break;
    case NoseShape::hemisphere:
    case NoseShape::flat:
      nose.reject_unknown_keys({"shape"});
      break;
    case NoseShape::tabulated:
      nose.reject_unknown_keys({"shape", "profile_mm"});
      profile.table = read_profile(nose, diameter_mm / 2);
      break;
  }
  check_nose_fits(root, nose, imitator);

  if (const toml::table* cap = root.optional_table("cap")) {
    imitator.cap = read_cap(root.sub(*cap, "cap"), diameter_mm, imitator.mass_kg);
  }
  if (const toml::table* drag = root.optional_table("drag")) {
    imitator.drag = read_drag(root.sub(*drag, "drag"));
  }
  return imitator;
}

}  // namespace soilpen
