// The record of one charge/angle table row as `soilpen table --format json` prints it,
// shared by the command line and the Python module so that both give the same fields and
// values.
#pragma once

#include <nlohmann/json.hpp>

#include "soilpen/flight/table.hpp"

namespace soilpen {

/// soil, soil_file, charge, muzzle_velocity_mps, firing_angle_deg, range_m, flight_time_s,
/// impact_velocity_mps, impact_angle_deg, depth_m, path_m, peak_force_filtered_N,
/// stop_reason, then the cap's cap_energy_J, margin_J, initiated, criterion and
/// criterion_energy_J (null without a cap result). SI units in the key names. Throws
/// NumericalError when a number is not finite.
nlohmann::json table_record(const TableRow& row);

}  // namespace soilpen
