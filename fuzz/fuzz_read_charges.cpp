// libFuzzer target: read_charges (charges TOML, [[charge]] tables).
#include <cmath>

#include "fuzz_support.hpp"
#include "soilpen/flight/ballistics.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = soilpen::fuzz::write_input(data, size, "charges.toml");
  try {
    const auto charges = soilpen::read_charges(path);
    if (charges.empty()) soilpen::fuzz::broken("no charges returned");
    for (const auto& c : charges) {
      if (c.name.empty()) soilpen::fuzz::broken("empty charge name");
      if (!(std::isfinite(c.muzzle_velocity_mps) && c.muzzle_velocity_mps > 0))
        soilpen::fuzz::broken("muzzle velocity not > 0");
    }
  } catch (const soilpen::InputError&) {
  }
  return 0;
}
