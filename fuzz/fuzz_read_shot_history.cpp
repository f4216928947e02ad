// libFuzzer target: read_shot_history (one shot id; depth_m/force_N/sigma_N, t_s/velocity_mps/
// sigma_mps or t_s/deceleration_mps2/sigma_mps2; x strictly increasing; >= 3 rows).
#include <cmath>

#include "fuzz_support.hpp"
#include "soilpen/fitting/observations.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = soilpen::fuzz::write_input(data, size, "shot.csv");
  try {
    const soilpen::ShotHistory h = soilpen::read_shot_history(path);
    const std::size_t n = h.x.size();
    if (n < 3 || h.y.size() != n || h.sigma.size() != n)
      soilpen::fuzz::broken("shot history: fewer than 3 rows or columns of different lengths");
    if (h.shot.empty()) soilpen::fuzz::broken("shot history: empty shot id");
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite(h.x[i]) || !std::isfinite(h.y[i]) || !std::isfinite(h.sigma[i]))
        soilpen::fuzz::broken("shot history: non-finite value");
      if (!(h.sigma[i] > 0)) soilpen::fuzz::broken("shot history: sigma not > 0");
      if (i > 0 && !(h.x[i] > h.x[i - 1]))
        soilpen::fuzz::broken("shot history: x not strictly increasing");
    }
    (void)soilpen::to_string(h.kind);
  } catch (const soilpen::InputError&) {
  }
  return 0;
}
