// Hydrostat: pressure vs volumetric strain of the soil in uniaxial-strain compression, and the
// smooth monotone law fitted to it.
#pragma once

#include <cstddef>
#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "soilpen/numerics/least_squares.hpp"

namespace soilpen {

/// The measured (or representative) curve as Mat 14 takes it: ln(V/V0) <= 0 in compression,
/// pressure in Pa (compression positive). Points are in order of increasing compression.
struct HydrostatCurve {
  std::vector<double> ln_volume_ratio;
  std::vector<double> pressure_Pa;
  std::string source;  ///< file it came from
};

/// Locking compaction law, compression positive, in the logarithmic volumetric strain
/// e = -ln(V/V0) = ln(rho/rho0):
///     p(e) = K0 * e / (1 - e/e_lock)^m ,   0 <= e < e_lock.
/// K0 is the initial loading modulus, e_lock the locking strain (p -> infinity), m > 0 the
/// sharpness of locking. Monotone and convex for all K0, m > 0, so a Rayleigh line from the
/// unstressed state meets it once: compaction shocks are unique. It extrapolates beyond the
/// data by stiffening towards lock, which is what granular soils do as pores close.
struct HydrostatLaw {
  double initial_modulus_Pa = 20e6;
  double locking_strain = 0.5;
  double exponent = 1.0;

  double pressure(double strain) const;
  /// dp/de, the loading (tangent) modulus.
  double tangent_modulus(double strain) const;
  /// Inverse of pressure(): the strain at which p is reached (p >= 0).
  double strain_at(double pressure_Pa) const;
  bool valid() const;
};

struct HydrostatFit {
  HydrostatLaw law;
  double rms_residual_Pa = 0;  ///< RMS of p_fit - p_data over the points
  double max_abs_residual_Pa = 0;
  double max_data_strain = 0;         ///< largest compression in the data
  double modulus_at_max_data_Pa = 0;  ///< loading modulus at the last point
  int evaluations = 0;
  std::string nlopt_result;
};

/// Least-squares fit (NLopt, bounded, deterministic) of HydrostatLaw to the curve; the
/// residual is relative to the largest data pressure so every point counts.
HydrostatFit fit_hydrostat(const HydrostatCurve& curve);

/// The fit as a JSON object: initial_modulus_Pa, locking_strain, exponent, rms_residual_Pa,
/// max_abs_residual_Pa, max_data_strain, modulus_at_max_data_Pa, evaluations, nlopt_result.
/// The one writer of these keys, for `soilpen law --format json` and the derived-law cache
/// (law_cache.cpp reads them back under the same names).
nlohmann::json hydrostat_fit_json(const HydrostatFit& fit);

/// Reads a hydrostat CSV with columns `ln_volume_ratio` (ln(V/V0), <= 0, Mat 14 sign) and
/// `pressure_MPa`; at most `max_points` points (10: Mat 14's limit, for a soil file's curve;
/// a compression test for `fit hydrostat` may have more); strictly monotone (compression
/// increasing).
HydrostatCurve read_hydrostat_csv(const std::filesystem::path& path, std::size_t max_points = 10);

/// The locking hydrostat p = K0 e / (1 - e/e_lock)^m against the curve's pressures
/// (sigma = the largest pressure for every point, so each counts by its share of the range):
/// constants initial_modulus_Pa (logarithmic, 1e-3..10 x the secant modulus),
/// locking_strain (1..20 x the largest strain) and exponent (0.01..20).
LeastSquaresProblem hydrostat_problem(const HydrostatCurve& curve);
HydrostatLaw hydrostat_law_from(const std::vector<double>& constants);

}  // namespace soilpen
