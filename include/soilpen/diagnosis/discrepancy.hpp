// What the model gets wrong (docs/physics.md, diagnosis): given measured depths (and, where there
// are any, time histories of some shots), fit the baseline (static and inertial constants R,
// B free), test its residuals against every covariate, fit each candidate extension - one
// small type per physical cause - and rank them by AICc, BIC and the leave-one-out error
// (hat-matrix approximation r_i / (1 - h_ii)). A cause is named only when it beats the
// baseline clearly (Delta BIC > 6 and a lower cross-validated error) and every rival
// clearly (Delta BIC > 4); when it beats the baseline but not a rival the answer is
// `ambiguous` with the tied causes; otherwise `none`. Criteria (Burnham & Anderson 2002,
// Model Selection and Multimodel Inference, 2nd ed.; Kass & Raftery 1995 for the BIC scale:
// Delta BIC > 6 "strong", > 10 "very strong"), with -2 ln L = chi2 at known noise levels
// (depth noise estimated from the baseline's residuals when the file gives no sigma_m):
//     AICc = chi2 + 2k + 2k(k+1)/(n-k-1),   BIC = chi2 + k ln n.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "soilpen/diagnosis/gp.hpp"
#include "soilpen/diagnosis/noise.hpp"
#include "soilpen/diagnosis/synthetic.hpp"
#include "soilpen/fitting/fit.hpp"
#include "soilpen/fitting/observations.hpp"

