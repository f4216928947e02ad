// The uncertainty spec: distributions against closed forms, the Philox stream against the
// Random123 known-answer vector, the reader's errors, the map onto the forward model.
#include <gsl/gsl_cdf.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "soilpen/errors.hpp"
#include "soilpen/flight/table.hpp"
#include "soilpen/reliability/reliability.hpp"
#include "soilpen/reliability/uncertainty.hpp"
#include "test_support.hpp"

namespace soilpen {
namespace {

namespace fs = std::filesystem;

const fs::path kDefaultSpec =
    fs::path(SOILPEN_SOURCE_DIR) / "data/uncertainty/trainer_default.toml";

Distribution normal(double m, double s) {
  Distribution d;
  d.kind = DistributionKind::normal;
  d.mean = m;
  d.sd = s;
  return d;
}

TEST(UncertaintyDistribution, QuantilesMatchClosedForms) {
  // Normal: the 97.5 % point is mean + 1.959963985 sd.
  EXPECT_NEAR(normal(10, 2).quantile(0.975), 10 + 2 * 1.959963984540054, 1e-12);
  // Lognormal from mean m and sd s: median m / sqrt(1 + (s/m)^2).
  Distribution ln;
  ln.kind = DistributionKind::lognormal;
  ln.mean = 2;
  ln.sd = 0.5;
  EXPECT_NEAR(ln.median(), 2 / std::sqrt(1 + 0.0625), 1e-14);
  // Its 84.13 % point (u = 1) is median exp(zeta), zeta^2 = ln(1 + cov^2).
  EXPECT_NEAR(ln.from_standard_normal(1.0), ln.median() * std::exp(std::sqrt(std::log1p(0.0625))),
              1e-13);
  Distribution uni;
  uni.kind = DistributionKind::uniform;
  uni.lower = 3;
  uni.upper = 7;
  EXPECT_NEAR(uni.quantile(0.25), 4.0, 1e-14);
  EXPECT_NEAR(uni.quantile(0.9), 6.6, 1e-13);
  // Truncated normal symmetric about the mean: median = mean; one-sided cut at the mean:
  // the half-normal, whose median is mean + 0.6744897502 sd.
  Distribution tn;
  tn.kind = DistributionKind::truncated_normal;
  tn.mean = 1;
  tn.sd = 0.5;
  tn.lower = 0;
  tn.upper = 2;
  EXPECT_NEAR(tn.median(), 1.0, 1e-14);
  tn.lower = 1;
  tn.upper = 100;
  EXPECT_NEAR(tn.median(), 1 + 0.5 * 0.6744897501960817, 1e-12);
  // Weibull: F(scale) = 1 - 1/e for any shape.
  Distribution wb;
  wb.kind = DistributionKind::weibull;
  wb.scale = 244;
  wb.shape = 24;
  EXPECT_NEAR(wb.quantile(1 - std::exp(-1.0)), 244.0, 1e-10);
  EXPECT_NEAR(wb.median(), 244 * std::pow(std::log(2.0), 1 / 24.0), 1e-10);
}

TEST(UncertaintyDistribution, StandardNormalRoundTripIntoTheTails) {
  Distribution ds[5];
  ds[0] = normal(5, 1);
  ds[1].kind = DistributionKind::lognormal, ds[1].mean = 1, ds[1].sd = 0.2;
  ds[2].kind = DistributionKind::uniform, ds[2].lower = -1, ds[2].upper = 2;
  ds[3].kind = DistributionKind::truncated_normal, ds[3].mean = 0.1, ds[3].sd = 0.01,
  ds[3].lower = 0.05, ds[3].upper = 0.15;
  ds[4].kind = DistributionKind::weibull, ds[4].scale = 244, ds[4].shape = 24;
  for (const Distribution& d : ds) {
    ASSERT_EQ(d.invalid_reason(), nullptr);
    for (double u = -6; u <= 6; u += 0.5) {
      const double x = d.from_standard_normal(u);
      // 2e-8 absolute in u: the inverse of a flat cdf near p = 1e-9 loses digits in p.
      EXPECT_NEAR(d.to_standard_normal(x), u, 2e-8) << to_string(d.kind) << " u = " << u;
    }
  }
}

TEST(UncertaintyPhilox, KnownAnswerAndCounterIndependence) {
  // Random123 kat_vectors: philox4x64-10, counter 0 and key 0 give 16554d9eca36314c ...
  const PhiloxStream zero(0, 0);
  double u[4];
  zero.uniforms4(0, 0, 0, 0, u);
  const std::uint64_t kat[4] = {0x16554d9eca36314cULL, 0xdb20fe9d672d0fdcULL, 0xd7e772cee186176bULL,
                                0x7e68b68aec7ba23bULL};
  for (int i = 0; i < 4; ++i)
    EXPECT_EQ(u[i], (static_cast<double>(kat[i] >> 11) + 0.5) * 0x1p-53) << i;

  // A sample's numbers depend on (seed, stream, index) only.
  const PhiloxStream s(20261216, 0);
  std::vector<double> a(11), b(11), c(11);
  s.normals(12345, a);
  s.normals(12345, b);
  s.normals(12346, c);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  std::vector<double> other(11);
  PhiloxStream(20261216, 1).normals(12345, other);
  EXPECT_NE(a, other);
}

TEST(UncertaintyPhilox, NormalMomentsOverManyIndices) {
  // 2e5 normals: the mean within 4 standard errors of 0, the variance within 4 of 1
  // (standard error sqrt(2/N) for the variance of a normal).
  const PhiloxStream s(7, 0);
  const int n = 200000;
  double sum = 0, sum2 = 0;
  std::vector<double> z(2);
  for (int i = 0; i < n / 2; ++i) {
    s.normals(static_cast<std::uint64_t>(i), z);
    for (double x : z) sum += x, sum2 += x * x;
  }
  const double mean = sum / n, var = sum2 / n - mean * mean;
  EXPECT_LT(std::abs(mean), 4 / std::sqrt(n));
  EXPECT_LT(std::abs(var - 1), 4 * std::sqrt(2.0 / n));
}

TEST(UncertaintySpec, DefaultTrainerSpecReadsInCanonicalOrder) {
  const UncertaintySpec spec = read_uncertainty_spec(kDefaultSpec);
  // Every input but law_static_scale (R = 0 for the default sand), in InputName order.
  ASSERT_EQ(spec.dimension(), kInputNameCount - 1);
  for (int i = 1; i < spec.dimension(); ++i)
    EXPECT_LT(spec.inputs[i - 1].name, spec.inputs[i].name);
  EXPECT_EQ(spec.inputs[0].name, InputName::impact_velocity_mps);
  EXPECT_TRUE(fs::exists(spec.soil_file));
  EXPECT_TRUE(fs::exists(spec.imitator_file));
  EXPECT_DOUBLE_EQ(spec.nominal_impact.velocity_mps, 35.0);
}

struct BadSpecCase {
  std::string from, to, key, expected_fragment;
};

TEST(UncertaintySpec, BadSpecsNameFileLineAndKey) {
  const std::string text = test::slurp(kDefaultSpec);
  const test::TempDir dir;
  const std::vector<BadSpecCase> cases = {
      {"[input.friction_soil]", "[input.friction_sol]", "input.friction_sol", "known input name"},
      {"sd = 1.05", "sd = -1.05", "input.impact_velocity_mps.sd", "standard deviation > 0"},
      {"lower = 0.3\nupper = 0.5", "lower = 0.5\nupper = 0.3", "input.friction_soil.upper",
       "upper > lower"},
      {"distribution = \"weibull\"", "distribution = \"gumbel\"",
       "input.cap_yield_stress_MPa.distribution", "truncated_normal"},
      {"shape = 24.0", "shape = 24.0\nmode = 3.0", "input.cap_yield_stress_MPa.mode",
       "one of the keys"},
  };
  for (const BadSpecCase& c : cases) {
    const fs::path file = dir.path() / "bad.toml";
    const std::string bad = test::replace(text, c.from, c.to);
    test::spit(file, bad);
    try {
      read_uncertainty_spec(file);
      ADD_FAILURE() << "no error for " << c.key;
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), file.string());
      EXPECT_EQ(e.key(), c.key);
      EXPECT_GT(e.line(), 0) << c.key;
      EXPECT_NE(e.expected().find(c.expected_fragment), std::string::npos) << e.what();
    }
  }
}

