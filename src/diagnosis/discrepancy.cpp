#include "soilpen/diagnosis/discrepancy.hpp"

#include <fmt/format.h>
#include <gsl/gsl_cdf.h>
#include <gsl/gsl_fit.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <numbers>
#include <numeric>
#include <stdexcept>
#include <thread>
#include <tuple>

#include "numerics/sampling.hpp"
#include "soilpen/errors.hpp"
#include "soilpen/penetration/planar.hpp"

namespace soilpen {

// ---- Candidates --------------------------------------------------------------------------

std::string Candidate::not_applicable(const DiagnosisData&) const {
  return {};
}

std::vector<std::vector<double>> Candidate::starts(const DiagnosisData& data,
                                                   const ResistanceLaw& base) const {
  std::vector<double> start;
  for (const FreeConstant& c : constants(data, base)) start.push_back(c.initial);
  return {start};
}

namespace {

constexpr double kGravity = 9.80665;

double max_depth(const DiagnosisData& data) {
  double m = 0;
  for (const Observation& o : data.observations.rows) m = std::max(m, o.depth_m);
  return m;
}

/// rate: a velocity-linear resistance C vn added to the law (strain-rate effects).
class RateCandidate final : public Candidate {
 public:
  std::string name() const override { return "rate"; }
  std::string physics() const override {
    return "velocity-linear (strain-rate) resistance C vn; signature: a trend with velocity";
  }
  std::vector<FreeConstant> constants(const DiagnosisData&,
                                      const ResistanceLaw& base) const override {
    // C may also be below the base law's value (down to 0 in all).
    return {{"C_Pa_s_per_m", 0.0, -base.linear_Pa_s_per_m, 1e6, 1e4}};
  }
  void apply(const std::vector<double>& extra, const Observation&, ShotModel& m) const override {
    m.law.linear_Pa_s_per_m += extra[0];
  }
};

/// moisture_cohesion: wet soil gains cohesion, R + c moisture.
class MoistureCandidate final : public Candidate {
 public:
  std::string name() const override { return "moisture_cohesion"; }
  std::string physics() const override {
    return "static strength grows with the moisture covariate, R + c moisture; signature: "
           "residuals correlate with moisture";
  }
  std::vector<FreeConstant> constants(const DiagnosisData&, const ResistanceLaw&) const override {
    return {{"c_Pa_per_moisture", 0.0, 0.0, 5e7, 1e5}};
  }
  std::string not_applicable(const DiagnosisData& data) const override {
    const auto& names = data.observations.covariate_names;
    if (std::find(names.begin(), names.end(), "moisture") == names.end())
      return "the observations have no 'moisture' column";
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const Observation& o : data.observations.rows) {
      lo = std::min(lo, o.covariates.at("moisture"));
      hi = std::max(hi, o.covariates.at("moisture"));
    }
    if (!(hi > lo)) return "the 'moisture' column is the same for every shot";
    return {};
  }
  void apply(const std::vector<double>& extra, const Observation& shot,
             ShotModel& m) const override {
    // R stays >= 0: a negative total static strength is not a resistance.
    m.law.static_Pa = std::max(0.0, m.law.static_Pa + extra[0] * shot.covariates.at("moisture"));
  }
};

/// datum_offset: depths measured from a shifted datum (e.g. to the tail): depth + d.
class DatumCandidate final : public Candidate {
 public:
  std::string name() const override { return "datum_offset"; }
  std::string physics() const override {
    return "depths read from a shifted datum, depth + d; signature: a constant offset";
  }
  std::vector<FreeConstant> constants(const DiagnosisData& data,
                                      const ResistanceLaw&) const override {
    const double span = std::max(0.05, max_depth(data));
    return {{"d_m", 0.0, -span, span, 0.01}};
  }
  void apply(const std::vector<double>& extra, const Observation&, ShotModel& m) const override {
    m.depth_offset_m += extra[0];
  }
};

/// overburden: static strength grows with depth, R(z) = R + k rho g z (z the depth of each
/// surface element; confinement by the soil's own weight).
class OverburdenCandidate final : public Candidate {
 public:
  std::string name() const override { return "overburden"; }
  std::string physics() const override {
    return "static strength grows with depth, R + k rho g z; signature: deep shots "
           "over-predicted";
  }
  std::vector<FreeConstant> constants(const DiagnosisData&, const ResistanceLaw&) const override {
    return {{"k", 0.0, 0.0, 5000.0, 10.0}};
  }
  void apply(const std::vector<double>& extra, const Observation&, ShotModel& m) const override {
    m.law.static_gradient_Pa_per_m += extra[0] * m.law.density_kg_m3 * kGravity;
  }
};

/// surface_layer: a top layer (crust, root mat) of thickness h with its own extra static
/// strength.
class SurfaceLayerCandidate final : public Candidate {
 public:
  std::string name() const override { return "surface_layer"; }
  std::string physics() const override {
    return "a top layer of thickness h with extra static strength; signature: an offset, "
           "largest at low velocity";
  }
  std::vector<FreeConstant> constants(const DiagnosisData& data,
                                      const ResistanceLaw&) const override {
    const double depth = std::max(0.05, max_depth(data));
    return {{"h_m", 0.25 * depth, 0.002, depth, 0.01}, {"layer_Pa", 0.0, 0.0, 2e7, 1e5}};
  }
  std::vector<std::vector<double>> starts(const DiagnosisData& data,
                                          const ResistanceLaw&) const override {
    const double depth = std::max(0.05, max_depth(data));
    return {{0.1 * depth, 0.0}, {0.3 * depth, 0.0}, {0.6 * depth, 0.0}};
  }
  void apply(const std::vector<double>& extra, const Observation&, ShotModel& m) const override {
    m.law.layer_thickness_m = extra[0];
    m.law.layer_static_Pa = extra[1];
  }
  std::size_t size_index() const override { return 0; }
};

/// oblique_rotation: the body pitches at oblique entry - the planar (3-DOF) model instead
/// of the straight path, with the same R and B (no constants of its own).
class ObliqueRotationCandidate final : public Candidate {
 public:
  std::string name() const override { return "oblique_rotation"; }
  std::string physics() const override {
    return "the body pitches at oblique entry (planar model); signature: a trend with angle, "
           "shallow angles over-predicted";
  }
  std::vector<FreeConstant> constants(const DiagnosisData&, const ResistanceLaw&) const override {
    return {};
  }
  std::string not_applicable(const DiagnosisData& data) const override {
    const auto& rows = data.observations.rows;
    for (const Observation& o : rows) {
      if (o.angle_deg != rows.front().angle_deg) return {};
    }
    return fmt::format(
        "every shot is at {} deg: the planar and the straight model then differ only by a "
        "factor the fitted R and B absorb (shots at two or more angles are needed)",
        rows.empty() ? 0.0 : rows.front().angle_deg);
  }
  void apply(const std::vector<double>&, const Observation&, ShotModel& m) const override {
    m.planar = true;
  }
};

}  // namespace

