// What the hidden-effect suites of `diagnose` (tests/hidden/test_hidden_*.cpp) share: the
// forward setups, the truth's body and soil from a setup's numbers, the designs, data drawn
// from the independent truth (tests/truth/truth.hpp), the effect builders and the tally of
// the answers over a run of seeds.
//
// Seeds: each test runs seeds 7001..7010 (kTestSeeds); its effect size or design was chosen
// by a power run on the disjoint seeds 1001..1010 (kPowerSeeds, the DISABLED_ power tests).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "soilpen/diagnosis/discrepancy.hpp"
#include "truth.hpp"

namespace soilpen::hidden {

constexpr int kSeeds = 10;
constexpr int kTestSeeds = 7001;
constexpr int kPowerSeeds = 1001;
constexpr double kNoise = 0.03;

/// The reference setup (tests/support/reference_setup.hpp) with t_max = 1 s, so that every
/// run (model and truth) ends at the stop velocity, not at the time bound.
ForwardSetup hidden_setup();

/// The truth's body and soil from the setup's numbers (only the numbers: the truth has its
/// own physics). The body's nose must be an ogive or a hemisphere.
truth::Body truth_body(const ForwardSetup& setup);
truth::Soil truth_soil(const ForwardSetup& setup);
/// The truth's run options: the setup's stop velocity and gravity.
truth::Options truth_options(const ForwardSetup& setup);

/// The trainer's field batch (docs/physics.md, diagnosis): 35-57 m/s x 45, 60, 80 deg x 8 = 96.
truth::Design field_batch();
/// A wide design spanning 10-80 m/s and 30-90 deg: 4 x 3 conditions x 8 shots = 96.
truth::Design wide_design();
ShotDesign shot_design(const truth::Design& d);

/// The noise of generated data: observed = depth (1 + relative z1) + absolute z2; the file
/// carries the sigma_m column when with_sigma (otherwise the diagnosis estimates the noise).
struct DataNoise {
  double relative = kNoise;
  double absolute_m = 0;
  bool with_sigma = true;
};

/// Observations from the truth with `effects` hidden, on `design`, seeded; a moisture
/// covariate uniform in [0, moisture_max) when moisture_max > 0.
DiagnosisData truth_data(const ForwardSetup& setup, const truth::Effects& effects,
                         const truth::Design& design, std::uint64_t seed, double moisture_max,
                         const DataNoise& noise = {});

/// One seed's answer.
struct Answer {
  std::uint64_t seed = 0;
  std::string cause;              ///< the diagnosis's answer
  std::vector<std::string> tied;  ///< when ambiguous
  std::string closest;            ///< when unexplained
  bool baseline_adequate = true;  ///< the baseline passes lack of fit and trend tests
  std::string noise_source;       ///< NoiseModel::source
};

struct Tally {
  int named = 0;   ///< the right cause named (never counted for cause "none")
  int inside = 0;  ///< ... with the true size inside its 95 % interval
  int wrong = 0;   ///< a candidate other than the right one named
  int none = 0;
  int unexplained = 0;
  int ambiguous = 0;
  std::vector<Answer> seeds;
  std::string answers;  ///< per seed: the answer, and the best candidate's size and interval
  /// Seeds whose answer satisfies `accept`.
  int count(const std::function<bool(const Answer&)>& accept) const;
  /// Seeds whose baseline lacks fit (is not adequate): the effect was detectable.
  int baseline_lacks_fit() const;
};

/// Whether `name` is among the tied causes of an ambiguous answer.
bool tied_with(const Answer& a, const std::string& name);

using MakeData = std::function<DiagnosisData(const ForwardSetup&, std::uint64_t seed)>;

/// Diagnoses the data of `make(setup, seed)` for seeds first..first+9 and prints the tally;
/// `cause` is the right answer ("none" for clean data) and `truth_size` the effect's size in
/// the candidate's constant.
Tally tally(const std::string& cause, double truth_size, int first, const MakeData& make,
            const ForwardSetup& setup = hidden_setup(), const DiagnoseOptions& options = {});

/// tally() of truth_data.
Tally from_truth(const std::string& cause, double size, const truth::Effects& effects,
                 const truth::Design& design, int first, double moisture_max = 0,
                 const DataNoise& noise = {}, const ForwardSetup& setup = hidden_setup());

/// The right cause named in >= 9 of 10 seeds, the true size inside its interval in >= 8.
void expect_found(const Tally& t);

/// The calibration of a candidate's reported 95 % interval over many seeds: the candidate
/// alone is fitted (no discrepancy map), and each seed's standardised error
/// z = (estimate - truth) / standard error is kept. For a calibrated interval z is close to
/// standard normal: its mean near 0 (no bias), its mean square near 1 (the standard error is
/// the spread's), and the truth inside the interval in about 95 % of the seeds.
struct Calibration {
  int seeds = 0;
  int fitted = 0;  ///< seeds where the candidate was fitted with a standard error
  int inside = 0;  ///< ... with the true size inside its 95 % interval
  double mean_z = 0;
  double mean_z2 = 0;
  double estimate_mean = 0;
  double estimate_sd = 0;
  double standard_error_mean = 0;
};
/// The calibration of `cause`'s size on truth data with `effects` hidden, seeds
/// first..first+count-1; prints each seed's estimate, standard error and z.
Calibration calibrate(const std::string& cause, double truth_size, const truth::Effects& effects,
                      const truth::Design& design, int first, int count,
                      const ForwardSetup& setup = hidden_setup());
truth::Effects overburden(double k);
truth::Effects rate(double c);
truth::Effects layer(double h, double pa);
truth::Effects moisture(double c);
truth::Effects datum(double m);
// The forms no candidate has (truth.hpp).
truth::Effects power15(double a);
truth::Effects oblique_shortening(double s);
truth::Effects velocity_depth(double e);

}  // namespace soilpen::hidden
