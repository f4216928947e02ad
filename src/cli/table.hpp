// `soilpen table`: the charge x firing-angle (x soil) table.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include "options.hpp"
#include "young.hpp"

namespace CLI {
class App;
}

namespace soilpen::cli {

struct TableArgs {
  std::string charges_file;  ///< empty: <data>/charges.toml
  std::vector<double> angles_deg{45, 60, 80};
  std::vector<std::string> soil_files;  ///< empty: the default soil
  std::string imitator_file;            ///< empty: the default trainer
  double target_height_m = 0;
  bool use_cap = true;
  std::string format = "text";  ///< text | csv | json | md
  /// Uncertainty spec: adds P(initiation) per row by crude Monte Carlo (reliability.hpp)
  /// with the spec's scatter centred on the row's impact and soil density.
  std::string spec_file;
  std::uint64_t spec_samples = 200;
  std::uint64_t seed = 1;
  int threads = 1;
  YoungArgs young;  ///< --compare young
};

void run_table(const TableArgs& args, std::ostream& out);

/// Registers `table` on `app`; its callback runs it on `invocation.out`.
void add_table(CLI::App& app, const Invocation& invocation);

}  // namespace soilpen::cli