const std::vector<std::string>& candidate_names() {
  static const std::vector<std::string> names{"overburden",        "rate",
                                              "oblique_rotation",  "surface_layer",
                                              "moisture_cohesion", "datum_offset"};
  return names;
}

std::unique_ptr<Candidate> make_candidate(const std::string& name) {
  if (name == "rate") return std::make_unique<RateCandidate>();
  if (name == "moisture_cohesion") return std::make_unique<MoistureCandidate>();
  if (name == "datum_offset") return std::make_unique<DatumCandidate>();
  if (name == "overburden") return std::make_unique<OverburdenCandidate>();
  if (name == "surface_layer") return std::make_unique<SurfaceLayerCandidate>();
  if (name == "oblique_rotation") return std::make_unique<ObliqueRotationCandidate>();
  std::string known;
  for (const auto& n : candidate_names()) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument(
      fmt::format("unknown candidate cause '{}': expected one of {}", name, known));
}

// ---- Data --------------------------------------------------------------------------------

DiagnosisData link_histories(ObservationSet observations, std::vector<ShotHistory> histories) {
  DiagnosisData data;
  for (const ShotHistory& h : histories) {
    std::vector<std::size_t> matches;
    for (std::size_t i = 0; i < observations.rows.size(); ++i) {
      if (observations.rows[i].shot == h.shot) matches.push_back(i);
    }
    if (matches.size() != 1) {
      throw InputError(h.file, 0, "shot",
                       fmt::format("a shot id found exactly once in the observations ({}), "
                                   "got '{}' {} times",
                                   observations.file, h.shot, matches.size()));
    }
    data.history_shot.push_back(matches.front());
  }
  data.observations = std::move(observations);
  data.histories = std::move(histories);
  return data;
}

bool DiagnoseOptions::valid() const {
  return baseline_margin_bic > 0 && rival_margin_bic > 0 && baseline_global_evaluations > 0 &&
         local_evaluations > 0 && !suggest_velocities_mps.empty() && !suggest_angles_deg.empty();
}

// ---- The engine -------------------------------------------------------------------------

namespace {

/// The model's values of a history quantity at the history's abscissae.
std::vector<double> history_values(const TrajectoryResult& r, const ShotHistory& h) {
  std::vector<double> x, y;
  for (const TrajectorySample& s : r.history) {
    switch (h.kind) {
      case HistoryKind::force_vs_depth:
        x.push_back(s.depth_m);
        y.push_back(s.force_filtered_N);
        break;
      case HistoryKind::velocity_vs_time:
        x.push_back(s.t_s);
        y.push_back(s.velocity_mps);
        break;
      case HistoryKind::deceleration_vs_time:
        x.push_back(s.t_s);
        y.push_back(-s.acceleration_mps2);
        break;
    }
  }
  // Depth is non-decreasing; drop repeated abscissae so the interpolation is defined.
  std::vector<double> xs, ys;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!xs.empty() && !(x[i] > xs.back())) continue;
    xs.push_back(x[i]);
    ys.push_back(y[i]);
  }
  std::vector<double> out;
  for (const double q : h.x) out.push_back(detail::interpolate_clamped(xs, ys, q));
  return out;
}

