// `soilpen diagnose`: what the model gets wrong in measured data (discrepancy.hpp).
#pragma once

#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include "commands.hpp"

namespace soilpen::cli {

struct DiagnoseArgs {
  std::string data_file;
  std::vector<std::string> history_files;
  std::vector<std::string> candidates;  ///< empty: all
  std::string soil_file;
  std::string imitator_file;
  bool suggest = false;
  int threads = 2;
  std::uint32_t seed = 20261216;
  Format format = Format::text;
};

void run_diagnose(const DiagnoseArgs& args, std::ostream& out);

}  // namespace soilpen::cli
