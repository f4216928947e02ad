#include "young.hpp"

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <stdexcept>

#include "common.hpp"
#include "options.hpp"
#include "soilpen/io/io.hpp"

namespace soilpen::cli {

void add_young_options(CLI::App* app, YoungArgs& args) {
  add_option(*app, "--compare", args.compare,
             "Add a peer estimate: 'young' = Young's empirical depth (SAND97-2426) with the "
             "S-number and nose coefficient used and whether the case is in Young's range")
      ->check(CLI::IsMember({"young"}))
      ->type_name("young");
  add_option(*app, "--young-s", args.s_number,
             "Young's S-number for every soil (> 0), instead of <data>/young.toml")
      ->type_name("S");
  add_option(*app, "--young-n", args.nose_coefficient,
             "Young's nose coefficient N (> 0), instead of the one from the nose shape")
      ->type_name("N");
  add_option(*app, "--young-file", args.s_file,
             "Young's S-numbers per soil name (default: <data>/young.toml)")
      ->type_name("FILE");
}

YoungComparison::YoungComparison(const YoungArgs& args, const Imitator& imitator)
    : mass_kg_(imitator.mass_kg), diameter_m_(imitator.diameter_m) {
  const bool s_given = !std::isnan(args.s_number);
  const bool n_given = !std::isnan(args.nose_coefficient);
  if (!args.enabled() && (s_given || n_given || !args.s_file.empty()))
    bad_option(s_given   ? "--young-s"
               : n_given ? "--young-n"
                         : "--young-file",
               "to be used with --compare young", "no --compare");
  if (s_given) {
    if (!(std::isfinite(args.s_number) && args.s_number > 0))
      bad_option("--young-s", "a finite S-number > 0", fmt::format("{}", args.s_number));
    s_override_ = args.s_number;
  } else {
    s_file_ = args.s_file.empty() ? (default_data_dir() / "young.toml").string() : args.s_file;
    if (args.enabled()) table_ = read_young_s_numbers(s_file_);
  }
  if (n_given) {
    if (!(std::isfinite(args.nose_coefficient) && args.nose_coefficient > 0))
      bad_option("--young-n", "a finite nose coefficient > 0",
                 fmt::format("{}", args.nose_coefficient));
    nose_coefficient_ = args.nose_coefficient;
  } else if (args.enabled()) {
    nose_coefficient_ = young_nose_coefficient(imitator.nose, imitator.diameter_m);
  }
}

std::optional<double> YoungComparison::s_number(const Soil& soil) const {
  if (s_override_) return s_override_;
  const double s = young_s_number_for(table_, soil.name);
  if (s > 0) return s;
  return std::nullopt;
}

std::optional<YoungEstimate> YoungComparison::estimate(const Soil& soil, double velocity_mps,
                                                       double angle_deg) const {
  const std::optional<double> s = s_number(soil);
  if (!s) return std::nullopt;
  YoungInputs in;
  in.s_number = *s;
  in.nose_coefficient = nose_coefficient_;
  in.mass_kg = mass_kg_;
  in.diameter_m = diameter_m_;
  return young_estimate(in, velocity_mps, angle_deg);
}

}  // namespace soilpen::cli
