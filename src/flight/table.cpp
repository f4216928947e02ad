#include "soilpen/flight/table.hpp"

#include <fmt/format.h>

#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <string_view>

#include "numerics/option_check.hpp"

namespace soilpen {

void TableOptions::validate() const {
  constexpr std::string_view type = "TableOptions";
  detail::require_option(!firing_angles_deg.empty(), type, "firing_angles_deg", "none",
                         "at least one angle");
  for (std::size_t i = 0; i < firing_angles_deg.size(); ++i) {
    const double a = firing_angles_deg[i];
    if (!(std::isfinite(a) && a > 0 && a < 90))
      detail::check_option(false, fmt::format("{}.firing_angles_deg[{}]", type, i),
                           "an angle in (0, 90) degrees", a);
  }
  detail::require_option(std::isfinite(target_height_m), type, "target_height_m", target_height_m,
                         "a finite height");
  ballistics.validate();  // "BallisticsOptions.<field>: ..."
  trajectory.validate();  // "TrajectoryOptions.<field>: ..."
}

bool TableOptions::valid() const {
  return detail::valid_options(*this);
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
  options.validate();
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
