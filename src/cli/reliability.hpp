// `soilpen reliability`: P(no initiation) of the cap from an uncertainty spec, by crude Monte
// Carlo, FORM, importance sampling, subset simulation or Sobol indices, with field evidence.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <string>

#include "options.hpp"

namespace CLI {
class App;
}

namespace soilpen::cli {

struct ReliabilityArgs {
  std::string spec_file;      ///< empty: <data>/uncertainty/trainer_default.toml
  std::string method = "mc";  ///< mc | form | is | subset | sobol
  std::uint64_t samples = 0;  ///< 0: the method's default
  double target_cov = 0;      ///< mc, is: stop at this CoV (0: none)
  int threads = 1;
  std::uint64_t seed = 1;
  std::string evidence;         ///< "s/n" or empty
  double prior_weight = 10;     ///< n0 pseudo-trials of the model in the prior
  std::string format = "text";  ///< text | json
  std::string checkpoint;       ///< mc, is: save/resume the tallies here
  bool local_form = false;      ///< form, is: HL-RF's design point only, no search beyond it
};

/// Runs the method; under mpirun (a build with SOILPEN_WITH_MPI) the samples are split
/// over the ranks and only rank 0 writes.
void run_reliability(const ReliabilityArgs& args, std::ostream& out);

/// Registers `reliability` on `app`; its callback runs it on `invocation.out`.
void add_reliability(CLI::App& app, const Invocation& invocation);

}  // namespace soilpen::cli
