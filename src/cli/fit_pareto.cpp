// `soilpen fit cap --pareto`: the Pareto front of the study's results S1-S6 over the cap's
// free constants under the handling constraint (cap_pareto.hpp), as text or JSON, and as a
// JSON file when --out is given.
#include <fmt/format.h>

#include <map>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>

#include "common.hpp"
#include "fit.hpp"
#include "soilpen/fitting/cap_pareto.hpp"
#include "soilpen/io/io.hpp"
#include "soilpen/soil/soil.hpp"
#include "soilpen/soil/soil_law.hpp"

namespace soilpen::cli {

namespace {

using json = nlohmann::ordered_json;

constexpr std::size_t kTextRows = 25;  // the text lists the first points; --out has them all

json point_json(const CapParetoPoint& p, const CapParetoFront& front) {
  json values = json::object();
  for (std::size_t j = 0; j < front.free_names.size(); ++j)
    values[front.free_names[j]] = p.values[j];
  return json{{"met", p.met()},
              {"met_ids", p.met_ids()},
              {"violation", p.violation},
              {"total_violation", p.total()},
              {"crush_onset_mps", p.crush_onset_mps},
              {"threshold_J", p.cap.initiation_threshold_J()},
              {"free_constants", std::move(values)}};
}

}  // namespace

void run_fit_cap_pareto(const FitCapArgs& args, const std::string& soil_file,
                        const std::string& imitator_file, std::ostream& out) {
  if (!args.out_file.empty()) {
    check_output_file("--out", args.out_file);
    refuse_overwriting_inputs({{"--out", args.out_file}},
                              {{"--soil", soil_file}, {"--imitator", imitator_file}});
  }
  CapParetoOptions options;
  options.calibration = args.options;
  options.seed = args.options.seed;
  options.samples = args.pareto_samples;
  options.refinements = args.pareto_refinements;
  options.local_evaluations = args.pareto_local_evaluations;
  validate_as_options(options, "CapParetoOptions",
                      {{"samples", "--pareto-samples"},
                       {"refinements", "--pareto-refinements"},
                       {"local_evaluations", "--pareto-local-evals"}});
  const Soil soil = read_soil(soil_file);
  const Imitator imitator = read_imitator(imitator_file);
  if (!imitator.cap) {
    throw InputError(imitator_file, 0, "cap",
                     "a [cap] table (fit cap --pareto searches the imitator's detonator cap)");
  }
  const ResistanceLaw law = derive_soil_law(soil).law;
  const CapParetoFront front = cap_pareto_front(imitator, law, options);

  // The combinations of results met on the front, each with its points and least total miss.
  std::map<std::string, std::pair<int, double>> patterns;
  for (const CapParetoPoint& p : front.points) {
    auto [it, fresh] = patterns.try_emplace(p.met_ids(), 0, p.total());
    ++it->second.first;
    it->second.second = std::min(it->second.second, p.total());
  }
  json points = json::array();
  for (const CapParetoPoint& p : front.points) points.push_back(point_json(p, front));
  json combos = json::array();
  for (const auto& [ids, count] : patterns)
    combos.push_back(
        json{{"met_ids", ids}, {"points", count.first}, {"least_total", count.second}});
  json s6_cuts_mm = json::array();
  for (double cut : options.calibration.checks.weakened_extra_cuts_m())
    s6_cuts_mm.push_back(cut * 1e3);
  const json result{
      {"kind", "cap_pareto_front"},
      {"command", args.command_line},
      {"inputs", json{{"soil", input_json(soil_file)}, {"imitator", input_json(imitator_file)}}},
      {"criterion", to_string(imitator.cap->criterion)},
      {"search", json{{"seed", options.seed},
                      {"samples", options.samples},
                      {"refinements", options.refinements},
                      {"local_evaluations", options.local_evaluations},
                      {"evaluations", front.evaluations},
                      {"feasible", front.feasible},
                      {"s6_extra_cuts_mm", s6_cuts_mm}}},
      {"handling",
       json{{"no_crush_speed_mps", options.calibration.handling.no_crush_speed_mps},
            {"initiation_limit_mps", options.calibration.handling.initiation_limit_mps}}},
      {"free_names", front.free_names},
      {"lower", front.lower},
      {"upper", front.upper},
      {"best_met", front.best_met()},
      {"all_six_met", front.best_met() == 6},
      {"combinations", std::move(combos)},
      {"points", std::move(points)}};
  require_finite(result, "");
  if (!args.out_file.empty()) write_file_atomically(args.out_file, result.dump(2) + "\n");
  if (args.format == Format::json) {
    out << result.dump(2) << "\n";
    return;
  }
  out << fmt::format(
      "soilpen fit cap --pareto: the front of the S1-S6 misses for the cap of {} ({})\n",
      imitator_file, to_string(imitator.cap->criterion));
  out << fmt::format("  soil {}: R = {:.6g} Pa, B = {:.6g}, C = {:.6g} Pa s/m\n", soil_file,
                     law.static_Pa, law.inertial_B, law.linear_Pa_s_per_m);
  out << fmt::format(
      "  search     Latin hypercube of {} (seed {}), {} LN_BOBYQA refinements of <= {}: {} "
      "caps, {} meet the handling constraint (no crush at {:.4g} m/s, no initiation below "
      "{:.4g} m/s)\n",
      options.samples, options.seed, options.refinements, options.local_evaluations,
      front.evaluations, front.feasible, options.calibration.handling.no_crush_speed_mps,
      options.calibration.handling.initiation_limit_mps);
  out << fmt::format("  front      {} non-dominated caps; at most {} of 6 met together{}\n",
                     front.points.size(), front.best_met(),
                     front.best_met() == 6 ? "" : " (no cap found meets all six)");
  out << "\ncombinations met on the front\n";
  for (const auto& [ids, count] : patterns)
    out << fmt::format("  {:<22}  {:>5} caps, least total miss {:.4g}\n", ids, count.first,
                       count.second);
  out << fmt::format(
      "\nfront (first {} of {}), violations\n  {:>3}  {:>8} {:>8} {:>8} {:>8} "
      "{:>8} {:>8}  {:>8}  {:>7}\n",
      std::min(kTextRows, front.points.size()), front.points.size(), "met", "S1", "S2", "S3", "S4",
      "S5", "S6", "total", "onset");
  for (std::size_t i = 0; i < front.points.size() && i < kTextRows; ++i) {
    const CapParetoPoint& p = front.points[i];
    out << fmt::format(
        "  {:>3}  {:>8.3g} {:>8.3g} {:>8.3g} {:>8.3g} {:>8.3g} {:>8.3g}  {:>8.4g}  "
        "{:>7.4g}\n",
        p.met(), p.violation[0], p.violation[1], p.violation[2], p.violation[3], p.violation[4],
        p.violation[5], p.total(), p.crush_onset_mps);
  }
  if (!args.out_file.empty()) out << fmt::format("\nfront: {}\n", args.out_file);
}

}  // namespace soilpen::cli
