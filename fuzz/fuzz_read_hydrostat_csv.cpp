// libFuzzer target: read_hydrostat_csv (ln_volume_ratio, pressure_MPa; <= 10 points, monotone).
#include <cmath>

#include "fuzz_support.hpp"
#include "soilpen/soil/hydrostat.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = soilpen::fuzz::write_input(data, size, "hydrostat.csv");
  try {
    const soilpen::HydrostatCurve c = soilpen::read_hydrostat_csv(path);
    const auto& e = c.ln_volume_ratio;
    const auto& p = c.pressure_Pa;
    if (e.size() != p.size() || e.empty() || e.size() > 10)
      soilpen::fuzz::broken("hydrostat size (1..10 points, columns equal)");
    for (std::size_t i = 0; i < e.size(); ++i) {
      if (!std::isfinite(e[i]) || !std::isfinite(p[i]) || e[i] > 0)
        soilpen::fuzz::broken("hydrostat point not finite or ln(V/V0) > 0");
      if (i > 0 && !(e[i] < e[i - 1] && p[i] > p[i - 1]))
        soilpen::fuzz::broken("hydrostat not strictly monotone");
    }
  } catch (const soilpen::InputError&) {
  }
  return 0;
}
