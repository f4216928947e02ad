// Benchmarks of the reliability run (Google Benchmark; run by tools/bench, not a timed test).
//   BM_CapLimitState              one evaluation of g(u) of the default spec (model set-up +
//                                 one cap solve), at a fresh sample point per iteration
//   BM_ReliabilityMonteCarlo/<T>  crude Monte Carlo of the default trainer spec, 256 samples
//                                 per iteration on T threads (ThreadEvaluator), wall time.
//                                 Target: 1e6 samples <= 60 s on 2 cores, i.e.
//                                 <= 15.36 ms per 256 samples at T = 2, and >= 1.8x from 1 to 2.
#include <benchmark/benchmark.h>

#include <exception>
#include <vector>

#include "soilpen/io/io.hpp"
#include "soilpen/reliability/reliability.hpp"
#include "soilpen/reliability/uncertainty.hpp"

namespace {

constexpr std::uint64_t kSamples = 256;

soilpen::CapLimitState default_limit_state() {
  return soilpen::CapLimitState(soilpen::read_uncertainty_spec(
      soilpen::default_data_dir() / "uncertainty" / "trainer_default.toml"));
}

void BM_CapLimitState(benchmark::State& state) {
  try {
    const soilpen::CapLimitState g = default_limit_state();
    const soilpen::PhiloxStream stream(1, 0);
    std::vector<double> u(g.dimension());
    std::uint64_t i = 0;
    for (auto _ : state) {
      stream.normals(i++, u);
      benchmark::DoNotOptimize(g(u));
    }
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
  }
}
BENCHMARK(BM_CapLimitState)->Unit(benchmark::kMicrosecond);

void BM_ReliabilityMonteCarlo(benchmark::State& state) {
  try {
    const soilpen::CapLimitState g = default_limit_state();
    const soilpen::ThreadEvaluator evaluator(static_cast<int>(state.range(0)));
    const soilpen::LimitStateFunction f = [&g](std::span<const double> u) { return g(u); };
    std::uint64_t seed = 1;
    for (auto _ : state) {
      soilpen::MonteCarloOptions o;
      o.seed = seed++;  // fresh samples each iteration
      o.max_samples = kSamples;
      o.batch = kSamples;
      benchmark::DoNotOptimize(
          soilpen::crude_monte_carlo(g.dimension(), f, evaluator, o).p_failure);
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * kSamples));
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
  }
}
BENCHMARK(BM_ReliabilityMonteCarlo)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace
