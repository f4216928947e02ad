// Benchmarks of the fitting core through the forward model (Google Benchmark; tools/bench).
//   BM_FitPenetration48/<cap>  R and B fitted to 48 generated depths (the trainer's field
//                              design, 2 % noise, seed 20261216), DIRECT-L (120) + BOBYQA,
//                              2 threads; /1 with the cap (the default model), /0 rigid
//                              (target <= 2 s)
#include <benchmark/benchmark.h>

#include "soilpen/diagnosis/synthetic.hpp"
#include "soilpen/fitting/fit.hpp"
#include "soilpen/io/io.hpp"
#include "soilpen/soil/soil.hpp"
#include "soilpen/soil/soil_law.hpp"

namespace {

void BM_FitPenetration48(benchmark::State& state) {
  using namespace soilpen;
  const Soil soil = read_soil(default_data_dir() / "soils" / "dry_loose_sand.toml");
  ResistanceLaw law = derive_soil_law(soil).law;
  law.static_Pa = 2e5;
  law.inertial_B = 0.9;
  ForwardSetup setup{read_imitator(default_data_dir() / "imitators" / "trainer.toml"), law,
                     TrajectoryOptions{}, 2};
  setup.trajectory.use_cap = state.range(0) != 0;
  const ObservationSet data = generate_observations(setup, ShotDesign{}, {0.02, 0, 20261216});
  const std::vector<FreeConstant> free{default_free_constant("static_Pa", law, setup.imitator),
                                       default_free_constant("inertial_B", law, setup.imitator)};
  LeastSquaresOptions options;
  options.optimizer.global_evaluations = 120;
  options.optimizer.local_evaluations = 300;
  int evaluations = 0;
  for (auto _ : state) {
    const LeastSquaresReport r = fit_least_squares(penetration_problem(setup, data, free), options);
    evaluations = r.optimization.evaluations;
    benchmark::DoNotOptimize(r.chi2);
  }
  state.counters["evaluations"] = evaluations;
}
BENCHMARK(BM_FitPenetration48)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
