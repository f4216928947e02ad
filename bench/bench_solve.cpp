// Benchmarks of the forward model (Google Benchmark; run by tools/bench, not a timed test).
//   BM_DeriveSoilLaw         soil file -> hydrostat fit -> cavity expansion -> fitted law
//   BM_Solve1D/<v>           one 1-D trajectory solve, default imitator, derived law, 80 deg
//                            (target <= 50 us at 45 m/s)
//   BM_WholeProcessSimulate  `soilpen simulate --velocity 45 --angle 80 --format json` as a
//                            separate process, wall time (target <= 30 ms)
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <exception>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include "soilpen/body/imitator.hpp"
#include "soilpen/io/io.hpp"
#include "soilpen/penetration/trajectory.hpp"
#include "soilpen/soil/soil.hpp"
#include "soilpen/soil/soil_law.hpp"

extern char** environ;

namespace {

soilpen::Soil default_soil() {
  return soilpen::read_soil(soilpen::default_data_dir() / "soils" / "dry_loose_sand.toml");
}

soilpen::Imitator default_imitator() {
  return soilpen::read_imitator(soilpen::default_data_dir() / "imitators" / "trainer.toml");
}

// The derived law is computed once per process, outside every timed loop. A failure is
// kept (and rethrown on each use) so that every benchmark depending on it reports it.
const soilpen::ResistanceLaw& derived_law() {
  static const std::variant<soilpen::ResistanceLaw, std::string> law =
      []() -> std::variant<soilpen::ResistanceLaw, std::string> {
    try {
      return soilpen::derive_soil_law(default_soil()).law;
    } catch (const std::exception& e) {
      return std::string("default law: ") + e.what();
    }
  }();
  if (const auto* error = std::get_if<std::string>(&law)) throw std::runtime_error(*error);
  return std::get<soilpen::ResistanceLaw>(law);
}

// Google Benchmark does not catch exceptions: a library error would abort the whole run.
// Benchmarks therefore report errors through SkipWithError and stop.
void skip(benchmark::State& state, const std::exception& e) {
  state.SkipWithError(e.what());
}

void BM_DeriveSoilLaw(benchmark::State& state) {
  try {
    const soilpen::Soil soil = default_soil();
    for (auto _ : state) {
      soilpen::SoilLaw result = soilpen::derive_soil_law(soil);
      benchmark::DoNotOptimize(result.law.inertial_B);
      benchmark::ClobberMemory();
    }
  } catch (const std::exception& e) {
    skip(state, e);
  }
}
BENCHMARK(BM_DeriveSoilLaw)->Unit(benchmark::kMillisecond);

// One 1-D solve of the default trainer at range(0) m/s, 80 deg: the rigid nose alone
// (use_cap false) or with the detonator cap.
void solve_benchmark(benchmark::State& state, bool use_cap) {
  try {
    const soilpen::PenetrationModel model(default_imitator(), derived_law());
    const soilpen::ImpactConditions impact{static_cast<double>(state.range(0)), 80.0};
    soilpen::TrajectoryOptions options{};
    options.use_cap = use_cap;
    // One untimed solve: builds this thread's CVODE solver and reports the answer.
    const soilpen::TrajectoryResult first = model.solve(impact, options);
    for (auto _ : state) {
      soilpen::TrajectoryResult result = model.solve(impact, options);
      benchmark::DoNotOptimize(result.depth_m);
      benchmark::DoNotOptimize(result.peak_force_filtered_N);
      benchmark::ClobberMemory();
    }
    state.counters["depth_mm"] = first.depth_m * 1e3;
    state.counters["steps"] = static_cast<double>(first.steps);
  } catch (const std::exception& e) {
    skip(state, e);
  }
}

void BM_Solve1D(benchmark::State& state) {
  solve_benchmark(state, false);
}
void BM_Solve1DWithCap(benchmark::State& state) {
  solve_benchmark(state, true);
}

BENCHMARK(BM_Solve1D)->Arg(35)->Arg(45)->Arg(57)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Solve1DWithCap)->Arg(35)->Arg(45)->Arg(57)->Unit(benchmark::kMicrosecond);

// Wall time of a whole soilpen process (spawn, read inputs, derive the law, solve, print).
void whole_process(benchmark::State& state, std::vector<std::string> args) {
  const std::string exe = SOILPEN_CLI_PATH;
  args.insert(args.begin(), exe);
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);

  for (auto _ : state) {
    pid_t pid = 0;
    const int rc = posix_spawn(&pid, exe.c_str(), &actions, nullptr, argv.data(), environ);
    if (rc != 0) {
      state.SkipWithError(("posix_spawn " + exe + ": " + std::strerror(rc)).c_str());
      break;
    }
    int status = 0;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    benchmark::DoNotOptimize(status);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      state.SkipWithError(("soilpen " + args[1] + " failed (non-zero exit status)").c_str());
      break;
    }
  }
  posix_spawn_file_actions_destroy(&actions);
}

void BM_WholeProcessSimulate(benchmark::State& state) {
  whole_process(state, {"simulate", "--velocity", "45", "--angle", "80", "--format", "json"});
}

// The default 12-row charge x angle table (4 charges x 45, 60, 80 deg).
void BM_WholeProcessTable(benchmark::State& state) {
  whole_process(state, {"table", "--format", "json"});
}
BENCHMARK(BM_WholeProcessTable)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK(BM_WholeProcessSimulate)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
