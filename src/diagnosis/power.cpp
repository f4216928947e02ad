// Generated data with a hidden effect, and the power analysis of a planned campaign
// (discrepancy.hpp): the smallest effect a design detects.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <stdexcept>

#include "engine.hpp"
#include "numerics/option_check.hpp"
#include "soilpen/diagnosis/discrepancy.hpp"
#include "soilpen/penetration/planar.hpp"

namespace soilpen {

using diagnosis_detail::history_values;
using diagnosis_detail::solve_shot;

// ---- Generator --------------------------------------------------------------------------

DiagnosisData generate_with_effect(const ForwardSetup& setup, const ShotDesign& design,
                                   const DepthNoise& noise, const HiddenEffect& effect,
                                   const HistoryDesign& histories, double moisture_max) {
  design.validate();
  noise.validate();
  histories.validate();
  std::unique_ptr<Candidate> candidate;
  if (effect.cause != "none") {
    candidate = make_candidate(effect.cause);
    const std::string error = candidate->effect_error(effect.values, setup);
    if (!error.empty()) throw std::invalid_argument(error);
  }
  if (effect.cause == "moisture_cohesion" && !(moisture_max > 0)) {
    throw std::invalid_argument("hidden effect 'moisture_cohesion' needs moisture_max > 0");
  }
  NormalStream normal(noise.seed);
  DiagnosisData data;
  ObservationSet& set = data.observations;
  set.file = "(generated)";
  set.has_sigma = noise.relative > 0 || noise.absolute_m > 0;
  if (moisture_max > 0) set.covariate_names.push_back("moisture");
  for (const double v : design.velocities_mps) {
    for (const double angle : design.angles_deg) {
      for (int k = 0; k < design.replicates; ++k) {
        Observation o;
        o.velocity_mps = v;
        o.angle_deg = angle;
        o.shot = fmt::format("v{}_a{}_{}", v, angle, k + 1);
        if (moisture_max > 0) o.covariates["moisture"] = moisture_max * normal.uniform();
        ShotModel model;
        model.law = setup.law;
        if (candidate) candidate->apply(effect.values, o, model);
        const bool with_history = histories.enabled && k == 0;
        TrajectoryOptions options = setup.trajectory;
        options.record_history = with_history;
        const TrajectoryResult r = solve_shot(setup.imitator, model, {v, angle}, options);
        const double depth = r.depth_m + model.depth_offset_m;
        o.depth_m = depth * (1 + noise.relative * normal.next()) + noise.absolute_m * normal.next();
        if (!(o.depth_m > 0)) {
          throw std::invalid_argument(
              fmt::format("generated depth {} m <= 0 at {} m/s, {} deg", o.depth_m, v, angle));
        }
        if (set.has_sigma) o.sigma_m = noise.sigma_m(depth);
        if (with_history) {
          ShotHistory h;
          h.file = "(generated)";
          h.shot = o.shot;
          h.kind = histories.kind;
          // The abscissae: evenly over the motion (depth or time), inside its span.
          const double end = histories.kind == HistoryKind::force_vs_depth ? r.depth_m : r.time_s;
          for (int p = 1; p <= histories.points; ++p)
            h.x.push_back(end * (p - 0.5) / histories.points);
          ShotHistory exact = h;
          const std::vector<double> y = history_values(r, exact);
          const double peak = std::abs(*std::max_element(
              y.begin(), y.end(), [](double a, double b) { return std::abs(a) < std::abs(b); }));
          const double sigma = std::max(histories.noise_relative * peak, 1e-12);
          for (const double yi : y) {
            h.y.push_back(yi + sigma * normal.next());
            h.sigma.push_back(sigma);
          }
          data.history_shot.push_back(set.rows.size());
          data.histories.push_back(std::move(h));
        }
        set.rows.push_back(std::move(o));
      }
    }
  }
  return data;
}

// ---- Power ------------------------------------------------------------------------------

void HistoryDesign::validate() const {
  if (!enabled) return;
  if (points < 3)
    throw std::invalid_argument(fmt::format("HistoryDesign.points: expected >= 3, got {}", points));
  if (!(noise_relative > 0))
    throw std::invalid_argument(
        fmt::format("HistoryDesign.noise_relative: expected > 0, got {}", noise_relative));
}

void CampaignDesign::validate() const {
  shots.validate();
  noise.validate();
  if (!(moisture_max >= 0))
    throw std::invalid_argument(
        fmt::format("CampaignDesign.moisture_max: expected >= 0, got {}", moisture_max));
  histories.validate();
}

bool CampaignDesign::valid() const {
  return detail::valid_options(*this);
}

std::vector<double> default_power_sizes(const std::string& cause, const ForwardSetup& setup) {
  if (cause == "overburden") return {10, 30, 100, 300, 1000};
  if (cause == "rate") return {5e3, 1e4, 2e4, 5e4, 1e5};
  if (cause == "surface_layer") return {2e4, 5e4, 1e5, 2e5, 5e5};
  if (cause == "moisture_cohesion") return {1e5, 3e5, 1e6, 3e6};
  if (cause == "datum_offset") return {0.002, 0.005, 0.01, 0.02, 0.05};
  // The body's own centre of mass only: the planar model as the imitator file describes it.
  // The scan below takes detection to grow with the size; a position of G has no such
  // known order, so it is not scanned.
  if (cause == "oblique_rotation")
    return {mass_properties(setup.imitator).centre_of_mass_from_tip_m};
  throw std::invalid_argument(fmt::format("no power sizes for cause '{}'", cause));
}

HiddenEffect effect_of_size(const std::string& cause, double size) {
  if (cause == "surface_layer") return {cause, {0.05, size}};
  make_candidate(cause);  // the name is checked
  return {cause, {size}};
}

std::string power_size_name(const std::string& cause) {
  if (cause == "surface_layer") return "layer_Pa (h_m = 0.05)";
  const std::unique_ptr<Candidate> candidate = make_candidate(cause);
  const std::vector<FreeConstant> constants = candidate->constants(DiagnosisData{}, {});
  return constants[candidate->size_index()].name;
}

std::vector<PowerResult> power_analysis(const ForwardSetup& setup, const CampaignDesign& design,
                                        const std::vector<std::string>& causes, int repeats,
                                        const DiagnoseOptions& options,
                                        const PowerProgress& progress) {
  design.validate();
  if (repeats < 1) throw std::invalid_argument("power analysis: repeats >= 1");
  std::vector<PowerResult> out;
  const int needed = (9 * repeats + 9) / 10;  // 9 of 10, rounded up
  for (const std::string& cause : causes) {
    PowerResult r;
    r.cause = cause;
    r.repeats = repeats;
    r.needed = needed;
    r.size_name = power_size_name(cause);
    r.smallest_detected = std::numeric_limits<double>::quiet_NaN();
    const double moisture =
        cause == "moisture_cohesion" && design.moisture_max <= 0 ? 0.2 : design.moisture_max;
    for (const double size : default_power_sizes(cause, setup)) {
      int named = 0, tried = 0;
      // Stop a size as soon as its verdict is settled: `needed` hits reached, or too many
      // misses to reach them.
      while (tried < repeats && named < needed && tried - named <= repeats - needed) {
        DepthNoise noise = design.noise;
        noise.seed = design.noise.seed + static_cast<std::uint64_t>(tried);
        const DiagnosisData data = generate_with_effect(
            setup, design.shots, noise, effect_of_size(cause, size), design.histories, moisture);
        const std::string answer = diagnose(setup, data, options).cause;
        if (answer == cause) ++named;
        ++tried;
        if (progress) progress(cause, size, tried, answer);
      }
      r.sizes.push_back(size);
      r.named.push_back(named);
      r.tried.push_back(tried);
      if (named >= needed) {
        r.smallest_detected = size;
        break;  // larger sizes are taken as detected too: the signal grows with the size
      }
    }
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace soilpen
