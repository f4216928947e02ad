// The diagnosis's forward model (private to src/diagnosis/): one shot under a candidate's
// extension (straight path or planar model), the solves of a data set under one candidate
// (each distinct shot solved once, in parallel), and the scores and residual trends the
// selection compares.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "soilpen/diagnosis/discrepancy.hpp"
#include "soilpen/penetration/planar.hpp"

namespace soilpen::diagnosis_detail {

/// The model's values of a history quantity at the history's abscissae.
std::vector<double> history_values(const TrajectoryResult& r, const ShotHistory& h);

/// One shot under a shot model: the straight path (PenetrationModel) or the planar model,
/// whose history is mapped onto the trajectory's samples (force: the magnitude of the soil
/// load, unfiltered; deceleration: that over the mass).
/// `straight` and `planar_model` (optional) are models of this imitator's shape to re-target
/// (law, mass, centre of mass) rather than rebuild.
TrajectoryResult solve_shot(const Imitator& imitator, const ShotModel& model,
                            const ImpactConditions& impact, const TrajectoryOptions& options,
                            const PenetrationModel* straight = nullptr,
                            const PlanarModel* planar_model = nullptr);

/// Solves the shots of the data under one candidate at one set of constants: each distinct
/// (law, offset, model, velocity, angle, mass) is solved once, in parallel.
class Engine {
 public:
  Engine(const ForwardSetup& setup, const DiagnosisData& data, std::vector<double> depth_sigma)
      : setup_(setup),
        data_(data),
        depth_sigma_(std::move(depth_sigma)),
        straight_(setup.imitator, setup.law),
        planar_(planar_model(setup)) {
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
  std::vector<double> predict(const Candidate* candidate, const std::vector<double>& theta) const;

 private:
  const ForwardSetup& setup_;
  const DiagnosisData& data_;
  std::vector<double> depth_sigma_;
  std::vector<bool> has_history_;
  PenetrationModel straight_;  ///< the imitator's straight-path model, re-lawed per solve
  /// Its planar model, re-targeted per solve; empty where the imitator has no planar model
  /// (a planar solve then fails as PlanarModel's constructor does).
  std::optional<PlanarModel> planar_;

  static std::optional<PlanarModel> planar_model(const ForwardSetup& setup);
};

/// k, chi2, AICc, BIC, the depths' RMSE and leave-one-out (hat-matrix) RMSE of a fit.
void score(CandidateResult& r, std::size_t n_depths);

/// The least-squares slope of the residuals against one covariate, with its two-sided t test.
ResidualTrend trend(const std::string& name, const std::vector<double>& x,
                    const std::vector<double>& residual);

/// Trends of `residual` against velocity, angle, `predicted` depth and every covariate of the
/// file, Holm-corrected together (p_holm). A covariate that does not vary in the data is
/// skipped: its name is appended to `skipped` (when given).
std::vector<ResidualTrend> residual_trends(const DiagnosisData& data,
                                           const std::vector<double>& residual,
                                           const std::vector<double>& predicted,
                                           std::vector<std::string>* skipped = nullptr);

/// The depth ratio of a candidate that swaps in the planar model (DepthRatio): the extended
/// model's depth over the straight model's at the shallowest angle of the data and their
/// mean velocity, at the fitted constants; its 95 % interval by the delta method over the
/// fit's covariance of all its constants (central differences of the ratio).
void depth_ratio(const ForwardSetup& setup, const DiagnosisData& data, const Candidate& candidate,
                 CandidateResult& result);

}  // namespace soilpen::diagnosis_detail