/// One shot under a shot model: the straight path (PenetrationModel) or the planar model,
/// whose history is mapped onto the trajectory's samples (force: the magnitude of the soil
/// load, unfiltered; deceleration: that over the mass).
/// `straight` (optional) is a straight-path model of this imitator to re-law rather than
/// rebuild.
TrajectoryResult solve_shot(const Imitator& imitator, const ShotModel& model,
                            const ImpactConditions& impact, const TrajectoryOptions& options,
                            const PenetrationModel* straight = nullptr) {
  // At 90 deg the planar model is the 1-D model (the planar tests check 1e-6 in depth): the
  // body neither pitches nor drifts, so the straight path is solved instead at a tenth of
  // the cost.
  if (!model.planar || impact.angle_deg == 90) {
    if (straight) return straight->with_law(model.law).solve(impact, options);
    return PenetrationModel(imitator, model.law).solve(impact, options);
  }
  PlanarOptions planar;
  // The diagnosis's planar solves run at rel_tol 1e-6, 100x the absolute tolerances (1e-7 m,
  // 1e-6 rad/s) and 4 rings rather than the model's defaults (1e-8, 1x, 6), which aim at a
  // 1e-8 energy balance. Measured on the trainer, R, B = 1.3e5 Pa, 3; 2e5 Pa, 0.9; 6e5 Pa,
  // 1.2 at 30-80 deg and 10-80 m/s: 45-55 % of the steps and 2/3 of the work per step; the
  // depth moves by <= 1e-5 m, a fifth of the 8-sector discretisation's own error (~5e-5 m
  // against 16 x 12) and two orders below a millimetre of field noise.
  planar.rel_tol = 1e-6;
  planar.abs_tol_scale = 100;
  planar.rings = 4;
  planar.stop_velocity_mps = options.stop_velocity_mps;
  planar.t_max_s = options.t_max_s;
  planar.gravity_mps2 = options.gravity_mps2;
  planar.record_history = options.record_history;
  const PlanarResult p = PlanarModel(imitator, model.law).solve(impact, planar);
  TrajectoryResult r;
  r.depth_m = p.depth_m;
  r.path_m = p.path_m;
  r.time_s = p.time_s;
  for (const PlanarSample& s : p.history) {
    const double force = std::hypot(s.force_x_N, s.force_z_N);
    TrajectorySample t{s.t_s, s.path_m, s.depth_m, s.speed_mps, -force / imitator.mass_kg,
                       force, force};
    r.history.push_back(t);
  }
  return r;
}

/// Solves the shots of the data under one candidate at one set of constants: each distinct
/// (law, offset, model, velocity, angle, mass) is solved once, in parallel.
class Engine {
 public:
  Engine(const ForwardSetup& setup, const DiagnosisData& data, std::vector<double> depth_sigma)
      : setup_(setup),
        data_(data),
        depth_sigma_(std::move(depth_sigma)),
        straight_(setup.imitator, setup.law) {
    has_history_.assign(data.observations.rows.size(), false);
    for (const std::size_t shot : data.history_shot) has_history_[shot] = true;
  }

  std::size_t residual_count() const {
    std::size_t n = data_.observations.rows.size();
    for (const ShotHistory& h : data_.histories) n += h.x.size();
    return n;
  }

  /// Observed values and sigmas in the order of predict(): depths, then history points.
  void observed(std::vector<double>& y, std::vector<double>& sigma) const {
    for (std::size_t i = 0; i < data_.observations.rows.size(); ++i) {
      y.push_back(data_.observations.rows[i].depth_m);
      sigma.push_back(depth_sigma_[i]);
    }
    for (const ShotHistory& h : data_.histories) {
      y.insert(y.end(), h.y.begin(), h.y.end());
      sigma.insert(sigma.end(), h.sigma.begin(), h.sigma.end());
    }
  }

