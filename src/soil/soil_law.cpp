#include "soilpen/soil/soil_law.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "soilpen/errors.hpp"

namespace soilpen {

namespace {

bool inside(const ResistanceFitOptions& fit, double v) {
  // The range's ends are grid points themselves: a relative margin keeps them inside.
  return v >= fit.velocity_low_mps * (1 - 1e-12) && v <= fit.velocity_high_mps * (1 + 1e-12);
}

ResistanceFit fit_to(const CavityExpansionTable& table, double density, bool linear_term,
                     const std::optional<ResistanceFitOptions>& range) {
  std::vector<double> v, sigma;
  for (const auto& p : table.points) {
    if (range && !inside(*range, p.velocity_mps)) continue;
    v.push_back(p.velocity_mps);
    sigma.push_back(p.radial_stress_Pa);
  }
  if (v.size() < 3)
    throw NumericalError("cavity expansion: " + std::to_string(v.size()) +
                         " solved wall speeds inside the fitted range (at least 3 needed)");
  return fit_resistance_law(v, sigma, density, linear_term);
}

// The regime sweep spaces its points by the regime parameters (amplitude, shock speed), not
// in V. Where that crowds the table (two points within kCrowded of each other in V: a
// precursor whose wall speed saturates, a shock regime whose V(c) is flat) or leaves it
// short of points, each crowded speed would weigh as several in the fit; the table is then
// rebuilt even in V over the sweep's own span.
constexpr double kCrowded = 0.005;

bool crowded(const CavityExpansionTable& table, int samples) {
  if (table.points.size() < static_cast<std::size_t>(samples)) return true;
  for (std::size_t i = 1; i < table.points.size(); ++i)
    if (table.points[i].velocity_mps < table.points[i - 1].velocity_mps * (1 + kCrowded))
      return true;
  return false;
}

CavityExpansionTable sweep_or_even_table(const Mat14Constants& mat14, const HydrostatLaw& law,
                                         const CavityExpansionOptions& cavity) {
  std::string sweep_failure;
  try {
    CavityExpansionTable table = cavity_expansion_table(mat14, law, cavity);
    if (!crowded(table, cavity.samples)) return table;
  } catch (const NumericalError& e) {
    sweep_failure = e.what();
  }
  ResistanceFitOptions span;
  span.velocity_low_mps = cavity.max_velocity_mps / cavity.samples;
  span.velocity_high_mps = cavity.max_velocity_mps;
  span.samples = 2 * cavity.samples;
  try {
    return cavity_expansion_table_at(mat14, law, resistance_fit_velocities(span, cavity), cavity);
  } catch (const NumericalError& e) {
    throw NumericalError(sweep_failure.empty() ? e.what()
                                               : sweep_failure + "; even table: " + e.what());
  }
}

}  // namespace

std::vector<double> resistance_fit_velocities(const ResistanceFitOptions& fit,
                                              const CavityExpansionOptions& cavity) {
  fit.validate();
  if (!cavity.valid()) throw std::invalid_argument("CavityExpansionOptions: invalid");
  const double lo = fit.velocity_low_mps, hi = fit.velocity_high_mps;
  const double step = std::log(hi / lo) / (fit.samples - 1);
  const double bottom = cavity.max_velocity_mps / cavity.samples;
  std::vector<double> v;
  for (int k = -1; lo * std::exp(k * step) >= bottom * (1 - 1e-12); --k)
    v.push_back(lo * std::exp(k * step));
  std::reverse(v.begin(), v.end());
  for (int k = 0; k < fit.samples - 1; ++k) v.push_back(lo * std::exp(k * step));
  v.push_back(hi);
  for (int k = 1; v.back() < cavity.max_velocity_mps; ++k) v.push_back(hi * std::exp(k * step));
  return v;
}

SoilLaw derive_soil_law(const Soil& soil, const SoilLawOptions& options) {
  if (!options.valid()) throw std::invalid_argument("SoilLawOptions: invalid");
  SoilLaw result;
  if (soil.resistance_override) {
    result.law = *soil.resistance_override;
    result.law.density_kg_m3 = soil.mat14.density_kg_m3;
    result.from_override = true;
    return result;
  }
  if (!soil.hydrostat)
    throw InputError(soil.source, 0, "hydrostat", "a [hydrostat] or a [resistance] table");
  try {
    result.hydrostat = fit_hydrostat(*soil.hydrostat);
    if (soil.resistance_fit) {
      result.cavity = cavity_expansion_table_at(
          soil.mat14, result.hydrostat->law,
          resistance_fit_velocities(*soil.resistance_fit, options.cavity), options.cavity);
    } else {
      result.cavity = sweep_or_even_table(soil.mat14, result.hydrostat->law, options.cavity);
    }
    result.fit =
        fit_to(*result.cavity, soil.mat14.density_kg_m3, options.linear_term, soil.resistance_fit);
  } catch (const NumericalError& e) {
    throw NumericalError("soil " + soil.source + ": " + e.what());
  }
  result.law = result.fit->law;
  return result;
}

FitRangeReport fit_range_report(const Soil& soil, const SoilLaw& soil_law) {
  const ResistanceFitOptions range = soil.resistance_fit.value_or(ResistanceFitOptions{});
  FitRangeReport report;
  report.velocity_low_mps = range.velocity_low_mps;
  report.velocity_high_mps = range.velocity_high_mps;
  report.from_soil_file = soil.resistance_fit.has_value();
  if (!soil_law.cavity) return report;
  struct Sums {
    int n = 0;
    double sum2 = 0, max = 0;
  };
  std::vector<std::string> regimes;
  std::vector<Sums> in, out;
  for (const auto& p : soil_law.cavity->points) {
    auto it = std::find(regimes.begin(), regimes.end(), p.regime);
    const auto k = static_cast<std::size_t>(it - regimes.begin());
    if (it == regimes.end()) {
      regimes.push_back(p.regime);
      in.emplace_back();
      out.emplace_back();
    }
    Sums& s = inside(range, p.velocity_mps) ? in[k] : out[k];
    const double rel = soil_law.law.normal_stress(p.velocity_mps) / p.radial_stress_Pa - 1;
    ++s.n;
    s.sum2 += rel * rel;
    s.max = std::max(s.max, std::abs(rel));
  }
  for (std::size_t k = 0; k < regimes.size(); ++k) {
    for (const bool is_inside : {true, false}) {
      const Sums& s = is_inside ? in[k] : out[k];
      if (s.n == 0) continue;
      report.bands.push_back({regimes[k], is_inside, s.n, std::sqrt(s.sum2 / s.n), s.max});
    }
  }
  return report;
}

}  // namespace soilpen
