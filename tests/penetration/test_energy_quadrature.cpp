// Energy from outside the integrator: the soil work recomputed by the trapezoidal rule of the
// sampled force over the sampled path (the `--history` samples), W = int F ds, against the
// loss of kinetic energy from the impact speed to the stop speed (both inputs, not results)
// plus gravity's work m g sin(theta) path. The integrator's own work integral is not used.
// And the force law by hand: the nose force at a few (z, v) from the element law summed in
// closed form for a flat and a conical nose.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "soilpen/penetration/trajectory.hpp"

namespace soilpen {
namespace {

constexpr double kPi = std::numbers::pi;

Imitator body(NoseShape shape) {
  Imitator im;
  im.name = "quadrature";
  im.mass_kg = 3.2;
  im.diameter_m = 0.082;
  im.friction_soil = 0.4;
  im.nose.shape = shape;
  im.nose.crh = 1.5;
  im.nose.cone_length_m = 0.06;
  return im;
}

ResistanceLaw law() {
  ResistanceLaw l;
  l.static_Pa = 2e5;
  l.inertial_B = 0.9;
  l.linear_Pa_s_per_m = 2e4;
  return l;
}

// The trapezoidal rule of F over the path through every `stride`-th sample (and the last).
double trapezoid(const std::vector<TrajectorySample>& h, std::size_t stride) {
  double w = 0;
  std::size_t i = 0;
  while (i + 1 < h.size()) {
    const std::size_t j = std::min(i + stride, h.size() - 1);
    w += 0.5 * (h[i].force_N + h[j].force_N) * (h[j].path_m - h[i].path_m);
    i = j;
  }
  return w;
}

TEST(TrajectoryEnergyQuadrature, SampledForceOverSampledPathBalancesTheKineticEnergy) {
  // Samples at 200 kHz (ds <= 0.4 mm at 80 m/s): the trapezoidal rule's error, ~ ds^2 F''/12
  // per panel and O(ds^2) at the kink of full embedment, is estimated from the samples as
  // |T(ds) - T(2 ds)| / 3 (Richardson); measured <= 2e-7 of the impact energy on this grid.
  // The balance must close to 3 x that estimate + 1e-7 of the impact energy (the samples'
  // interpolation in time, from the integrator's dense output, adds ~1e-9).
  for (const NoseShape shape : {NoseShape::ogive, NoseShape::cone, NoseShape::flat}) {
    const PenetrationModel model(body(shape), law());
    for (const double v : {15.0, 45.0, 80.0}) {
      for (const double angle : {30.0, 90.0}) {
        TrajectoryOptions o;
        o.use_cap = false;
        o.t_max_s = 1.0;
        o.sample_rate_hz = 200e3;
        o.record_history = true;
        const TrajectoryResult r = model.solve({v, angle}, o);
        ASSERT_EQ(r.stop_reason, StopReason::stop_velocity);
        ASSERT_GT(r.history.size(), 20u);
        const double m = 3.2, s = std::sin(angle * kPi / 180);
        const double path = r.history.back().path_m;
        const double e0 = 0.5 * m * v * v;
        const double expected = e0 - 0.5 * m * o.stop_velocity_mps * o.stop_velocity_mps +
                                m * o.gravity_mps2 * s * path;
        const double w1 = trapezoid(r.history, 1), w2 = trapezoid(r.history, 2);
        const double sampling = std::abs(w1 - w2) / 3;
        EXPECT_LT(sampling, 1e-6 * e0) << to_string(shape) << " " << v << " " << angle;
        EXPECT_NEAR(w1, expected, 3 * sampling + 1e-7 * e0)
            << to_string(shape) << " " << v << " m/s " << angle << " deg: sampling error "
            << sampling / e0;
        // The sampled path ends at the reported one, and the depth is path sin(theta).
        EXPECT_NEAR(path, r.path_m, 1e-12);
        EXPECT_NEAR(r.depth_m, path * s, 1e-12);
      }
    }
  }
}

TEST(TrajectoryForceLaw, FlatAndConeForcesByHand) {
  // Flat: the disc pi a^2 sigma(v), friction carrying nothing. Cone (a = 0.041 m, L = 0.06 m):
  // r = a s / L, r' = a/L = 0.68333, sin(beta) = r' / sqrt(1 + r'^2) = 0.5641905; wetted to z
  // <= L, F = int_0^z 2 pi r (r' + mu) ds sigma(v sin beta) = pi (a/L)(a/L + mu) z^2 sigma.
  const ResistanceLaw l = law();
  auto sigma = [&](double vn) {
    return l.static_Pa + l.inertial_B * l.density_kg_m3 * vn * vn + l.linear_Pa_s_per_m * vn;
  };
  const PenetrationModel flat(body(NoseShape::flat), l), cone(body(NoseShape::cone), l);
  const double a = 0.041, t = a / 0.06, sin_beta = t / std::sqrt(1 + t * t);
  EXPECT_NEAR(sin_beta, 0.5641905, 1e-7);
  for (const double z : {0.01, 0.03, 0.06, 0.2}) {
    for (const double v : {3.0, 30.0, 80.0}) {
      const double f_flat = kPi * a * a * sigma(v);
      EXPECT_NEAR(flat.force(z, v), f_flat, 1e-9 * f_flat) << z << " " << v;
      const double zw = std::min(z, 0.06);
      const double f_cone = kPi * t * (t + 0.4) * zw * zw * sigma(v * sin_beta);
      EXPECT_NEAR(cone.force(z, v), f_cone, 1e-8 * f_cone) << z << " " << v;
    }
  }
  // One number in full: flat nose at 30 m/s: sigma = 2e5 + 0.9 1700 900 + 2e4 30 = 2.177e6 Pa,
  // A = 5.28102e-3 m^2, F = 11496.7 N.
  EXPECT_NEAR(flat.force(0.05, 30), 11496.7, 0.1);
}

}  // namespace
}  // namespace soilpen
