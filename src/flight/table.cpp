#include "soilpen/flight/table.hpp"

#include <fmt/format.h>

#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>

namespace soilpen {

std::string TableOptions::validate() const {
  if (firing_angles_deg.empty()) return "firing_angles_deg: expected at least one angle, got none";
  for (std::size_t i = 0; i < firing_angles_deg.size(); ++i) {
    const double a = firing_angles_deg[i];
    if (!(std::isfinite(a) && a > 0 && a < 90))
      return fmt::format("firing_angles_deg[{}]: expected an angle in (0, 90) degrees, got {}", i,
                         a);
  }
  if (!std::isfinite(target_height_m))
    return fmt::format("target_height_m: expected a finite height, got {}", target_height_m);
  if (const std::string why = ballistics.validate(); !why.empty()) return "ballistics." + why;
  if (!trajectory.valid()) return "trajectory: expected valid trajectory options";
  return "";
}

const SoilLaw& cached_soil_law(const Soil& soil) {
  static std::mutex mutex;
  static std::map<std::string, std::unique_ptr<SoilLaw>> cache;
  const std::string key = soil.source + '\n' + soil.name;
  std::lock_guard<std::mutex> lock(mutex);
  auto it = cache.find(key);
  if (it == cache.end())
    it = cache.emplace(key, std::make_unique<SoilLaw>(derive_soil_law(soil))).first;
  return *it->second;
}

std::vector<TableRow> charge_angle_table(const std::vector<Soil>& soils, const Imitator& imitator,
                                         const std::vector<Charge>& charges,
                                         const TableOptions& options) {
  if (const std::string why = options.validate(); !why.empty())
    throw std::invalid_argument("TableOptions." + why);
  const DragSpec drag = imitator.drag.value_or(DragSpec{});
  std::vector<TableRow> rows;
  for (const Soil& soil : soils) {
    const PenetrationModel model(imitator, cached_soil_law(soil).law);
    for (const Charge& charge : charges) {
      for (double angle : options.firing_angles_deg) {
        TableRow row;
        row.soil = soil.name;
        row.soil_file = soil.source;
        row.charge = charge.name;
        row.muzzle_velocity_mps = charge.muzzle_velocity_mps;
        row.firing_angle_deg = angle;
        LaunchConditions launch;
        launch.muzzle_velocity_mps = charge.muzzle_velocity_mps;
        launch.elevation_deg = angle;
        launch.target_height_m = options.target_height_m;
        row.flight = fly(launch, imitator.mass_kg, imitator.diameter_m, drag, options.ballistics);
        row.penetration = model.solve({row.flight.impact_velocity_mps, row.flight.impact_angle_deg},
                                      options.trajectory);
        rows.push_back(std::move(row));
      }
    }
  }
  return rows;
}

}  // namespace soilpen
