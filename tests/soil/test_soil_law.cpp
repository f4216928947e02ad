// Tests of the soil-law derivation chain: hydrostat law and its fit, spherical cavity expansion
// (closed form, locking and small-amplitude limits, the regimes of the default soil), the
// resistance-law fit and derive_soil_law. Every tolerance is stated with the reason for it;
// the measured errors are printed so a regression shows by how much.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "soilpen/io/io.hpp"
#include "soilpen/soil/cavity_expansion.hpp"
#include "soilpen/soil/hydrostat.hpp"
#include "soilpen/soil/resistance_law.hpp"
#include "soilpen/soil/soil.hpp"
#include "soilpen/soil/soil_law.hpp"

namespace fs = std::filesystem;
using soilpen::CavityExpansionOptions;
using soilpen::HydrostatCurve;
using soilpen::HydrostatLaw;
using soilpen::Mat14Constants;

namespace {

fs::path soil_toml() {
  return soilpen::default_data_dir() / "soils" / "dry_loose_sand.toml";
}
fs::path hydrostat_csv() {
  return soilpen::default_data_dir() / "soils" / "dry_loose_sand_hydrostat.csv";
}

double rel_err(double got, double want) {
  return std::abs(got - want) / std::abs(want);
}

HydrostatLaw reference_law() {
  HydrostatLaw law;
  law.initial_modulus_Pa = 20e6;
  law.locking_strain = 0.5;
  law.exponent = 1.5;
  return law;
}

}  // namespace

// ---------------------------------------------------------------------------------------
// Hydrostat
// ---------------------------------------------------------------------------------------

TEST(Hydrostat, OriginValues) {
  const HydrostatLaw law = reference_law();
  // Exact: p = K0 e (1 - e/e_lock)^-m is 0 at e = 0 with no rounding, and the tangent there is
  // K0 by definition (the e <= 0 branch returns it unchanged).
  EXPECT_EQ(law.pressure(0.0), 0.0);
  EXPECT_EQ(law.tangent_modulus(0.0), law.initial_modulus_Pa);
  // Just inside compression the tangent tends to K0: K0 (1 + (m + 1) e/e_lock + ...), so at
  // e = 1e-12 it is K0 to a few 1e-12 relative.
  EXPECT_LT(rel_err(law.tangent_modulus(1e-12), law.initial_modulus_Pa), 1e-11);
}

TEST(Hydrostat, IncreasingAndConvexOnGrid) {
  const HydrostatLaw law = reference_law();
  // Grid 0 .. 0.98 e_lock: p and dp/de strictly increasing, second difference > 0. Exact
  // inequalities (tolerance 0): the smallest second difference is p''(0) h^2 = 2 m K0 h^2 /
  // e_lock ~ 180 Pa, many orders above the rounding of p (<= 1e-6 Pa even at the top).
  const int n = 400;
  const double h = 0.98 * law.locking_strain / n;
  double min_second = 1e300;
  for (int i = 0; i <= n; ++i) {
    const double e = i * h;
    const double p = law.pressure(e);
    ASSERT_TRUE(std::isfinite(p));
    if (i > 0) {
      EXPECT_GT(p, law.pressure(e - h)) << "e = " << e;
      EXPECT_GT(law.tangent_modulus(e), law.tangent_modulus(e - h)) << "e = " << e;
    }
    if (i > 0 && i < n) {
      const double second = law.pressure(e + h) - 2 * p + law.pressure(e - h);
      min_second = std::min(min_second, second);
      EXPECT_GT(second, 0.0) << "e = " << e;
    }
  }
  std::printf("[measured] smallest second difference of p on the grid: %.3e Pa\n", min_second);
}

TEST(Hydrostat, StrainAtInvertsPressure) {
  const HydrostatLaw law = reference_law();
  // strain_at is a safeguarded Newton/bisection iteration converged to 1e-15 e_lock; the
  // round trip e -> p -> e is then limited by the conditioning of p (dp/de / (p/e) <= ~60 on
  // this grid), so 1e-12 relative is a safe bound several orders above double rounding.
  double worst = 0;
  for (int i = 1; i <= 200; ++i) {
    const double e = 0.97 * law.locking_strain * i / 200.0;
    const double back = law.strain_at(law.pressure(e));
    worst = std::max(worst, rel_err(back, e));
    EXPECT_LT(rel_err(back, e), 1e-12) << "e = " << e;
  }
  // Also the other way round, for pressures from 1 Pa to 10 GPa.
  for (double p = 1.0; p <= 1e10; p *= 10) {
    const double e = law.strain_at(p);
    worst = std::max(worst, rel_err(law.pressure(e), p));
    EXPECT_LT(rel_err(law.pressure(e), p), 1e-12) << "p = " << p;
  }
  EXPECT_EQ(law.strain_at(0.0), 0.0);
  std::printf("[measured] worst strain_at round-trip relative error: %.3e\n", worst);
}

