// The depth-dependent static strength of the diagnosis's extensions (resistance_law.hpp,
// src/penetration/depth_strength.hpp) in the 1-D trajectory, against closed forms on a flat nose with
// B = C = 0: the axial force is then A (R + g_R z sin(theta)) (overburden) or
// A (R + R_layer [z sin(theta) < h]) (surface layer), and the work-energy balance
//     m (v0^2 - vs^2) / 2 + m g sin(theta) z = A R z + A g_R sin(theta) z^2 / 2  (overburden)
// gives the path z at the stop velocity vs in closed form.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "soilpen/body/imitator.hpp"
#include "soilpen/io/io.hpp"
#include "soilpen/penetration/trajectory.hpp"

namespace soilpen {
namespace {

Imitator flat_body() {
  Imitator body;
  body.mass_kg = 3.2;
  body.diameter_m = 0.082;
  body.nose.shape = NoseShape::flat;
  body.friction_soil = 0.4;  // no effect on a flat disc
  return body;
}

constexpr double kPi = std::numbers::pi;
constexpr double kFlatArea = kPi * 0.041 * 0.041;  // flat_body()'s face

// The flat body's rigid solve (B = C = 0 in the closed-form tests below).
TrajectoryResult solve_flat(const ResistanceLaw& law, double v0, double angle_deg,
                            double t_max_s = TrajectoryOptions{}.t_max_s) {
  TrajectoryOptions options;
  options.use_cap = false;
  options.t_max_s = t_max_s;
  return PenetrationModel(flat_body(), law).solve({v0, angle_deg}, options);
}

TEST(DepthStrength, OverburdenOnAFlatNoseMatchesTheEnergyBalance) {
  const Imitator body = flat_body();
  const double area = kFlatArea;
  ResistanceLaw law;
  law.static_Pa = 2e5;
  law.inertial_B = 0;
  law.static_gradient_Pa_per_m = 4e6;
  const double angle = 60, s = std::sin(angle * kPi / 180), v0 = 40, vs = 2.5, g = 9.80665;
  const TrajectoryResult r = solve_flat(law, v0, angle);
  // a z^2 + b z - c = 0 with a = A g_R s / 2, b = A R - m g s, c = m (v0^2 - vs^2) / 2.
  const double a = 0.5 * area * law.static_gradient_Pa_per_m * s;
  const double b = area * law.static_Pa - body.mass_kg * g * s;
  const double c = 0.5 * body.mass_kg * (v0 * v0 - vs * vs);
  const double z = (-b + std::sqrt(b * b + 4 * a * c)) / (2 * a);
  EXPECT_NEAR(r.path_m, z, 1e-6 * z);
  EXPECT_NEAR(r.depth_m, z * s, 1e-6 * z);
  EXPECT_LT(r.energy_balance_rel_error, 1e-6);
}

TEST(DepthStrength, SurfaceLayerOnAFlatNoseMatchesTheEnergyBalance) {
  const Imitator body = flat_body();
  const double area = kFlatArea;
  ResistanceLaw law;
  law.static_Pa = 3e5;
  law.inertial_B = 0;
  law.layer_thickness_m = 0.05;
  law.layer_static_Pa = 4e5;
  const double v0 = 40, vs = 2.5, g = 9.80665;
  const TrajectoryResult r = solve_flat(law, v0, 90, 0.5);  // the weak soil needs ~0.1 s
  // m (v0^2 - vs^2)/2 + m g z = A R z + A R_layer h   (z > h)
  const double z = (0.5 * body.mass_kg * (v0 * v0 - vs * vs) - area * law.layer_static_Pa * 0.05) /
                   (area * law.static_Pa - body.mass_kg * g);
  ASSERT_GT(z, 0.05);
  EXPECT_EQ(r.stop_reason, StopReason::stop_velocity);
  EXPECT_NEAR(r.depth_m, z, 1e-5 * z);
  EXPECT_LT(r.energy_balance_rel_error, 1e-6);
}

TEST(DepthStrength, ALayerDeeperThanThePenetrationIsAUniformStrength) {
  // On the trainer's ogive (friction on), R + R_layer everywhere = a layer that is never left.
  Imitator body = flat_body();
  body.nose.shape = NoseShape::ogive;
  body.nose.crh = 1.5;
  ResistanceLaw layered;
  layered.static_Pa = 1e5;
  layered.inertial_B = 0.9;
  layered.layer_thickness_m = 10;
  layered.layer_static_Pa = 2e5;
  ResistanceLaw uniform = layered;
  uniform.layer_thickness_m = 0;
  uniform.layer_static_Pa = 0;
  uniform.static_Pa = 3e5;
  TrajectoryOptions options;
  options.use_cap = false;
  for (const double angle : {45.0, 80.0}) {
    const TrajectoryResult a = PenetrationModel(body, layered).solve({45, angle}, options);
    const TrajectoryResult b = PenetrationModel(body, uniform).solve({45, angle}, options);
    EXPECT_NEAR(a.depth_m, b.depth_m, 1e-6 * b.depth_m) << angle;
    EXPECT_LT(a.energy_balance_rel_error, 1e-6);
  }
}

TEST(DepthStrength, OverburdenMakesTheOgiveStopShallower) {
  Imitator body = flat_body();
  body.nose.shape = NoseShape::ogive;
  body.nose.crh = 1.5;
  ResistanceLaw law;
  law.static_Pa = 1e5;
  law.inertial_B = 0.9;
  TrajectoryOptions options;
  options.use_cap = false;
  const double plain = PenetrationModel(body, law).solve({45, 80}, options).depth_m;
  law.static_gradient_Pa_per_m = 2e6;
  const TrajectoryResult r = PenetrationModel(body, law).solve({45, 80}, options);
  EXPECT_LT(r.depth_m, plain);
  EXPECT_LT(r.energy_balance_rel_error, 1e-6);
}

TEST(DepthStrength, NotWithTheCapAndNotNegative) {
  const Imitator trainer = read_imitator(default_data_dir() / "imitators" / "trainer.toml");
  ResistanceLaw law;
  EXPECT_NO_THROW(PenetrationModel(trainer, law).solve({45, 80}));
  law.static_gradient_Pa_per_m = 1e6;
  EXPECT_THROW(PenetrationModel(trainer, law).solve({45, 80}), std::invalid_argument);
  TrajectoryOptions rigid;
  rigid.use_cap = false;
  EXPECT_NO_THROW(PenetrationModel(trainer, law).solve({45, 80}, rigid));
  law.static_gradient_Pa_per_m = -1;
  EXPECT_FALSE(law.valid());
}

}  // namespace
}  // namespace soilpen
