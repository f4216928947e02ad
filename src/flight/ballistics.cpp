#include "soilpen/flight/ballistics.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <string_view>

#include "numerics/ode.hpp"
#include "numerics/option_check.hpp"
#include "soilpen/errors.hpp"

namespace soilpen {

bool DragSpec::valid() const {
  return std::isfinite(drag_coefficient) && drag_coefficient >= 0 &&
         std::isfinite(reference_area_m2) && reference_area_m2 >= 0 &&
         std::isfinite(air_density_kg_m3) && air_density_kg_m3 >= 0;
}

void LaunchConditions::validate() const {
  constexpr std::string_view type = "LaunchConditions";
  detail::require_option(std::isfinite(muzzle_velocity_mps) && muzzle_velocity_mps > 0, type,
                         "muzzle_velocity_mps", muzzle_velocity_mps, "a finite velocity > 0 m/s");
  detail::require_option(std::isfinite(elevation_deg) && elevation_deg > 0 && elevation_deg < 90,
                         type, "elevation_deg", elevation_deg, "an angle in (0, 90) degrees");
  detail::require_option(std::isfinite(target_height_m), type, "target_height_m", target_height_m,
                         "a finite height");
}

bool LaunchConditions::valid() const {
  return detail::valid_options(*this);
}

void BallisticsOptions::validate() const {
  constexpr std::string_view type = "BallisticsOptions";
  detail::require_option(std::isfinite(gravity_mps2) && gravity_mps2 > 0, type, "gravity_mps2",
                         gravity_mps2, "a finite value > 0");
  detail::require_option(std::isfinite(rel_tol) && rel_tol > 0 && rel_tol <= 1e-4, type, "rel_tol",
                         rel_tol, "a tolerance in (0, 1e-4]");
  detail::require_option(max_steps > 0, type, "max_steps", max_steps, "a count > 0");
}

bool BallisticsOptions::valid() const {
  return detail::valid_options(*this);
}

namespace {

// State: position x (horizontal), z (up), velocity vx, vz, and the work W done on the round
// by the drag (dW/dt = |F_drag| |v|, for the energy balance).
enum { kX = 0, kZ = 1, kVx = 2, kVz = 3, kWork = 4 };
constexpr int kDimension = 5;
// Roots: 0 the target height z = h (accepted falling, past the apex); 1 the apex vz = 0.
enum { kRootTarget = 0, kRootApex = 1 };
constexpr int kRootCount = 2;

}  // namespace

BallisticResult fly(const LaunchConditions& launch, double mass_kg, double diameter_m,
                    const DragSpec& drag, const BallisticsOptions& options) {
  launch.validate();
  options.validate();
  if (!drag.valid())
    throw std::invalid_argument(
        "DragSpec: expected finite Cd >= 0, reference area >= 0 and air density >= 0");
  if (!(std::isfinite(mass_kg) && mass_kg > 0))
    throw std::invalid_argument("fly: expected a finite mass > 0");
  if (!(std::isfinite(diameter_m) && diameter_m > 0))
    throw std::invalid_argument("fly: expected a finite calibre diameter > 0");

  const double g = options.gravity_mps2;
  const double v0 = launch.muzzle_velocity_mps;
  const double h = launch.target_height_m;
  const double elevation = launch.elevation_deg * std::numbers::pi / 180;
  const double vx0 = v0 * std::cos(elevation), vz0 = v0 * std::sin(elevation);

  // Drag cannot lift the round: the vacuum apex bounds the apex with drag.
  const double vacuum_apex = vz0 * vz0 / (2 * g);
  if (!(h < vacuum_apex))
    throw NumericalError("ballistics: the round never reaches the target height (" +
                         std::to_string(h) + " m above the muzzle; the vacuum apex is " +
                         std::to_string(vacuum_apex) + " m)");

  const double area = drag.reference_area_m2 > 0
                          ? drag.reference_area_m2
                          : 0.25 * std::numbers::pi * diameter_m * diameter_m;
  // Drag deceleration per |v|^2: |F| / m = k |v|^2.
  const double k = 0.5 * drag.air_density_kg_m3 * drag.drag_coefficient * area / mass_kg;

  // Physical time bound (never hang): 10 x (the vacuum flight time to the target height plus
  // the fall from the vacuum apex at the terminal velocity sqrt(g/k)) + 10 s.
  const double vacuum_time = (vz0 + std::sqrt(vz0 * vz0 - 2 * g * h)) / g;
  const double terminal_fall = k > 0 ? (vacuum_apex - h) * std::sqrt(k / g) : 0.0;
  const double t_max = 10 * (vacuum_time + terminal_fall) + 10;

  auto rhs = [g, k, mass_kg](double, const double* y, double* dy) -> int {
    const double speed = std::hypot(y[kVx], y[kVz]);
    dy[kX] = y[kVx];
    dy[kZ] = y[kVz];
    dy[kVx] = -k * speed * y[kVx];
    dy[kVz] = -g - k * speed * y[kVz];
    dy[kWork] = mass_kg * k * speed * speed * speed;
    return 0;
  };
  auto roots = [h](double, const double* y, double* r) {
    r[kRootTarget] = y[kZ] - h;
    r[kRootApex] = y[kVz];
  };

  thread_local detail::OdeSolver solver(kDimension, kRootCount, detail::OdeMethod::cvode_adams);
  detail::OdeOptions ode;
  ode.rel_tol = options.rel_tol;
  ode.max_steps = options.max_steps;
  // Absolute floors (x, z and W start at 0, vz passes through 0): the tolerance times the
  // scale of the problem, V^2/g for lengths, V for speeds, 1/2 m V^2 for the work.
  const double length_scale = std::max(1.0, v0 * v0 / g);
  const double speed_scale = std::max(1.0, v0);
  const double energy_scale = std::max(1.0, 0.5 * mass_kg * v0 * v0);
  ode.abs_tol = {options.rel_tol * length_scale, options.rel_tol * length_scale,
                 options.rel_tol * speed_scale, options.rel_tol * speed_scale,
                 options.rel_tol * energy_scale};
  const double y0[kDimension] = {0.0, 0.0, vx0, vz0, 0.0};

  BallisticResult result;
  double apex = 0;  // the apex root's height, or the highest step end before it
  try {
    solver.reset(0.0, y0, rhs, roots, ode);
    long steps = 0;
    while (true) {
      if (++steps > options.max_steps)
        throw NumericalError("ballistics: more than " + std::to_string(options.max_steps) +
                             " integrator steps before the impact");
      const auto step = solver.step(t_max);
      const double* y = solver.state();
      apex = std::max(apex, y[kZ]);
      if (step.root_found && step.root_direction[kRootApex] < 0) {
        if (!(apex > h))
          throw NumericalError("ballistics: the round never reaches the target height (" +
                               std::to_string(h) + " m above the muzzle; the apex is " +
                               std::to_string(apex) + " m)");
      }
      if (step.root_found && step.root_direction[kRootTarget] < 0 && y[kVz] < 0) {
        result.range_m = y[kX];
        result.flight_time_s = step.t;
        result.impact_velocity_mps = std::hypot(y[kVx], y[kVz]);
        result.impact_angle_deg = std::atan2(-y[kVz], y[kVx]) * 180 / std::numbers::pi;
        result.drag_work_J = y[kWork];
        break;
      }
      if (step.stop_time_reached || step.t >= t_max)
        throw NumericalError("ballistics: the round did not come down to the target height " +
                             std::string("within ") + std::to_string(t_max) + " s");
    }
  } catch (const NumericalError& error) {
    const std::string what = error.what();
    if (what.rfind("ballistics:", 0) == 0) throw;
    throw NumericalError("ballistics: " + what);
  }
  result.apex_height_m = apex;
  return result;
}

}  // namespace soilpen