TEST(Hydrostat, TangentMatchesCentralDifference) {
  const HydrostatLaw law = reference_law();
  // Central difference with h = 1e-6 e_lock: truncation h^2 p'''/(6 p') <= ~1e-9 and rounding
  // eps p/(h p') ~ 1e-10 up to e = 0.9 e_lock, so 1e-6 relative is a wide margin.
  const double h = 1e-6 * law.locking_strain;
  double worst = 0;
  for (int i = 1; i <= 90; ++i) {
    const double e = law.locking_strain * i / 100.0;
    const double fd = (law.pressure(e + h) - law.pressure(e - h)) / (2 * h);
    const double err = rel_err(law.tangent_modulus(e), fd);
    worst = std::max(worst, err);
    EXPECT_LT(err, 1e-6) << "e = " << e;
  }
  std::printf("[measured] worst tangent vs central-difference relative error: %.3e\n", worst);
}

TEST(Hydrostat, FitRecoversKnownLaw) {
  const HydrostatLaw truth = reference_law();
  HydrostatCurve curve;
  curve.source = "synthetic";
  for (int i = 0; i < 10; ++i) {
    const double e = 0.35 * i / 9.0;
    curve.ln_volume_ratio.push_back(-e);
    curve.pressure_Pa.push_back(truth.pressure(e));
  }
  const soilpen::HydrostatFit fit = soilpen::fit_hydrostat(curve);
  const double max_p = curve.pressure_Pa.back();
  const double err_k = rel_err(fit.law.initial_modulus_Pa, truth.initial_modulus_Pa);
  const double err_lock = rel_err(fit.law.locking_strain, truth.locking_strain);
  const double err_m = rel_err(fit.law.exponent, truth.exponent);
  std::printf(
      "[measured] fit of exact data: K0 %.3e, e_lock %.3e, m %.3e relative; rms %.3e of max p "
      "(%s, %d evaluations)\n",
      err_k, err_lock, err_m, fit.rms_residual_Pa / max_p, fit.nlopt_result.c_str(),
      fit.evaluations);
  // The data are exact, so the least-squares minimum is the true law; 1e-3 relative leaves
  // room for the optimizer's stopping tolerances on a flat valley (e_lock and m trade off
  // over a curve that stops at 0.7 e_lock).
  EXPECT_LT(err_k, 1e-3);
  EXPECT_LT(err_lock, 1e-3);
  EXPECT_LT(err_m, 1e-3);
  EXPECT_LT(fit.rms_residual_Pa, 1e-3 * max_p);
}

TEST(Hydrostat, FitRepresentativeCurve) {
  const HydrostatCurve curve = soilpen::read_hydrostat_csv(hydrostat_csv());
  const soilpen::HydrostatFit fit = soilpen::fit_hydrostat(curve);
  const double max_p = *std::max_element(curve.pressure_Pa.begin(), curve.pressure_Pa.end());
  std::printf(
      "[measured] representative curve: rms %.3e, max %.3e of max p; K0 %.4g Pa, e_lock %.4g, "
      "m %.4g\n",
      fit.rms_residual_Pa / max_p, fit.max_abs_residual_Pa / max_p, fit.law.initial_modulus_Pa,
      fit.law.locking_strain, fit.law.exponent);
  ASSERT_TRUE(fit.law.valid());
  // The curve is p = 11.65 MPa (exp(e/0.412) - 1) rounded to 1 kPa, a different family from
  // the locking law, so the fit is not exact; 1 % of the largest pressure is the quality the
  // derivation needs (the cavity stress is ~linear in p).
  EXPECT_LT(fit.rms_residual_Pa, 0.01 * max_p);
  EXPECT_EQ(fit.max_data_strain, -curve.ln_volume_ratio.back());
  // Monotone (exact inequalities) over the data and beyond, up to near lock.
  double previous = fit.law.pressure(0.0);
  for (int i = 1; i <= 500; ++i) {
    const double e = 0.99 * fit.law.locking_strain * i / 500.0;
    const double p = fit.law.pressure(e);
    EXPECT_GT(p, previous) << "e = " << e;
    EXPECT_GT(fit.law.tangent_modulus(e), 0.0) << "e = " << e;
    previous = p;
  }
}