TEST(UncertaintyLimitState, MedianPointIsTheDirectSolveAtTheMedians) {
  const UncertaintySpec spec = read_uncertainty_spec(kDefaultSpec);
  const CapLimitState g(spec);
  const std::vector<double> u0(spec.dimension(), 0.0);
  const PhysicalInputs x = g.physical(u0);
  for (const RandomInput& in : spec.inputs)
    EXPECT_DOUBLE_EQ(x[in.name], in.distribution.median()) << to_string(in.name);

  // The same margin by hand: the imitator and law changed as CapLimitState documents.
  Imitator imitator = read_imitator(spec.imitator_file);
  ResistanceLaw law = cached_soil_law(read_soil(spec.soil_file)).law;
  law.density_kg_m3 = x[InputName::soil_density_kg_m3];
  law.static_Pa *= x[InputName::law_static_scale];
  law.inertial_B *= x[InputName::law_inertial_scale];
  law.linear_Pa_s_per_m *= x[InputName::law_linear_scale];
  imitator.friction_soil = x[InputName::friction_soil];
  CapSpec& cap = *imitator.cap;
  cap.friction_body_cap = x[InputName::friction_body_cap];
  cap.yield_stress_Pa = 1e6 * x[InputName::cap_yield_stress_MPa];
  for (CapZone& z : cap.zones) z.thickness_m *= x[InputName::zone_thickness_scale];
  cap.cut_depth_m = 1e-3 * x[InputName::cut_depth_mm];
  cap.energy_threshold_J = x[InputName::energy_threshold_J];
  const TrajectoryResult r =
      PenetrationModel(imitator, law)
          .solve({x[InputName::impact_velocity_mps], x[InputName::impact_angle_deg]});
  EXPECT_EQ(g(u0), r.cap->energy_J - x[InputName::energy_threshold_J]);
  // At the medians of the 35 m/s charge the margin is near zero: the threshold was
  // calibrated as the cap energy at 35 m/s (the medians differ a little from the nominals).
  EXPECT_LT(std::abs(g(u0)), 1.0);
}

