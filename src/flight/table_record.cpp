// The record of one table row (table_record.hpp).
#include "soilpen/flight/table_record.hpp"

#include <fmt/format.h>

#include <cmath>

#include "soilpen/errors.hpp"

namespace soilpen {

nlohmann::json table_record(const TableRow& row) {
  nlohmann::json r;
  r["soil"] = row.soil;
  r["soil_file"] = row.soil_file;
  r["charge"] = row.charge;
  r["muzzle_velocity_mps"] = row.muzzle_velocity_mps;
  r["firing_angle_deg"] = row.firing_angle_deg;
  r["range_m"] = row.flight.range_m;
  r["flight_time_s"] = row.flight.flight_time_s;
  r["impact_velocity_mps"] = row.flight.impact_velocity_mps;
  r["impact_angle_deg"] = row.flight.impact_angle_deg;
  r["depth_m"] = row.penetration.depth_m;
  r["path_m"] = row.penetration.path_m;
  r["peak_force_filtered_N"] = row.penetration.peak_force_filtered_N;
  r["stop_reason"] = to_string(row.penetration.stop_reason);
  if (row.penetration.cap) {
    r["cap_energy_J"] = row.penetration.cap->energy_J;
    r["margin_J"] = row.penetration.cap->margin_J;
    r["initiated"] = row.penetration.cap->initiated;
    r["criterion"] = to_string(row.penetration.cap->criterion);
    r["criterion_energy_J"] = row.penetration.cap->criterion_energy_J;
  } else {
    r["cap_energy_J"] = nullptr;
    r["margin_J"] = nullptr;
    r["initiated"] = nullptr;
    r["criterion"] = nullptr;
    r["criterion_energy_J"] = nullptr;
  }
  for (const auto& [key, value] : r.items())
    if (value.is_number_float() && !std::isfinite(value.get<double>()))
      throw NumericalError(fmt::format("table: '{}' is not finite", key));
  return r;
}

}  // namespace soilpen
