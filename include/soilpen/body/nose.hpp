// Nose force: the integral over the wetted part of the nose of the normal stress sigma_n(vn)
// on each surface element plus Coulomb friction mu * sigma_n along the surface.
//
// For a body of revolution moving along its axis at speed v, an element at axial distance s
// from the tip with radius r(s) and surface slope r'(s) = tan(beta) has normal speed
// vn = v sin(beta). Its axial force is (normal + friction)
//     dF = 2 pi r(s) [r'(s) + mu] sigma_n(v sin(beta)) ds,
// and a flat tip disc adds pi r0^2 sigma_n(v). An element carries load only when it is below
// the undisturbed surface (s <= embedment) and vn > 0. For a tangent ogive at full embedment
// this gives F = pi a^2 (R N1 + B rho N2 V^2) with Forrestal's N1, N2 (Forrestal & Luk 1992,
// Int. J. Impact Eng. 12:427; friction mu sigma_n tangential to the surface).
//
// Profiles (a = diameter/2): tangent ogive of CRH psi (Ro = 2 psi a, L = a sqrt(4 psi - 1),
// r = sqrt(Ro^2 - (L - s)^2) - (Ro - a)); cone (r = a s / L); hemisphere (the ogive with
// psi = 1/2, L = a); flat (L = 0, tip disc of radius a); tabulated (piecewise linear, a
// nonzero r at s = 0 is a flat tip disc). Beyond the nose the cylinder carries nothing.
// Ogive and hemisphere rings are Gauss-Legendre panels in the arc angle phi
// (s = L - Ro cos phi), where every weight is smooth even though r' is infinite at the tip of
// the hemisphere; cone and table segments are Gauss-Legendre panels in s.
#pragma once

#include <cstddef>
#include <memory>
#include <vector>

#include "soilpen/body/imitator.hpp"
#include "soilpen/soil/resistance_law.hpp"

namespace soilpen {

/// One ring of the discretised nose surface.
struct SurfaceElement {
  double s_m;              ///< axial distance of the ring's centre from the tip
  double radius_m;         ///< r(s)
  double sin_beta;         ///< sine of the surface slope angle to the axis (1 for a flat disc)
  double normal_weight;    ///< 2 pi r r' ds (or pi r^2 for a disc): axial projection of area
  double friction_weight;  ///< 2 pi r ds (0 for a disc): axial weight of friction
  double area_m2;          ///< true surface area of the ring
};

class NoseGeometry {
 public:
  /// Discretises the nose of `imitator` into `rings` rings (Gauss-Legendre panels of ~8
  /// points; a table gets at least one ring per segment), plus a tip disc element if blunt.
  /// Throws std::invalid_argument for invalid geometry (crh < 0.5, diameter <= 0, cone length
  /// <= 0, a table with < 2 points, s not strictly increasing from 0, r < 0 or decreasing, or
  /// not ending at the body radius within 1e-9 m), friction < 0, or rings < 1.
  explicit NoseGeometry(const Imitator& imitator, int rings = 400);

  /// The same nose with another friction coefficient: the rings are kept (their weights
  /// do not depend on it) and only the load-moment table is rebuilt, by the same code as the
  /// constructor, so the result is bit-identical to NoseGeometry(imitator with that
  /// friction) at a fraction of the cost (the Monte Carlo samples the friction). Throws
  /// std::invalid_argument for friction < 0 or not finite.
  NoseGeometry with_friction(double friction_soil) const;
  double friction() const { return friction_; }
  /// Whether `imitator` has this nose's profile and diameter (so that only friction may
  /// differ from the imitator it was built from).
  bool same_shape(const Imitator& imitator) const;

  double radius_m() const { return radius_; }
  double nose_length_m() const { return nose_length_; }
  /// The rings, tip to shoulder. A flat (or blunt tabulated) tip is the first element, a disc
  /// at s = 0 with sin_beta = 1, normal_weight = area = pi r0^2, friction_weight = 0.
  const std::vector<SurfaceElement>& elements() const { return *elements_; }

  /// Profile radius at axial distance s from the tip (body radius beyond the nose).
  double profile_radius(double s_m) const;

  /// Axial soil force (N) at `embedment_m` of the tip below the surface and axial speed
  /// `speed_mps`, by direct summation over the wetted elements: those with centre
  /// s <= embedment (a tip disc is wetted for embedment >= 0). Zero for speed <= 0.
  double axial_force(const ResistanceLaw& law, double embedment_m, double speed_mps) const;

  /// The same force from the cumulative load moments
  ///   G_k(z) = integral_0^z 2 pi r (r' + mu) sin^k(beta) ds   (plus the tip disc),
  /// F = R G0 + B rho v^2 G2 + C v G1: an exact rewriting of the integral for the polynomial
  /// law. G_k is tabulated at construction (Gauss-Legendre in the profile's smooth parameter)
  /// and interpolated by cubic Hermite with the exact densities, so it is accurate to ~1e-10
  /// and C1 in z at partial embedment; used in the ODE right-hand side.
  /// It equals axial_force (to ~1e-10) once the nose is fully embedded.
  /// Zero for speed <= 0, and for embedment <= 0 unless there is a tip disc.
  double axial_force_fast(const ResistanceLaw& law, double embedment_m, double speed_mps) const;

