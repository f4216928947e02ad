// The forward model as a least-squares problem: the constants a penetration or force fit
// frees (R, B, C of the law, the soil friction), the depth and force targets against
// observations, and the record a fit writes. The minimisation and the uncertainties are
// numerics/least_squares.hpp's.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "soilpen/body/imitator.hpp"
#include "soilpen/fitting/observations.hpp"
#include "soilpen/numerics/least_squares.hpp"
#include "soilpen/penetration/trajectory.hpp"
#include "soilpen/soil/resistance_law.hpp"

namespace soilpen {

/// The constants a penetration or force fit can free: the law's static_Pa (R),
/// inertial_B (B), linear_Pa_s_per_m (C) and the imitator's friction_soil (mu).
const std::vector<std::string>& model_constant_names();
/// Sets / reads one named constant; std::invalid_argument names the allowed ones otherwise.
void set_model_constant(const std::string& name, double value, ResistanceLaw& law,
                        Imitator& imitator);
double model_constant(const std::string& name, const ResistanceLaw& law, const Imitator& imitator);
/// A named constant started at its current value, with default bounds and scale:
/// static_Pa [0, 5 MPa] (scale 1e5), inertial_B [0.01, 20] (1), linear_Pa_s_per_m
/// [0, 1e6] (1e5), friction_soil [0, 1] (0.1); the start is clamped into the bounds.
FreeConstant default_free_constant(const std::string& name, const ResistanceLaw& law,
                                   const Imitator& imitator);

/// The forward model a fit calls: imitator, law and solve options. `threads` solves of one
/// prediction run in parallel (the model is thread-safe; results do not depend on it).
struct ForwardSetup {
  Imitator imitator;
  ResistanceLaw law;
  TrajectoryOptions trajectory;
  int threads = 2;
  bool valid() const { return threads >= 1 && trajectory.valid(); }
};

/// Final vertical depths at the observations' impact conditions (and masses) against the
/// observed depths; sigma from the file's sigma_m or 1 m for every row (the noise level
/// is then estimated from the residuals: s^2 = RSS / (n - p)).
LeastSquaresProblem penetration_problem(const ForwardSetup& setup,
                                        const ObservationSet& observations,
                                        std::vector<FreeConstant> constants);

/// The model's CFC-filtered contact force (trajectory.filter) at the history's times - or,
/// for a depth-only history, at its depths - against the history's force; the history is
/// filtered with the same CFC filter when it has times and `filter_data` is set (a uniform
/// record may end with one sample off the grid, as `simulate --history` writes it; any other
/// record is resampled uniformly at its mean period first). Beyond the model's stop the
/// model force holds its last value (continuous in the constants). sigma from sigma_N or 1 N.
LeastSquaresProblem force_problem(const ForwardSetup& setup, const ForceHistory& history,
                                  const ImpactConditions& impact,
                                  std::vector<FreeConstant> constants, bool filter_data = true);

/// The history's force as it is compared (filtered as force_problem does).
std::vector<double> compared_force(const ForceHistory& history, const CfcFilterOptions& filter,
                                   bool filter_data);

/// What `soilpen simulate --fit FILE` takes from a fit record (read_fit_record, io.hpp):
/// the fitted resistance law (its "law" object: static_Pa, inertial_B, linear_Pa_s_per_m,
/// density_kg_m3) and friction_soil when the fit freed it.
struct FitRecord {
  std::string file;
  std::string kind;  ///< "penetration" or "force"
  ResistanceLaw law;
  std::optional<double> friction_soil;
};

/// Reads a record written by `soilpen fit penetration` or `soilpen fit force` (fit.hpp's
/// FitRecord): its kind and its "law" object, and friction_soil when fitted. Throws
/// InputError naming the file and key for anything else (another kind, a missing key, a
/// value out of range).
FitRecord read_fit_record(const std::filesystem::path& path);

}  // namespace soilpen