  /// theta = (R, B, extension constants...).
  std::vector<double> predict(const Candidate* candidate, const std::vector<double>& theta) const {
    const auto& rows = data_.observations.rows;
    std::vector<ShotModel> models(rows.size());
    const std::vector<double> extra(theta.begin() + 2, theta.end());
    for (std::size_t i = 0; i < rows.size(); ++i) {
      models[i].law = setup_.law;
      models[i].law.static_Pa = theta[0];
      models[i].law.inertial_B = theta[1];
      if (candidate) candidate->apply(extra, rows[i], models[i]);
    }
    // Distinct solves.
    std::map<std::vector<double>, std::size_t> index;
    std::vector<std::size_t> solve_of(rows.size());
    std::vector<std::size_t> representative;
    std::vector<bool> record;  // per distinct solve: keep its history
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const ResistanceLaw& l = models[i].law;
      const double mass = std::isnan(rows[i].mass_kg) ? setup_.imitator.mass_kg : rows[i].mass_kg;
      std::vector<double> key{l.static_Pa,
                              l.inertial_B,
                              l.linear_Pa_s_per_m,
                              l.density_kg_m3,
                              l.static_gradient_Pa_per_m,
                              l.layer_thickness_m,
                              l.layer_static_Pa,
                              models[i].planar ? 1.0 : 0.0,
                              rows[i].velocity_mps,
                              rows[i].angle_deg,
                              mass};
      const auto [it, inserted] = index.emplace(std::move(key), representative.size());
      if (inserted) {
        representative.push_back(i);
        record.push_back(false);
      }
      solve_of[i] = it->second;
      // A shot with a history records it; its replicates share that solve.
      if (has_history_[i]) record[it->second] = true;
    }
    // The costliest solves first (parallel_for hands them out in order): planar before
    // straight, then shallow before steep (a planar solve at 30 deg takes ~5x the steps of
    // one at 90 deg), then fast before slow.
    std::vector<std::size_t> order(representative.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    const auto cost_rank = [&](std::size_t k) {
      const std::size_t i = representative[k];
      return std::make_tuple(!models[i].planar, rows[i].angle_deg, -rows[i].velocity_mps);
    };
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return cost_rank(a) < cost_rank(b); });
    std::vector<TrajectoryResult> results(representative.size());
    detail::parallel_for(order.size(), setup_.threads, [&](std::size_t j) {
      const std::size_t k = order[j];
      const std::size_t i = representative[k];
      const Observation& o = rows[i];
      Imitator imitator = setup_.imitator;
      if (!std::isnan(o.mass_kg)) imitator.mass_kg = o.mass_kg;
      TrajectoryOptions options = setup_.trajectory;
      options.record_history = record[k];
      if (!models[i].law.valid()) {
        throw NumericalError(fmt::format("the extended law is not valid at shot line {}", o.line));
      }
      // The shared straight model serves every shot of the file's mass.
      const PenetrationModel* straight = std::isnan(o.mass_kg) ? &straight_ : nullptr;
      results[k] =
          solve_shot(imitator, models[i], {o.velocity_mps, o.angle_deg}, options, straight);
    });
    std::vector<double> out;
    out.reserve(residual_count());
    for (std::size_t i = 0; i < rows.size(); ++i)
      out.push_back(results[solve_of[i]].depth_m + models[i].depth_offset_m);
    for (std::size_t j = 0; j < data_.histories.size(); ++j) {
      const std::vector<double> v =
          history_values(results[solve_of[data_.history_shot[j]]], data_.histories[j]);
      out.insert(out.end(), v.begin(), v.end());
    }
    return out;
  }

 private:
  const ForwardSetup& setup_;
  const DiagnosisData& data_;
  std::vector<double> depth_sigma_;
  std::vector<bool> has_history_;
  PenetrationModel straight_;  ///< the imitator's straight-path model, re-lawed per solve
};

void score(CandidateResult& r, std::size_t n_depths) {
  const LeastSquaresReport& rep = r.report;
  const double n = rep.n, k = rep.p;
  r.k = rep.p;
  r.chi2 = rep.chi2;
  r.aicc = r.chi2 + 2 * k + (n - k - 1 > 0 ? 2 * k * (k + 1) / (n - k - 1) : 0.0);
  r.bic = r.chi2 + k * std::log(n);
  double sum2 = 0, cv2 = 0;
  for (std::size_t i = 0; i < n_depths; ++i) {
    const double e = rep.residuals[i];
    sum2 += e * e;
    const double h = std::min(rep.leverage[i], 0.999);
    cv2 += std::pow(e / (1 - h), 2);
  }
  r.rmse_m = std::sqrt(sum2 / static_cast<double>(n_depths));
  r.cv_rmse_m = std::sqrt(cv2 / static_cast<double>(n_depths));
}

ResidualTrend trend(const std::string& name, const std::vector<double>& x,
                    const std::vector<double>& residual) {
  ResidualTrend t;
  t.covariate = name;
  t.n = static_cast<int>(x.size());
  double c0 = 0, c1 = 0, cov00 = 0, cov01 = 0, cov11 = 0, sumsq = 0;
  gsl_fit_linear(x.data(), 1, residual.data(), 1, x.size(), &c0, &c1, &cov00, &cov01, &cov11,
                 &sumsq);
  t.slope = c1;
  const double dof = static_cast<double>(x.size()) - 2;
  if (dof > 0 && cov11 > 0 && std::isfinite(cov11)) {
    const double tstat = c1 / std::sqrt(cov11);
    t.p_value = 2 * gsl_cdf_tdist_Q(std::abs(tstat), dof);
  } else {
    t.p_value = 1;  // a covariate with no spread: no trend can be tested
  }
  return t;
}

