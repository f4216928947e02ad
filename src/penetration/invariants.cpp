// The invariants of a forward-model result (invariants.hpp).
#include "soilpen/penetration/invariants.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstddef>

#include "soilpen/errors.hpp"

namespace soilpen {

namespace {

constexpr double kLengthFloor = 1e-9;  // m
constexpr double kWorkFloor = 1e-9;    // of the impact energy
// The sampled path comes from the integrator's interpolant, whose error near a stop at rest
// may exceed the position tolerance: 1 um (the defect it guards against lost 0.09 m).
constexpr double kMonotoneFloor = 1e-6;  // m

[[noreturn]] void violated(std::string_view model, std::string_view invariant,
                           const std::string& values) {
  throw NumericalError(
      fmt::format("{} result violates the invariant {}: {}", model, invariant, values));
}

}  // namespace

double energy_tolerance_for(double rel_tol) {
  return std::max(1e-5, 100 * rel_tol);
}

void check_invariants(const ResultInvariants& r) {
  const auto m = r.model;
  if (!std::isfinite(r.depth_m) || !std::isfinite(r.path_m) || !std::isfinite(r.soil_work_J) ||
      !std::isfinite(r.energy_balance_rel_error))
    violated(m, "'finite values'",
             fmt::format("depth {} m, path {} m, soil work {} J, energy balance {}", r.depth_m,
                         r.path_m, r.soil_work_J, r.energy_balance_rel_error));
  if (r.depth_checked && !(r.depth_m >= -kLengthFloor))
    violated(m, "'depth >= 0'", fmt::format("depth {} m (path {} m)", r.depth_m, r.path_m));
  if (!(r.path_m >= -kLengthFloor)) violated(m, "'path >= 0'", fmt::format("path {} m", r.path_m));
  const double work_floor = kWorkFloor * std::max(1.0, r.impact_energy_J);
  if (!(r.soil_work_J >= -work_floor))
    violated(
        m, "'soil work >= 0'",
        fmt::format("soil work {} J of an impact energy {} J", r.soil_work_J, r.impact_energy_J));
  const auto& p = r.path_samples;
  for (std::size_t i = 1; i < p.size(); ++i)
    if (!(p[i] >= p[i - 1] - kMonotoneFloor))
      violated(m, "'depth non-decreasing in time (and with t_max)'",
               fmt::format("sampled path {} m after {} m (sample {} of {})", p[i], p[i - 1], i,
                           p.size()));
  if (!p.empty() && !(r.path_m >= p.back() - kMonotoneFloor))
    violated(m, "'depth non-decreasing in time (and with t_max)'",
             fmt::format("final path {} m after the sampled {} m", r.path_m, p.back()));
  const double imbalance = r.energy_balance_rel_error * r.impact_energy_J;
  const double allowed =
      r.energy_tolerance * (r.impact_energy_J + std::abs(r.gravity_work_J)) + 10 * work_floor;
  if (!(imbalance <= allowed))
    violated(m, "'energy balance'",
             fmt::format("imbalance {} J > {} J (relative error {}, tolerance {}; impact energy "
                         "{} J, gravity work {} J, soil work {} J)",
                         imbalance, allowed, r.energy_balance_rel_error, r.energy_tolerance,
                         r.impact_energy_J, r.gravity_work_J, r.soil_work_J));
}

}  // namespace soilpen