// ---------------------------------------------------------------------------------------
// Cavity
// ---------------------------------------------------------------------------------------

TEST(Cavity, ClosedFormLogLimitIsContinuous) {
  // alpha = 3 lambda/(3 + 2 lambda) = 1/2 at lambda = 3/4, where (gamma^(2 alpha - 1) - 1)/
  // (2 alpha - 1) takes its limit ln(gamma).
  const double v = 50, rho = 1700, eta = 1 - std::exp(-0.2), tau0 = 1e4;
  const double at = soilpen::locking_cavity_stress(v, rho, eta, 0.75, 0.0);
  const double at_c = soilpen::locking_cavity_stress(v, rho, eta, 0.75, tau0);
  ASSERT_TRUE(std::isfinite(at));
  ASSERT_TRUE(std::isfinite(at_c));
  EXPECT_GT(at, 0.0);
  EXPECT_GT(at_c, at);  // cohesion only adds resistance
  // Nearby lambda: sigma_r is smooth in lambda, so the change is |d sigma/d lambda| d with a
  // slope measured from d = 1e-4 (one-sided differences on either side agree to O(d)). The
  // tolerance allows 2x the linear change plus the rounding of (gamma^k - 1)/k, ~eps/|k|
  // for k = 2 alpha - 1: the library forms it as pow(gamma, k) - 1, which cancels for
  // 1e-12 < |k| << 1 (measured 1.7e-5 relative at lambda = 0.75 + 1e-11, where the true
  // change is 4e-12; reported, expm1(k ln gamma)/k would be exact to rounding).
  const double up = soilpen::locking_cavity_stress(v, rho, eta, 0.75 + 1e-4, 0.0);
  const double down = soilpen::locking_cavity_stress(v, rho, eta, 0.75 - 1e-4, 0.0);
  const double slope = (up - down) / 2e-4;
  EXPECT_LT(rel_err((up - at) / 1e-4, slope), 1e-2);
  EXPECT_LT(rel_err((at - down) / 1e-4, slope), 1e-2);
  for (double d : {1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12, 1e-13}) {
    for (double sign : {-1.0, 1.0}) {
      const double lambda = 0.75 + sign * d;
      const double s = soilpen::locking_cavity_stress(v, rho, eta, lambda, 0.0);
      const double k = std::abs(2 * 3 * lambda / (3 + 2 * lambda) - 1);
      const double allowed = 2 * std::abs(slope) * d / at + 1e-14 + 4e-16 / std::max(k, 1e-12);
      std::printf("[measured] lambda = 0.75 %+g: |change| %.3e (allowed %.3e)\n", sign * d,
                  rel_err(s, at), allowed);
      EXPECT_LT(rel_err(s, at), allowed) << "lambda = 0.75 + " << sign * d;
    }
  }
}

TEST(Cavity, ClosedFormScalesAsVelocitySquared) {
  // With tau0 = 0 every term is proportional to V^2: exact up to rounding (a few ulp).
  const double rho = 1700, eta = 1 - std::exp(-0.2);
  for (double lambda : {0.0, 0.3, 0.75, std::sqrt(0.9), 2.0}) {
    const double base = soilpen::locking_cavity_stress(1.0, rho, eta, lambda, 0.0);
    ASSERT_TRUE(std::isfinite(base));
    ASSERT_GT(base, 0.0);
    for (double v : {0.5, 7.0, 20.0, 100.0, 300.0}) {
      EXPECT_LT(rel_err(soilpen::locking_cavity_stress(v, rho, eta, lambda, 0.0), base * v * v),
                1e-13)
          << "lambda = " << lambda << ", V = " << v;
    }
  }
}

// The locking limit (the closed form with and without cohesion, through a soil file) is
// verified in test_soil_verification.cpp.