/// The size of a candidate without constants of its own (oblique_rotation): the vertical
/// depth of the extended model over the straight model's at the shallowest angle of the
/// data and their mean velocity, at the fitted R and B; its 95 % interval by the delta
/// method over the covariance of (R, B) (central differences of the ratio).
void derived_size(const ForwardSetup& setup, const DiagnosisData& data, const Candidate& candidate,
                  CandidateResult& result) {
  const auto& rows = data.observations.rows;
  Observation shot = rows.front();
  double mean_v = 0;
  for (const Observation& o : rows) {
    shot.angle_deg = std::min(shot.angle_deg, o.angle_deg);
    mean_v += o.velocity_mps;
  }
  shot.velocity_mps = mean_v / static_cast<double>(rows.size());
  const auto ratio = [&](const std::vector<double>& theta) {
    ShotModel straight, extended;
    straight.law = setup.law;
    straight.law.static_Pa = theta[0];
    straight.law.inertial_B = theta[1];
    extended = straight;
    candidate.apply({}, shot, extended);
    const ImpactConditions impact{shot.velocity_mps, shot.angle_deg};
    return solve_shot(setup.imitator, extended, impact, setup.trajectory).depth_m /
           solve_shot(setup.imitator, straight, impact, setup.trajectory).depth_m;
  };
  const std::vector<double> theta = result.report.optimization.values;
  result.size_name = fmt::format("depth_ratio_at_{}_deg", shot.angle_deg);
  result.size = ratio(theta);
  double variance = 0;
  std::vector<double> gradient(2);
  for (std::size_t j = 0; j < 2; ++j) {
    const double h = 1e-4 * std::max(std::abs(theta[j]), j == 0 ? 1e5 : 1.0);
    std::vector<double> plus = theta, minus = theta;
    plus[j] += h;
    minus[j] = std::max(0.0, minus[j] - h);
    gradient[j] = (ratio(plus) - ratio(minus)) / (plus[j] - minus[j]);
  }
  for (std::size_t j = 0; j < 2; ++j)
    for (std::size_t k = 0; k < 2; ++k)
      variance += gradient[j] * result.report.covariance[j][k] * gradient[k];
  const double half = 1.959964 * std::sqrt(std::max(0.0, variance));
  result.size_low = result.size - half;
  result.size_high = result.size + half;
}

}  // namespace

