// A fixed loop of forward solves for tools/instructions, which counts the instructions they
// retire under callgrind: a figure of the code alone, independent of the host's clock, its
// load and its drift (the wall-clock medians of tools/bench move 10-15 % over minutes on
// the benchmark VM).
//   soilpen_solve_loop MODE VELOCITY_MPS SOLVES
// MODE: rigid (the rigid nose, full output: force samples and the CFC filter), rigid-depth
// (the rigid nose without force samples, as fits and the diagnosis solve), cap (with the
// cap, full output), cap-settled (with the cap, stopped once it has settled, as a
// reliability sample).
// Builds the default model (dry loose sand, derived law; the trainer imitator) once, solves
// once as a warm-up (it sets up the thread_local integrator, as BM_Solve1D's first
// iteration does; callgrind counts it too), then SOLVES times
// at VELOCITY_MPS and 80 deg with the default TrajectoryOptions, exactly as BM_Solve1D and
// BM_Solve1DWithCap do, and prints the steps and the depth of the last solve. callgrind
// counts only inside PenetrationModel::solve; tools/instructions divides by SOLVES + 1.
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "soilpen/body/imitator.hpp"
#include "soilpen/io/io.hpp"
#include "soilpen/penetration/trajectory.hpp"
#include "soilpen/soil/soil.hpp"
#include "soilpen/soil/soil_law.hpp"

int main(int argc, char** argv) {
  const std::string mode = argc == 4 ? argv[1] : "";
  if (mode != "rigid" && mode != "rigid-depth" && mode != "cap" && mode != "cap-settled") {
    std::fprintf(stderr,
                 "usage: soilpen_solve_loop rigid|rigid-depth|cap|cap-settled VELOCITY_MPS "
                 "SOLVES\n");
    return 2;
  }
  const double velocity = std::strtod(argv[2], nullptr);
  const long solves = std::strtol(argv[3], nullptr, 10);
  if (!(velocity > 0) || solves < 1) {
    std::fprintf(stderr, "soilpen_solve_loop: expected VELOCITY_MPS > 0 and SOLVES >= 1\n");
    return 2;
  }
  try {
    const auto data = soilpen::default_data_dir();
    const soilpen::Soil soil = soilpen::read_soil(data / "soils" / "dry_loose_sand.toml");
    const soilpen::Imitator imitator = soilpen::read_imitator(data / "imitators" / "trainer.toml");
    const soilpen::PenetrationModel model(imitator, soilpen::derive_soil_law(soil).law);
    soilpen::TrajectoryOptions options;
    options.use_cap = mode == "cap" || mode == "cap-settled";
    options.sample_forces = mode != "rigid-depth";
    options.stop_when_cap_settled = mode == "cap-settled";
    const soilpen::ImpactConditions impact{velocity, 80};
    soilpen::TrajectoryResult result = model.solve(impact, options);  // warm-up
    for (long i = 0; i < solves; ++i) result = model.solve(impact, options);
    std::printf("steps %ld depth_m %.9f\n", result.steps, result.depth_m);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "soilpen_solve_loop: %s\n", e.what());
    return 1;
  }
  return 0;
}
