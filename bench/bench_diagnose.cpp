// Benchmark of `diagnose` (Google Benchmark; tools/bench).
//   BM_Diagnose96  96 generated depths (10, 30, 55, 80 m/s x 30, 60, 90 deg x 8 shots, a
//                  hidden rate term C = 5e4 Pa s/m, 3 % noise, seed 1001; R = 2e5 Pa, B = 0.9,
//                  C = 0, the trainer's rigid nose) diagnosed with all six candidates on 2
//                  threads (target <= 10 s). One iteration per repetition, 3
//                  repetitions: a diagnosis takes seconds.
#include <benchmark/benchmark.h>

#include "reference_setup.hpp"
#include "soilpen/diagnosis/discrepancy.hpp"
#include "soilpen/errors.hpp"

namespace {

void BM_Diagnose96(benchmark::State& state) {
  using namespace soilpen;
  const ForwardSetup setup = test::rigid_reference_setup();
  const DiagnosisData data = generate_with_effect(
      setup, ShotDesign{{10, 30, 55, 80}, {30, 60, 90}, 8}, {0.03, 0, 1001}, {"rate", {5e4}});
  std::string cause;
  for (auto _ : state) {
    const Diagnosis d = diagnose(setup, data);
    cause = d.cause;
    benchmark::DoNotOptimize(d.baseline.chi2);
  }
  state.SetLabel("cause " + cause);
}
BENCHMARK(BM_Diagnose96)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1)->Repetitions(3);

}  // namespace
