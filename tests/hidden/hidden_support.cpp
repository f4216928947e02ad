// The shared helpers of the hidden-effect suites (hidden_support.hpp).
#include "hidden_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "reference_setup.hpp"

namespace soilpen::hidden {

ForwardSetup hidden_setup() {
  ForwardSetup setup = test::rigid_reference_setup();
  setup.trajectory.t_max_s = 1.0;
  return setup;
}

truth::Body truth_body(const ForwardSetup& setup) {
  truth::Body b;
  b.mass_kg = setup.imitator.mass_kg;
  b.diameter_m = setup.imitator.diameter_m;
  switch (setup.imitator.nose.shape) {
    case NoseShape::ogive:
      b.nose = truth::Nose::ogive;
      break;
    case NoseShape::hemisphere:
      b.nose = truth::Nose::hemisphere;
      break;
    default:
      throw std::invalid_argument("truth_body: the hidden suites use ogive or hemisphere noses");
  }
  b.crh = setup.imitator.nose.crh;
  b.friction = setup.imitator.friction_soil;
  return b;
}

truth::Soil truth_soil(const ForwardSetup& setup) {
  truth::Soil s;
  s.static_Pa = setup.law.static_Pa;
  s.inertial_B = setup.law.inertial_B;
  s.linear_Pa_s_per_m = setup.law.linear_Pa_s_per_m;
  s.density_kg_m3 = setup.law.density_kg_m3;
  return s;
}

truth::Options truth_options(const ForwardSetup& setup) {
  truth::Options o;
  o.stop_velocity_mps = setup.trajectory.stop_velocity_mps;
  o.gravity_mps2 = setup.trajectory.gravity_mps2;
  // Depths at rest are those of the drop tests, 2-38 mm: steps of 1e-5 m keep the truth's RK4
  // error below 1e-10 there (tests/truth/test_truth.cpp, AgreesWithPenetrationModelAtRest).
  if (o.stop_velocity_mps == 0) o.max_step_m = 1e-5;
  return o;
}

truth::Design field_batch() {
  return {{35, 45, 52, 57}, {45, 60, 80}, 8};
}
truth::Design wide_design() {
  return {{10, 30, 55, 80}, {30, 60, 90}, 8};
}
ShotDesign shot_design(const truth::Design& d) {
  return {d.velocities_mps, d.angles_deg, d.replicates};
}

DiagnosisData truth_data(const ForwardSetup& setup, const truth::Effects& effects,
                         const truth::Design& design, std::uint64_t seed, double moisture_max,
                         const DataNoise& noise) {
  const std::vector<truth::Row> rows =
      truth::generate(truth_body(setup), truth_soil(setup), effects, design,
                      {noise.relative, noise.absolute_m, seed}, moisture_max, truth_options(setup));
  DiagnosisData data;
  ObservationSet& set = data.observations;
  set.file = "(truth)";
  set.has_sigma = noise.with_sigma;
  if (moisture_max > 0) set.covariate_names.push_back("moisture");
  for (const truth::Row& r : rows) {
    Observation o;
    o.shot = r.shot;
    o.velocity_mps = r.velocity_mps;
    o.angle_deg = r.angle_deg;
    o.depth_m = r.depth_m;
    if (noise.with_sigma) o.sigma_m = r.sigma_m;
    if (moisture_max > 0) o.covariates["moisture"] = r.moisture;
    set.rows.push_back(o);
  }
  return data;
}

int Tally::count(const std::function<bool(const Answer&)>& accept) const {
  return static_cast<int>(std::count_if(seeds.begin(), seeds.end(), accept));
}

int Tally::baseline_lacks_fit() const {
  return count([](const Answer& a) { return !a.baseline_adequate; });
}

bool tied_with(const Answer& a, const std::string& name) {
  return a.cause == "ambiguous" && std::find(a.tied.begin(), a.tied.end(), name) != a.tied.end();
}

Tally tally(const std::string& cause, double truth_size, int first, const MakeData& make,
            const ForwardSetup& setup, const DiagnoseOptions& options) {
  Tally t;
  for (int seed = first; seed < first + kSeeds; ++seed) {
    const DiagnosisData data = make(setup, static_cast<std::uint64_t>(seed));
    const Diagnosis d = diagnose(setup, data, options);
    Answer a;
    a.seed = static_cast<std::uint64_t>(seed);
    a.cause = d.cause;
    a.tied = d.tied;
    a.closest = d.closest;
    a.baseline_adequate = d.baseline.adequate;
    a.noise_source = d.noise_model.source;
    t.answers += "\n  seed " + std::to_string(seed) + ": " + d.cause;
    if (d.cause == "ambiguous") {
      std::string tied;
      for (const std::string& n : d.tied) tied += (tied.empty() ? "" : ", ") + n;
      t.answers += " [" + tied + "]";
    }
    if (d.cause == "unexplained") t.answers += " (closest " + d.closest + ")";
    if (!d.baseline.adequate) t.answers += " {baseline lacks fit}";
    if (d.best >= 0) {
      const CandidateResult& best = d.candidates[static_cast<std::size_t>(d.best)];
      t.answers += " (best " + best.name + " " + best.size_name + " = " +
                   std::to_string(best.size) + " in [" + std::to_string(best.size_low) + ", " +
                   std::to_string(best.size_high) + "], dBIC vs baseline " +
                   std::to_string(d.baseline.bic - best.bic) + ")";
    }
    if (d.cause == cause && cause != "none") {
      ++t.named;
      const CandidateResult& best = d.candidates[static_cast<std::size_t>(d.best)];
      if (best.size_low <= truth_size && truth_size <= best.size_high) ++t.inside;
    } else if (d.cause == "none") {
      ++t.none;
    } else if (d.cause == "ambiguous") {
      ++t.ambiguous;
    } else if (d.cause == "unexplained") {
      ++t.unexplained;
    } else {
      ++t.wrong;
    }
    t.seeds.push_back(std::move(a));
  }
  std::printf(
      "[ tally    ] %s size %g seeds %d..%d: named %d inside %d none %d wrong %d unexplained %d "
      "ambiguous %d baseline-lacks-fit %d (noise %s)%s\n",
      cause.c_str(), truth_size, first, first + kSeeds - 1, t.named, t.inside, t.none, t.wrong,
      t.unexplained, t.ambiguous, t.baseline_lacks_fit(),
      t.seeds.empty() ? "" : t.seeds.front().noise_source.c_str(), t.answers.c_str());
  std::fflush(stdout);
  return t;
}

Tally from_truth(const std::string& cause, double size, const truth::Effects& effects,
                 const truth::Design& design, int first, double moisture_max,
                 const DataNoise& noise, const ForwardSetup& setup) {
  return tally(
      cause, size, first,
      [&](const ForwardSetup& s, std::uint64_t seed) {
        return truth_data(s, effects, design, seed, moisture_max, noise);
      },
      setup);
}

void expect_found(const Tally& t) {
  EXPECT_GE(t.named, 9) << t.answers;
  EXPECT_GE(t.inside, 8) << t.answers;
}

Calibration calibrate(const std::string& cause, double truth_size, const truth::Effects& effects,
                      const truth::Design& design, int first, int count,
                      const ForwardSetup& setup) {
  DiagnoseOptions options;
  options.candidates = {cause};
  options.discrepancy_map = false;
  Calibration c;
  std::vector<double> estimates;
  double sum_z = 0, sum_z2 = 0, sum_se = 0;
  std::string lines;
  for (int seed = first; seed < first + count; ++seed) {
    ++c.seeds;
    const DiagnosisData data =
        truth_data(setup, effects, design, static_cast<std::uint64_t>(seed), 0);
    const Diagnosis d = diagnose(setup, data, options);
    const auto r = std::find_if(d.candidates.begin(), d.candidates.end(),
                                [&](const CandidateResult& x) { return x.name == cause; });
    if (r == d.candidates.end() || !r->fitted) continue;
    const auto size = std::find_if(r->report.constants.begin(), r->report.constants.end(),
                                   [&](const FittedConstant& f) { return f.name == r->size_name; });
    if (size == r->report.constants.end() || !(size->standard_error > 0)) continue;
    ++c.fitted;
    const double z = (size->value - truth_size) / size->standard_error;
    if (size->ci_low <= truth_size && truth_size <= size->ci_high) ++c.inside;
    estimates.push_back(size->value);
    sum_z += z;
    sum_z2 += z * z;
    sum_se += size->standard_error;
    char line[160];
    std::snprintf(line, sizeof line, "\n  seed %d: %s = %.6g, se %.3g, z %+.2f", seed,
                  r->size_name.c_str(), size->value, size->standard_error, z);
    lines += line;
  }
  if (c.fitted > 0) {
    const double n = c.fitted;
    c.mean_z = sum_z / n;
    c.mean_z2 = sum_z2 / n;
    c.standard_error_mean = sum_se / n;
    for (const double e : estimates) c.estimate_mean += e / n;
    double ss = 0;
    for (const double e : estimates) ss += (e - c.estimate_mean) * (e - c.estimate_mean);
    c.estimate_sd = c.fitted > 1 ? std::sqrt(ss / (n - 1)) : 0;
  }
  std::printf(
      "[ calibr.  ] %s size %g seeds %d..%d: fitted %d inside %d mean z %+.3f mean z^2 %.3f "
      "estimates %.6g +- %.3g (sd), mean se %.3g%s\n",
      cause.c_str(), truth_size, first, first + count - 1, c.fitted, c.inside, c.mean_z, c.mean_z2,
      c.estimate_mean, c.estimate_sd, c.standard_error_mean, lines.c_str());
  std::fflush(stdout);
  return c;
}

truth::Effects overburden(double k) {
  return {.overburden_k = k};
}
truth::Effects rate(double c) {
  return {.rate_Pa_s_per_m = c};
}
truth::Effects layer(double h, double pa) {
  return {.layer_thickness_m = h, .layer_Pa = pa};
}
truth::Effects moisture(double c) {
  return {.moisture_Pa_per_unit = c};
}
truth::Effects datum(double m) {
  return {.datum_offset_m = m};
}
truth::Effects power15(double a) {
  return {.power15_Pa_per_m15 = a};
}
truth::Effects oblique_shortening(double s) {
  return {.oblique_shortening = s};
}
truth::Effects velocity_depth(double e) {
  return {.velocity_depth_Pa_s_per_m2 = e};
}

}  // namespace soilpen::hidden