TEST(Cavity, SmallAmplitudeElasticPrecursor) {
  const soilpen::Soil soil = soilpen::read_soil(soil_toml());
  ASSERT_TRUE(soil.hydrostat.has_value());
  const HydrostatLaw law = soilpen::fit_hydrostat(*soil.hydrostat).law;
  const double c_d = std::sqrt((law.initial_modulus_Pa + 4.0 / 3.0 * soil.mat14.shear_modulus_Pa) /
                               soil.mat14.density_kg_m3);
  const soilpen::CavityPoint point = soilpen::cavity_wall_stress(soil.mat14, law, 0.5);
  std::printf("[measured] V = 0.5: regime %s, front %.6g m/s, c_d %.6g m/s, sigma_r %.4g Pa\n",
              point.regime.c_str(), point.front_speed_mps, c_d, point.radial_stress_Pa);
  EXPECT_EQ(point.regime, "elastic-precursor");
  // The precursor front runs at c_d by construction; the same expression evaluated in the
  // same order, so equal to rounding.
  EXPECT_LT(rel_err(point.front_speed_mps, c_d), 1e-14);
  EXPECT_LT(rel_err(point.velocity_mps, 0.5), 1e-12);
  EXPECT_GT(point.radial_stress_Pa, 0.0);
  EXPECT_TRUE(std::isfinite(point.radial_stress_Pa));
}

TEST(Cavity, RegimesOfDefaultSoil) {
  const soilpen::Soil soil = soilpen::read_soil(soil_toml());
  ASSERT_TRUE(soil.hydrostat.has_value());
  const HydrostatLaw law = soilpen::fit_hydrostat(*soil.hydrostat).law;
  const soilpen::CavityExpansionTable table = soilpen::cavity_expansion_table(soil.mat14, law);
  ASSERT_GE(table.points.size(), 3u);
  EXPECT_TRUE(std::isfinite(table.elastic_wave_speed_mps));
  EXPECT_GT(table.elastic_wave_speed_mps, 0.0);
  const double rho = soil.mat14.density_kg_m3;
  bool seen_shock = false;
  int precursors = 0, shocks = 0;
  for (std::size_t i = 0; i < table.points.size(); ++i) {
    const auto& p = table.points[i];
    std::printf("[measured] %2zu %-17s V %8.3f  sigma_r %.4e  sigma/(rho V^2) %.4f  c %.3f\n", i,
                p.regime.c_str(), p.velocity_mps, p.radial_stress_Pa,
                p.radial_stress_Pa / (rho * p.velocity_mps * p.velocity_mps), p.front_speed_mps);
    EXPECT_TRUE(std::isfinite(p.velocity_mps) && std::isfinite(p.radial_stress_Pa) &&
                std::isfinite(p.front_speed_mps) && std::isfinite(p.wall_strain));
    EXPECT_GT(p.velocity_mps, 0.0);
    EXPECT_GT(p.radial_stress_Pa, 0.0);
    EXPECT_TRUE(p.regime == "elastic-precursor" || p.regime == "compaction-shock") << p.regime;
    if (p.regime == "compaction-shock") {
      seen_shock = true;
      ++shocks;
    } else {
      EXPECT_FALSE(seen_shock) << "precursor point after a shock point at " << i;
      ++precursors;
    }
    if (i > 0) {
      const auto& q = table.points[i - 1];
      EXPECT_GT(p.velocity_mps, q.velocity_mps) << i;
      EXPECT_GT(p.radial_stress_Pa, q.radial_stress_Pa) << i;
      EXPECT_LT(p.radial_stress_Pa / (p.velocity_mps * p.velocity_mps),
                q.radial_stress_Pa / (q.velocity_mps * q.velocity_mps))
          << i;
    }
  }
  EXPECT_GT(precursors, 0);
  EXPECT_GT(shocks, 0);
  EXPECT_GE(table.points.back().velocity_mps, 100.0);
}

// ---------------------------------------------------------------------------------------
// ResistanceFit
// ---------------------------------------------------------------------------------------

