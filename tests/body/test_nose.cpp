// Tests of the nose force (soilpen/nose.hpp) against closed-form integrals of
//     dF = 2 pi r (r' + mu) sigma_n(v sin beta) ds,  sigma_n(vn) = R + B rho vn^2 + C vn,
// plus pi r0^2 sigma_n(v) for a flat tip disc.
//
// References / closed forms (a = body radius, V = speed):
//  * tangent ogive, CRH psi, full embedment (Forrestal & Luk 1992, Int. J. Impact Eng. 12:427):
//      F = pi a^2 (R N1 + B rho N2 V^2),  phi0 = asin((2 psi - 1)/(2 psi)),
//      N1 = 1 + 4 mu psi^2 (pi/2 - phi0) - mu (2 psi - 1) sqrt(4 psi - 1),
//      N2 = (8 psi - 1)/(24 psi^2) + mu psi^2 (pi/2 - phi0)
//           - mu (2 psi - 1)(6 psi^2 + 4 psi - 1) sqrt(4 psi - 1)/(24 psi^2).
//    The linear term (derived here in the arc angle phi, s = L - Ro cos phi,
//    r = Ro sin phi - (Ro - a), sin beta = cos phi, frictionless):
//      F_C = C V pi a^2 N_C,  N_C = (2/a^2) [Ro^2 cos^3(phi0)/3
//            - Ro (Ro - a) ((pi/2 - phi0)/2 - sin(2 phi0)/4)].
//  * cone of length L, half-angle alpha = atan(a/L), sin beta = sin alpha, embedment z <= L:
//      F(z) = pi (a z/L)^2 (1 + mu L/a) sigma_n(V sin alpha).
//  * hemisphere (psi = 1/2): sin beta = (a - s)/a, r r' = a - s:
//      F = pi a^2 [R (1 + mu pi/2) + B rho V^2 (1/2 + mu pi/8) + C V (2/3)(1 + mu)].
//  * flat: F = pi a^2 sigma_n(V) for any embedment >= 0.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>
#include <utility>
#include <vector>

#include "soilpen/body/nose.hpp"

