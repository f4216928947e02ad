// libFuzzer target: read_force_history (force_N with t_s strictly increasing >= 0 and/or
// depth_m non-decreasing; optional sigma_N > 0; at least 3 rows).
#include <cmath>
#include <vector>

#include "fuzz_support.hpp"
#include "soilpen/fitting/observations.hpp"

namespace {

bool all_finite(const std::vector<double>& v) {
  for (const double x : v)
    if (!std::isfinite(x)) return false;
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = soilpen::fuzz::write_input(data, size, "force.csv");
  try {
    const soilpen::ForceHistory h = soilpen::read_force_history(path);
    const std::size_t n = h.force_N.size();
    if (n < 3) soilpen::fuzz::broken("force history: fewer than 3 rows accepted");
    if (h.t_s.empty() && h.depth_m.empty())
      soilpen::fuzz::broken("force history: neither times nor depths");
    for (const std::vector<double>* column : {&h.t_s, &h.depth_m, &h.sigma_N}) {
      if (!column->empty() && column->size() != n)
        soilpen::fuzz::broken("force history: columns of different lengths");
      if (!all_finite(*column)) soilpen::fuzz::broken("force history: non-finite value");
    }
    if (!all_finite(h.force_N)) soilpen::fuzz::broken("force history: non-finite force");
    if (h.lines.size() != n) soilpen::fuzz::broken("force history: line numbers per row");
    for (std::size_t i = 0; i < h.t_s.size(); ++i) {
      if (h.t_s[i] < 0) soilpen::fuzz::broken("force history: negative time");
      if (i > 0 && !(h.t_s[i] > h.t_s[i - 1]))
        soilpen::fuzz::broken("force history: times not strictly increasing");
    }
    for (std::size_t i = 1; i < h.depth_m.size(); ++i)
      if (!(h.depth_m[i] >= h.depth_m[i - 1]))
        soilpen::fuzz::broken("force history: depths decreasing");
    for (const double s : h.sigma_N)
      if (!(s > 0)) soilpen::fuzz::broken("force history: sigma_N not > 0");
  } catch (const soilpen::InputError&) {
  }
  return 0;
}
