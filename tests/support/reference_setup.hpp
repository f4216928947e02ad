// The forward setup shared by the diagnosis tests (tests/diagnosis/test_diagnose.cpp, the hidden-effect
// suite in tests/hidden/) and its benchmark (bench/bench_diagnose.cpp): a sand with some
// static strength, R = 2e5 Pa, B = 0.9, C = 0 (so that both fitted constants matter), the
// trainer's rigid nose (no cap), 2 threads.
#pragma once

#include "soilpen/fitting/fit.hpp"
#include "soilpen/io/io.hpp"

namespace soilpen::test {

inline ForwardSetup rigid_reference_setup() {
  ResistanceLaw law;
  law.static_Pa = 2e5;
  law.inertial_B = 0.9;
  law.linear_Pa_s_per_m = 0;
  ForwardSetup setup{read_imitator(default_data_dir() / "imitators" / "trainer.toml"), law,
                     TrajectoryOptions{}, 2};
  setup.trajectory.use_cap = false;
  return setup;
}

}  // namespace soilpen::test
