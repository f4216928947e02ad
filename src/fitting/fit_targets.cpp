// The fit targets of fit.hpp: the forward model (trajectory, hydrostat) wrapped as
// least-squares problems over named constants.
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <exception>
#include <map>
#include <memory>
#include <numeric>
#include <span>
#include <stdexcept>
#include <thread>

#include "numerics/sampling.hpp"
#include "soilpen/fitting/fit.hpp"
#include "soilpen/penetration/filter.hpp"

namespace soilpen {

const std::vector<std::string>& model_constant_names() {
  static const std::vector<std::string> names{"static_Pa", "inertial_B", "linear_Pa_s_per_m",
                                              "friction_soil"};
  return names;
}

namespace {

double* constant_slot(const std::string& name, ResistanceLaw& law, Imitator& imitator) {
  if (name == "static_Pa") return &law.static_Pa;
  if (name == "inertial_B") return &law.inertial_B;
  if (name == "linear_Pa_s_per_m") return &law.linear_Pa_s_per_m;
  if (name == "friction_soil") return &imitator.friction_soil;
  throw std::invalid_argument(fmt::format(
      "unknown model constant '{}': expected one of static_Pa, inertial_B, linear_Pa_s_per_m, "
      "friction_soil",
      name));
}

}  // namespace

void set_model_constant(const std::string& name, double value, ResistanceLaw& law,
                        Imitator& imitator) {
  *constant_slot(name, law, imitator) = value;
}

double model_constant(const std::string& name, const ResistanceLaw& law, const Imitator& imitator) {
  ResistanceLaw l = law;
  Imitator i = imitator;
  return *constant_slot(name, l, i);
}

FreeConstant default_free_constant(const std::string& name, const ResistanceLaw& law,
                                   const Imitator& imitator) {
  FreeConstant c;
  c.name = name;
  if (name == "static_Pa") {
    c.lower = 0, c.upper = 5e6, c.scale = 1e5;
  } else if (name == "inertial_B") {
    c.lower = 0.01, c.upper = 20, c.scale = 1;
  } else if (name == "linear_Pa_s_per_m") {
    c.lower = 0, c.upper = 1e6, c.scale = 1e5;
  } else if (name == "friction_soil") {
    c.lower = 0, c.upper = 1, c.scale = 0.1;
  }
  c.initial = std::clamp(model_constant(name, law, imitator), c.lower, c.upper);
  return c;
}

namespace {

void check_free(const std::vector<FreeConstant>& constants) {
  for (const FreeConstant& c : constants) {
    const auto& names = model_constant_names();
    if (std::find(names.begin(), names.end(), c.name) == names.end()) {
      ResistanceLaw law;
      Imitator imitator;
      constant_slot(c.name, law, imitator);  // throws, naming the allowed constants
    }
  }
}

/// The model at a set of constant values: law and imitator with the constants applied.
struct ModelAt {
  ResistanceLaw law;
  Imitator imitator;
  ModelAt(const ForwardSetup& setup, const std::vector<FreeConstant>& constants,
          const std::vector<double>& values)
      : law(setup.law), imitator(setup.imitator) {
    for (std::size_t j = 0; j < constants.size(); ++j)
      set_model_constant(constants[j].name, values[j], law, imitator);
  }
};

}  // namespace

LeastSquaresProblem penetration_problem(const ForwardSetup& setup,
                                        const ObservationSet& observations,
                                        std::vector<FreeConstant> constants) {
  if (!setup.valid()) throw std::invalid_argument("penetration fit: invalid forward setup");
  check_free(constants);
  LeastSquaresProblem problem;
  problem.constants = std::move(constants);
  for (const Observation& o : observations.rows) {
    problem.observed.push_back(o.depth_m);
    problem.sigma.push_back(std::isnan(o.sigma_m) ? 1.0 : o.sigma_m);
  }
  auto shared_setup = std::make_shared<const ForwardSetup>(setup);
  auto rows = std::make_shared<const std::vector<Observation>>(observations.rows);
  const std::vector<FreeConstant> free = problem.constants;
  problem.predict = [shared_setup, rows, free](const std::vector<double>& values) {
    const ModelAt at(*shared_setup, free, values);
    // Each distinct shot (velocity, angle, mass) is solved once: replicates share a solve.
    std::map<std::array<double, 3>, std::size_t> index;
    std::vector<std::size_t> solve_of(rows->size());
    std::vector<std::array<double, 3>> shots;
    for (std::size_t i = 0; i < rows->size(); ++i) {
      const Observation& o = (*rows)[i];
      const double mass = std::isnan(o.mass_kg) ? at.imitator.mass_kg : o.mass_kg;
      const std::array<double, 3> key{o.velocity_mps, o.angle_deg, mass};
      const auto [it, inserted] = index.emplace(key, shots.size());
      if (inserted) shots.push_back(key);
      solve_of[i] = it->second;
    }
    // One model per distinct mass (building the nose geometry is not free).
    std::map<double, std::unique_ptr<PenetrationModel>> models;
    for (const auto& shot : shots) {
      auto& slot = models[shot[2]];
      if (!slot) {
        Imitator imitator = at.imitator;
        imitator.mass_kg = shot[2];
        slot = std::make_unique<PenetrationModel>(imitator, at.law);
      }
    }
    // The depths only: no force samples or CFC filter.
    TrajectoryOptions options = shared_setup->trajectory;
    options.record_history = false;
    options.sample_forces = false;
    std::vector<double> shot_depth(shots.size());
    detail::parallel_for(shots.size(), shared_setup->threads, [&](std::size_t k) {
      shot_depth[k] = models.at(shots[k][2])->solve({shots[k][0], shots[k][1]}, options).depth_m;
    });
    std::vector<double> depth(rows->size());
    for (std::size_t i = 0; i < rows->size(); ++i) depth[i] = shot_depth[solve_of[i]];
    return depth;
  };
  return problem;
}

std::vector<double> compared_force(const ForceHistory& history, const CfcFilterOptions& filter,
                                   bool filter_data) {
  if (!filter_data || history.t_s.empty()) return history.force_N;
  const std::vector<double>& t = history.t_s;
  // A uniform record, possibly with one last sample off the grid (where a solver or an FE
  // code stopped, as `simulate --history` writes it): the uniform part is filtered and the
  // last sample takes the last filtered value, as the trajectory does for its own history.
  const double dt = t[1] - t[0];
  std::size_t uniform = 1;
  while (uniform < t.size() &&
         std::abs(t[uniform] - t[0] - static_cast<double>(uniform) * dt) <= 1e-6 * dt)
    ++uniform;
  if (uniform + 1 >= t.size() && uniform >= 2) {
    std::vector<double> out =
        cfc_filter(std::span<const double>(history.force_N.data(), uniform), dt, filter);
    if (uniform < t.size()) out.push_back(out.back());
    return out;
  }
  // Not uniform: filter on a uniform resampling at the mean period, read back at the times.
  const double mean_dt = (t.back() - t.front()) / static_cast<double>(t.size() - 1);
  const std::vector<double> resampled = resample_uniform(t, history.force_N, mean_dt);
  const std::vector<double> filtered = cfc_filter(resampled, mean_dt, filter);
  std::vector<double> grid(filtered.size());
  for (std::size_t k = 0; k < grid.size(); ++k)
    grid[k] = t.front() + static_cast<double>(k) * mean_dt;
  std::vector<double> out;
  out.reserve(t.size());
  for (const double ti : t)
    out.push_back(detail::interpolate_clamped(grid, filtered, std::min(ti, grid.back())));
  return out;
}

LeastSquaresProblem force_problem(const ForwardSetup& setup, const ForceHistory& history,
                                  const ImpactConditions& impact,
                                  std::vector<FreeConstant> constants, bool filter_data) {
  if (!setup.valid()) throw std::invalid_argument("force fit: invalid forward setup");
  if (!impact.valid()) throw std::invalid_argument("force fit: invalid impact conditions");
  check_free(constants);
  LeastSquaresProblem problem;
  problem.constants = std::move(constants);
  problem.observed = compared_force(history, setup.trajectory.filter, filter_data);
  problem.sigma =
      history.sigma_N.empty() ? std::vector<double>(history.force_N.size(), 1.0) : history.sigma_N;
  auto shared_setup = std::make_shared<const ForwardSetup>(setup);
  auto shared_history = std::make_shared<const ForceHistory>(history);
  const std::vector<FreeConstant> free = problem.constants;
  problem.predict = [shared_setup, shared_history, free,
                     impact](const std::vector<double>& values) {
    const ModelAt at(*shared_setup, free, values);
    TrajectoryOptions options = shared_setup->trajectory;
    options.record_history = true;
    const TrajectoryResult r = PenetrationModel(at.imitator, at.law).solve(impact, options);
    const bool by_time = !shared_history->t_s.empty();
    std::vector<double> x, force;
    for (const TrajectorySample& s : r.history) {
      x.push_back(by_time ? s.t_s : s.depth_m);
      force.push_back(s.force_filtered_N);
    }
    const std::vector<double>& q = by_time ? shared_history->t_s : shared_history->depth_m;
    std::vector<double> out;
    out.reserve(q.size());
    for (const double qi : q) out.push_back(detail::interpolate_clamped(x, force, qi));
    return out;
  };
  return problem;
}

}  // namespace soilpen