  /// Axial force on the nose surface between stations s_from <= s_to (axial distances from
  /// the tip; the tip disc, if any, is not included), all of it wetted, at axial speed v.
  double axial_force_between(const ResistanceLaw& law, double s_from_m, double s_to_m,
                             double speed_mps) const;
  /// The same with the load moments at s_from given (load_moments(s_from_m, g_from)), for a
  /// caller whose s_from is fixed (the cap's face station): bit-identical, one lookup fewer.
  double axial_force_between(const ResistanceLaw& law, double s_from_m, const double g_from[3],
                             double s_to_m, double speed_mps) const;
  /// The cumulative load moments G_0, G_1, G_2 at embedment z (the tip disc not included),
  /// as used by axial_force_fast: constant (the whole nose) for z >= nose length.
  void load_moments(double embedment_m, double g[3]) const { moments_at(embedment_m, g); }
  /// Pieces of the load-moment table: between consecutive knots G_k is the cubic that
  /// load_moments interpolates (the same Hermite data), for a solver that integrates over
  /// the nose piece by piece. 0 for a flat nose.
  std::size_t moment_pieces() const {
    return moment_nodes_->empty() ? 0 : moment_nodes_->size() - 1;
  }
  /// Piece i (< moment_pieces()): its knots s0 < s1 and the coefficients with
  ///   G_k(s) = c[k][0] + c[k][1] t + c[k][2] t^2 + c[k][3] t^3,   t = (s - s0)/(s1 - s0),
  /// the cubic Hermite of load_moments in monomial form (equal to round-off).
  void moment_piece(std::size_t i, double& s0, double& s1, double c[3][4]) const;

  /// Highest degree of a coarse piece.
  static constexpr int kCoarseDegree = 15;
  /// A coarse piece of the load moments: G_k(s) = sum_n c[k][n] t^n, n <= degree,
  /// t = (s - s0)/(s1 - s0), between knots s0 < s1 of the moment table.
  struct CoarsePiece {
    double s0, s1;
    int degree;
    double c[3][kCoarseDegree + 1];
  };
  /// The load-moment table regrouped into a few pieces of higher degree, for a solver that
  /// steps over the nose piece by piece (the series entry): each is the interpolant of the
  /// exact moments at Chebyshev points over a run of the table's pieces, kept where it is
  /// within 1e-12 of the largest moment at every knot and mid-knot it spans (the Hermite
  /// table is within ~1e-10 of the exact moments between its knots) and its power
  /// coefficients do not cancel (sum |c_n| <= 4 max |G_k|); elsewhere the run is halved, down
  /// to one table piece (its cubic, exact). A run never spans a corner of the profile (a
  /// knot whose densities differ on its two sides). Tip to shoulder; empty for a flat nose.
  const std::vector<CoarsePiece>& coarse_pieces() const { return *coarse_; }
  /// Area weight pi r0^2 of a flat tip disc (0 for a pointed nose).
  double tip_disc_area_m2() const { return tip_disc_weight_; }
  /// First station at which the profile radius reaches r (0 if the tip is at least r).
  double station_at_radius(double radius_m) const;

 private:
  double radius_;
  double nose_length_;
  double friction_;
  NoseProfile profile_;
  // Immutable once built, and independent of the friction: shared by copies (with_friction,
  // the Monte Carlo's per-sample models) instead of copied (~30 k instructions a sample).
  std::shared_ptr<const std::vector<SurfaceElement>> elements_;
  // Hermite table of the cumulative load moments G_k(z), k = 0, 1, 2, over the nose length:
  // values at the nodes and the exact load densities dG_k/dz on each side of a node (they
  // differ only at the corners of a tabulated profile). Cubic Hermite interpolation makes the
  // force C1 in embedment, so the integrator is not slowed by kinks.
  struct MomentNode {
    double s;
    double g[3];
    double density_left[3];
    double density_right[3];
  };
  // Rebuilt (a new vector) for each friction and shared by copies of the same friction, so
  // that with_friction does not first copy the table it replaces.
  std::shared_ptr<const std::vector<MomentNode>> moment_nodes_ =
      std::make_shared<const std::vector<MomentNode>>();
  // The coarse pieces for this friction: the normal and friction parts' pieces combined.
  std::shared_ptr<const std::vector<CoarsePiece>> coarse_ =
      std::make_shared<const std::vector<CoarsePiece>>();
  // The friction enters the load moments linearly: with the normal and the friction part of
  // the density 2 pi r (r' + mu) sin^k(beta), G_k = N_k + mu F_k, and so the node densities.
  // The two parts are tabulated once per nose shape (stations, Gauss quadrature) and shared by
  // with_friction copies, which only combine them (the constructor combines them the same way,
  // so both tables are bit-identical).
  struct MomentParts {
    double s;
    double g_normal[3], g_friction[3];
    double left_normal[3], left_friction[3];
    double right_normal[3], right_friction[3];
  };
  // A coarse piece of the normal (c[k]) and the friction part (c[3 + k]).
  struct CoarseParts {
    double s0, s1;
    int degree;
    double c[6][kCoarseDegree + 1];
  };
  struct MomentQuadrature {
    std::vector<MomentParts> nodes;
    std::vector<CoarseParts> coarse;  // nose_coarse.cpp
  };
  std::vector<CoarseParts> fit_coarse(const std::vector<MomentParts>& nodes) const;
  /// Normal and friction parts of the moments between s0 < s1 inside one smooth segment.
  void segment_integral(double s0, double s1, double normal[3], double friction[3]) const;
  std::shared_ptr<const MomentQuadrature> quadrature_;
  MomentQuadrature make_quadrature() const;
  void build_moment_table();
  /// Normal and friction parts of the load density at station s (a corner's side by from_left).
  void moment_density(double s, bool from_left, double normal[3], double friction[3]) const;
  void moment_integral(double s0, double s1, double normal[3], double friction[3]) const;
  /// G_k at embedment z (no tip disc): Hermite interpolation of the table.
  void moments_at(double z, double g[3]) const;
  double tip_disc_weight_ = 0;  // pi r0^2 of a flat (or blunt) tip
};

}  // namespace soilpen