namespace {

using soilpen::Imitator;
using soilpen::NoseGeometry;
using soilpen::NoseShape;
using soilpen::ResistanceLaw;

constexpr double kPi = std::numbers::pi;
constexpr double kDiameter = 0.082;  // m
constexpr double kA = kDiameter / 2;
constexpr double kRho = 1700;  // kg/m^3
constexpr double kV = 150;     // m/s

Imitator make_imitator(NoseShape shape, double mu) {
  Imitator im;
  im.diameter_m = kDiameter;
  im.friction_soil = mu;
  im.nose.shape = shape;
  return im;
}

Imitator ogive(double psi, double mu) {
  Imitator im = make_imitator(NoseShape::ogive, mu);
  im.nose.crh = psi;
  return im;
}

Imitator cone(double length, double mu) {
  Imitator im = make_imitator(NoseShape::cone, mu);
  im.nose.cone_length_m = length;
  return im;
}

Imitator tabulated(std::vector<std::pair<double, double>> table, double mu) {
  Imitator im = make_imitator(NoseShape::tabulated, mu);
  im.nose.table = std::move(table);
  return im;
}

ResistanceLaw law(double r, double b, double c) {
  ResistanceLaw l;
  l.static_Pa = r;
  l.inertial_B = b;
  l.linear_Pa_s_per_m = c;
  l.density_kg_m3 = kRho;
  return l;
}

double rel_err(double value, double expected) {
  return std::abs(value - expected) / std::abs(expected);
}

struct Forrestal {
  double n1, n2, nc0;  // nc0: linear-term factor, frictionless
};

Forrestal forrestal(double psi, double mu) {
  const double phi0 = std::asin((2 * psi - 1) / (2 * psi));
  const double q = std::sqrt(4 * psi - 1);
  Forrestal f;
  f.n1 = 1 + 4 * mu * psi * psi * (kPi / 2 - phi0) - mu * (2 * psi - 1) * q;
  f.n2 = (8 * psi - 1) / (24 * psi * psi) + mu * psi * psi * (kPi / 2 - phi0) -
         mu * (2 * psi - 1) * (6 * psi * psi + 4 * psi - 1) * q / (24 * psi * psi);
  const double ro = 2 * psi;  // in units of a
  const double c0 = std::cos(phi0);
  f.nc0 = 2 * (ro * ro * c0 * c0 * c0 / 3 -
               ro * (ro - 1) * ((kPi / 2 - phi0) / 2 - std::sin(2 * phi0) / 4));
  return f;
}

// ---------------------------------------------------------------------------------------------
// Tangent ogive at full embedment vs. Forrestal's N1 (R only) and N2 (B only).
// Required: 0.5 %. The ring sums are Gauss-Legendre in the arc angle, where the integrand is
// analytic, so the error is at round-off level; asserted at 1e-12.

TEST(NoseOgive, ForrestalN1N2FullEmbedment) {
  const double r_static = 5e6;
  const double b = 1.2;
  for (double psi : {0.5, 1.0, 2.0, 3.0}) {
    for (double mu : {0.0, 0.2}) {
      const NoseGeometry nose(ogive(psi, mu));
      const Forrestal ref = forrestal(psi, mu);
      const double z = 2 * nose.nose_length_m();
      const double area = kPi * kA * kA;
      const double f1 = nose.axial_force(law(r_static, 0, 0), z, kV);
      const double f2 = nose.axial_force(law(0, b, 0), z, kV);
      const double e1 = rel_err(f1, area * r_static * ref.n1);
      const double e2 = rel_err(f2, area * b * kRho * kV * kV * ref.n2);
      std::printf("  ogive psi=%.1f mu=%.1f: N1 rel err %.2e, N2 rel err %.2e\n", psi, mu, e1, e2);
      EXPECT_LT(e1, 1e-12) << "psi=" << psi << " mu=" << mu;
      EXPECT_LT(e2, 1e-12) << "psi=" << psi << " mu=" << mu;
      // Both R and B together, and the fast path.
      const double f12 = nose.axial_force_fast(law(r_static, b, 0), z, kV);
      EXPECT_LT(rel_err(f12, area * (r_static * ref.n1 + b * kRho * kV * kV * ref.n2)), 1e-12);
    }
  }
}

TEST(NoseOgive, SpectralConvergenceWithFewRings) {
  // 16 rings (two 8-point panels) already give N2 to ~1e-12: analytic integrand in phi.
  const Forrestal ref = forrestal(2.0, 0.2);
  const NoseGeometry nose(ogive(2.0, 0.2), 16);
  ASSERT_EQ(nose.elements().size(), 16u);
  const double f = nose.axial_force(law(0, 1, 0), 1.0, kV);
  EXPECT_LT(rel_err(f, kPi * kA * kA * kRho * kV * kV * ref.n2), 1e-10);
}

TEST(NoseOgive, GeometryOfTheRings) {
  const double psi = 2.0;
  const NoseGeometry nose(ogive(psi, 0.0));
  const double ro = 2 * psi * kA;
  const double len = kA * std::sqrt(4 * psi - 1);
  EXPECT_NEAR(nose.nose_length_m(), len, 1e-15);
  EXPECT_DOUBLE_EQ(nose.radius_m(), kA);
  ASSERT_EQ(nose.elements().size(), 400u);
  double projected = 0, area = 0, prev_s = -1;
  for (const auto& e : nose.elements()) {
    EXPECT_GT(e.s_m, prev_s);
    EXPECT_LT(e.s_m, len);
    EXPECT_GT(e.sin_beta, 0);
    EXPECT_LE(e.sin_beta, 1);
    EXPECT_NEAR(e.radius_m, nose.profile_radius(e.s_m), 1e-12);
    prev_s = e.s_m;
    projected += e.normal_weight;
    area += e.area_m2;
  }
  // Axial projection = pi a^2; ogive surface area = 2 pi Ro [Ro cos phi0 - (Ro - a)(pi/2 - phi0)].
  const double phi0 = std::asin((2 * psi - 1) / (2 * psi));
  const double area_ref = 2 * kPi * ro * (ro * std::cos(phi0) - (ro - kA) * (kPi / 2 - phi0));
  EXPECT_LT(rel_err(projected, kPi * kA * kA), 1e-13);
  EXPECT_LT(rel_err(area, area_ref), 1e-13);
  // Profile: r(0) = 0, r(L) = a, formula in between, cylinder beyond.
  EXPECT_NEAR(nose.profile_radius(0), 0, 1e-12);
  EXPECT_DOUBLE_EQ(nose.profile_radius(len), kA);
  EXPECT_DOUBLE_EQ(nose.profile_radius(2 * len), kA);
  const double s = 0.3 * len;
  EXPECT_NEAR(nose.profile_radius(s), std::sqrt(ro * ro - (len - s) * (len - s)) - (ro - kA),
              1e-15);
}

// ---------------------------------------------------------------------------------------------
// Flat nose: the tip disc only, exact at any embedment >= 0.

TEST(NoseFlat, ExactDiscForce) {
  const ResistanceLaw l = law(3e6, 1.1, 2e4);
  const NoseGeometry nose(make_imitator(NoseShape::flat, 0.3));
  EXPECT_EQ(nose.nose_length_m(), 0);
  ASSERT_EQ(nose.elements().size(), 1u);
  const double expected = kPi * kA * kA * l.normal_stress(kV);
  for (double z : {0.0, 1e-9, 1e-3, 0.05, 1.0}) {
    EXPECT_LT(rel_err(nose.axial_force(l, z, kV), expected), 1e-12) << z;
    EXPECT_LT(rel_err(nose.axial_force_fast(l, z, kV), expected), 1e-12) << z;
  }
  EXPECT_EQ(nose.axial_force(l, -1e-6, kV), 0);
  EXPECT_EQ(nose.axial_force_fast(l, -1e-6, kV), 0);
  EXPECT_DOUBLE_EQ(nose.profile_radius(0), kA);
}

// ---------------------------------------------------------------------------------------------
// Cone: constant slope, closed form at full and partial embedment.

TEST(NoseCone, FrictionlessFullEmbedmentClosedForm) {
  const double len = 0.1;
  const double sin_alpha = kA / std::hypot(kA, len);
  const NoseGeometry nose(cone(len, 0.0));
  const double r_static = 4e6, b = 1.3;
  const double f = nose.axial_force(law(r_static, b, 0), len, kV);
  const double expected = kPi * kA * kA * (r_static + b * kRho * kV * kV * sin_alpha * sin_alpha);
  const double e = rel_err(f, expected);
  std::printf("  cone frictionless full embedment: rel err %.2e\n", e);
  EXPECT_LT(e, 1e-13);
}

TEST(NoseCone, FrictionAndPartialEmbedment) {
  const double len = 0.1, mu = 0.3;
  const double sin_alpha = kA / std::hypot(kA, len);
  const ResistanceLaw l = law(4e6, 1.3, 3e4);
  const NoseGeometry nose(cone(len, mu));
  const double sigma = l.normal_stress(kV * sin_alpha);
  auto exact = [&](double z) {
    const double r = kA * std::min(z, len) / len;
    return kPi * r * r * (1 + mu * len / kA) * sigma;
  };
  EXPECT_LT(rel_err(nose.axial_force(l, len, kV), exact(len)), 1e-13);
  EXPECT_LT(rel_err(nose.axial_force_fast(l, len, kV), exact(len)), 1e-13);
  // The fast path interpolates the (quadratic) G_k linearly inside a ring of width h ~ L/400:
  // relative error ~ (h/z)^2/8, below 1e-5 for z >= 0.1 L.
  // The direct sum is a step function in z (ring centre <= z): error up to ~ 2 h/z.
  double worst = 0, worst_direct = 0;
  for (double frac : {0.1, 0.2, 0.37, 0.5, 0.81, 0.999}) {
    const double z = frac * len;
    worst = std::max(worst, rel_err(nose.axial_force_fast(l, z, kV), exact(z)));
    worst_direct = std::max(worst_direct, rel_err(nose.axial_force(l, z, kV), exact(z)));
  }
  std::printf("  cone partial embedment z >= 0.1 L: max rel err fast %.2e, direct %.2e\n", worst,
              worst_direct);
  EXPECT_LT(worst, 1e-5);
  EXPECT_LT(worst_direct, 5e-2);
}

// ---------------------------------------------------------------------------------------------
// Hemisphere: r' infinite at the tip, r r' finite.

TEST(NoseHemisphere, FrictionlessClosedForm) {
  const NoseGeometry nose(make_imitator(NoseShape::hemisphere, 0.0));
  EXPECT_DOUBLE_EQ(nose.nose_length_m(), kA);
  const double r_static = 2e6, b = 1.0;
  const double z = kA;
  const double f = nose.axial_force(law(r_static, b, 0), z, kV);
  const double expected = kPi * kA * kA * (r_static + b * kRho * kV * kV / 2);
  const double e = rel_err(f, expected);
  std::printf("  hemisphere frictionless: rel err %.2e\n", e);
  EXPECT_LT(e, 1e-13);
  double area = 0;
  for (const auto& el : nose.elements()) area += el.area_m2;
  EXPECT_LT(rel_err(area, 2 * kPi * kA * kA), 1e-13);
  EXPECT_NEAR(nose.profile_radius(0.5 * kA), std::sqrt(kA * kA - 0.25 * kA * kA), 1e-15);
}

TEST(NoseHemisphere, FrictionAndLinearTerm) {
  const double mu = 0.25, r_static = 2e6, b = 0.9, c = 5e4;
  const NoseGeometry nose(make_imitator(NoseShape::hemisphere, mu));
  const double area = kPi * kA * kA;
  const double z = 1.0;
  EXPECT_LT(
      rel_err(nose.axial_force(law(r_static, 0, 0), z, kV), area * r_static * (1 + mu * kPi / 2)),
      1e-13);
  EXPECT_LT(rel_err(nose.axial_force(law(0, b, 0), z, kV),
                    area * b * kRho * kV * kV * (0.5 + mu * kPi / 8)),
            1e-13);
  EXPECT_LT(rel_err(nose.axial_force(law(0, 0, c), z, kV), area * c * kV * (2.0 / 3) * (1 + mu)),
            1e-13);
}

// ---------------------------------------------------------------------------------------------
// Fast path vs. direct sum.

std::vector<Imitator> all_shapes() {
  return {ogive(1.0, 0.2),
          ogive(3.0, 0.0),
          cone(0.07, 0.4),
          make_imitator(NoseShape::hemisphere, 0.1),
          make_imitator(NoseShape::flat, 0.2),
          tabulated({{0, 0.01}, {0.02, 0.03}, {0.05, kA}}, 0.3),
          tabulated({{0, 0}, {0.01, 0.02}, {0.015, 0.02}, {0.04, kA}}, 0.3)};
}

TEST(NoseFast, EqualsDirectSumAtFullEmbedment) {
  const ResistanceLaw l = law(4e6, 1.2, 2e4);
  for (const Imitator& im : all_shapes()) {
    const NoseGeometry nose(im);
    for (double extra : {0.0, 0.01, 1.0}) {
      const double z = nose.nose_length_m() + extra;
      for (double v : {1.0, 50.0, 300.0}) {
        EXPECT_LT(rel_err(nose.axial_force_fast(l, z, v), nose.axial_force(l, z, v)), 1e-9)
            << soilpen::to_string(im.nose.shape) << " z=" << z << " v=" << v;
      }
    }
  }
}

TEST(NoseFast, MatchesDirectSumAtPartialEmbedment) {
  // The two differ only in the ring that straddles z: the direct sum counts it whole or not at
  // all (centre <= z), the fast path a linear share. So |fast - direct| <= that ring's load.
  // Relative to the force this is ~ 2 h / z for rings of width h (the direct sum is a step
  // function in z; the fast path is the accurate one, see NoseCone.FrictionAndPartialEmbedment):
  // with 400 rings, < 1 % for z >= L/2.
  const ResistanceLaw l = law(4e6, 1.2, 2e4);
  double worst_rel = 0;
  for (const Imitator& im : all_shapes()) {
    const NoseGeometry nose(im);
    const double len = nose.nose_length_m();
    double max_ring = 0;
    for (const auto& e : nose.elements()) {
      if (e.friction_weight == 0 && e.s_m == 0) continue;  // the tip disc is always whole
      max_ring = std::max(max_ring, (e.normal_weight + im.friction_soil * e.friction_weight) *
                                        l.normal_stress(kV * e.sin_beta));
    }
    for (int i = 1; i < 200; ++i) {
      const double z = len * i / 200.0;
      const double fast = nose.axial_force_fast(l, z, kV);
      const double direct = nose.axial_force(l, z, kV);
      EXPECT_LE(std::abs(fast - direct), max_ring * (1 + 1e-12))
          << soilpen::to_string(im.nose.shape) << " z=" << z;
      if (i >= 100) worst_rel = std::max(worst_rel, rel_err(fast, direct));
    }
  }
  std::printf("  fast vs direct, partial embedment z >= L/2, 400 rings: max rel diff %.2e\n",
              worst_rel);
  EXPECT_LT(worst_rel, 1e-2);
}

TEST(NoseFast, ContinuousNonDecreasingAndZeroOutside) {
  const ResistanceLaw l = law(4e6, 1.2, 2e4);
  for (const Imitator& im : all_shapes()) {
    const NoseGeometry nose(im);
    const double len = std::max(nose.nose_length_m(), 0.01);
    double prev_fast = 0, prev_direct = 0;
    for (int i = 0; i <= 3000; ++i) {
      const double z = -0.1 * len + 1.3 * len * i / 3000.0;
      const double fast = nose.axial_force_fast(l, z, kV);
      const double direct = nose.axial_force(l, z, kV);
      EXPECT_GE(fast, prev_fast * (1 - 1e-14)) << soilpen::to_string(im.nose.shape) << " " << z;
      EXPECT_GE(direct, prev_direct * (1 - 1e-14)) << soilpen::to_string(im.nose.shape) << " " << z;
      prev_fast = fast;
      prev_direct = direct;
    }
    // Not yet at the surface / not moving into the soil.
    EXPECT_EQ(nose.axial_force(l, -1e-6, kV), 0);
    EXPECT_EQ(nose.axial_force_fast(l, -1e-6, kV), 0);
    for (double v : {0.0, -1.0, -200.0}) {
      EXPECT_EQ(nose.axial_force(l, len, v), 0);
      EXPECT_EQ(nose.axial_force_fast(l, len, v), 0);
    }
  }
  // Continuity of the fast path: a jump of at most O(dz) across a ring boundary.
  const NoseGeometry nose(ogive(2.0, 0.2));
  const double z0 = 0.4 * nose.nose_length_m(), dz = 1e-9;
  const double f_lo = nose.axial_force_fast(l, z0 - dz, kV);
  const double f_hi = nose.axial_force_fast(l, z0 + dz, kV);
  EXPECT_LT(rel_err(f_hi, f_lo), 1e-5);
  // Without a disc the force vanishes at z = 0.
  EXPECT_EQ(nose.axial_force_fast(l, 0.0, kV), 0);
}

TEST(NoseFast, LinearTermC) {
  // C alone: F = C V pi a^2 N_C; and the law is linear in (R, B, C).
  const double c = 3e4;
  for (double psi : {1.0, 2.0, 3.0}) {
    const NoseGeometry nose(ogive(psi, 0.0));
    const double z = nose.nose_length_m();
    const double expected = c * kV * kPi * kA * kA * forrestal(psi, 0).nc0;
    EXPECT_LT(rel_err(nose.axial_force(law(0, 0, c), z, kV), expected), 1e-12) << psi;
    EXPECT_LT(rel_err(nose.axial_force_fast(law(0, 0, c), z, kV), expected), 1e-12) << psi;
  }
  const double len = 0.08, mu = 0.2;
  const NoseGeometry nose(cone(len, mu));
  const double sin_alpha = kA / std::hypot(kA, len);
  const double expected = kPi * kA * kA * (1 + mu * len / kA) * c * kV * sin_alpha;
  EXPECT_LT(rel_err(nose.axial_force_fast(law(0, 0, c), len, kV), expected), 1e-13);
  for (double z : {0.3 * len, len}) {
    const double sum = nose.axial_force_fast(law(1e6, 0, 0), z, kV) +
                       nose.axial_force_fast(law(0, 1.1, 0), z, kV) +
                       nose.axial_force_fast(law(0, 0, c), z, kV);
    EXPECT_LT(rel_err(nose.axial_force_fast(law(1e6, 1.1, c), z, kV), sum), 1e-13);
  }
}

// ---------------------------------------------------------------------------------------------
// Tabulated profiles.

TEST(NoseTabulated, StraightTableEqualsCone) {
  const double len = 0.09, mu = 0.35;
  const ResistanceLaw l = law(3e6, 1.0, 1e4);
  const NoseGeometry table(tabulated({{0, 0}, {len, kA}}, mu));
  const NoseGeometry cone_nose(cone(len, mu));
  for (double z : {0.2 * len, 0.55 * len, len, 2 * len}) {
    EXPECT_LT(rel_err(table.axial_force_fast(l, z, kV), cone_nose.axial_force_fast(l, z, kV)),
              1e-12);
  }
  EXPECT_NEAR(table.profile_radius(0.25 * len), 0.25 * kA, 1e-15);
}

TEST(NoseTabulated, BluntTipIsDiscPlusFrustum) {
  // Frustum from r0 at s = 0 to a at s = L: F = pi r0^2 sigma(V)
  //   + pi (a^2 - r0^2) sigma(V sin b) + mu pi (r0 + a) L sigma(V sin b), tan b = (a - r0)/L.
  const double r0 = 0.015, len = 0.05, mu = 0.2;
  const ResistanceLaw l = law(3e6, 1.0, 1e4);
  const NoseGeometry nose(tabulated({{0, r0}, {len, kA}}, mu));
  const double sin_b = (kA - r0) / std::hypot(kA - r0, len);
  const double sb = l.normal_stress(kV * sin_b);
  const double expected = kPi * r0 * r0 * l.normal_stress(kV) + kPi * (kA * kA - r0 * r0) * sb +
                          mu * kPi * (r0 + kA) * len * sb;
  EXPECT_LT(rel_err(nose.axial_force(l, len, kV), expected), 1e-13);
  EXPECT_LT(rel_err(nose.axial_force_fast(l, len, kV), expected), 1e-13);
  // The disc is wetted as soon as the tip touches the surface.
  EXPECT_LT(rel_err(nose.axial_force_fast(l, 0.0, kV), kPi * r0 * r0 * l.normal_stress(kV)), 1e-13);
  EXPECT_LT(rel_err(nose.axial_force(l, 0.0, kV), kPi * r0 * r0 * l.normal_stress(kV)), 1e-13);
  EXPECT_DOUBLE_EQ(nose.profile_radius(0), r0);
}

TEST(NoseTabulated, SampledOgiveConvergesToForrestal) {
  // Chord approximation of the psi = 2 ogive with points uniform in the arc angle: O(h^2).
  const double psi = 2.0, mu = 0.2;
  const NoseGeometry exact(ogive(psi, mu));
  std::vector<std::pair<double, double>> table;
  const int n = 200;
  const double ro = 2 * psi * kA, len = exact.nose_length_m();
  const double phi0 = std::asin((2 * psi - 1) / (2 * psi));
  for (int i = 0; i <= n; ++i) {
    const double phi = phi0 + (kPi / 2 - phi0) * i / n;
    const double s = (i == 0) ? 0.0 : len - ro * std::cos(phi);
    const double r = (i == 0) ? 0.0 : (i == n ? kA : ro * std::sin(phi) - (ro - kA));
    table.emplace_back(s, r);
  }
  const NoseGeometry sampled(tabulated(table, mu));
  const Forrestal ref = forrestal(psi, mu);
  const double f = sampled.axial_force(law(0, 1, 0), len, kV);
  EXPECT_LT(rel_err(f, kPi * kA * kA * kRho * kV * kV * ref.n2), 1e-4);
}

// ---------------------------------------------------------------------------------------------
// Invalid geometry.

TEST(NoseGeometryValidation, InvalidGeometryThrows) {
  EXPECT_THROW(NoseGeometry(ogive(0.49, 0.2)), std::invalid_argument);
  EXPECT_THROW(NoseGeometry(ogive(std::nan(""), 0.2)), std::invalid_argument);
  EXPECT_NO_THROW(NoseGeometry(ogive(0.5, 0.2)));
  Imitator bad_d = ogive(2.0, 0.2);
  bad_d.diameter_m = 0;
  EXPECT_THROW(NoseGeometry{bad_d}, std::invalid_argument);
  bad_d.diameter_m = -0.08;
  EXPECT_THROW(NoseGeometry{bad_d}, std::invalid_argument);
  EXPECT_THROW(NoseGeometry(cone(0.0, 0.2)), std::invalid_argument);
  EXPECT_THROW(NoseGeometry(cone(-0.1, 0.2)), std::invalid_argument);
  // Tables: too short, s not from 0, s not increasing, r decreasing, wrong end radius, r < 0.
  EXPECT_THROW(NoseGeometry(tabulated({{0, kA}}, 0.2)), std::invalid_argument);
  EXPECT_THROW(NoseGeometry(tabulated({}, 0.2)), std::invalid_argument);
  EXPECT_THROW(NoseGeometry(tabulated({{0.01, 0}, {0.05, kA}}, 0.2)), std::invalid_argument);
  EXPECT_THROW(NoseGeometry(tabulated({{0, 0}, {0.03, 0.02}, {0.03, kA}}, 0.2)),
               std::invalid_argument);
  EXPECT_THROW(NoseGeometry(tabulated({{0, 0}, {0.03, 0.02}, {0.02, kA}}, 0.2)),
               std::invalid_argument);
  EXPECT_THROW(NoseGeometry(tabulated({{0, 0}, {0.03, 0.03}, {0.04, 0.02}, {0.05, kA}}, 0.2)),
               std::invalid_argument);
  EXPECT_THROW(NoseGeometry(tabulated({{0, 0}, {0.05, kA - 1e-6}}, 0.2)), std::invalid_argument);
  EXPECT_NO_THROW(NoseGeometry(tabulated({{0, 0}, {0.05, kA - 1e-10}}, 0.2)));
  EXPECT_THROW(NoseGeometry(tabulated({{0, -0.001}, {0.05, kA}}, 0.2)), std::invalid_argument);
  EXPECT_THROW(NoseGeometry(ogive(2.0, 0.2), 0), std::invalid_argument);
}

TEST(NoseGeometryValidation, ShapeNames) {
  EXPECT_STREQ(soilpen::to_string(NoseShape::ogive), "ogive");
  EXPECT_STREQ(soilpen::to_string(NoseShape::cone), "cone");
  EXPECT_STREQ(soilpen::to_string(NoseShape::hemisphere), "hemisphere");
  EXPECT_STREQ(soilpen::to_string(NoseShape::flat), "flat");
  EXPECT_STREQ(soilpen::to_string(NoseShape::tabulated), "tabulated");
}

}  // namespace
