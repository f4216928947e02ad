// The record of one forward solve as `soilpen simulate --format json` prints it, shared by
// the command line and the Python module so that both give the same fields and values.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "soilpen/penetration/trajectory.hpp"
#include "soilpen/soil/soil_law.hpp"

namespace soilpen {

/// The law of a record: static_Pa, inertial_B, linear_Pa_s_per_m, density_kg_m3 and
/// source ("override" for a soil file's [resistance] table, else "derived").
nlohmann::ordered_json law_record(const SoilLaw& soil_law);

/// The keys of a simulate record, in its order: depth_m ... steps, then `law` (as given),
/// `soil` and `imitator` (the files), then `cap` (true or false) and, with a cap result, the
/// cap keys (cap_energy_J ... initiated). SI units in the key names.
nlohmann::ordered_json simulate_record(const TrajectoryResult& result,
                                       const TrajectoryOptions& options,
                                       const nlohmann::ordered_json& law, const std::string& soil,
                                       const std::string& imitator);

}  // namespace soilpen
