// `--compare young` for simulate and table: Young's empirical depth
// (include/soilpen/penetration/young.hpp) beside soilpen's, with the S-number and nose coefficient
// used and the validity flag.
#pragma once

#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "soilpen/body/imitator.hpp"
#include "soilpen/penetration/young.hpp"
#include "soilpen/soil/soil.hpp"

namespace CLI {
class App;
}

namespace soilpen::cli {

struct YoungArgs {
  std::string compare;                                         ///< "" or "young"
  double s_number = std::numeric_limits<double>::quiet_NaN();  ///< --young-s: overrides the file
  double nose_coefficient = std::numeric_limits<double>::quiet_NaN();  ///< --young-n
  std::string s_file;  ///< --young-file; empty: <data>/young.toml
  bool enabled() const { return compare == "young"; }
};

/// Registers --compare, --young-s, --young-n and --young-file on a subcommand.
void add_young_options(CLI::App* app, YoungArgs& args);

/// Resolved once per command: the S table and N. Throws std::invalid_argument for bad
/// options (S or N not finite and > 0, a tabulated nose without --young-n), InputError for
/// a bad S file.
class YoungComparison {
 public:
  YoungComparison(const YoungArgs& args, const Imitator& imitator);
  /// S for the soil (the --young-s override, else the file's entry); nullopt if it has none.
  std::optional<double> s_number(const Soil& soil) const;
  /// Young's estimate at the impact, or nullopt if the soil has no S-number.
  std::optional<YoungEstimate> estimate(const Soil& soil, double velocity_mps,
                                        double angle_deg) const;
  const std::string& s_file() const { return s_file_; }
  double nose_coefficient() const { return nose_coefficient_; }

 private:
  std::optional<double> s_override_;
  std::vector<YoungSoil> table_;
  std::string s_file_;
  double nose_coefficient_ = 0;
  double mass_kg_ = 0;
  double diameter_m_ = 0;
};

/// The young_* keys: young_path_m, young_depth_m, young_calibres, young_s_number,
/// young_nose_coefficient, young_mass_factor, young_branch, young_valid (null without S).
template <typename Json>
void add_young_json(Json& record, const std::optional<YoungEstimate>& e) {
  if (!e) {
    for (const char* key :
         {"young_path_m", "young_depth_m", "young_calibres", "young_s_number",
          "young_nose_coefficient", "young_mass_factor", "young_branch", "young_valid"})
      record[key] = nullptr;
    return;
  }
  record["young_path_m"] = e->path_m;
  record["young_depth_m"] = e->depth_m;
  record["young_calibres"] = e->calibres;
  record["young_s_number"] = e->s_number;
  record["young_nose_coefficient"] = e->nose_coefficient;
  record["young_mass_factor"] = e->mass_factor;
  record["young_branch"] = e->high_velocity_branch ? "high" : "low";
  record["young_valid"] = e->valid;
}

}  // namespace soilpen::cli
