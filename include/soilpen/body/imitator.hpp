// Imitator: the rigid body (mass, calibre, nose profile, friction) of the mine imitator.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "soilpen/body/cap.hpp"

namespace soilpen {

/// Aerodynamic drag of the round (the imitator file's [drag] table).
struct DragSpec {
  double drag_coefficient = 0.15;  ///< Cd, referred to reference_area_m2
  double reference_area_m2 = 0;    ///< 0: the calibre's cross-section pi d^2/4
  double air_density_kg_m3 = 1.225;
  bool valid() const;
};

enum class NoseShape { ogive, cone, hemisphere, flat, tabulated };

/// Nose profile, measured from the tip along the axis. All lengths in m.
struct NoseProfile {
  NoseShape shape = NoseShape::ogive;
  double crh = 2.0;            ///< ogive: ogive radius / calibre (tangent ogive), >= 0.5
  double cone_length_m = 0.0;  ///< cone: length from tip to the shoulder
  /// tabulated: (axial distance from tip, radius) pairs, s increasing from 0, r from >= 0
  /// to the body radius, r non-decreasing.
  std::vector<std::pair<double, double>> table;
};

struct Imitator {
  std::string name;
  std::string source;
  double mass_kg = 3.2;
  double diameter_m = 0.082;
  double length_m = 0.33;
  NoseProfile nose;
  double friction_soil = 0.4;  ///< Coulomb friction nose/body - soil
  /// Mass properties for the planar model (planar.hpp); empty: derived for a uniform solid.
  std::optional<double> centre_of_mass_from_tip_m;
  std::optional<double> pitch_inertia_kg_m2;  ///< about the transverse axis through G
  std::optional<CapSpec> cap;    ///< the detonator cap at the tip ([cap] table), if any
  std::optional<DragSpec> drag;  ///< aerodynamic drag ([drag] table), for the ballistics
};

const char* to_string(NoseShape shape);

/// Reads an imitator TOML (see data/imitators/README.md), with its optional [cap] and [drag]
/// tables. A [drag] table without reference_area_mm2 gives DragSpec::reference_area_m2 = 0,
/// meaning the calibre's cross-section pi d^2/4.
Imitator read_imitator(const std::filesystem::path& path);

}  // namespace soilpen
