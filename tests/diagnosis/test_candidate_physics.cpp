// The diagnosis's candidates checked by hand: each candidate's apply() (discrepancy.hpp's
// public API) on a flat-nosed body, solved by the straight-path model, against a closed form
// of that body's motion. On a flat nose of area A = pi a^2 the whole load is the tip disc at
// vertical depth d = z sin(theta), and with w = v^2 over the path z
//     dw/dz = 2 g sin(theta) - (2 A / m) (R(d) + C v + B rho w),
// which is linear in w with constant coefficients when C = 0 (closed form in exponentials:
// w = alpha + beta z + (w0 - alpha) exp(-a z) for R linear in z), and separable in v when R
// is constant (the integral of m v dv / (A sigma(v) - m g sin) in closed form). Every depth to
// 1e-6 relative (the integrator's rel_tol is 1e-9). The candidates' constants: overburden k
// (R += k rho g d, g = 9.80665), rate C (Pa s/m), surface_layer (h, R_layer), moisture c
// (R += c moisture), datum_offset (m added to the depth), oblique_rotation (the planar model).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "soilpen/diagnosis/discrepancy.hpp"
#include "soilpen/penetration/planar.hpp"
#include "soilpen/penetration/trajectory.hpp"

namespace soilpen {
namespace {

constexpr double kG = 9.80665;
constexpr double kPi = std::numbers::pi;

Imitator flat_body() {
  Imitator im;
  im.name = "flat";
  im.mass_kg = 3.2;
  im.diameter_m = 0.082;
  im.nose.shape = NoseShape::flat;
  im.friction_soil = 0.4;  // carries nothing on a flat disc
  return im;
}

ResistanceLaw base_law() {
  ResistanceLaw law;
  law.static_Pa = 2e5;
  law.inertial_B = 0.9;
  law.linear_Pa_s_per_m = 0;
  law.density_kg_m3 = 1700;
  return law;
}

TrajectoryOptions options() {
  TrajectoryOptions o;
  o.use_cap = false;
  o.t_max_s = 1.0;
  return o;
}

// The model's vertical depth after the candidate `name` at `extra` for one shot.
double candidate_depth(const std::string& name, const std::vector<double>& extra,
                       const Observation& shot, ShotModel* out = nullptr) {
  ShotModel m;
  m.law = base_law();
  make_candidate(name)->apply(extra, shot, m);
  if (out) *out = m;
  EXPECT_FALSE(m.planar);
  const TrajectoryResult r =
      PenetrationModel(flat_body(), m.law).solve({shot.velocity_mps, shot.angle_deg}, options());
  EXPECT_EQ(r.stop_reason, StopReason::stop_velocity);
  return r.depth_m + m.depth_offset_m;
}

// The flat nose under R(z) = R0 + q z (path z), B: w(z) = alpha + beta z + (w0 - alpha)
// exp(-a z); returns the path where w = v_stop^2, by bisection (w decreases: the load
// exceeds the weight).
struct LinearFlat {
  double a, beta, alpha, w0;
  LinearFlat(double r0, double q, double b_rho, double sin_t, double v0) {
    const Imitator im = flat_body();
    const double area = kPi * 0.25 * im.diameter_m * im.diameter_m, m = im.mass_kg;
    a = 2 * area * b_rho / m;
    const double c = 2 * area * q / m, e = 2 * (area * r0 / m - kG * sin_t);
    beta = -c / a;
    alpha = -(beta + e) / a;
    w0 = v0 * v0;
  }
  double w(double z) const { return alpha + beta * z + (w0 - alpha) * std::exp(-a * z); }
  double stop_path(double v_stop, double lo = 0, double hi = 10) const {
    for (int i = 0; i < 200; ++i) {
      const double mid = 0.5 * (lo + hi);
      (w(mid) > v_stop * v_stop ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  }
};

Observation shot(double v, double angle) {
  Observation o;
  o.velocity_mps = v;
  o.angle_deg = angle;
  return o;
}

TEST(CandidatePhysics, OverburdenOnAFlatNoseHasTheClosedFormDepth) {
  // R(d) = R + k rho g d with d = z sin(theta): linear in the path, q = k rho g sin(theta).
  const ResistanceLaw law = base_law();
  for (const double k : {300.0, 1000.0}) {
    for (const double angle : {30.0, 60.0, 90.0}) {
      for (const double v : {20.0, 57.0}) {
        const double s = std::sin(angle * kPi / 180);
        const LinearFlat f(law.static_Pa, k * law.density_kg_m3 * kG * s,
                           law.inertial_B * law.density_kg_m3, s, v);
        const double expected = f.stop_path(2.5) * s;
        EXPECT_NEAR(candidate_depth("overburden", {k}, shot(v, angle)), expected, 1e-6 * expected)
            << "k " << k << " " << v << " m/s " << angle << " deg";
      }
    }
  }
}

TEST(CandidatePhysics, OverburdenHandComputedNumber) {
  // The closed form itself, worked by hand for k = 1000, 57 m/s, 90 deg (and evaluated
  // with python3's math module to the digits given): A = pi 0.041^2 = 5.28102e-3 m^2,
  // a = 2 A B rho / m = 5.04997 /m, q = k rho g = 1.66713e7 Pa/m, beta = -q / (B rho) =
  // -10896.28 m/s^2, alpha = -(beta + 2 (A R / m - g)) / a = 2030.855 m^2/s^2, and
  // w = 2.5^2 at z = 0.2222057 m.
  const LinearFlat f(2e5, 1000 * 1700 * kG, 0.9 * 1700, 1.0, 57);
  EXPECT_NEAR(f.a, 5.04997, 1e-5);
  EXPECT_NEAR(f.beta, -10896.28, 0.01);
  EXPECT_NEAR(f.alpha, 2030.855, 1e-3);
  EXPECT_NEAR(f.stop_path(2.5), 0.2222057, 1e-7);
  EXPECT_NEAR(candidate_depth("overburden", {1000}, shot(57, 90)), 0.2222057, 1e-7);
}

TEST(CandidatePhysics, RateOnAFlatNoseHasTheClosedFormDepth) {
  // Constant R, sigma = R + C v + B rho v^2: z = int_{vs}^{v0} m v dv / Q(v), Q(v) = A sigma(v)
  // - m g sin = p v^2 + q v + r, with int v/Q = ln(Q)/(2p) - q/(2p) int dv/Q and, for the
  // discriminant D = q^2 - 4 p r > 0, int dv/Q = ln|(2pv + q - sqrt D)/(2pv + q + sqrt D)|/sqrt D
  // (< 0: 2 atan((2pv + q)/sqrt(-D))/sqrt(-D)).
  const ResistanceLaw law = base_law();
  const Imitator im = flat_body();
  const double area = kPi * 0.25 * im.diameter_m * im.diameter_m, m = im.mass_kg;
  for (const double c : {5e4, 2e5}) {
    for (const double angle : {45.0, 90.0}) {
      for (const double v0 : {15.0, 57.0}) {
        const double s = std::sin(angle * kPi / 180);
        const double p = area * law.inertial_B * law.density_kg_m3, q = area * c,
                     r = area * law.static_Pa - m * kG * s, disc = q * q - 4 * p * r;
        auto inv = [&](double v) {
          if (disc > 0) {
            const double sd = std::sqrt(disc);
            return std::log(std::abs((2 * p * v + q - sd) / (2 * p * v + q + sd))) / sd;
          }
          const double sd = std::sqrt(-disc);
          return 2 * std::atan((2 * p * v + q) / sd) / sd;
        };
        auto prim = [&](double v) {
          return std::log(p * v * v + q * v + r) / (2 * p) - q / (2 * p) * inv(v);
        };
        const double expected = m * (prim(v0) - prim(2.5)) * s;
        EXPECT_NEAR(candidate_depth("rate", {c}, shot(v0, angle)), expected, 1e-6 * expected)
            << "C " << c << " " << v0 << " m/s " << angle << " deg";
      }
    }
  }
}

TEST(CandidatePhysics, SurfaceLayerOnAFlatNoseIsTwoExponentialSegments) {
  // The disc carries R + R_layer while its depth z sin < h, then R: two constant-coefficient
  // segments joined at z1 = h / sin (w continuous there).
  const ResistanceLaw law = base_law();
  const double b_rho = law.inertial_B * law.density_kg_m3;
  for (const double h : {0.05, 0.12}) {
    for (const double layer : {5e5, 2e6}) {
      for (const double angle : {45.0, 90.0}) {
        const double s = std::sin(angle * kPi / 180), v0 = 57, z1 = h / s;
        const LinearFlat top(law.static_Pa + layer, 0, b_rho, s, v0);
        double path;
        if (top.w(z1) <= 2.5 * 2.5) {
          path = top.stop_path(2.5, 0, z1);
        } else {
          const LinearFlat below(law.static_Pa, 0, b_rho, s, std::sqrt(top.w(z1)));
          path = z1 + below.stop_path(2.5);
        }
        const double expected = path * s;
        EXPECT_NEAR(candidate_depth("surface_layer", {h, layer}, shot(v0, angle)), expected,
                    1e-6 * expected)
            << "h " << h << " layer " << layer << " " << angle << " deg";
      }
    }
  }
}

TEST(CandidatePhysics, MoistureCohesionAddsToTheStaticStrength) {
  // R + c moisture with c = 2e6 Pa, moisture 0.15 -> R = 5e5 Pa: the constant-R closed form.
  const ResistanceLaw law = base_law();
  for (const double moisture : {0.0, 0.15}) {
    Observation o = shot(45, 60);
    o.covariates["moisture"] = moisture;
    const double s = std::sin(60 * kPi / 180);
    const LinearFlat f(law.static_Pa + 2e6 * moisture, 0, law.inertial_B * law.density_kg_m3, s,
                       45);
    const double expected = f.stop_path(2.5) * s;
    EXPECT_NEAR(candidate_depth("moisture_cohesion", {2e6}, o), expected, 1e-6 * expected)
        << "moisture " << moisture;
  }
}

TEST(CandidatePhysics, DatumOffsetAddsToTheDepthOnly) {
  // The depth of the plain model plus the offset, the law untouched.
  const ResistanceLaw law = base_law();
  const double s = std::sin(80 * kPi / 180);
  const LinearFlat f(law.static_Pa, 0, law.inertial_B * law.density_kg_m3, s, 35);
  const double plain = f.stop_path(2.5) * s;
  ShotModel m;
  const double depth = candidate_depth("datum_offset", {0.02}, shot(35, 80), &m);
  EXPECT_EQ(m.depth_offset_m, 0.02);
  EXPECT_EQ(m.law.static_Pa, law.static_Pa);
  EXPECT_NEAR(depth, plain + 0.02, 1e-6 * plain);
}

TEST(CandidatePhysics, ObliqueRotationSwitchesToThePlanarModelWhichIsExactAtNormalIncidence) {
  // apply() changes only the model: the law and the datum stay. At 90 deg the planar model
  // has no pitching moment, so its depth is the flat nose's closed form.
  ShotModel m;
  m.law = base_law();
  make_candidate("oblique_rotation")->apply({}, shot(45, 90), m);
  EXPECT_TRUE(m.planar);
  EXPECT_EQ(m.depth_offset_m, 0);
  EXPECT_EQ(m.law.static_Pa, base_law().static_Pa);
  EXPECT_EQ(m.law.static_gradient_Pa_per_m, 0);
  const ResistanceLaw law = base_law();
  const LinearFlat f(law.static_Pa, 0, law.inertial_B * law.density_kg_m3, 1.0, 45);
  const double expected = f.stop_path(2.5);
  PlanarOptions p;
  p.t_max_s = 1.0;
  const PlanarResult r = PlanarModel(flat_body(), m.law).solve({45, 90}, p);
  EXPECT_NEAR(r.depth_m, expected, 1e-6 * expected);
}

}  // namespace
}  // namespace soilpen