namespace {

struct Samples {
  std::vector<double> v, sigma;
};

Samples sample_law(double r, double b, double c, double rho) {
  Samples s;
  for (double v = 5; v <= 100; v += 5) {
    s.v.push_back(v);
    s.sigma.push_back(r + b * rho * v * v + c * v);
  }
  return s;
}

/// Optimality (KKT) of a fit for J = sum (model_i/sigma_i - 1)^2 with coefficients >= 0: the
/// gradient g_j = sum (model_i/sigma_i - 1) basis_j(v_i)/sigma_i vanishes for a free
/// coefficient and is >= 0 for one held at zero (raising it would not lower J). Rounding of
/// the sum is ~1e-16 of sum |basis_j/sigma|; 1e-10 of it is the bound.
void expect_constrained_optimum(const soilpen::ResistanceFit& fit, const std::vector<double>& v,
                                const std::vector<double>& sigma) {
  const double rho = fit.law.density_kg_m3;
  const double coef[3] = {fit.law.static_Pa, fit.law.inertial_B, fit.law.linear_Pa_s_per_m};
  const int columns = fit.with_linear_term ? 3 : 2;
  for (int j = 0; j < columns; ++j) {
    double g = 0, scale = 0;
    for (std::size_t i = 0; i < v.size(); ++i) {
      const double basis[3] = {1.0, rho * v[i] * v[i], v[i]};
      const double res = fit.law.normal_stress(v[i]) / sigma[i] - 1;
      g += res * basis[j] / sigma[i];
      scale += std::abs(basis[j] / sigma[i]);
    }
    std::printf("[measured] KKT: coefficient %d = %.6g, gradient %.3e of its scale\n", j, coef[j],
                g / scale);
    if (coef[j] > 0) {
      EXPECT_LT(std::abs(g), 1e-10 * scale) << "free coefficient " << j;
    } else {
      EXPECT_GT(g, -1e-10 * scale) << "coefficient " << j << " held at 0";
    }
  }
}

}  // namespace

TEST(ResistanceFit, RecoversExactCoefficients) {
  const double rho = 1700;
  // Exact data and a 3-column QR on a weighted system of condition ~1e3: the coefficients
  // come back to ~1e-13; 1e-9 relative is the requested bound.
  {
    const Samples s = sample_law(2e5, 1.2, 3e4, rho);
    const soilpen::ResistanceFit fit = soilpen::fit_resistance_law(s.v, s.sigma, rho, true);
    const double er = rel_err(fit.law.static_Pa, 2e5), eb = rel_err(fit.law.inertial_B, 1.2),
                 ec = rel_err(fit.law.linear_Pa_s_per_m, 3e4);
    std::printf("[measured] with C: R %.3e, B %.3e, C %.3e relative; rms %.3e\n", er, eb, ec,
                fit.rms_relative_error);
    EXPECT_LT(er, 1e-9);
    EXPECT_LT(eb, 1e-9);
    EXPECT_LT(ec, 1e-9);
    EXPECT_LT(fit.rms_relative_error, 1e-12);
    EXPECT_TRUE(fit.with_linear_term);
    EXPECT_EQ(fit.points, static_cast<int>(s.v.size()));
    EXPECT_EQ(fit.law.density_kg_m3, rho);
  }
  {
    const Samples s = sample_law(2e5, 1.2, 0.0, rho);
    const soilpen::ResistanceFit fit = soilpen::fit_resistance_law(s.v, s.sigma, rho, false);
    const double er = rel_err(fit.law.static_Pa, 2e5), eb = rel_err(fit.law.inertial_B, 1.2);
    std::printf("[measured] without C: R %.3e, B %.3e relative; rms %.3e\n", er, eb,
                fit.rms_relative_error);
    EXPECT_LT(er, 1e-9);
    EXPECT_LT(eb, 1e-9);
    EXPECT_EQ(fit.law.linear_Pa_s_per_m, 0.0);
    EXPECT_FALSE(fit.with_linear_term);
  }
}

TEST(ResistanceFit, NegativeStaticTermIsHeldAtZero) {
  const double rho = 1700;
  // sigma = R + B rho v^2 (+ C v) with R < 0 and every stress still positive (>= 3.1e4 Pa at
  // 5 m/s): the unconstrained fit is exactly that negative R, so the active set must drop R.
  struct Case {
    bool linear;
    double r, c;
  };
  for (const Case& k : {Case{true, -1e5, 3e4}, Case{false, -2e4, 0.0}}) {
    const Samples s = sample_law(k.r, 1.2, k.c, rho);
    for (double x : s.sigma) ASSERT_GT(x, 0.0);
    const soilpen::ResistanceFit fit = soilpen::fit_resistance_law(s.v, s.sigma, rho, k.linear);
    std::printf("[measured] negative R (linear %d): R %.4g, B %.6g, C %.6g, rms %.3e\n",
                static_cast<int>(k.linear), fit.law.static_Pa, fit.law.inertial_B,
                fit.law.linear_Pa_s_per_m, fit.rms_relative_error);
    EXPECT_EQ(fit.law.static_Pa, 0.0);
    EXPECT_GT(fit.law.inertial_B, 0.0);
    EXPECT_GE(fit.law.linear_Pa_s_per_m, 0.0);
    if (!k.linear) {
      EXPECT_EQ(fit.law.linear_Pa_s_per_m, 0.0);
    }
    EXPECT_TRUE(fit.law.valid());
    expect_constrained_optimum(fit, s.v, s.sigma);
  }
}