// Each thread keeps its own copy of a limit state's nominal model (src/reliability/uncertainty.cpp
// thread_model). Two limit states with different noses, evaluated in turn on one thread and
// on two threads, give each its own margins, bit-identical to a limit state used alone.
TEST(UncertaintyLimitState, LimitStatesWithDifferentNosesDoNotShareAModel) {
  const UncertaintySpec spec = read_uncertainty_spec(kDefaultSpec);
  const ResistanceLaw law = cached_soil_law(read_soil(spec.soil_file)).law;
  const Imitator ogive = read_imitator(spec.imitator_file);
  Imitator blunter = ogive;
  blunter.nose.crh = 0.5 * ogive.nose.crh + 0.25;  // another ogive: another nose shape
  ASSERT_NE(blunter.nose.crh, ogive.nose.crh);
  std::vector<std::vector<double>> points;
  const PhiloxStream stream(7, 0);
  for (std::uint64_t i = 0; i < 6; ++i) {
    std::vector<double> u(spec.dimension());
    stream.normals(i, u);
    points.push_back(u);
  }
  std::vector<double> alone_a, alone_b;
  {
    const CapLimitState a(spec, ogive, law);
    for (const auto& u : points) alone_a.push_back(a(u));
  }
  {
    const CapLimitState b(spec, blunter, law);
    for (const auto& u : points) alone_b.push_back(b(u));
  }
  const CapLimitState a(spec, ogive, law), b(spec, blunter, law);
  for (std::size_t i = 0; i < points.size(); ++i) {
    EXPECT_EQ(a(points[i]), alone_a[i]) << i;
    EXPECT_EQ(b(points[i]), alone_b[i]) << i;
    EXPECT_NE(alone_a[i], alone_b[i]) << i;
  }
  const LimitStateFunction fa = [&](std::span<const double> u) { return a(u); };
  const LimitStateFunction fb = [&](std::span<const double> u) { return b(u); };
  const PointFunction point = [&](std::uint64_t i, std::span<double> u) {
    std::copy(points[i].begin(), points[i].end(), u.begin());
  };
  const ThreadEvaluator two(2);
  for (int round = 0; round < 2; ++round) {
    const auto ea = two.evaluate(points.size(), spec.dimension(), point, fa);
    const auto eb = two.evaluate(points.size(), spec.dimension(), point, fb);
    for (std::size_t i = 0; i < points.size(); ++i) {
      EXPECT_EQ(ea[i].g, alone_a[i]) << i;
      EXPECT_EQ(eb[i].g, alone_b[i]) << i;
    }
  }
}

}  // namespace
}  // namespace soilpen
