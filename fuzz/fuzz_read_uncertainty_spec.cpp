// libFuzzer target: read_uncertainty_spec (reliability spec TOML: files, nominal impact,
// [input.*] distributions). Each accepted distribution is also evaluated at its median and
// tails, which must be finite.
#include <cmath>

#include "fuzz_support.hpp"
#include "soilpen/reliability/uncertainty.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = soilpen::fuzz::write_input(data, size, "spec.toml");
  try {
    const soilpen::UncertaintySpec spec = soilpen::read_uncertainty_spec(path);
    for (const auto& input : spec.inputs)
      for (const double p : {1e-12, 0.5, 1 - 1e-12})
        if (!std::isfinite(input.distribution.quantile(p)))
          soilpen::fuzz::broken("accepted distribution with a non-finite quantile");
  } catch (const soilpen::InputError&) {
  }
  return 0;
}
