// The shipped default model for tests: the trainer (data/imitators/trainer.toml) and the law
// derived for the default dry loose sand, read once per test program.
#pragma once

#include "soilpen/body/imitator.hpp"
#include "soilpen/io/io.hpp"
#include "soilpen/soil/resistance_law.hpp"
#include "soilpen/soil/soil.hpp"
#include "soilpen/soil/soil_law.hpp"

namespace soilpen::test {

inline const ResistanceLaw& dry_sand() {
  static const ResistanceLaw law =
      derive_soil_law(read_soil(default_data_dir() / "soils" / "dry_loose_sand.toml")).law;
  return law;
}

inline Imitator trainer() {
  return read_imitator(default_data_dir() / "imitators" / "trainer.toml");
}

}  // namespace soilpen::test
