// The independent truth (tests/truth/truth.hpp) against soilpen's straight path on clean
// data: PenetrationModel with the rigid nose (no cap) and the truth, written separately from
// it, must give the same depth to 1e-6 relative over a grid of speeds, angles and noses, and
// the same force at a few (z, v). The truth's own accuracy is shown first by halving its
// step and doubling its quadrature.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "soilpen/body/imitator.hpp"
#include "soilpen/diagnosis/discrepancy.hpp"
#include "soilpen/penetration/trajectory.hpp"
#include "truth.hpp"

namespace soilpen {
namespace {

struct NoseCase {
  std::string name;
  truth::Body body;
};

std::vector<NoseCase> noses() {
  truth::Body flat, cone, ogive, ogive3, hemisphere;
  flat.nose = truth::Nose::flat;
  cone.nose = truth::Nose::cone;
  cone.cone_length_m = 0.06;
  ogive.crh = 1.5;  // the trainer's
  ogive3.crh = 3.0;
  ogive3.friction = 0.1;
  hemisphere.nose = truth::Nose::hemisphere;
  return {{"flat", flat},
          {"cone", cone},
          {"ogive1.5", ogive},
          {"ogive3", ogive3},
          {"hemisphere", hemisphere}};
}

Imitator imitator_of(const truth::Body& b) {
  Imitator im;
  im.name = "truth";
  im.mass_kg = b.mass_kg;
  im.diameter_m = b.diameter_m;
  im.friction_soil = b.friction;
  im.nose.shape = b.nose == truth::Nose::flat         ? NoseShape::flat
                  : b.nose == truth::Nose::cone       ? NoseShape::cone
                  : b.nose == truth::Nose::hemisphere ? NoseShape::hemisphere
                                                      : NoseShape::ogive;
  im.nose.crh = b.nose == truth::Nose::hemisphere ? 0.5 : b.crh;
  im.nose.cone_length_m = b.cone_length_m;
  return im;
}

ResistanceLaw law_of(const truth::Soil& s) {
  ResistanceLaw law;
  law.static_Pa = s.static_Pa;
  law.inertial_B = s.inertial_B;
  law.linear_Pa_s_per_m = s.linear_Pa_s_per_m;
  law.density_kg_m3 = s.density_kg_m3;
  return law;
}

TrajectoryOptions rigid_options() {
  TrajectoryOptions o;
  o.use_cap = false;
  o.t_max_s = 1.0;  // the stop velocity ends every run here, not the time bound
  return o;
}

TEST(Truth, ConvergedInStepAndQuadrature) {
  // Halving the RK4 step and doubling the Gauss points move the depth by < 1e-9 relative
  // (RK4's error ~ h^4: 2e-4 m steps on a ~0.3 m path), so the 1e-6 comparison below tests
  // soilpen, not the truth's discretisation.
  const truth::Soil soil;
  truth::Options fine;
  fine.max_step_m = 1e-4;
  fine.quadrature_points = 64;
  for (const NoseCase& n : noses()) {
    for (const double v : {10.0, 57.0}) {
      const double a = truth::penetrate(n.body, soil, {}, v, 45).depth_m;
      const double b = truth::penetrate(n.body, soil, {}, v, 45, 0, fine).depth_m;
      EXPECT_NEAR(a, b, 1e-9 * b) << n.name << " " << v << " m/s";
    }
  }
}

TEST(Truth, AgreesWithPenetrationModelOnCleanData) {
  // Measured: max relative difference 8.0e-8 over this grid (soilpen's rel_tol 1e-9; its
  // moment table's ~1e-10).
  std::vector<truth::Soil> soils(2);
  soils[1].static_Pa = 5e5;
  soils[1].inertial_B = 1.3;
  soils[1].linear_Pa_s_per_m = 3e4;
  soils[1].density_kg_m3 = 1900;
  double worst = 0;
  for (const NoseCase& n : noses()) {
    for (const truth::Soil& soil : soils) {
      const PenetrationModel model(imitator_of(n.body), law_of(soil));
      for (const double v : {10.0, 35.0, 57.0, 80.0}) {
        for (const double angle : {30.0, 60.0, 90.0}) {
          const TrajectoryResult r = model.solve({v, angle}, rigid_options());
          ASSERT_EQ(r.stop_reason, StopReason::stop_velocity);
          const truth::Result t = truth::penetrate(n.body, soil, {}, v, angle);
          const double rel = std::abs(r.depth_m - t.depth_m) / t.depth_m;
          worst = std::max(worst, rel);
          EXPECT_LT(rel, 1e-6) << n.name << " R " << soil.static_Pa << " " << v << " m/s " << angle
                               << " deg: soilpen " << r.depth_m << " truth " << t.depth_m;
          EXPECT_NEAR(r.time_s, t.time_s, 1e-6 * t.time_s) << n.name << " " << v << " " << angle;
        }
      }
    }
  }
  char worst_text[32];
  std::snprintf(worst_text, sizeof worst_text, "%.3g", worst);
  RecordProperty("worst_relative_depth_difference", worst_text);
}

TEST(Truth, ForceAgreesWithPenetrationModelAtSeveralStates) {
  // The surface integral at partial and full embedment: soilpen's cumulative load moments
  // (Hermite table, ~1e-10) against the truth's Gauss quadrature of the element law.
  truth::Soil soil;
  soil.linear_Pa_s_per_m = 2e4;
  for (const NoseCase& n : noses()) {
    const PenetrationModel model(imitator_of(n.body), law_of(soil));
    for (const double z : {0.003, 0.02, 0.05, 0.2}) {
      for (const double v : {3.0, 40.0}) {
        const double f = truth::axial_force(n.body, soil, {}, 0, z, v, 1.0);
        // Measured: <= 1e-9 from z = 0.02 m on; 3.7e-7 at z = 3 mm on the ogives (soilpen's
        // Hermite moment table near the tip, where the moments bend most).
        const double tol = z < 0.01 ? 1e-6 : 1e-8;
        EXPECT_NEAR(model.force(z, v), f, tol * f) << n.name << " z " << z << " v " << v;
      }
    }
  }
}

TEST(Truth, CandidatesReproduceTheTruthsEffects) {
  // Each candidate's extension (apply() on soilpen's law, solved by PenetrationModel) against
  // the truth's effect coded from its definition, on the trainer's ogive and a cone: the
  // constants mean the same physics (k: R += k rho g d at each element's depth d, g =
  // 9.80665; C in Pa s/m on vn; a layer h thick R_layer stronger; c per unit moisture; a datum
  // in m). Tolerance 1e-6 relative (soilpen's depth terms integrate G0 by the trapezoidal
  // rule on 2000 nodes, ~1e-7).
  struct Case {
    std::string name;
    std::vector<double> extra;
    truth::Effects effects;
    double moisture = 0;
  };
  std::vector<Case> cases(5);
  cases[0] = {"overburden", {300}, {}};
  cases[0].effects.overburden_k = 300;
  cases[1] = {"rate", {5e4}, {}};
  cases[1].effects.rate_Pa_s_per_m = 5e4;
  cases[2] = {"surface_layer", {0.05, 5e5}, {}};
  cases[2].effects.layer_thickness_m = 0.05;
  cases[2].effects.layer_Pa = 5e5;
  cases[3] = {"moisture_cohesion", {2e6}, {}, 0.15};
  cases[3].effects.moisture_Pa_per_unit = 2e6;
  cases[4] = {"datum_offset", {0.02}, {}};
  cases[4].effects.datum_offset_m = 0.02;
  const truth::Soil soil;
  truth::Body cone;
  cone.nose = truth::Nose::cone;
  for (const truth::Body& body : {truth::Body{}, cone}) {
    for (const Case& c : cases) {
      for (const auto& [v, angle] :
           std::vector<std::pair<double, double>>{{10, 30}, {35, 45}, {57, 60}, {80, 90}}) {
        Observation o;
        o.velocity_mps = v;
        o.angle_deg = angle;
        o.covariates["moisture"] = c.moisture;
        ShotModel m;
        m.law = law_of(soil);
        make_candidate(c.name)->apply(c.extra, o, m);
        const TrajectoryResult r =
            PenetrationModel(imitator_of(body), m.law).solve({v, angle}, rigid_options());
        ASSERT_EQ(r.stop_reason, StopReason::stop_velocity);
        const double t =
            truth::penetrate(body, soil, c.effects, v, angle, c.moisture).observed_depth_m;
        EXPECT_NEAR(r.depth_m + m.depth_offset_m, t, 1e-6 * t)
            << c.name << " " << v << " m/s " << angle << " deg";
      }
    }
  }
}

TEST(Truth, NonCandidateFormsChangeTheDepthAsTheirDefinitionsSay) {
  // The three forms no candidate has, against limits worked out from their definitions:
  // the oblique shortening is exactly the factor 1 - s cos^2(theta) (none at 90 deg); a
  // depth^1.5 strength and a velocity x depth stress shorten every run and vanish at zero size.
  const truth::Body body;
  const truth::Soil soil;
  const double plain30 = truth::penetrate(body, soil, {}, 45, 30).depth_m;
  truth::Effects shorten;
  shorten.oblique_shortening = 0.2;
  const double c2 = std::pow(std::cos(30 * std::numbers::pi / 180), 2);
  EXPECT_NEAR(truth::penetrate(body, soil, shorten, 45, 30).observed_depth_m,
              plain30 * (1 - 0.2 * c2), 1e-15);
  EXPECT_EQ(truth::penetrate(body, soil, shorten, 45, 90).observed_depth_m,
            truth::penetrate(body, soil, {}, 45, 90).depth_m);
  truth::Effects p15, vd;
  p15.power15_Pa_per_m15 = 2e6;
  vd.velocity_depth_Pa_s_per_m2 = 2e5;
  for (const double angle : {30.0, 90.0}) {
    const double plain = truth::penetrate(body, soil, {}, 45, angle).depth_m;
    EXPECT_LT(truth::penetrate(body, soil, p15, 45, angle).depth_m, 0.99 * plain);
    EXPECT_LT(truth::penetrate(body, soil, vd, 45, angle).depth_m, 0.99 * plain);
  }
  // At the surface (z -> 0 on a flat nose) neither adds anything: the force equals the
  // plain law's.
  truth::Body flat;
  flat.nose = truth::Nose::flat;
  EXPECT_EQ(truth::axial_force(flat, soil, p15, 0, 0, 40, 1),
            truth::axial_force(flat, soil, {}, 0, 0, 40, 1));
  EXPECT_EQ(truth::axial_force(flat, soil, vd, 0, 0, 40, 1),
            truth::axial_force(flat, soil, {}, 0, 0, 40, 1));
  // And at depth d they add a d^1.5 and e v d per unit area of the disc.
  const double area = std::numbers::pi * 0.041 * 0.041, d = 0.1;
  EXPECT_NEAR(truth::axial_force(flat, soil, p15, 0, d, 40, 1) -
                  truth::axial_force(flat, soil, {}, 0, d, 40, 1),
              area * 2e6 * std::pow(d, 1.5), 1e-9 * area * 2e6);
  EXPECT_NEAR(truth::axial_force(flat, soil, vd, 0, d, 40, 1) -
                  truth::axial_force(flat, soil, {}, 0, d, 40, 1),
              area * 2e5 * 40 * d, 1e-9 * area * 2e5);
}

// A 40 mm steel ball (a hemisphere nose, 0.26 kg, mu 0.3) in a soft soil, R = 4e4 Pa: the
// body of the drop tests of the hidden-effect suite.
truth::Body small_sphere() {
  truth::Body b;
  b.nose = truth::Nose::hemisphere;
  b.mass_kg = 0.26;
  b.diameter_m = 0.04;
  b.friction = 0.3;
  return b;
}
truth::Soil soft_soil() {
  truth::Soil s;
  s.static_Pa = 4e4;
  s.inertial_B = 1.0;
  s.density_kg_m3 = 1600;
  return s;
}

TEST(Truth, HemisphereForceFullyEmbeddedHasItsClosedForm) {
  // With phi the arc angle (truth.hpp), F = int_0^{pi/2} 2 pi a^2 (sin cos + mu sin^2)
  // [R + B rho v^2 cos^2] dphi = pi a^2 [R (1 + mu pi / 2) + B rho v^2 (1 / 2 + mu pi / 8)].
  const truth::Body b = small_sphere();
  const truth::Soil soil = soft_soil();
  const double a = 0.5 * b.diameter_m, pi = std::numbers::pi, mu = b.friction;
  for (const double v : {0.5, 4.0, 40.0}) {
    const double exact = pi * a * a *
                         (soil.static_Pa * (1 + mu * pi / 2) +
                          soil.inertial_B * soil.density_kg_m3 * v * v * (0.5 + mu * pi / 8));
    for (const double z : {a, 1.5 * a, 0.3}) {
      EXPECT_NEAR(truth::axial_force(b, soil, {}, 0, z, v, 1.0), exact, 1e-12 * exact)
          << "z " << z << " v " << v;
    }
  }
}

TEST(Truth, AgreesWithPenetrationModelAtRest) {
  // Stop velocity 0 (the depth at rest): the truth continues its force past u = 0 (truth.hpp)
  // and soilpen ends at the root of v. Every nose in the soil of the other tests at 10 and 45
  // m/s, and the small sphere of the drop tests at 0.2-4 m/s, vertically and at 45 or 60 deg,
  // plain and with an overburden (k = 40). The truth's step is 1e-5 m for the sphere (its
  // depths are 2-38 mm; at the default 2e-4 m a 2 mm run has 10 steps and an error of 2e-8);
  // halving the step moves the truth's depth by < 1e-8 relative (measured: 2e-11 on the
  // sphere at 0.2 m/s).
  TrajectoryOptions rest = rigid_options();
  rest.stop_velocity_mps = 0;
  truth::Options truth_rest;
  truth_rest.stop_velocity_mps = 0;
  struct Case {
    std::string name;
    truth::Body body;
    truth::Soil soil;
    std::vector<double> velocities;
    std::vector<double> angles;
    truth::Options options;
  };
  std::vector<Case> cases;
  for (const NoseCase& n : noses())
    cases.push_back({n.name, n.body, {}, {10, 45}, {45, 90}, truth_rest});
  truth::Options sphere_rest = truth_rest;
  sphere_rest.max_step_m = 1e-5;
  cases.push_back(
      {"small sphere", small_sphere(), soft_soil(), {0.2, 1, 4}, {60, 90}, sphere_rest});
  double worst = 0;
  for (const Case& c : cases) {
    for (const double k : {0.0, 40.0}) {
      ResistanceLaw law = law_of(c.soil);
      ShotModel m;
      m.law = law;
      make_candidate("overburden")->apply({k}, Observation{}, m);
      truth::Effects effects;
      effects.overburden_k = k;
      const PenetrationModel model(imitator_of(c.body), m.law);
      for (const double v : c.velocities) {
        for (const double angle : c.angles) {
          const TrajectoryResult r = model.solve({v, angle}, rest);
          ASSERT_EQ(r.stop_reason, StopReason::at_rest) << c.name;
          truth::Options fine_options = c.options;
          fine_options.max_step_m *= 0.5;
          const double t =
              truth::penetrate(c.body, c.soil, effects, v, angle, 0, c.options).depth_m;
          const double fine =
              truth::penetrate(c.body, c.soil, effects, v, angle, 0, fine_options).depth_m;
          EXPECT_NEAR(t, fine, 1e-8 * fine) << c.name << " " << v << " m/s " << angle << " deg";
          const double rel = std::abs(r.depth_m - t) / t;
          worst = std::max(worst, rel);
          EXPECT_LT(rel, 1e-6) << c.name << " k " << k << " " << v << " m/s " << angle
                               << " deg: soilpen " << r.depth_m << " truth " << t;
        }
      }
    }
  }
  char worst_text[32];
  std::snprintf(worst_text, sizeof worst_text, "%.3g", worst);
  RecordProperty("worst_relative_depth_difference_at_rest", worst_text);
  std::printf("worst relative depth difference at rest: %s\n", worst_text);
}

}  // namespace
}  // namespace soilpen
