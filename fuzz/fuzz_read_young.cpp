// libFuzzer target: read_young_s_numbers (Young's S-numbers TOML, [[soil]] tables).
#include <cmath>

#include "fuzz_support.hpp"
#include "soilpen/penetration/young.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = soilpen::fuzz::write_input(data, size, "young.toml");
  try {
    for (const auto& s : soilpen::read_young_s_numbers(path))
      if (s.soil_name.empty() || !(std::isfinite(s.s_number) && s.s_number > 0))
        soilpen::fuzz::broken("invalid S-number entry accepted");
  } catch (const soilpen::InputError&) {
  }
  return 0;
}
