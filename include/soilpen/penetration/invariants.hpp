// The physical invariants every forward-model result satisfies, checked on each result
// before it is returned (PenetrationModel::solve, PlanarModel::solve), so that a numerical
// defect surfaces as a NumericalError (exit code 1) naming the invariant and the values,
// never as a printed number:
//  * every reported number is finite;
//  * the tip's final depth >= 0 (1-D; planar: the deepest point of the body, unless the body
//    left the soil) and the path >= 0: the body moves into the soil;
//  * the soil work >= 0: the soil only resists (sigma_n >= 0 on every loaded element);
//  * the path is non-decreasing in time (1-D: the speed stays >= the stop velocity >= 0 up
//    to the stop), so the depth is non-decreasing with t_max: checked on the sampled path;
//  * the energy balance: |impact energy + gravity work - soil work - cap energy - final
//    kinetic energy| <= the tolerance times the energy put in (impact energy + |gravity
//    work|: a slow impact's work is mostly gravity's) plus 10x the work floor below.
// Lengths and works are compared with round-off floors: 1 nm (the integrators' absolute
// tolerance of a position; 1 um between the interpolated samples) and 1e-9 of the impact
// energy (that of the work).
#pragma once

#include <span>
#include <string_view>

namespace soilpen {

struct ResultInvariants {
  std::string_view model;     ///< "trajectory" or "planar", for the message
  double depth_m = 0;         ///< final depth (planar: of the body's deepest point)
  bool depth_checked = true;  ///< false when the body left the soil (planar)
  double path_m = 0;
  double soil_work_J = 0;
  double impact_energy_J = 0;
  double gravity_work_J = 0;
  double energy_balance_rel_error = 0;  ///< the imbalance / impact energy
  double energy_tolerance = 1e-5;
  std::span<const double> path_samples;  ///< in time order; empty: not checked
};

/// The energy tolerance for an integrator's relative tolerance: 1e-5 of the impact energy
/// (the robustness sweep's bound; the solves reach 1e-9 ... 1e-7), or 100 rel_tol for a
/// coarser integration.
double energy_tolerance_for(double rel_tol);

/// Throws NumericalError naming the first violated invariant and the values.
void check_invariants(const ResultInvariants& result);

}  // namespace soilpen
