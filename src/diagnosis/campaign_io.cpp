// Reader of a planned campaign for the power analysis (data/designs/).
#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "io/toml_reader.hpp"
#include "soilpen/diagnosis/discrepancy.hpp"

namespace soilpen {

namespace fs = std::filesystem;
using namespace io_detail;

CampaignDesign read_campaign_design(const fs::path& path) {
  const toml::table root_table = parse_toml(path);
  const TableReader root(path.string(), root_table, "");
  root.reject_unknown_keys({"velocities_mps", "angles_deg", "replicates", "depth_noise_rel",
                            "depth_noise_abs_mm", "moisture_max", "seed", "history"});
  CampaignDesign design;
  design.shots.velocities_mps =
      read_number_array(root, "velocities_mps", "an array of impact velocities in m/s",
                        "a finite number > 0 in m/s", positive);
  design.shots.angles_deg =
      read_number_array(root, "angles_deg", "an array of impact angles in degrees",
                        "an angle in (0, 90] degrees", [](double a) { return a > 0 && a <= 90; });
  const double replicates = root.number("replicates", "a whole number >= 1 of shots per condition",
                                        [](double r) { return r >= 1 && r == std::floor(r); });
  if (replicates > 1e6) {
    root.fail(line_of(*root.find("replicates")), "replicates",
              fmt::format("a whole number of shots per condition <= 1e6, got {}", replicates));
  }
  design.shots.replicates = static_cast<int>(replicates);
  design.noise.relative = root.optional_number(
      "depth_noise_rel", "a relative depth noise >= 0 (a fraction)", non_negative, 0.0);
  design.noise.absolute_m = root.optional_number(
      "depth_noise_abs_mm", "an absolute depth noise >= 0 in mm", non_negative, 0.0, kMm);
  if (!(design.noise.relative > 0 || design.noise.absolute_m > 0)) {
    root.fail(root.line(), "depth_noise_rel",
              "a depth noise > 0: depth_noise_rel or depth_noise_abs_mm (a campaign measures with "
              "some noise)");
  }
  design.moisture_max = root.optional_number(
      "moisture_max", "the largest moisture >= 0 (a covariate uniform in [0, max])", non_negative,
      0.0);
  const double seed = root.optional_number(
      "seed", "a whole number >= 0 below 2^53 seeding the noise",
      [](double v) { return v >= 0 && v < 9007199254740992.0 && v == std::floor(v); },
      static_cast<double>(design.noise.seed));
  design.noise.seed = static_cast<std::uint64_t>(seed);
  if (const toml::table* h = root.optional_table("history")) {
    const TableReader history = root.sub(*h, "history");
    history.reject_unknown_keys({"quantity", "points", "noise_rel"});
    design.histories.enabled = true;
    const std::string quantity =
        history.string("quantity", "one of force_vs_depth, velocity_vs_time, deceleration_vs_time");
    bool known = false;
    for (const HistoryKind kind : {HistoryKind::force_vs_depth, HistoryKind::velocity_vs_time,
                                   HistoryKind::deceleration_vs_time}) {
      if (quantity == to_string(kind)) {
        design.histories.kind = kind;
        known = true;
      }
    }
    if (!known) {
      history.fail(line_of(*history.find("quantity")), "quantity",
                   fmt::format("one of force_vs_depth, velocity_vs_time, deceleration_vs_time, "
                               "got '{}'",
                               quantity));
    }
    const double points = history.optional_number(
        "points", "a whole number of points per history, 3 to 10000",
        [](double p) { return p >= 3 && p <= 10000 && p == std::floor(p); },
        static_cast<double>(design.histories.points));
    design.histories.points = static_cast<int>(points);
    design.histories.noise_relative = history.optional_number(
        "noise_rel", "a noise > 0 per point, as a fraction of the history's peak", positive,
        design.histories.noise_relative);
  }
  return design;
}

}  // namespace soilpen
