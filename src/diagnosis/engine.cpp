#include "engine.hpp"

#include <fmt/format.h>
#include <gsl/gsl_cdf.h>
#include <gsl/gsl_fit.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <optional>
#include <stdexcept>
#include <tuple>
#include <utility>

#include "numerics/sampling.hpp"
#include "soilpen/errors.hpp"
#include "soilpen/penetration/planar.hpp"

namespace soilpen::diagnosis_detail {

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
                            const PenetrationModel* straight, const PlanarModel* planar_model) {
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
  // The planar model stops at a speed > 0. At rest (stop velocity 0) it stops at 0.02 m/s:
  // under a static resistance R A >= 1 kN on a few kilograms (deceleration >= ~100 m/s^2)
  // the remaining travel is v^2 / (2 a) <= 2e-6 m, far below any depth noise.
  planar.stop_velocity_mps = std::max(options.stop_velocity_mps, 0.02);
  planar.t_max_s = options.t_max_s;
  planar.gravity_mps2 = options.gravity_mps2;
  planar.record_history = options.record_history;
  planar.sample_forces = options.sample_forces;  // the depth alone is read unless recorded
  Imitator body = imitator;
  if (model.centre_of_mass_from_tip_m)
    body.centre_of_mass_from_tip_m = model.centre_of_mass_from_tip_m;
  const PlanarResult p = planar_model ? planar_model->with(body, model.law).solve(impact, planar)
                                      : PlanarModel(body, model.law).solve(impact, planar);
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

std::optional<PlanarModel> Engine::planar_model(const ForwardSetup& setup) {
  try {
    return PlanarModel(setup.imitator, setup.law);
  } catch (const std::invalid_argument&) {
    return std::nullopt;  // no planar model of this imitator: its solves fail when asked
  }
}

std::vector<double> Engine::predict(const Candidate* candidate,
                                    const std::vector<double>& theta) const {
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
                            models[i].centre_of_mass_from_tip_m.value_or(-1.0),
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
    options.sample_forces = record[k];  // otherwise only the depth is read
    if (!models[i].law.valid()) {
      throw NumericalError(fmt::format("the extended law is not valid at shot line {}", o.line));
    }
    // The shared straight model serves every shot; a shot of its own mass takes a copy with
    // that mass (the same nose and load-moment tables, bit-identical to a new model, without
    // rebuilding them per solve).
    if (std::isnan(o.mass_kg)) {
      results[k] = solve_shot(imitator, models[i], {o.velocity_mps, o.angle_deg}, options,
                              &straight_, planar_ ? &*planar_ : nullptr);
    } else {
      const PenetrationModel own_mass = straight_.with_imitator(imitator, setup_.law);
      results[k] = solve_shot(imitator, models[i], {o.velocity_mps, o.angle_deg}, options,
                              &own_mass, planar_ ? &*planar_ : nullptr);
    }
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

std::vector<ResidualTrend> residual_trends(const DiagnosisData& data,
                                           const std::vector<double>& residual,
                                           const std::vector<double>& predicted,
                                           std::vector<std::string>* skipped) {
  const auto& rows = data.observations.rows;
  std::vector<std::pair<std::string, std::vector<double>>> columns{
      {"velocity_mps", {}}, {"angle_deg", {}}, {"predicted_depth_m", predicted}};
  for (const Observation& o : rows) {
    columns[0].second.push_back(o.velocity_mps);
    columns[1].second.push_back(o.angle_deg);
  }
  for (const std::string& name : data.observations.covariate_names) {
    std::vector<double> x;
    for (const Observation& o : rows) x.push_back(o.covariates.at(name));
    columns.emplace_back(name, std::move(x));
  }
  std::vector<ResidualTrend> trends;
  for (const auto& [name, x] : columns) {
    const auto [lo, hi] = std::minmax_element(x.begin(), x.end());
    // No spread, no slope: the regression is singular (a single-angle drop test).
    if (x.empty() || !(*hi - *lo > 1e-9 * std::max({1.0, std::abs(*lo), std::abs(*hi)}))) {
      if (skipped) skipped->push_back(name);
      continue;
    }
    trends.push_back(trend(name, x, residual));
  }
  // Holm (1979): the i-th smallest of m p-values times (m - i), made monotone, capped at 1.
  std::vector<std::size_t> order(trends.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return trends[a].p_value < trends[b].p_value; });
  double running = 0;
  for (std::size_t r = 0; r < order.size(); ++r) {
    const double m = static_cast<double>(order.size() - r);
    running = std::max(running, std::min(1.0, m * trends[order[r]].p_value));
    trends[order[r]].p_holm = running;
  }
  return trends;
}

void depth_ratio(const ForwardSetup& setup, const DiagnosisData& data, const Candidate& candidate,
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
    candidate.apply(std::vector<double>(theta.begin() + 2, theta.end()), shot, extended);
    const ImpactConditions impact{shot.velocity_mps, shot.angle_deg};
    return solve_shot(setup.imitator, extended, impact, setup.trajectory).depth_m /
           solve_shot(setup.imitator, straight, impact, setup.trajectory).depth_m;
  };
  const std::vector<double> theta = result.report.optimization.values;
  const std::vector<FittedConstant>& constants = result.report.constants;
  DepthRatio& out = result.depth_ratio;
  out.computed = true;
  out.angle_deg = shot.angle_deg;
  out.velocity_mps = shot.velocity_mps;
  out.value = ratio(theta);
  // Central differences inside the bounds: R and B at 1e-4 of their value (R at least
  // 10 Pa), an extension constant at 1e-3 of its range (the planar solves' tolerance moves
  // the depth by ~1e-5 m, well below the change such a step makes).
  std::vector<double> gradient(theta.size());
  for (std::size_t j = 0; j < theta.size(); ++j) {
    const double h = j < 2 ? 1e-4 * std::max(std::abs(theta[j]), j == 0 ? 1e5 : 1.0)
                           : 1e-3 * (constants[j].upper_bound - constants[j].lower_bound);
    std::vector<double> plus = theta, minus = theta;
    plus[j] = std::min(theta[j] + h, constants[j].upper_bound);
    minus[j] = std::max(theta[j] - h, j < 2 ? 0.0 : constants[j].lower_bound);
    gradient[j] = (ratio(plus) - ratio(minus)) / (plus[j] - minus[j]);
  }
  double variance = 0;
  for (std::size_t j = 0; j < theta.size(); ++j)
    for (std::size_t k = 0; k < theta.size(); ++k)
      variance += gradient[j] * result.report.covariance[j][k] * gradient[k];
  const double half = 1.959964 * std::sqrt(std::max(0.0, variance));
  out.low = out.value - half;
  out.high = out.value + half;
}

}  // namespace soilpen::diagnosis_detail
