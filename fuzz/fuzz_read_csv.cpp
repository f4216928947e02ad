// libFuzzer target: read_csv, the generic CSV reader behind observations and force histories
// (required columns t_s and force_N, as a force history has).
#include <cmath>

#include "fuzz_support.hpp"
#include "soilpen/io/io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = soilpen::fuzz::write_input(data, size, "table.csv");
  try {
    const soilpen::CsvTable t = soilpen::read_csv(path, {"t_s", "force_N"});
    if (t.line_numbers.size() != t.rows.size()) soilpen::fuzz::broken("line numbers per row");
    for (const auto& row : t.rows) {
      if (row.size() != t.columns.size()) soilpen::fuzz::broken("ragged row accepted");
      for (const double x : row)
        if (!std::isfinite(x)) soilpen::fuzz::broken("non-finite cell accepted");
    }
    (void)t.values("t_s");
    (void)t.values("force_N");
  } catch (const soilpen::InputError&) {
  }
  return 0;
}
