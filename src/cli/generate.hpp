// `soilpen generate`: observation CSVs from the forward model on a shot design, with seeded
// Gaussian noise, labelled as generated (include/soilpen/diagnosis/synthetic.hpp).
#pragma once

#include <cstdint>
#include <iosfwd>
#include <limits>
#include <string>
#include <vector>

#include "options.hpp"

namespace CLI {
class App;
}

namespace soilpen::cli {

struct GenerateArgs {
  std::string soil_file;      ///< empty: default soil
  std::string imitator_file;  ///< empty: default imitator
  std::vector<double> velocities_mps{35, 45, 52, 57};
  std::vector<double> angles_deg{45, 60, 80};
  int replicates = 4;
  /// Law constants replacing the soil's (NaN: keep the soil's).
  double static_Pa = std::numeric_limits<double>::quiet_NaN();
  double inertial_B = std::numeric_limits<double>::quiet_NaN();
  double linear_Pa_s_per_m = std::numeric_limits<double>::quiet_NaN();
  double noise_relative = 0.02;
  double noise_absolute_m = 0;
  std::uint64_t seed = 20261216;
  bool use_cap = true;
  /// A hidden effect (discrepancy.hpp): a candidate cause and its constants, e.g.
  /// --effect surface_layer --values 0.05,5e5; empty: none.
  std::string effect;
  std::vector<double> effect_values;
  double moisture_max = 0;  ///< > 0: a moisture covariate uniform in [0, max]
  /// > 0: one history of the first shot of every condition, with this many points, written
  /// as <history_dir>/<shot>.csv.
  int history_points = 0;
  std::string history_quantity = "force_vs_depth";
  double history_noise_relative = 0.03;
  std::string history_dir;
  std::string out_file;  ///< empty: stdout
  std::string command_line;
};

void run_generate(const GenerateArgs& args, std::ostream& out);

/// Registers `generate` on `app`; its callback runs it on `invocation.out`.
void add_generate(CLI::App& app, const Invocation& invocation);

}  // namespace soilpen::cli