Diagnosis diagnose(const ForwardSetup& setup, const DiagnosisData& data,
                   const DiagnoseOptions& options) {
  if (!options.valid()) throw std::invalid_argument("DiagnoseOptions: invalid");
  if (!setup.valid()) throw std::invalid_argument("diagnose: invalid forward setup");
  std::vector<std::unique_ptr<Candidate>> candidates;
  for (const std::string& name : options.candidates) candidates.push_back(make_candidate(name));
  const auto& rows = data.observations.rows;
  const std::size_t n_depths = rows.size();
  if (n_depths < 4) {
    throw InputError(data.observations.file, 0, "",
                     fmt::format("at least 4 observations for a diagnosis (the baseline has 2 "
                                 "free constants), got {}",
                                 n_depths));
  }
  Diagnosis out;
  out.n_depths = static_cast<int>(n_depths);
  for (const ShotHistory& h : data.histories) out.n_history_points += static_cast<int>(h.x.size());
  out.decision_rule = fmt::format(
      "a cause is named when it beats the baseline by Delta BIC > {} with a lower "
      "cross-validated RMSE and every other candidate by Delta BIC > {}; `ambiguous` when it "
      "beats the baseline but not a rival; otherwise `none`",
      options.baseline_margin_bic, options.rival_margin_bic);

  const ResistanceLaw& base = setup.law;
  std::vector<FreeConstant> baseline_constants{
      default_free_constant("static_Pa", base, setup.imitator),
      default_free_constant("inertial_B", base, setup.imitator)};

  // The depth noise: as given, or estimated from a depth-only baseline fit.
  std::vector<double> depth_sigma(n_depths, 1.0);
  if (data.observations.has_sigma) {
    for (std::size_t i = 0; i < n_depths; ++i) depth_sigma[i] = rows[i].sigma_m;
    double sum = 0;
    for (const double s : depth_sigma) sum += s;
    out.depth_sigma_m = sum / static_cast<double>(n_depths);
  }
  LeastSquaresOptions baseline_options;
  baseline_options.optimizer.global = GlobalMethod::direct_l;
  baseline_options.optimizer.global_evaluations = options.baseline_global_evaluations;
  baseline_options.optimizer.local_evaluations = options.local_evaluations;
  baseline_options.optimizer.local_xtol_rel = 1e-8;
  baseline_options.optimizer.seed = options.seed;

  const auto problem_for = [&](const Engine& engine, const Candidate* candidate,
                               std::vector<FreeConstant> constants) {
    LeastSquaresProblem p;
    p.constants = std::move(constants);
    engine.observed(p.observed, p.sigma);
    p.predict = [&engine, candidate](const std::vector<double>& theta) {
      return engine.predict(candidate, theta);
    };
    return p;
  };

  if (!data.observations.has_sigma) {
    DiagnosisData depths_only;
    depths_only.observations = data.observations;
    const Engine engine(setup, depths_only, depth_sigma);
    const LeastSquaresReport r =
        fit_least_squares(problem_for(engine, nullptr, baseline_constants), baseline_options);
    out.depth_sigma_m = std::sqrt(r.chi2 / static_cast<double>(n_depths - 2));
    out.depth_sigma_estimated = true;
    if (!(out.depth_sigma_m > 0)) out.depth_sigma_m = 1e-6;  // an exact fit: tiny noise
    depth_sigma.assign(n_depths, out.depth_sigma_m);
  }
  const Engine engine(setup, data, depth_sigma);

  // Baseline.
  out.baseline.name = "none";
  out.baseline.report =
      fit_least_squares(problem_for(engine, nullptr, baseline_constants), baseline_options);
  out.baseline.fitted = true;
  score(out.baseline, n_depths);
  const std::vector<double> theta0 = out.baseline.report.optimization.values;

  // Residual trends of the baseline's depths (observed - predicted).
  {
    std::vector<double> residual, velocity, angle, predicted;
    for (std::size_t i = 0; i < n_depths; ++i) {
      residual.push_back(-out.baseline.report.residuals[i]);
      velocity.push_back(rows[i].velocity_mps);
      angle.push_back(rows[i].angle_deg);
      predicted.push_back(out.baseline.report.predicted[i]);
    }
    out.residual_trends.push_back(trend("velocity_mps", velocity, residual));
    out.residual_trends.push_back(trend("angle_deg", angle, residual));
    out.residual_trends.push_back(trend("predicted_depth_m", predicted, residual));
    for (const std::string& name : data.observations.covariate_names) {
      std::vector<double> x;
      for (const Observation& o : rows) x.push_back(o.covariates.at(name));
      out.residual_trends.push_back(trend(name, x, residual));
    }
  }

  // Candidates: warm-started at the baseline, local polish from each start.
  for (const auto& candidate : candidates) {
    CandidateResult result;
    result.name = candidate->name();
    result.failure = candidate->not_applicable(data);
    if (result.failure.empty()) {
      try {
        std::vector<FreeConstant> constants = baseline_constants;
        constants[0].initial = theta0[0];
        constants[1].initial = theta0[1];
        const std::vector<FreeConstant> extra = candidate->constants(data, base);
        constants.insert(constants.end(), extra.begin(), extra.end());
        if (engine.residual_count() <= constants.size() + 1) {
          throw InputError(data.observations.file, 0, "",
                           fmt::format("more data than the {} constants of '{}'", constants.size(),
                                       result.name));
        }
        LeastSquaresOptions local = baseline_options;
        local.optimizer.global = GlobalMethod::none;
        // R and B start at the baseline's optimum, clamped into their bounds (the scaled
        // optimiser can return a bound plus a rounding error). A baseline pinned at a bound
        // of R or B is far from any good fit (the data need another model), so the soil's
        // own R and B are tried as a second start.
        std::vector<std::vector<double>> rb_starts;
        bool at_bound = false;
        std::vector<double> rb(2);
        for (std::size_t j = 0; j < 2; ++j) {
          const FreeConstant& c = constants[j];
          rb[j] = std::clamp(theta0[j], c.lower, c.upper);
          const double span = c.upper - c.lower;
          if (rb[j] - c.lower < 1e-6 * span || c.upper - rb[j] < 1e-6 * span) at_bound = true;
        }
        rb_starts.push_back(rb);
        if (at_bound) {
          rb_starts.push_back(
              {std::clamp(base.static_Pa, constants[0].lower, constants[0].upper),
               std::clamp(base.inertial_B, constants[1].lower, constants[1].upper)});
        }
        std::vector<std::vector<double>> starts;  // full vectors (R, B, extension...)
        for (const std::vector<double>& extra_start : candidate->starts(data, base)) {
          for (const std::vector<double>& r : rb_starts) {
            std::vector<double> start = r;
            start.insert(start.end(), extra_start.begin(), extra_start.end());
            starts.push_back(std::move(start));
          }
        }
        if (starts.size() > 1) {
          // Several starts (a multimodal misfit): a short local run from each, then the
          // full polish from the best of them.
          LeastSquaresOptions scout = local;
          scout.optimizer.local_evaluations = std::max(20, options.local_evaluations / 5);
          const LeastSquaresProblem problem = problem_for(engine, candidate.get(), constants);
          double best_chi2 = std::numeric_limits<double>::infinity();
          std::vector<double> best_values;
          for (const std::vector<double>& start : starts) {
            for (std::size_t j = 0; j < start.size(); ++j) constants[j].initial = start[j];
            const OptimizationReport r = minimize(
                constants,
                [&](const std::vector<double>& theta) {
                  return weighted_sum_of_squares(problem, theta);
                },
                scout.optimizer);
            if (r.objective < best_chi2) {
              best_chi2 = r.objective;
              best_values = r.values;
            }
          }
          for (std::size_t j = 0; j < constants.size(); ++j)
            constants[j].initial =
                std::clamp(best_values[j], constants[j].lower, constants[j].upper);
        } else if (!starts.empty()) {
          for (std::size_t j = 0; j < starts.front().size(); ++j)
            constants[j].initial = starts.front()[j];
        }
        result.report = fit_least_squares(problem_for(engine, candidate.get(), constants), local);
        result.fitted = true;
        score(result, n_depths);
        if (extra.empty()) {
          derived_size(setup, data, *candidate, result);
        } else {
          const FittedConstant& size = result.report.constants[2 + candidate->size_index()];
          result.size_name = size.name;
          result.size = size.value;
          result.size_low = size.ci_low;
          result.size_high = size.ci_high;
        }
      } catch (const NumericalError& e) {
        result.failure = std::string("the fit failed: ") + e.what();
      } catch (const InputError& e) {
        result.failure = e.what();
      }
    }
    out.candidates.push_back(std::move(result));
  }

  // Decision.
  for (std::size_t c = 0; c < out.candidates.size(); ++c) {
    if (!out.candidates[c].fitted) continue;
    if (out.best < 0 ||
        out.candidates[c].bic < out.candidates[static_cast<std::size_t>(out.best)].bic)
      out.best = static_cast<int>(c);
  }
  out.rmse_before_m = out.baseline.rmse_m;
  out.cv_rmse_before_m = out.baseline.cv_rmse_m;
  out.rmse_after_m = out.rmse_before_m;
  out.cv_rmse_after_m = out.cv_rmse_before_m;
  if (out.best >= 0) {
    const CandidateResult& best = out.candidates[static_cast<std::size_t>(out.best)];
    const double gain_bic = out.baseline.bic - best.bic;
    const bool beats_baseline =
        gain_bic > options.baseline_margin_bic && best.cv_rmse_m < out.baseline.cv_rmse_m;
    std::vector<std::string> rivals;
    for (std::size_t c = 0; c < out.candidates.size(); ++c) {
      const CandidateResult& other = out.candidates[c];
      if (static_cast<int>(c) == out.best || !other.fitted) continue;
      if (other.bic - best.bic <= options.rival_margin_bic) rivals.push_back(other.name);
    }
    if (!beats_baseline) {
      out.cause = "none";
      out.reason = fmt::format(
          "the best candidate, {}, improves BIC by {:.2f} (needs > {}) with a cross-validated "
          "RMSE of {:.4g} m against the baseline's {:.4g} m: the baseline explains the data "
          "within noise",
          best.name, gain_bic, options.baseline_margin_bic, best.cv_rmse_m, out.baseline.cv_rmse_m);
    } else if (!rivals.empty()) {
      out.cause = "ambiguous";
      out.tied.push_back(best.name);
      out.tied.insert(out.tied.end(), rivals.begin(), rivals.end());
      std::string names;
      for (const auto& r : rivals) names += (names.empty() ? "" : ", ") + r;
      out.reason = fmt::format(
          "{} beats the baseline by Delta BIC {:.2f} but not {} (within Delta BIC {}): the data "
          "cannot tell them apart",
          best.name, gain_bic, names, options.rival_margin_bic);
      out.rmse_after_m = best.rmse_m;
      out.cv_rmse_after_m = best.cv_rmse_m;
    } else {
      out.cause = best.name;
      out.reason = fmt::format(
          "{} beats the baseline by Delta BIC {:.2f} (cross-validated RMSE {:.4g} -> {:.4g} m) "
          "and every other candidate by more than {}",
          best.name, gain_bic, out.baseline.cv_rmse_m, best.cv_rmse_m, options.rival_margin_bic);
      out.rmse_after_m = best.rmse_m;
      out.cv_rmse_after_m = best.cv_rmse_m;
    }
  } else {
    out.reason = "no candidate could be fitted";
  }
  out.gain_rel = out.rmse_before_m > 0 ? 1 - out.rmse_after_m / out.rmse_before_m : 0;

  // Discriminating shots between the two best fitted models (rivals when ambiguous).
  if ((out.cause == "ambiguous" || options.suggest) && out.best >= 0) {
    const CandidateResult& a = out.candidates[static_cast<std::size_t>(out.best)];
    const CandidateResult* b = &out.baseline;
    const Candidate* cb = nullptr;
    if (out.tied.size() > 1) {
      for (std::size_t c = 0; c < out.candidates.size(); ++c) {
        if (out.candidates[c].name == out.tied[1]) {
          b = &out.candidates[c];
          cb = candidates[c].get();
        }
      }
    }
    const Candidate* ca = candidates[static_cast<std::size_t>(out.best)].get();
    // Relative noise of the depths as measured, applied to the suggested shot's depth.
    double rel = 0;
    for (std::size_t i = 0; i < n_depths; ++i) rel += depth_sigma[i] / rows[i].depth_m;
    rel /= static_cast<double>(n_depths);
    const Observation template_shot = rows.front();
    std::vector<SuggestedShot> shots;
    for (const double v : options.suggest_velocities_mps) {
      for (const double angle : options.suggest_angles_deg) {
        ObservationSet one;
        Observation o = template_shot;
        o.velocity_mps = v;
        o.angle_deg = angle;
        o.depth_m = 1;
        one.rows.push_back(o);
        DiagnosisData shot_data;
        shot_data.observations = one;
        const Engine e(setup, shot_data, {1.0});
        try {
          const double da = e.predict(ca, a.report.optimization.values).front();
          const double db = e.predict(cb, b->report.optimization.values).front();
          SuggestedShot s;
          s.velocity_mps = v;
          s.angle_deg = angle;
          s.quantity = "depth";
          s.separation = std::abs(da - db) / (rel * std::max(da, db));
          s.expected_delta_bic = s.separation * s.separation;
          shots.push_back(s);
        } catch (const NumericalError&) {
          // A shot the model cannot solve is not suggested.
        }
      }
    }
    std::sort(shots.begin(), shots.end(), [](const SuggestedShot& x, const SuggestedShot& y) {
      return x.separation > y.separation;
    });
    if (shots.size() > 3) shots.resize(3);
    out.suggested = std::move(shots);
  }
  return out;
}

// ---- Generator --------------------------------------------------------------------------

DiagnosisData generate_with_effect(const ForwardSetup& setup, const ShotDesign& design,
                                   const DepthNoise& noise, const HiddenEffect& effect,
                                   const HistoryDesign& histories, double moisture_max) {
  if (!design.valid()) throw std::invalid_argument("ShotDesign: invalid");
  if (!noise.valid()) throw std::invalid_argument("DepthNoise: invalid");
  std::unique_ptr<Candidate> candidate;
  if (effect.cause != "none") {
    candidate = make_candidate(effect.cause);
    const std::size_t need = candidate->constants(DiagnosisData{}, setup.law).size();
    if (effect.values.size() != need) {
      throw std::invalid_argument(fmt::format("hidden effect '{}' needs {} value(s), got {}",
                                              effect.cause, need, effect.values.size()));
    }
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

bool CampaignDesign::valid() const {
  return shots.valid() && noise.valid() && moisture_max >= 0 &&
         (!histories.enabled || (histories.points >= 3 && histories.noise_relative > 0));
}

std::vector<double> default_power_sizes(const std::string& cause) {
  if (cause == "overburden") return {10, 30, 100, 300, 1000};
  if (cause == "rate") return {5e3, 1e4, 2e4, 5e4, 1e5};
  if (cause == "surface_layer") return {2e4, 5e4, 1e5, 2e5, 5e5};
  if (cause == "moisture_cohesion") return {1e5, 3e5, 1e6, 3e6};
  if (cause == "datum_offset") return {0.002, 0.005, 0.01, 0.02, 0.05};
  if (cause == "oblique_rotation") return {1.0};  // no size of its own: the physics fixes it
  throw std::invalid_argument(fmt::format("no power sizes for cause '{}'", cause));
}

HiddenEffect effect_of_size(const std::string& cause, double size) {
  if (cause == "surface_layer") return {cause, {0.05, size}};
  if (cause == "oblique_rotation") return {cause, {}};
  make_candidate(cause);  // the name is checked
  return {cause, {size}};
}

std::string power_size_name(const std::string& cause) {
  if (cause == "surface_layer") return "layer_Pa (h_m = 0.05)";
  const std::unique_ptr<Candidate> candidate = make_candidate(cause);
  const std::vector<FreeConstant> constants = candidate->constants(DiagnosisData{}, {});
  return constants.empty() ? "(none: the planar model itself)"
                           : constants[candidate->size_index()].name;
}

std::vector<PowerResult> power_analysis(const ForwardSetup& setup, const CampaignDesign& design,
                                        const std::vector<std::string>& causes, int repeats,
                                        const DiagnoseOptions& options,
                                        const PowerProgress& progress) {
  if (!design.valid()) throw std::invalid_argument("CampaignDesign: invalid");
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
    for (const double size : default_power_sizes(cause)) {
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
