// `soilpen diagnose`: what the model gets wrong in measured data (discrepancy.hpp).
#pragma once

#include <cstdint>
#include <iosfwd>
#include <limits>
#include <string>
#include <vector>

#include "common.hpp"
#include "options.hpp"

namespace CLI {
class App;
}

namespace soilpen::cli {

struct DiagnoseArgs {
  std::string data_file;
  std::vector<std::string> history_files;
  std::vector<std::string> candidates;  ///< empty: all
  std::string soil_file;
  std::string imitator_file;
  bool suggest = false;
  /// Law constants replacing the soil's (NaN: keep the soil's): R and B are the baseline's
  /// start, C is held.
  double static_Pa = std::numeric_limits<double>::quiet_NaN();
  double inertial_B = std::numeric_limits<double>::quiet_NaN();
  double linear_Pa_s_per_m = std::numeric_limits<double>::quiet_NaN();
  double t_max_s = 0.020;
  std::string plot_file;  ///< residuals before/after against each covariate (SVG or PNG)
  bool power = false;     ///< the power analysis of a planned campaign instead
  std::string design_file;
  int repeats = 10;
  std::string command_line;
  int threads = 2;
  std::uint32_t seed = 20261216;
  Format format = Format::text;
};

void run_diagnose(const DiagnoseArgs& args, std::ostream& out);

/// Registers `diagnose` on `app`; its callback runs it on `invocation.out`.
void add_diagnose(CLI::App& app, const Invocation& invocation);

}  // namespace soilpen::cli
