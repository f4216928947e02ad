// Dynamic spherical cavity expansion in a Mat 14 soil: a cavity grows from zero radius at
// constant speed V; the flow is self-similar in xi = r/(c t). The result is the radial stress
// at the cavity wall, sigma_r(V), from which the resistance law is fitted.
//
// Material (LS-DYNA Mat 14, compression positive, log strains, monotone loading):
//   pressure    p = p(e_v), the fitted hydrostat, e_v = ln(rho/rho0);
//   shear       q = sigma_r - sigma_theta = min(2G (e_v + 3 L), Y(p)),
//               Y(p) = sqrt(3 (a0 + a1 p + a2 p^2))  (sqrt(3 J2) = |sigma_r - sigma_theta|),
//               L = ln(r/r0) the hoop stretch. The min() is deformation theory: exact for the
//               monotone, radial loading every particle sees ahead of an expanding cavity;
//   radial      sigma_r = p + 2q/3.
// Balance laws (spherical, Eulerian), in xi with U = v/c:
//   mass        (U - xi) e_v' + U' = -2U/xi
//   momentum    sigma_r' + 2q/xi = -rho c^2 (U - xi) U'
//   kinematics  L' = 1/xi - 1/(xi - U)
// integrated inward (xi decreasing) with SUNDIALS CVODE until U = xi: the cavity wall, which
// moves with the material there, so V = c xi_wall.
//
// The regimes, chosen per velocity:
//  * elastic precursor (V below the elastic wave speed c_d = sqrt((K0 + 4G/3)/rho0), K0 the
//    hydrostat's initial loading modulus): the outer region is elastic; near the front at
//    c_d the field is the linear elastic self-similar solution (potential r phi = A (t -
//    r/c_d)^3), whose amplitude A is found (GSL Brent) so that the wall moves at V;
//  * elastic precursor ending in a shock (a cohesive soil with a soft or locking hydrostat
//    under a stiff G): where the precursor's material yields with the plastic flow
//    supersonic, a compaction shock stands at the yield point; behind it the flow runs on
//    to the wall (regime "elastic-precursor-shock");
//  * compaction shock (V at or above c_d, or by option): a shock at speed c into undisturbed
//    soil, the state behind it from the Rankine-Hugoniot jump (Rayleigh line meets the
//    loading curve); c is found so that the wall moves at V.
// Known limitation (measured, not yet fixed): the precursor regime starts the integration a
// distance delta inside the front from the linear elastic field. With a stiffening hydrostat
// the result drifts logarithmically with delta (at V ~ 19 m/s sigma_r/(rho V^2) moves by
// ~1 % per decade of delta, 3.36 -> 3.47 from delta = 1e-3 to 1e-6, and the end of the regime
// from 35 to 28 m/s): a compression front in a stiffening soil steepens, so the front should
// be fitted as a weak shock rather than started from the linear field. The default delta
// (strain 1e-9 at the start, capped at 1e-3) is therefore one point of that drift.
// Verification: with a locking hydrostat (soft, then locked at e*), rigid-plastic shear and
// no precursor, the solution tends to the closed form locking_cavity_stress() below.
#pragma once

#include <string>
#include <vector>

#include "soilpen/soil/hydrostat.hpp"
#include "soilpen/soil/soil.hpp"

namespace soilpen {

struct CavityExpansionOptions {
  double max_velocity_mps = 100;  ///< the table reaches at least this wall speed
  int samples = 12;               ///< points per regime in the table
  double rel_tol = 1e-9;          ///< ODE tolerance
  bool elastic_precursor = true;  ///< false: compaction shock into undisturbed soil always
  bool rigid_plastic = false;     ///< true: q = Y(p) everywhere behind the front (G -> inf)
  bool valid() const;
};

struct CavityPoint {
  double velocity_mps = 0;
  double radial_stress_Pa = 0;  ///< sigma_r at the cavity wall
  double front_speed_mps = 0;   ///< c: the precursor front or the compaction shock
  double wall_strain = 0;       ///< e_v at the wall
  /// "elastic-precursor", "plastic-precursor" (the front is a plastic wave), "compaction-shock"
  /// (a shock into undisturbed soil), or "elastic-precursor-shock" (an elastic precursor
  /// whose material yields where the plastic flow is supersonic, so that a compaction shock
  /// stands at the yield point: a cohesive soil with a soft or locking hydrostat).
  std::string regime;
};

struct CavityExpansionTable {
  std::vector<CavityPoint> points;
  double elastic_wave_speed_mps = 0;
};

/// sigma_r at the wall for one velocity. Throws NumericalError if no regime gives a solution.
CavityPoint cavity_wall_stress(const Mat14Constants& soil, const HydrostatLaw& hydrostat,
                               double velocity_mps, const CavityExpansionOptions& options = {});

/// The table sigma_r(V) from about max_velocity/samples up to (just past) max_velocity:
/// elastic-precursor points below the weakest compaction shock's wall speed, then
/// compaction-shock points, in increasing V. Between the last precursor point (the field
/// turns sonic) and the weakest shock lies a short transition (a precursor followed by a
/// shock) that neither regime resolves; the table has no points there.
CavityExpansionTable cavity_expansion_table(const Mat14Constants& soil,
                                            const HydrostatLaw& hydrostat,
                                            const CavityExpansionOptions& options = {});

/// The table at the given wall speeds (increasing, > 0), one cavity_wall_stress() each. A
/// speed that no regime solves (the short transition between the precursor and the
/// compaction-shock regimes, see above) is left out. Throws NumericalError when fewer than
/// `min_points` remain.
CavityExpansionTable cavity_expansion_table_at(const Mat14Constants& soil,
                                               const HydrostatLaw& hydrostat,
                                               const std::vector<double>& velocities_mps,
                                               const CavityExpansionOptions& options = {},
                                               std::size_t min_points = 3);

/// Closed form for a rigid-plastic locking Mohr-Coulomb medium (the locking limit of
/// Forrestal & Luk 1992, Int. J. Impact Eng. 12:427; elastic region neglected): shear
/// strength q = tau0 + lambda p, density locked at rho* = rho0/(1 - eta*) behind a shock at
/// c = V eta*^(-1/3). With alpha = 3 lambda/(3 + 2 lambda), beta = 3 tau0/(3 + 2 lambda),
/// gamma = c/V:
///   sigma_r = rho0 V^2 gamma^(2 alpha - 1) + (beta/alpha)(gamma^(2 alpha) - 1)
///           + 2 rho* V^2 [(gamma^(2 alpha - 1) - 1)/(2 alpha - 1)
///                         - (gamma^(2 alpha - 4) - 1)/(2 alpha - 4)].
/// Derived by integrating the momentum equation across the incompressible plastic region
/// (v = V^3 t^2/r^2) from the shock (sigma = rho0 c v) to the wall. The momentum equation
/// there is linear in sigma (sigma' + 2 alpha sigma/r = ...), so a radial stress sigma_a on
/// the soil just ahead of the shock adds sigma_a gamma^(2 alpha) at the wall: stress_ahead_Pa.
/// It is 0 without an elastic region (the closed form above) and 2 tau0/3 in the limit of a
/// stiff elastic region (G -> infinity: an incompressible, quasi-static elastic field
/// sigma_r = 2q/3 ahead of a shock that stands where q reaches the strength tau0; the regime
/// "elastic-precursor-shock"); derivation in docs/physics-soil-law.md.
double locking_cavity_stress(double velocity_mps, double density_kg_m3, double locking_eta,
                             double lambda, double tau0_Pa, double stress_ahead_Pa = 0);

}  // namespace soilpen
