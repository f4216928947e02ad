// libFuzzer target: read_soil (soil TOML, and the hydrostat CSV it names).
#include <cmath>

#include "fuzz_support.hpp"
#include "soilpen/soil/soil.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = soilpen::fuzz::write_input(data, size, "soil.toml");
  try {
    const soilpen::Soil soil = soilpen::read_soil(path);
    const auto& m = soil.mat14;
    for (const double x : {m.density_kg_m3, m.shear_modulus_Pa, m.bulk_unloading_Pa, m.a0_Pa2,
                           m.a1_Pa, m.a2, m.pressure_cutoff_Pa, m.vcr, m.ref})
      if (!std::isfinite(x)) soilpen::fuzz::broken("non-finite Mat 14 constant");
    if (!(m.density_kg_m3 > 0)) soilpen::fuzz::broken("density <= 0");
    if (!soil.hydrostat && !soil.resistance_override) soilpen::fuzz::broken("no hydrostat or law");
    if (soil.resistance_override && !soil.resistance_override->valid())
      soilpen::fuzz::broken("invalid resistance override");
  } catch (const soilpen::InputError&) {
  }
  return 0;
}
