// Exterior ballistics for the charge/angle tables: a point mass with quadratic drag and
// gravity, launched at the muzzle velocity and the firing angle,
//     m dv/dt = -1/2 rho_air Cd A |v| v + m g,
// integrated with SUNDIALS CVODE with a root where the round comes down through the target
// height (the launch height by default). At trainer speeds (35-60 m/s) the impact speed is
// within ~1-8 % of the muzzle speed and the impact angle within ~2 deg of the firing angle.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "soilpen/body/imitator.hpp"

namespace soilpen {

/// One propelling charge (data/charges.toml).
struct Charge {
  std::string name;
  double muzzle_velocity_mps = 0;
};

struct LaunchConditions {
  double muzzle_velocity_mps = 45;
  double elevation_deg = 60;   ///< firing angle to the horizontal, in (0, 90)
  double target_height_m = 0;  ///< ground height relative to the muzzle (negative below)
  /// Finite values, muzzle velocity > 0, elevation in the open interval (0, 90): throws
  /// std::invalid_argument naming the wrong field, what it expects and its value.
  void validate() const;
  bool valid() const;
};

struct BallisticsOptions {
  double gravity_mps2 = 9.80665;
  double rel_tol = 1e-10;
  long max_steps = 100000;
  /// Finite gravity > 0, rel_tol in (0, 1e-4], max_steps > 0: throws
  /// std::invalid_argument naming the wrong field, what it expects and its value.
  void validate() const;
  bool valid() const;
};

struct BallisticResult {
  double range_m = 0;  ///< horizontal distance to the impact point
  double flight_time_s = 0;
  double impact_velocity_mps = 0;
  double impact_angle_deg = 0;  ///< angle of the velocity below the horizontal at impact
  double apex_height_m = 0;     ///< above the muzzle
  /// Work done against the drag, integral of |F_drag| |v| dt; the energy balance is
  /// 1/2 m V0^2 = 1/2 m v_impact^2 + m g target_height + drag_work_J.
  double drag_work_J = 0;
};

/// Flies the round (mass in kg, calibre diameter in m for the default reference area) from
/// the muzzle at (0, 0) to where it comes down through the target height after the apex
/// (CVODE Adams, roots at z = target height and at the apex vz = 0). The physical time is
/// bounded by 10 x (vacuum flight time + fall from the vacuum apex at terminal velocity)
/// + 10 s, the steps by options.max_steps.
/// Throws std::invalid_argument for invalid conditions/options/drag, mass or diameter not
/// finite and > 0; NumericalError when the integrator fails, the step or time bound is hit or
/// the round never reaches the target height (target above the apex).
BallisticResult fly(const LaunchConditions& launch, double mass_kg, double diameter_m,
                    const DragSpec& drag, const BallisticsOptions& options = {});

/// Reads the propelling charges (data/charges.toml, see data/README.md): an array of tables
/// [[charge]], each with a non-empty `name` unique in the file and a finite
/// `muzzle_velocity_mps` > 0; at least one charge; no other keys. Errors name the entry by
/// its 0-based index (charge[2].muzzle_velocity_mps) and its line. Charges come back in the
/// order of the file.
std::vector<Charge> read_charges(const std::filesystem::path& path);

}  // namespace soilpen
