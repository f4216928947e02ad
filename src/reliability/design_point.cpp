// The search for a nearer failure point beyond HL-RF (reliability.hpp).
#include <gsl/gsl_cdf.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <nlopt.hpp>
#include <numeric>
#include <optional>
#include <stdexcept>
#include <string>

#include "methods_detail.hpp"
#include "soilpen/reliability/reliability.hpp"
#include "soilpen/reliability/uncertainty.hpp"

namespace soilpen {

using namespace reliability_detail;

namespace {

// The scan's unit directions: the ray to u*, then -e_k, +e_k, then uniform on the sphere.
std::vector<std::vector<double>> search_directions(int d, const FormResult& local,
                                                   const DesignPointSearchOptions& options) {
  const double local_radius = std::abs(local.beta);
  std::vector<std::vector<double>> directions;
  if (local_radius > 0) {
    std::vector<double> e(local.design_point);
    for (double& x : e) x /= local_radius;
    directions.push_back(std::move(e));
  }
  for (int k = 0; k < d; ++k) {
    for (int sign : {-1, 1}) {
      std::vector<double> e(d, 0.0);
      e[k] = sign;
      directions.push_back(std::move(e));
    }
  }
  const PhiloxStream stream(options.seed, kStreamDesignSearch);
  const auto random_count = static_cast<std::uint64_t>(options.directions_per_dimension) * d;
  for (std::uint64_t i = 0; i < random_count; ++i) {
    std::vector<double> e(d);
    stream.normals(i, e);
    const double norm = std::sqrt(dot(e, e));
    for (double& x : e) x /= norm;
    directions.push_back(std::move(e));
  }
  return directions;
}

// g at a point the polish tries (the caller keeps the nearest failure point); nullopt when
// the solve failed, which stops the polish.
using PolishConstraint = std::function<std::optional<double>(const std::vector<double>& u)>;

// COBYLA from `start`: min |u|^2/2 subject to g(u) <= 0 within `budget` evaluations, with
// initial step 5 % of |start| (at least 10 tolerances). Returns NLopt's status.
std::string polish(int d, int budget, double tolerance_u, const std::vector<double>& start,
                   const PolishConstraint& g) {
  struct Polish {
    std::function<double(const double*)> constraint;
  } data;
  data.constraint = [&](const double* x) {
    const std::optional<double> value = g(std::vector<double>(x, x + d));
    if (!value) throw nlopt::forced_stop();
    return *value;
  };
  nlopt::opt opt(nlopt::LN_COBYLA, static_cast<unsigned>(d));
  opt.set_min_objective(
      [](const std::vector<double>& x, std::vector<double>&, void*) { return 0.5 * dot(x, x); },
      nullptr);
  opt.add_inequality_constraint(
      [](const std::vector<double>& x, std::vector<double>&, void* p) {
        return static_cast<Polish*>(p)->constraint(x.data());
      },
      &data, 0.0);
  opt.set_xtol_abs(tolerance_u);
  opt.set_maxeval(budget);
  opt.set_initial_step(std::max(0.05 * std::sqrt(dot(start, start)), 10 * tolerance_u));
  std::vector<double> x = start;
  double value = 0;
  try {
    return nlopt_result_to_string(static_cast<nlopt_result>(opt.optimize(x, value)));
  } catch (const nlopt::forced_stop&) {
    return "NLOPT_FORCED_STOP (a solve failed)";
  } catch (const nlopt::roundoff_limited&) {
    return "NLOPT_ROUNDOFF_LIMITED";
  } catch (const std::runtime_error&) {
    return "NLOPT_FAILURE";
  }
}

}  // namespace

void DesignPointSearchOptions::validate() const {
  const char* s = "DesignPointSearchOptions.";
  check_option(directions_per_dimension >= 0, fmt::format("{}directions_per_dimension", s), ">= 0",
               directions_per_dimension);
  check_option(radii >= 2, fmt::format("{}radii", s), ">= 2", radii);
  check_option(bisections >= 0, fmt::format("{}bisections", s), ">= 0", bisections);
  check_option(polish_evaluations_per_dimension >= 0,
               fmt::format("{}polish_evaluations_per_dimension", s), ">= 0",
               polish_evaluations_per_dimension);
  check_option(std::isfinite(polish_tolerance_u) && polish_tolerance_u > 0,
               fmt::format("{}polish_tolerance_u", s), "a finite tolerance > 0 in u",
               polish_tolerance_u);
  check_option(std::isfinite(move_tolerance) && move_tolerance >= 0,
               fmt::format("{}move_tolerance", s), "a finite tolerance >= 0 in u", move_tolerance);
  check_option(std::isfinite(max_radius) && max_radius > 0, fmt::format("{}max_radius", s),
               "a finite radius > 0 in u", max_radius);
}

bool DesignPointSearchOptions::valid() const { return valid_options(*this); }

DesignPointSearch search_design_point(int d, const LimitStateFunction& g,
                                      const Evaluator& evaluator, const FormResult& local,
                                      const DesignPointSearchOptions& options) {
  options.validate();
  if (d < 1 || static_cast<int>(local.design_point.size()) != d)
    throw std::invalid_argument("search_design_point: the FORM result's dimension differs");
  DesignPointSearch s;
  s.result = local;
  if (!(local.g_at_origin > 0)) return s;
  const double local_radius = std::abs(local.beta);
  const double r_max =
      local.converged ? std::min(local_radius, options.max_radius) : options.max_radius;
  s.scan_radius = r_max;
  if (!(r_max > 0)) return s;

  const std::vector<std::vector<double>> directions = search_directions(d, local, options);
  s.directions = static_cast<int>(directions.size());

  // Evaluates g at radius radius[j] along directions[which[j]]; failed solves are listed
  // (index: the evaluation's running number) and come back as NaN.
  std::uint64_t probe_index = 0;
  auto probe = [&](const std::vector<int>& which, const std::vector<double>& radius) {
    const auto values = evaluator.evaluate(
        which.size(), d,
        [&](std::uint64_t j, std::span<double> u) {
          for (int k = 0; k < d; ++k) u[k] = radius[j] * directions[which[j]][k];
        },
        g);
    s.model_calls += which.size();
    std::vector<double> out(which.size());
    for (std::size_t j = 0; j < which.size(); ++j) {
      if (values[j].ok()) {
        out[j] = values[j].g;
      } else {
        out[j] = std::numeric_limits<double>::quiet_NaN();
        SolverFailure f{probe_index + j, std::vector<double>(d), values[j].error};
        for (int k = 0; k < d; ++k) f.u[k] = radius[j] * directions[which[j]][k];
        s.solver_failures.push_back(std::move(f));
      }
    }
    probe_index += which.size();
    return out;
  };

  auto evaluate_point = [&](const std::vector<double>& u) {
    const auto values = evaluator.evaluate(
        1, d, [&](std::uint64_t, std::span<double> p) { std::copy(u.begin(), u.end(), p.begin()); },
        g);
    ++s.model_calls;
    return values[0];
  };

  // 1. Scan outwards until some direction fails.
  std::vector<int> active(directions.size());
  std::iota(active.begin(), active.end(), 0);
  std::vector<int> hits;
  double safe_radius = 0, fail_radius = 0;
  for (int level = 1; level <= options.radii && hits.empty() && !active.empty(); ++level) {
    const double r = r_max * level / options.radii;
    const auto values = probe(active, std::vector<double>(active.size(), r));
    std::vector<int> still;
    for (std::size_t j = 0; j < active.size(); ++j) {
      if (std::isnan(values[j])) continue;  // a failed solve: the direction is dropped
      (values[j] < 0 ? hits : still).push_back(active[j]);
    }
    active = std::move(still);
    if (hits.empty()) safe_radius = r;
    fail_radius = r;
  }
  if (hits.empty()) return s;
  s.failing_directions = static_cast<int>(hits.size());
  s.first_failing_radius = fail_radius;

  // 2. Bisect each failing direction between the last safe radius and the failing one.
  std::vector<double> lo(hits.size(), safe_radius), hi(hits.size(), fail_radius);
  for (int b = 0; b < options.bisections; ++b) {
    std::vector<double> mid(hits.size());
    for (std::size_t j = 0; j < hits.size(); ++j) mid[j] = 0.5 * (lo[j] + hi[j]);
    const auto values = probe(hits, mid);
    for (std::size_t j = 0; j < hits.size(); ++j) {
      if (std::isnan(values[j])) continue;  // keep the bracket
      (values[j] < 0 ? hi[j] : lo[j]) = mid[j];
    }
  }
  const auto nearest =
      static_cast<std::size_t>(std::min_element(hi.begin(), hi.end()) - hi.begin());
  std::vector<double> best(d);
  for (int k = 0; k < d; ++k) best[k] = hi[nearest] * directions[hits[nearest]][k];
  double best_norm2 = dot(best, best);
  double best_g = std::numeric_limits<double>::quiet_NaN();  // < 0, not stored by the scan

  // 3. Polish: min |u|^2/2 subject to g(u) <= 0 (COBYLA), keeping the nearest feasible point.
  const int budget = options.polish_evaluations_per_dimension * d;
  if (budget > 0) {
    const PolishConstraint constraint = [&](const std::vector<double>& u) -> std::optional<double> {
      const Evaluation values = evaluate_point(u);
      if (!values.ok()) {
        s.solver_failures.push_back({probe_index++, u, values.error});
        return std::nullopt;
      }
      ++probe_index;
      const double n2 = dot(u, u);
      if (values.g <= 0 && n2 < best_norm2) {
        best = u;
        best_norm2 = n2;
        best_g = values.g;
      }
      return values.g;
    };
    s.polish_status = polish(d, budget, options.polish_tolerance_u, best, constraint);
  }
  if (std::isnan(best_g)) {  // the bracketed point itself, when the polish found none nearer
    const Evaluation value = evaluate_point(best);
    best_g = value.ok() ? value.g : kMinusInf;
  }

  const double beta = std::sqrt(best_norm2);
  if (!(beta < local_radius - options.move_tolerance) && local.converged) return s;
  s.moved = true;
  FormResult& r = s.result;
  r.design_point = best;
  r.beta = beta;
  r.p_failure = gsl_cdf_ugaussian_P(-beta);
  r.alpha.assign(d, 0.0);
  for (int k = 0; k < d; ++k) r.alpha[k] = best[k] / beta;
  r.g_at_design_point = best_g;
  return s;
}

}  // namespace soilpen