// ---------------------------------------------------------------------------------------
// SoilLaw
// ---------------------------------------------------------------------------------------

TEST(SoilLaw, DefaultSoil) {
  const soilpen::Soil soil = soilpen::read_soil(soil_toml());
  const soilpen::SoilLaw law = soilpen::derive_soil_law(soil);
  EXPECT_FALSE(law.from_override);
  ASSERT_TRUE(law.hydrostat.has_value());
  ASSERT_TRUE(law.cavity.has_value());
  ASSERT_TRUE(law.fit.has_value());
  std::printf("[measured] default soil: R %.4g Pa, B %.4g, C %.4g Pa s/m; rms %.3e, max %.3e\n",
              law.law.static_Pa, law.law.inertial_B, law.law.linear_Pa_s_per_m,
              law.fit->rms_relative_error, law.fit->max_relative_error);
  EXPECT_GE(law.law.static_Pa, 0.0);
  EXPECT_GT(law.law.inertial_B, 0.0);
  EXPECT_GE(law.law.linear_Pa_s_per_m, 0.0);
  // sigma_r(V) is not exactly quadratic (its two regimes, the stiffening hydrostat), so the
  // 3-term law fits it only approximately; 10 % rms is the quality the trajectory model needs.
  EXPECT_LT(law.fit->rms_relative_error, 0.10);
  EXPECT_EQ(law.law.density_kg_m3, 1700.0);
  EXPECT_EQ(law.fit->points, static_cast<int>(law.cavity->points.size()));
  // The fit is the constrained least-squares optimum of the cavity table.
  std::vector<double> v, sigma;
  for (const auto& p : law.cavity->points) {
    v.push_back(p.velocity_mps);
    sigma.push_back(p.radial_stress_Pa);
  }
  expect_constrained_optimum(*law.fit, v, sigma);
}

TEST(SoilLaw, OverrideIsReturnedExactly) {
  const fs::path dir = fs::temp_directory_path() /
                       ("soilpen_test_soil_law_" + std::to_string(static_cast<long>(::getpid())));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path file = dir / "override.toml";
  {
    std::ofstream out(file);
    out << "name = \"override sand\"\n"
           "[mat14]\n"
           "density_kg_m3 = 1700.0\n"
           "shear_modulus_MPa = 1.84\n"
           "bulk_unloading_MPa = 69.0\n"
           "a0_MPa2 = 0.0\n"
           "a1_MPa = 0.0\n"
           "a2 = 0.3\n"
           "pressure_cutoff_MPa = -50.0\n"
           "vcr = 0.0\n"
           "ref = 0.0\n"
           "[resistance]\n"
           "static_Pa = 2.5e5\n"
           "inertial_B = 1.15\n"
           "linear_Pa_s_per_m = 1.25e3\n";
  }
  const soilpen::Soil soil = soilpen::read_soil(file);
  fs::remove_all(dir);
  ASSERT_FALSE(soil.hydrostat.has_value());
  ASSERT_TRUE(soil.resistance_override.has_value());
  const soilpen::SoilLaw law = soilpen::derive_soil_law(soil);
  // Exact: the override is copied, not derived.
  EXPECT_TRUE(law.from_override);
  EXPECT_EQ(law.law.static_Pa, 2.5e5);
  EXPECT_EQ(law.law.inertial_B, 1.15);
  EXPECT_EQ(law.law.linear_Pa_s_per_m, 1.25e3);
  EXPECT_EQ(law.law.density_kg_m3, 1700.0);
  EXPECT_FALSE(law.hydrostat.has_value());
  EXPECT_FALSE(law.cavity.has_value());
  EXPECT_FALSE(law.fit.has_value());
}
