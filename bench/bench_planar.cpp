// Benchmark of one planar (3-DOF) solve (soilpen/planar.hpp; run by tools/bench, not a
// timed test). BM_SolvePlanar/<angle deg>/<velocity m/s>: the default trainer into the
// default soil's derived law (R = 0: Adams), default PlanarOptions (8 sectors x 6 rings,
// rel_tol 1e-8); BM_SolvePlanarWetSand the same in the wet sand (R > 0: BDF).
// Target: a few ms per solve (the diagnosis calls it thousands of times in a fit).
#include <benchmark/benchmark.h>

#include <exception>
#include <string>

#include "soilpen/body/imitator.hpp"
#include "soilpen/io/io.hpp"
#include "soilpen/penetration/planar.hpp"
#include "soilpen/soil/soil.hpp"
#include "soilpen/soil/soil_law.hpp"

namespace {

void solve_planar(benchmark::State& state, const char* soil) {
  try {
    const soilpen::Imitator imitator =
        soilpen::read_imitator(soilpen::default_data_dir() / "imitators" / "trainer.toml");
    const soilpen::ResistanceLaw law =
        soilpen::derive_soil_law(soilpen::read_soil(soilpen::default_data_dir() / "soils" / soil))
            .law;
    const soilpen::PlanarModel model(imitator, law);
    soilpen::ImpactConditions impact;
    impact.angle_deg = static_cast<double>(state.range(0));
    impact.velocity_mps = static_cast<double>(state.range(1));
    const soilpen::PlanarResult first = model.solve(impact);  // untimed: builds the solver
    for (auto _ : state) {
      soilpen::PlanarResult result = model.solve(impact);
      benchmark::DoNotOptimize(result.depth_m);
      benchmark::ClobberMemory();
    }
    state.counters["depth_mm"] = first.depth_m * 1e3;
    state.counters["steps"] = static_cast<double>(first.steps);
    state.counters["loads"] = static_cast<double>(first.load_evaluations);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
  }
}
void BM_SolvePlanar(benchmark::State& state) {
  solve_planar(state, "dry_loose_sand.toml");
}
// The wet sand has static strength (R = 1.18 MPa): the automatic integrator is BDF.
void BM_SolvePlanarWetSand(benchmark::State& state) {
  solve_planar(state, "wet_sand.toml");
}
BENCHMARK(BM_SolvePlanarWetSand)->Args({45, 45})->Args({80, 45})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SolvePlanar)
    ->Args({90, 45})
    ->Args({80, 45})
    ->Args({60, 45})
    ->Args({45, 35})
    ->Args({45, 57})
    ->Unit(benchmark::kMillisecond);

}  // namespace
