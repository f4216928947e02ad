// Measured data the model is fitted to or judged against: penetration observations (one row
// per shot: impact velocity, angle, final vertical depth, covariates) and contact-force
// histories (force against time and/or depth, as an FE code or an instrumented shot gives
// them). Read by read_observations / read_force_history (io.hpp); SI units.
#pragma once

#include <filesystem>
#include <limits>
#include <map>
#include <string>
#include <vector>

namespace soilpen {

struct Observation {
  double velocity_mps = 0;
  double angle_deg = 90;
  double depth_m = 0;  ///< final vertical depth of the nose tip
  /// Standard deviation of depth_m; NaN when the file gives none (then every row counts
  /// alike and the noise level is estimated from the residuals).
  double sigma_m = std::numeric_limits<double>::quiet_NaN();
  double mass_kg = std::numeric_limits<double>::quiet_NaN();  ///< NaN: the imitator's
  std::string soil;                          ///< label (text column `soil`), "" when absent
  std::string shot;                          ///< shot id (text column `shot`), "" when absent
  std::map<std::string, double> covariates;  ///< every other numeric column
  int line = 0;                              ///< 1-based line in the file
};

struct ObservationSet {
  std::string file;
  std::vector<Observation> rows;
  std::vector<std::string> covariate_names;  ///< in file order
  bool has_sigma = false;
};

struct ForceHistory {
  std::string file;
  std::vector<double> t_s;      ///< empty when the file gives depth only
  std::vector<double> depth_m;  ///< empty when the file gives time only
  std::vector<double> force_N;
  std::vector<double> sigma_N;  ///< empty: unweighted
  std::vector<int> lines;
};

/// What a shot's history measures, against what.
enum class HistoryKind { force_vs_depth, velocity_vs_time, deceleration_vs_time };
const char* to_string(HistoryKind kind);

/// A measured history of one shot for the diagnosis, linked to its observation by `shot`:
/// columns shot, and depth_m + force_N + sigma_N, or t_s + velocity_mps + sigma_mps, or
/// t_s + deceleration_mps2 + sigma_mps2 (read_shot_history, io.hpp).
struct ShotHistory {
  std::string file;
  std::string shot;
  HistoryKind kind = HistoryKind::force_vs_depth;
  std::vector<double> x;      ///< depth_m or t_s, increasing
  std::vector<double> y;      ///< force_N, velocity_mps or deceleration_mps2
  std::vector<double> sigma;  ///< per point, > 0
};

/// Reads penetration observations (see data/observations/README.md): columns
/// velocity_mps (> 0), angle_deg (0 < angle <= 90), depth_m (> 0); optional sigma_m (> 0),
/// mass_kg (> 0), and the text columns soil and shot; every other column is a numeric
/// covariate (e.g. moisture).
ObservationSet read_observations(const std::filesystem::path& path);

/// Reads a contact-force history as an FE code or an instrumented shot gives it: force_N
/// with t_s (strictly increasing, >= 0) and/or depth_m (non-decreasing), optional sigma_N
/// (> 0); at least 3 rows.
ForceHistory read_force_history(const std::filesystem::path& path);

/// Reads one shot's history for the diagnosis (observations.hpp's ShotHistory): a text
/// column `shot` with one id throughout, and one of (depth_m, force_N, sigma_N),
/// (t_s, velocity_mps, sigma_mps), (t_s, deceleration_mps2, sigma_mps2); x strictly
/// increasing; at least 3 rows.
ShotHistory read_shot_history(const std::filesystem::path& path);

}  // namespace soilpen
