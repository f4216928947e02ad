// An independent truth for the tests: a straight-path penetration model written from the
// physics alone, without any soilpen header or code, so that tests can check soilpen's
// forward model, its diagnosis candidates and its hidden-effect recovery against data that
// soilpen did not make.
//
// Physics (the same conventions as soilpen's straight path, derived here from the formulas):
// a rigid body of revolution enters soil along a straight path inclined at theta to the
// horizontal. On a nose surface element at axial station s from the tip, with radius r(s) and
// slope r'(s) = tan(beta), moving at speed v, the normal stress is
//     sigma_n = R(d) + B rho vn^2 + C vn,    vn = v sin(beta)            (zero for vn <= 0)
// with Coulomb friction mu sigma_n along the surface; its axial force is
//     dF = 2 pi r (r' + mu) sigma_n ds,
// and a flat tip disc carries pi a^2 sigma_n(v). With the tip at path z, the element at s is
// below the surface when s <= z, at vertical depth d = (z - s) sin(theta) (its ring's
// centre; the ring's depth varies linearly around it, so a strength linear in depth averages
// to the centre's). Motion along the path, with u = v^2 as the state over the path z:
//     du/dz = 2 (g sin(theta) - F(z, v) / m),
// integrated by classical RK4 at a fixed step, with the step ends placed on the force's
// kinks (the nose fully embedded, a layer's base reached); the body stops where v reaches
// the stop velocity, found by a root of the last step in its length. Depth = z sin(theta).
// A stop velocity of 0 gives the depth at rest: the force is then continued to u <= 0 as
// its polynomial in u (the elements' static strength and B rho u sin^2(beta); the terms in
// vn, whose continuation is not smooth, are dropped there), so that the last RK4 step's
// stages straddling u = 0 stay accurate. The time of such a run is not accurate (1 / v has
// a square-root singularity at rest), only its depth.
//
// Hemisphere nose (radius a = calibre / 2, length a): with the arc angle phi from the axis at
// the tip, s = a (1 - cos phi), r = a sin phi, r' = cot phi, sin(beta) = cos phi, so
//     dF = 2 pi a^2 (sin phi cos phi + mu sin^2 phi) sigma_n(v cos phi) dphi,
// smooth in phi although r' is infinite at the tip (the RK4 steps are graded towards the tip,
// ends at a 2^-k, since the friction load grows as sqrt(z) there); fully embedded in the
// plain law,
//     F = pi a^2 [R (1 + mu pi / 2) + B rho v^2 (1 / 2 + mu pi / 8)].
//
// The effects (Effects) each change the law by their physical definition: a static strength
// growing with each element's depth (overburden k rho g d), a velocity-linear rate term, a
// surface layer of finite thickness, cohesion from moisture, a datum offset of the reading;
// and three forms no soilpen candidate has: a strength growing as depth^1.5, a multiplicative
// shortening of the depth that grows with obliquity, and a stress ~ velocity x depth.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace truth {

enum class Nose { flat, cone, ogive, hemisphere };

struct Body {
  double mass_kg = 3.2;
  double diameter_m = 0.082;
  Nose nose = Nose::ogive;
  double crh = 1.5;             ///< ogive: ogive radius / calibre (tangent ogive), > 0.5
  double cone_length_m = 0.06;  ///< cone: tip to shoulder
  double friction = 0.4;        ///< Coulomb mu, nose - soil
};

/// sigma_n = R + B rho vn^2 + C vn on the undisturbed soil.
struct Soil {
  double static_Pa = 2e5;
  double inertial_B = 0.9;
  double linear_Pa_s_per_m = 0;
  double density_kg_m3 = 1700;
};

struct Effects {
  double overburden_k = 0;       ///< R += k rho g d (d the element's vertical depth)
  double rate_Pa_s_per_m = 0;    ///< sigma += C_extra vn
  double layer_thickness_m = 0;  ///< R += layer_Pa on elements with d < thickness
  double layer_Pa = 0;
  double moisture_Pa_per_unit = 0;  ///< R += c moisture (the shot's moisture)
  double datum_offset_m = 0;        ///< observed depth = depth + offset
  // Forms no candidate has:
  double power15_Pa_per_m15 = 0;          ///< R += a d^1.5
  double oblique_shortening = 0;          ///< observed depth x (1 - s cos^2(theta))
  double velocity_depth_Pa_s_per_m2 = 0;  ///< sigma += e vn d
};

struct Options {
  double stop_velocity_mps = 2.5;  ///< 0: the depth at rest (needs static strength)
  double gravity_mps2 = 9.80665;
  double max_step_m = 2e-4;    ///< RK4 step in path (the convergence test halves it)
  int quadrature_points = 32;  ///< Gauss-Legendre points per surface panel
  double max_path_m = 5.0;     ///< a path longer than this throws (never stops)
};

struct Result {
  double path_m = 0;            ///< of the tip
  double depth_m = 0;           ///< vertical, z sin(theta), before the datum and the shortening
  double observed_depth_m = 0;  ///< with the datum offset and the oblique shortening
  double time_s = 0;
  double final_velocity_mps = 0;
  long steps = 0;
};

/// The axial soil force (N) with the tip at path z, speed v, on a path with sin(theta).
double axial_force(const Body& body, const Soil& soil, const Effects& effects, double moisture,
                   double path_m, double speed_mps, double sin_theta, const Options& options = {});

/// One shot. Throws std::invalid_argument for bad input, std::runtime_error when the body
/// does not stop within max_path_m.
Result penetrate(const Body& body, const Soil& soil, const Effects& effects, double velocity_mps,
                 double angle_deg, double moisture = 0, const Options& options = {});

/// Generated observations: every velocity x angle, `replicates` times, with seeded noise
///   observed = depth (1 + relative z1) + absolute z2,  z ~ N(0, 1),
/// sigma the noise's standard deviation at the noise-free depth; moisture (when
/// moisture_max > 0) uniform in [0, moisture_max) drawn before each shot's noise.
struct Design {
  std::vector<double> velocities_mps{35, 45, 52, 57};
  std::vector<double> angles_deg{45, 60, 80};
  int replicates = 4;
};
struct Noise {
  double relative = 0.03;
  double absolute_m = 0;
  std::uint64_t seed = 7001;
};
struct Row {
  std::string shot;
  double velocity_mps = 0, angle_deg = 0, depth_m = 0, sigma_m = 0;
  double moisture = -1;  ///< < 0: no moisture column
};
std::vector<Row> generate(const Body& body, const Soil& soil, const Effects& effects,
                          const Design& design, const Noise& noise, double moisture_max = 0,
                          const Options& options = {});

/// Gauss-Legendre nodes and weights on [-1, 1] (Newton on P_n from the Chebyshev guesses).
void gauss_legendre(int n, std::vector<double>& nodes, std::vector<double>& weights);

}  // namespace truth
