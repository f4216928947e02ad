// Checkpoints of the sampling methods (crude Monte Carlo, importance sampling): the running
// tallies saved after every batch, so that a stopped run can be resumed.
//
// A checkpoint belongs to one run. It records that run's identity, a list of named texts:
// the SHA-256 of every input file (the spec, the soil file and the hydrostat file it names,
// the imitator), the program's identity (io.hpp program_identity: a rebuilt program has
// another one), the method, the dimension and the resolved options that the tallies depend
// on (seed, batch, the confidence of Monte Carlo's interval, the centre of importance
// sampling as hex-floats). The stopping rule (sample limit, target CoV) is not part of it:
// a run may be resumed with a larger sample limit to extend it. The file also carries the
// SHA-256 of its own content (format, identity and state, as written).
//
// On resume:
//  - a file that is not a JSON object of this format, a key of the wrong type, a count that
//    is negative, not an integer, or over 2^53, or tallies that cannot have come from a run
//    (failures > samples, solver failures that are not failures or lie past the samples,
//    a sample count off the batch structure, non-finite or negative sums, sum_w^2 > hits
//    sum_w2) is malformed: InputError (exit 2) naming the file and the key;
//  - a different identity (an input file, the program or an option changed) or content that
//    does not match its SHA-256 (edited by hand, or damaged): the run starts over with a
//    warning naming what changed, or, with `strict`, InputError (exit 2);
//  - a checkpoint holding more samples than the run asks for: its tally is reported as it is
//    (no sample is dropped), with a warning.
//
// The file is written whole or not at all (write_file_atomically), and only ever over a
// regular file: a link, a FIFO or a device at that path is refused, as is an input file.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "soilpen/reliability/reliability.hpp"
#include "soilpen/reliability/uncertainty.hpp"

namespace soilpen {

/// Named texts a run's tallies depend on (see above), in a fixed order.
using RunIdentity = std::vector<std::pair<std::string, std::string>>;

/// The identity items of the input files and the program behind `spec`: spec_sha256,
/// soil_sha256, hydrostat_sha256 ("-" when the soil file holds its hydrostat),
/// imitator_sha256, program. Throws InputError when a file cannot be read.
RunIdentity spec_identity(const UncertaintySpec& spec);

struct CheckpointOptions {
  std::filesystem::path file;  ///< empty: no checkpoint
  bool strict = false;         ///< refuse (InputError) a checkpoint of another run
  RunIdentity identity;        ///< the run's (spec_identity and any option of the caller)
  /// The files the run reads: the checkpoint must be none of them.
  std::vector<std::filesystem::path> inputs;
  /// Throws std::invalid_argument naming the wrong field.
  void validate() const;
};

/// A resumed state and what was said about the checkpoint (for stderr and the report).
template <class State>
struct Resume {
  std::optional<State> state;         ///< none: start from nothing
  std::vector<std::string> warnings;  ///< e.g. "... changed: starting over"
  /// The checkpoint held more samples than asked for (its tally is reported as it is).
  bool holds_more_than_asked = false;
};

/// Reads the checkpoint of a crude Monte Carlo run (see above); no file: no state.
Resume<MonteCarloState> load_checkpoint(const CheckpointOptions& checkpoint,
                                        const MonteCarloOptions& options, int dimension);
/// The same for importance sampling about `centre`.
Resume<ImportanceState> load_checkpoint(const CheckpointOptions& checkpoint,
                                        const ImportanceOptions& options, int dimension,
                                        std::span<const double> centre);

/// Writes the state (no-op without a file).
void save_checkpoint(const CheckpointOptions& checkpoint, const MonteCarloOptions& options,
                     int dimension, const MonteCarloState& state);
void save_checkpoint(const CheckpointOptions& checkpoint, const ImportanceOptions& options,
                     int dimension, std::span<const double> centre, const ImportanceState& state);

}  // namespace soilpen