namespace soilpen {

/// The data of a diagnosis: the observations and the histories, each history linked to its
/// shot (by the shot id).
struct DiagnosisData {
  ObservationSet observations;
  std::vector<ShotHistory> histories;
  std::vector<std::size_t> history_shot;  ///< index into observations.rows per history
};

/// Links each history to the observation with its shot id. Throws InputError naming the
/// history file when its shot matches no observation (or several).
DiagnosisData link_histories(ObservationSet observations, std::vector<ShotHistory> histories);

/// The forward model of one shot after an extension: the law (R, B set by the fit, then
/// modified), a datum offset added to the depth, which trajectory model solves it and, for
/// the planar model, where the body's centre of mass sits.
struct ShotModel {
  ResistanceLaw law;
  double depth_offset_m = 0;
  bool planar = false;  ///< the planar (3-DOF) model instead of the straight path
  /// Planar model only: the centre of mass from the tip (m) in place of the imitator's own
  /// (empty: the imitator's). The pitch inertia follows planar.hpp's mass_properties: kept
  /// when the imitator file gives it, else derived about the moved centre of mass.
  std::optional<double> centre_of_mass_from_tip_m;
};

/// A candidate cause: a physical extension of the baseline with its own free constants.
/// New causes derive from this; the engine (diagnose) fits them all alike.
class Candidate {
 public:
  virtual ~Candidate() = default;
  virtual std::string name() const = 0;
  /// One line: the physics and the residual signature.
  virtual std::string physics() const = 0;
  /// The extension's own constants (beyond R and B), started at "no effect" (or, for a
  /// property of the body, at the imitator's own value). `setup` gives the base law and the
  /// body.
  virtual std::vector<FreeConstant> constants(const DiagnosisData& data,
                                              const ForwardSetup& setup) const = 0;
  /// Empty when the candidate can be fitted to these data, else the reason it cannot.
  virtual std::string not_applicable(const DiagnosisData& data) const;
  /// The extension applied to one shot, at the extension's constants `extra`.
  virtual void apply(const std::vector<double>& extra, const Observation& shot,
                     ShotModel& model) const = 0;
  /// Starting values of the extension's constants to try (several when the misfit is
  /// multimodal in them); the default is the single start of constants().
  virtual std::vector<std::vector<double>> starts(const DiagnosisData& data,
                                                  const ForwardSetup& setup) const;
  /// Index of the extension constant reported as the effect's size.
  virtual std::size_t size_index() const { return 0; }
  /// Empty when `values` can be hidden in generated data (generate_with_effect), else the
  /// reason. The default asks for one value per constant; a candidate with bounds set by
  /// the body checks them too.
  virtual std::string effect_error(const std::vector<double>& values,
                                   const ForwardSetup& setup) const;
};

/// The candidate causes by name: overburden, rate, surface_layer, moisture_cohesion,
/// datum_offset (and oblique_rotation when the planar model is built in).
const std::vector<std::string>& candidate_names();
/// Throws std::invalid_argument naming the known causes for an unknown name.
std::unique_ptr<Candidate> make_candidate(const std::string& name);

struct ResidualTrend {
  std::string covariate;
  double slope = 0;    ///< of the baseline's depth residual (observed - predicted) per unit
  double p_value = 1;  ///< two-sided, t test of slope = 0
  double p_holm = 1;   ///< Holm-corrected over the trends tested together
  int n = 0;
};

/// What a candidate that swaps in the planar model does to the depth: the vertical depth of
/// the extended model over the straight model's at the shallowest angle of the data and
/// their mean velocity, at the fitted constants; its 95 % interval by the delta method over
/// the fit's covariance.
struct DepthRatio {
  bool computed = false;
  double angle_deg = 0;
  double velocity_mps = 0;
  double value = 0;
  double low = 0;
  double high = 0;
};

struct CandidateResult {
  std::string name;
  bool fitted = false;
  std::string failure;  ///< why it was not fitted (not applicable, or a solver failure)
  int k = 0;            ///< free constants, R and B included
  double chi2 = 0;
  double aicc = 0;
  double bic = 0;
  double rmse_m = 0;     ///< of the depths
  double cv_rmse_m = 0;  ///< leave-one-out (hat-matrix) RMSE of the depths
  LeastSquaresReport report;
  std::string size_name;  ///< the effect's size: its constant's name, value and 95 % interval
  double size = 0;
  double size_low = 0;
  double size_high = 0;
  DepthRatio depth_ratio;  ///< candidates that swap in the planar model
  LackOfFit lack_of_fit;   ///< of the depths: F against pure error, or chi2 against sigma
  /// Trends of the standardised depth residuals (observed - predicted) / sigma against
  /// velocity, angle, predicted depth and every covariate that varies, Holm-corrected.
  std::vector<ResidualTrend> trends;
  std::vector<std::string> structure;  ///< covariates whose trend has p_holm < adequacy_p
  /// Passes the lack-of-fit test (or has none) and shows no trend (p_holm >= adequacy_p).
  bool adequate = false;
};

struct SuggestedShot {
  double velocity_mps = 0;
  double angle_deg = 0;
  std::string quantity;   ///< "depth" or "force_vs_depth history"
  double separation = 0;  ///< |difference of the rivals' predictions| / noise (rms per point)
  double expected_delta_bic = 0;  ///< of one such shot: separation^2 x points
};

struct DiagnoseOptions {
  std::vector<std::string> candidates = candidate_names();
  double baseline_margin_bic = 6;  ///< a cause must beat the baseline by more
  double rival_margin_bic = 6;     ///< and every rival by more
  /// A model is adequate when its lack-of-fit p and every Holm-corrected trend p are >= this.
  double adequacy_p = 0.01;
  /// The noise model sigma^2 = abs^2 + (rel depth)^2 when given (NaN: not given; one given
  /// alone holds the other at 0). Given, it takes precedence over the file's sigma_m.
  double noise_abs_m = std::numeric_limits<double>::quiet_NaN();
  double noise_rel = std::numeric_limits<double>::quiet_NaN();
  ReplicateTolerance replicate_tolerance;  ///< which rows are replicates of each other
  /// Degrees of freedom of pure error the replicate noise estimate needs; below, the noise
  /// comes from the baseline's residuals.
  int min_pure_error_dof = 4;
  bool discrepancy_map = true;  ///< fit the map (DiscrepancyMap)
  GpKernel map_kernel = GpKernel::matern52;
  int map_velocities = 13;  ///< grid points of the map over the data's velocity range
  int map_angles = 7;       ///< and angle range (1 when one angle)
  int baseline_global_evaluations = 80;
  int local_evaluations = 250;
  std::uint32_t seed = 20261216;
  bool suggest = false;  ///< also suggest shots when the answer is not ambiguous
  std::vector<double> suggest_velocities_mps{10, 20, 30, 40, 50, 60, 70, 80};
  std::vector<double> suggest_angles_deg{30, 45, 60, 75, 90};
  /// Throws std::invalid_argument naming the first wrong field and what it expects.
  void validate() const;
  bool valid() const;
};

/// What a flexible correction makes of the baseline's misfit (gp.hpp): a Gaussian process of
/// the baseline's standardised depth residuals z = (observed - predicted) / sigma over
/// (velocity, angle), noise sd 1 (the noise model's units), hyper-parameters by marginal
/// likelihood.
struct DiscrepancyMap {
  bool fitted = false;
  std::string note;  ///< why not fitted
  std::string kernel = "matern52";
  double signal_sd = 0;  ///< of the correction, in sigma units
  double length_velocity_mps = 0;
  double length_angle_deg = 0;  ///< 0 when every shot is at one angle
  double log_marginal_likelihood = 0;
  double misfit = 0;  ///< sum z^2 over the depths (the baseline's chi2 of the depths)
  /// 1 - sum(leave-one-out GP residual^2) / misfit, >= 0: the share of the misfit a flexible
  /// smooth correction explains out of sample.
  double explained_fraction = 0;
  std::string cause;  ///< the named cause, else the closest or best candidate
  /// (misfit - the cause's chi2 of the depths) / (misfit - sum loo^2): the cause's share of
  /// the explainable misfit (NaN without a cause or when explained_fraction < 0.05).
  double cause_share = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> grid_velocity_mps;
  std::vector<double> grid_angle_deg;
  std::vector<std::vector<double>> mean;  ///< [velocity][angle], GP mean of z
};

struct Diagnosis {
  /// A candidate's name, "none", "ambiguous" or "unexplained" (the baseline or the best
  /// candidate lacks fit and no adequate candidate is clearly best).
  std::string cause = "none";
  std::vector<std::string> tied;
  std::string reason;  ///< why, in one sentence with the numbers
  std::string decision_rule;
  CandidateResult baseline;
  std::vector<CandidateResult> candidates;
  int best = -1;  ///< index into candidates of the lowest BIC among the fitted, -1 if none
  std::vector<ResidualTrend> residual_trends;
  double depth_sigma_m = 0;  ///< the depth noise used (mean over the shots)
  bool depth_sigma_estimated = false;
  NoiseModel noise_model;  ///< where the depth noise came from
  /// When unexplained: the best candidate, its gain over the baseline and what its
  /// residuals still carry.
  std::string closest;
  double closest_delta_bic = 0;
  std::vector<std::string> structure;
  std::vector<std::string> notes;  ///< covariates skipped, the noise fallback
  DiscrepancyMap map;
  int n_depths = 0;
  int n_history_points = 0;
  // The gain of the named (or best, when ambiguous) cause over the baseline.
  double rmse_before_m = 0, rmse_after_m = 0;
  double cv_rmse_before_m = 0, cv_rmse_after_m = 0;
  double gain_rel = 0;
  std::vector<SuggestedShot> suggested;
};

/// Runs the diagnosis with the forward model of `setup` (its law's R and B are the start of
/// the baseline fit). Throws std::invalid_argument for invalid options or unknown
/// candidates, InputError for data too small for the baseline, NumericalError when the
/// baseline cannot be fitted; a candidate that cannot be fitted is reported with its reason.
Diagnosis diagnose(const ForwardSetup& setup, const DiagnosisData& data,
                   const DiagnoseOptions& options = {});

/// A parametric bootstrap of the choice: `runs` data sets simulated from the runner-up
/// model's fit (the lowest-BIC fitted model other than the winner's; the baseline counts)
/// with the diagnosis's noise model, each diagnosed again (seeded by `seed`).
struct Confirmation {
  int runs = 0;
  std::uint64_t seed = 0;
  std::string answer;     ///< the diagnosis's answer being checked
  std::string runner_up;  ///< the model simulated from ("none": the baseline)
  int same_answer = 0;    ///< runs that gave the same answer anyway
  /// same_answer / runs: how often this answer is given when the runner-up is true.
  double error_rate = 0;
  std::map<std::string, int> answers;  ///< every answer and its count
};

Confirmation confirm_choice(const ForwardSetup& setup, const DiagnosisData& data,
                            const Diagnosis& diagnosis, int runs, std::uint64_t seed,
                            const DiagnoseOptions& options = {});

/// The stop velocity an observations CSV states for its depths, in a comment line before
/// the header: `# stop_velocity_mps = 0` (0: depths at rest; data/observations/README.md).
/// Empty when it states none; InputError naming the line for a malformed or second value.
std::optional<double> stated_stop_velocity(const std::filesystem::path& path);

/// A hidden effect for generated data: a cause and its extension constants (for
/// oblique_rotation the centre of mass from the tip in m, or none: the imitator's own).
struct HiddenEffect {
  std::string cause = "none";
  std::vector<double> values;
};

struct HistoryDesign {
  bool enabled = false;
  HistoryKind kind = HistoryKind::force_vs_depth;
  int points = 40;               ///< per history, evenly spread over the penetration
  double noise_relative = 0.03;  ///< of the history's peak, per point
  /// Throws std::invalid_argument naming the first wrong field (checked only when enabled).
  void validate() const;
};

/// Observations (and, if asked, one history for the first replicate of every condition)
/// from the model with the effect hidden, with seeded noise. A `moisture` covariate,
/// uniform in [0, moisture_max] from the same seed, is added when moisture_max > 0.
DiagnosisData generate_with_effect(const ForwardSetup& setup, const ShotDesign& design,
                                   const DepthNoise& noise, const HiddenEffect& effect,
                                   const HistoryDesign& histories = {}, double moisture_max = 0);

/// A planned campaign for the power analysis: shots, noise, histories, a moisture spread.
struct CampaignDesign {
  ShotDesign shots;
  DepthNoise noise;
  HistoryDesign histories;
  double moisture_max = 0;
  /// Throws std::invalid_argument naming the first wrong field and what it expects.
  void validate() const;
  bool valid() const;
};

struct PowerResult {
  std::string cause;
  std::string size_name;      ///< what the sizes measure (see power_size_name)
  std::vector<double> sizes;  ///< the sizes tried, increasing, up to the first detected one
  std::vector<int> named;     ///< per size: repeats in which the cause was named
  std::vector<int> tried;     ///< per size: repeats run (fewer once the verdict is settled)
  int repeats = 0;
  int needed = 0;  ///< hits out of `repeats` that count as detected: 9 of 10, rounded up
  /// The smallest size named in at least `needed` of `repeats`; NaN when none of the sizes
  /// tried is.
  double smallest_detected = 0;
};

/// Called after each repeat: the cause, the size, the repeats run at that size, the answer.
using PowerProgress =
    std::function<void(const std::string& cause, double size, int tried, const std::string&)>;

/// For each cause, over its default sizes in increasing order: data generated on the design
/// with the effect at that size (seeds design.noise.seed + 0, 1, ... per repeat), diagnosed
/// with `options`' candidates; a size counts as detected when the right cause is named in
/// 9 of 10 repeats (scaled to `repeats`). A size stops as soon as its verdict is settled and
/// the scan stops at the first detected size: detection is taken to grow with the size
/// (the effect's signal does), so the larger sizes are not run.
std::vector<PowerResult> power_analysis(const ForwardSetup& setup, const CampaignDesign& design,
                                        const std::vector<std::string>& causes, int repeats,
                                        const DiagnoseOptions& options,
                                        const PowerProgress& progress = {});

/// What a cause's power sizes measure: its size constant, or for surface_layer the layer's
/// extra strength at a thickness held at 0.05 m.
std::string power_size_name(const std::string& cause);

/// The default sizes tried per cause and the extension values for a size (e.g. the
/// surface layer's thickness is held at 0.05 m while its strength varies). The oblique
/// rotation's one size is the centre of mass of `setup`'s imitator (planar.hpp).
std::vector<double> default_power_sizes(const std::string& cause, const ForwardSetup& setup);
HiddenEffect effect_of_size(const std::string& cause, double size);

/// Reads a planned campaign for the power analysis (data/designs/README.md): velocities_mps,
/// angles_deg, replicates, depth_noise_rel and/or depth_noise_abs_mm (> 0 together),
/// optional moisture_max and seed, and an optional [history] table (quantity, points,
/// noise_rel) for one history of the first shot of every condition.
CampaignDesign read_campaign_design(const std::filesystem::path& path);

}  // namespace soilpen
