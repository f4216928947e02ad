// libFuzzer target: read_imitator (imitator TOML with [nose], [cap], [drag]).
#include <cmath>

#include "fuzz_support.hpp"
#include "soilpen/body/imitator.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = soilpen::fuzz::write_input(data, size, "imitator.toml");
  try {
    const soilpen::Imitator imitator = soilpen::read_imitator(path);
    for (const double x : {imitator.mass_kg, imitator.diameter_m, imitator.length_m})
      if (!(std::isfinite(x) && x > 0)) soilpen::fuzz::broken("mass/diameter/length not > 0");
    if (!(imitator.friction_soil >= 0 && imitator.friction_soil < 1))
      soilpen::fuzz::broken("friction outside [0, 1)");
    if (imitator.cap && imitator.cap->invalid_reason() != nullptr)
      soilpen::fuzz::broken("invalid cap accepted");
    if (imitator.drag && !imitator.drag->valid()) soilpen::fuzz::broken("invalid drag accepted");
  } catch (const soilpen::InputError&) {
  }
  return 0;
}
