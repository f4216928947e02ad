// Charge/angle tables: for every charge x firing angle (x soil), exterior ballistics from
// the muzzle to the ground, then the 1-D penetration (with the cap) at the impact speed and
// angle. The soil law is derived once per soil file within the process (cached).
#pragma once

#include <string>
#include <vector>

#include "soilpen/body/imitator.hpp"
#include "soilpen/flight/ballistics.hpp"
#include "soilpen/penetration/trajectory.hpp"
#include "soilpen/soil/soil.hpp"
#include "soilpen/soil/soil_law.hpp"

namespace soilpen {

struct TableRow {
  std::string soil;  ///< soil name
  std::string soil_file;
  std::string charge;
  double muzzle_velocity_mps = 0;
  double firing_angle_deg = 0;
  BallisticResult flight;
  TrajectoryResult penetration;  ///< at the impact speed and angle
};

struct TableOptions {
  std::vector<double> firing_angles_deg{45, 60, 80};
  double target_height_m = 0;
  BallisticsOptions ballistics;
  TrajectoryOptions trajectory;
  /// Firing angles (at least one) in (0, 90) degrees, a finite target height, valid
  /// ballistics and trajectory options: throws std::invalid_argument naming the
  /// wrong field, what it expects and its value.
  void validate() const;
  bool valid() const;
};

/// The law of a soil, derived on first use and kept for the process (keyed by the soil's
/// source file and name); thread-safe.
const SoilLaw& cached_soil_law(const Soil& soil);

/// Rows in the order soil, charge, firing angle. Throws std::invalid_argument on invalid
/// options (a firing angle outside (0, 90)), NumericalError when a solver fails.
std::vector<TableRow> charge_angle_table(const std::vector<Soil>& soils, const Imitator& imitator,
                                         const std::vector<Charge>& charges,
                                         const TableOptions& options = {});

}  // namespace soilpen
