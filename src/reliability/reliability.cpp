#include "soilpen/reliability/reliability.hpp"

#include <gsl/gsl_cdf.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <nlopt.hpp>
#include <numeric>
#include <stdexcept>
#include <string>

#include "numerics/worker_pool.hpp"
#include "soilpen/errors.hpp"
#include "soilpen/reliability/uncertainty.hpp"

namespace soilpen {

namespace {

constexpr double kMinusInf = -std::numeric_limits<double>::infinity();

// Streams of the methods (the Philox key's second word).
enum : std::uint32_t {
  kStreamMonteCarlo = 0,
  kStreamImportance = 1,
  kStreamSubsetStart = 2,
  kStreamSubsetChains = 3,
  kStreamSobolA = 4,
  kStreamSobolB = 5,
  kStreamDesignSearch = 6,
};

Evaluation evaluate_one(const LimitStateFunction& g, std::span<const double> u) {
  Evaluation e;
  try {
    e.g = g(u);
    if (std::isnan(e.g)) {
      e.g = kMinusInf;
      e.error = "limit state returned NaN";
    }
  } catch (const NumericalError& err) {
    e.g = kMinusInf;
    e.error = err.what();
    if (e.error.empty()) e.error = "numerical failure";
  }
  return e;
}

double dot(std::span<const double> a, std::span<const double> b) {
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}

double z_two_sided(double confidence) {
  return gsl_cdf_ugaussian_Pinv(0.5 + 0.5 * confidence);
}

// Quantile of Beta(a, b) at lower-tail probability p by bisection on the cdf (GSL's
// gsl_cdf_beta_Pinv fails to converge for parameters of 1e5 and more): 200 halvings of
// [0, 1], or until the bracket stops shrinking in floating point. The upper tail is used
// where it holds the digits (p > 1/2).
double beta_quantile(double p, double a, double b) {
  double lo = 0, hi = 1;
  const bool upper = p > 0.5;
  const double q = 1 - p;
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;
    const bool below = upper ? gsl_cdf_beta_Q(mid, a, b) > q : gsl_cdf_beta_P(mid, a, b) < p;
    (below ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

// ---------------------------------------------------------------------------------------
// Evaluators
// ---------------------------------------------------------------------------------------

ThreadEvaluator::ThreadEvaluator(int threads) : threads_(threads) {
  if (threads < 1) throw std::invalid_argument("threads: expected >= 1");
  pool_ = std::make_unique<detail::WorkerPool>(threads);
}

ThreadEvaluator::~ThreadEvaluator() = default;

std::vector<Evaluation> ThreadEvaluator::evaluate(std::uint64_t count, int dimension,
                                                  const PointFunction& point,
                                                  const LimitStateFunction& g) const {
  std::vector<Evaluation> out(count);
  // Chunks of up to 8 points from a shared counter, shrinking to 1 towards the end of the
  // batch (a quarter of the remainder per thread): balance within about one point's solve,
  // without changing what is computed (each result lands at its own index).
  constexpr std::uint64_t kMaxChunk = 8;
  const std::uint64_t share = 4 * static_cast<std::uint64_t>(threads_);
  std::atomic<std::uint64_t> next{0};
  std::exception_ptr error;
  std::atomic<bool> failed{false};
  const std::function<void()> work = [&] {
    std::vector<double> u(dimension);
    try {
      std::uint64_t begin = next.load(std::memory_order_relaxed);
      while (begin < count && !failed) {
        const std::uint64_t chunk =
            std::clamp<std::uint64_t>((count - begin) / share, 1, kMaxChunk);
        if (!next.compare_exchange_weak(begin, begin + chunk, std::memory_order_relaxed))
          continue;  // begin now holds the counter's current value
        for (std::uint64_t i = begin; i < begin + chunk; ++i) {
          point(i, u);
          out[i] = evaluate_one(g, u);
        }
        begin = next.load(std::memory_order_relaxed);
      }
    } catch (...) {  // anything but a NumericalError is a bug or bad input: stop and rethrow
      if (!failed.exchange(true)) error = std::current_exception();
    }
  };
  if (threads_ <= 1 || count <= 1) {
    work();
  } else {
    pool_->run(work);
  }
  if (error) std::rethrow_exception(error);
  return out;
}

// ---------------------------------------------------------------------------------------
// Crude Monte Carlo
// ---------------------------------------------------------------------------------------

bool MonteCarloOptions::valid() const {
  return max_samples > 0 && batch > 0 && std::isfinite(target_cov) && target_cov >= 0 &&
         confidence > 0 && confidence < 1;
}

void clopper_pearson(std::uint64_t k, std::uint64_t n, double confidence, double& low,
                     double& high) {
  if (n == 0 || k > n) throw std::invalid_argument("clopper_pearson: need 0 <= k <= n, n > 0");
  const double a = 0.5 * (1 - confidence);
  const double kd = static_cast<double>(k), nd = static_cast<double>(n);
  low = k == 0 ? 0.0 : beta_quantile(a, kd, nd - kd + 1);
  high = k == n ? 1.0 : beta_quantile(1 - a, kd + 1, nd - kd);
}

MonteCarloResult crude_monte_carlo(int dimension, const LimitStateFunction& g,
                                   const Evaluator& evaluator, const MonteCarloOptions& options,
                                   const MonteCarloState* resume,
                                   const std::function<void(const MonteCarloState&)>& on_batch,
                                   const ProgressFunction& progress) {
  if (!options.valid()) throw std::invalid_argument("MonteCarloOptions: invalid");
  MonteCarloResult result;
  if (resume) result.state = *resume;
  MonteCarloState& s = result.state;
  const PhiloxStream stream(options.seed, kStreamMonteCarlo);
  auto cov_of = [](const MonteCarloState& st) {
    if (st.failures == 0) return std::numeric_limits<double>::infinity();
    const double p = static_cast<double>(st.failures) / static_cast<double>(st.samples);
    return std::sqrt((1 - p) / (static_cast<double>(st.samples) * p));
  };
  auto done = [&] {
    return s.samples >= options.max_samples ||
           (options.target_cov > 0 && cov_of(s) <= options.target_cov);
  };
  while (!done()) {
    const std::uint64_t first = s.samples;
    const std::uint64_t count = std::min(options.batch, options.max_samples - first);
    const auto values = evaluator.evaluate(
        count, dimension,
        [&](std::uint64_t i, std::span<double> u) { stream.normals(first + i, u); }, g);
    result.model_calls += count;
    for (std::uint64_t i = 0; i < count; ++i) {
      if (values[i].g < 0) ++s.failures;
      if (!values[i].ok()) {
        SolverFailure f{first + i, std::vector<double>(dimension), values[i].error};
        stream.normals(first + i, f.u);
        s.solver_failures.push_back(std::move(f));
      }
    }
    s.samples += count;
    if (on_batch) on_batch(s);
    if (progress)
      progress(s.samples, options.max_samples,
               static_cast<double>(s.failures) / static_cast<double>(s.samples));
  }
  result.p_failure = static_cast<double>(s.failures) / static_cast<double>(s.samples);
  clopper_pearson(s.failures, s.samples, options.confidence, result.ci_low, result.ci_high);
  result.cov = cov_of(s);
  result.reached_target_cov = options.target_cov > 0 && result.cov <= options.target_cov;
  return result;
}

// ---------------------------------------------------------------------------------------
// FORM
// ---------------------------------------------------------------------------------------

bool FormOptions::valid() const {
  return gradient_step > 0 && std::isfinite(gradient_step) && max_iterations > 0 &&
         tolerance_u > 0 && tolerance_g > 0;
}

FormResult form(int d, const LimitStateFunction& g, const Evaluator& evaluator,
                const FormOptions& options) {
  if (!options.valid()) throw std::invalid_argument("FormOptions: invalid");
  if (d < 1) throw std::invalid_argument("form: dimension must be >= 1");
  FormResult r;
  const double h = options.gradient_step;
  auto require = [](const Evaluation& e, std::span<const double> u) {
    if (!e.ok()) {
      std::string where;
      for (double x : u) where += (where.empty() ? "" : ", ") + std::to_string(x);
      throw NumericalError("FORM: the limit state failed at u = (" + where + "): " + e.error);
    }
    return e.g;
  };
  // g at u and the central-difference gradient: one batch of 2d + 1 points.
  auto value_and_gradient = [&](const std::vector<double>& u, std::vector<double>& grad) {
    const auto values = evaluator.evaluate(
        2 * d + 1, d,
        [&](std::uint64_t i, std::span<double> p) {
          std::copy(u.begin(), u.end(), p.begin());
          if (i > 0) p[(i - 1) / 2] += (i % 2 == 1 ? h : -h);
        },
        g);
    r.model_calls += 2 * d + 1;
    std::vector<double> p(u);
    for (int k = 0; k < d; ++k) {
      p[k] = u[k] + h;
      const double plus = require(values[1 + 2 * k], p);
      p[k] = u[k] - h;
      const double minus = require(values[2 + 2 * k], p);
      p[k] = u[k];
      grad[k] = (plus - minus) / (2 * h);
    }
    return require(values[0], u);
  };
  auto value = [&](const std::vector<double>& u) {
    const auto values = evaluator.evaluate(
        1, d, [&](std::uint64_t, std::span<double> p) { std::copy(u.begin(), u.end(), p.begin()); },
        g);
    ++r.model_calls;
    return require(values[0], u);
  };

  std::vector<double> u(d, 0.0), grad(d);
  double gu = value_and_gradient(u, grad);
  r.g_at_origin = gu;
  const double g_scale = std::max(std::abs(gu), 1e-300);
  for (r.iterations = 1; r.iterations <= options.max_iterations; ++r.iterations) {
    const double gg = dot(grad, grad);
    if (!(gg > 0)) throw NumericalError("FORM: the gradient of the limit state vanishes");
    // HL-RF: u_new = [(grad.u - g)/|grad|^2] grad; search direction d = u_new - u.
    const double factor = (dot(grad, u) - gu) / gg;
    std::vector<double> target(d), dir(d);
    for (int k = 0; k < d; ++k) {
      target[k] = factor * grad[k];
      dir[k] = target[k] - u[k];
    }
    // Armijo on the merit m = |u|^2/2 + c |g|, c > |u|/|grad| (Zhang & Der Kiureghian).
    const double norm_grad = std::sqrt(gg);
    const double c = 2 * std::sqrt(dot(u, u)) / norm_grad + 10;
    auto merit = [&](const std::vector<double>& x, double gx) {
      return 0.5 * dot(x, x) + c * std::abs(gx);
    };
    const double m0 = merit(u, gu);
    // Directional derivative of the merit along dir (g' = grad.dir).
    const double slope = dot(u, dir) + c * (gu >= 0 ? 1 : -1) * dot(grad, dir);
    double step = 1;
    std::vector<double> trial(d);
    double g_trial = 0;
    for (int ls = 0; ls < 20; ++ls) {
      for (int k = 0; k < d; ++k) trial[k] = u[k] + step * dir[k];
      g_trial = value(trial);
      if (merit(trial, g_trial) <= m0 + 0.5 * step * std::min(slope, 0.0) || step < 1e-6) break;
      step *= 0.5;
    }
    double change = 0;
    for (int k = 0; k < d; ++k) change += (trial[k] - u[k]) * (trial[k] - u[k]);
    u = trial;
    gu = value_and_gradient(u, grad);
    if (std::sqrt(change) <= options.tolerance_u && std::abs(gu) <= options.tolerance_g * g_scale) {
      r.converged = true;
      break;
    }
  }
  r.iterations = std::min(r.iterations, options.max_iterations);
  r.design_point = u;
  r.g_at_design_point = gu;
  const double norm_grad = std::sqrt(dot(grad, grad));
  r.alpha.resize(d);
  for (int k = 0; k < d; ++k) r.alpha[k] = -grad[k] / norm_grad;
  r.beta = std::sqrt(dot(u, u));
  if (r.g_at_origin < 0) r.beta = -r.beta;  // the median point fails: beta < 0
  r.p_failure = gsl_cdf_ugaussian_P(-r.beta);
  return r;
}

// ---------------------------------------------------------------------------------------
// FORM check
// ---------------------------------------------------------------------------------------

bool FormCheckOptions::valid() const {
  return points_per_ray >= 3 && refine_points >= 4 && refine_points % 2 == 0 && levels >= 1 &&
         std::isfinite(smooth_ratio) && smooth_ratio > 1 && std::isfinite(floor) && floor > 0;
}

FormCheck check_form(int d, const LimitStateFunction& g, const Evaluator& evaluator,
                     const FormResult& result, const FormCheckOptions& options) {
  if (!options.valid()) throw std::invalid_argument("FormCheckOptions: invalid");
  if (d < 1 || static_cast<int>(result.design_point.size()) != d)
    throw std::invalid_argument("check_form: the FORM result's dimension differs");
  FormCheck check;
  const double g0 = result.g_at_origin;
  const double radius = std::max(std::abs(result.beta), 3.0);
  // Rays: to the design point (when it is off the origin), then -e_k and +e_k.
  std::vector<std::pair<int, int>> rays;  // (axis, sign); axis -1: the design point's ray
  const double norm_star = std::sqrt(dot(result.design_point, result.design_point));
  if (norm_star > 0) rays.emplace_back(-1, 1);
  for (int k = 0; k < d; ++k) {
    rays.emplace_back(k, -1);
    rays.emplace_back(k, 1);
  }
  auto point_on = [&](const std::pair<int, int>& ray, double r, std::span<double> u) {
    if (ray.first < 0) {
      for (int k = 0; k < d; ++k) u[k] = r * result.design_point[k] / norm_star;
    } else {
      std::fill(u.begin(), u.end(), 0.0);
      u[ray.first] = ray.second * r;
    }
  };
  // Records a finding of `kind` on `ray` at radius r where g = value.
  auto add_finding = [&](FormCheckFinding::Kind kind, const std::pair<int, int>& ray, double r,
                         double value) -> FormCheckFinding& {
    FormCheckFinding& f = check.findings.emplace_back();
    f.kind = kind;
    f.axis = ray.first;
    f.sign = ray.second;
    f.radius = r;
    f.g = value;
    return f;
  };
  // Evaluates the radii on a ray; false (and a finding) when a solve failed.
  auto evaluate_ray = [&](const std::pair<int, int>& ray, const std::vector<double>& radii,
                          std::vector<double>& values) {
    const auto e = evaluator.evaluate(
        radii.size(), d, [&](std::uint64_t i, std::span<double> u) { point_on(ray, radii[i], u); },
        g);
    check.model_calls += radii.size();
    values.resize(radii.size());
    for (std::size_t i = 0; i < radii.size(); ++i) {
      if (!e[i].ok()) {
        add_finding(FormCheckFinding::Kind::solver_failure, ray, radii[i], e[i].g).message =
            e[i].error;
        return false;
      }
      values[i] = e[i].g;
    }
    return true;
  };
  // The largest |second difference| of equally spaced values and its centre index.
  auto largest_second_difference = [](const std::vector<double>& v, std::size_t& at) {
    double best = -1;
    for (std::size_t j = 1; j + 1 < v.size(); ++j) {
      const double dj = std::abs(v[j + 1] - 2 * v[j] + v[j - 1]);
      if (dj > best) {
        best = dj;
        at = j;
      }
    }
    return best;
  };

  const int n = options.points_per_ray;
  for (const auto& ray : rays) {
    std::vector<double> radii(n), values;
    for (int i = 0; i < n; ++i) radii[i] = radius * (i + 1) / n;
    if (!evaluate_ray(ray, radii, values)) continue;
    radii.insert(radii.begin(), 0.0);
    values.insert(values.begin(), g0);
    // A failure point nearer than |beta|: u* is not the nearest point of the failure domain.
    if (g0 > 0) {
      for (int i = 1; i <= n; ++i) {
        if (values[i] < 0 && radii[i] < std::abs(result.beta) * (1 - 1e-9)) {
          add_finding(FormCheckFinding::Kind::nearer_failure, ray, radii[i], values[i]);
          break;
        }
      }
    }
    const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
    const double noise_floor = options.floor * (std::abs(g0) + (*hi - *lo));
    std::size_t at = 0;
    double dmax = largest_second_difference(values, at);
    if (!(dmax > noise_floor)) continue;  // straight to the noise floor: smooth
    bool smooth = false, failed = false;
    double fall = 0;
    for (int level = 0; level < options.levels && !smooth; ++level) {
      // Refine the two steps about the centre of the largest second difference.
      const double a = radii[at - 1], b = radii[at + 1];
      const int m = options.refine_points;
      std::vector<double> fine(m + 1), fine_values;
      for (int i = 0; i <= m; ++i) fine[i] = a + (b - a) * i / m;
      if (!evaluate_ray(ray, fine, fine_values)) {
        failed = true;
        break;
      }
      radii = std::move(fine);
      values = std::move(fine_values);
      const double dfine = largest_second_difference(values, at);
      fall = dfine > 0 ? dmax / dfine : std::numeric_limits<double>::infinity();
      dmax = dfine;
      smooth = !(dmax > noise_floor) || fall >= options.smooth_ratio;
    }
    if (smooth || failed) continue;
    FormCheckFinding& f =
        add_finding(FormCheckFinding::Kind::slope_jump, ray, radii[at], values[at]);
    f.second_difference = dmax;
    f.fall_ratio = fall;
  }
  return check;
}

// ---------------------------------------------------------------------------------------
// Design-point search
// ---------------------------------------------------------------------------------------

bool DesignPointSearchOptions::valid() const {
  return directions_per_dimension >= 0 && radii >= 2 && bisections >= 0 &&
         polish_evaluations_per_dimension >= 0 && std::isfinite(polish_tolerance_u) &&
         polish_tolerance_u > 0 && std::isfinite(move_tolerance) && move_tolerance >= 0 &&
         std::isfinite(max_radius) && max_radius > 0;
}

DesignPointSearch search_design_point(int d, const LimitStateFunction& g,
                                      const Evaluator& evaluator, const FormResult& local,
                                      const DesignPointSearchOptions& options) {
  if (!options.valid()) throw std::invalid_argument("DesignPointSearchOptions: invalid");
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

  // Directions: the ray to u*, then -e_k, +e_k, then uniform on the sphere.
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
    struct Polish {
      std::function<double(const double*)> constraint;
    } polish;
    polish.constraint = [&](const double* x) {
      std::vector<double> u(x, x + d);
      const Evaluation values = evaluate_point(u);
      if (!values.ok()) {
        s.solver_failures.push_back({probe_index++, u, values.error});
        throw nlopt::forced_stop();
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
    nlopt::opt opt(nlopt::LN_COBYLA, static_cast<unsigned>(d));
    opt.set_min_objective(
        [](const std::vector<double>& x, std::vector<double>&, void*) { return 0.5 * dot(x, x); },
        nullptr);
    opt.add_inequality_constraint(
        [](const std::vector<double>& x, std::vector<double>&, void* data) {
          return static_cast<Polish*>(data)->constraint(x.data());
        },
        &polish, 0.0);
    opt.set_xtol_abs(options.polish_tolerance_u);
    opt.set_maxeval(budget);
    opt.set_initial_step(std::max(0.05 * std::sqrt(best_norm2), 10 * options.polish_tolerance_u));
    std::vector<double> x = best;
    double value = 0;
    try {
      s.polish_status = nlopt_result_to_string(static_cast<nlopt_result>(opt.optimize(x, value)));
    } catch (const nlopt::forced_stop&) {
      s.polish_status = "NLOPT_FORCED_STOP (a solve failed)";
    } catch (const nlopt::roundoff_limited&) {
      s.polish_status = "NLOPT_ROUNDOFF_LIMITED";
    } catch (const std::runtime_error&) {
      s.polish_status = "NLOPT_FAILURE";
    }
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

// ---------------------------------------------------------------------------------------
// Importance sampling
// ---------------------------------------------------------------------------------------

bool ImportanceOptions::valid() const {
  return max_samples > 0 && batch > 0 && std::isfinite(target_cov) && target_cov >= 0;
}

ImportanceResult importance_sampling(int d, const LimitStateFunction& g, const Evaluator& evaluator,
                                     std::span<const double> centre,
                                     const ImportanceOptions& options,
                                     const ImportanceState* resume,
                                     const std::function<void(const ImportanceState&)>& on_batch,
                                     const ProgressFunction& progress) {
  if (!options.valid()) throw std::invalid_argument("ImportanceOptions: invalid");
  if (static_cast<int>(centre.size()) != d)
    throw std::invalid_argument("importance_sampling: centre has the wrong dimension");
  ImportanceResult r;
  if (resume) r.state = *resume;
  ImportanceState& s = r.state;
  const PhiloxStream stream(options.seed, kStreamImportance);
  const std::vector<double> c(centre.begin(), centre.end());
  const double half_cc = 0.5 * dot(c, c);
  auto sample = [&](std::uint64_t index, std::span<double> u) {
    stream.normals(index, u);
    for (int k = 0; k < d; ++k) u[k] += c[k];
  };
  auto estimate = [&](double& p, double& cov, double& se) {
    const double n = static_cast<double>(s.samples);
    p = s.sum_w / n;
    const double var = std::max(0.0, s.sum_w2 / n - p * p) / n;  // of the mean
    se = std::sqrt(var);
    cov = p > 0 ? se / p : std::numeric_limits<double>::infinity();
  };
  auto done = [&] {
    if (s.samples >= options.max_samples) return true;
    if (options.target_cov <= 0 || s.samples == 0) return false;
    double p, cov, se;
    estimate(p, cov, se);
    return cov <= options.target_cov;
  };
  std::vector<double> u(d);
  while (!done()) {
    const std::uint64_t first = s.samples;
    const std::uint64_t count = std::min(options.batch, options.max_samples - first);
    const auto values = evaluator.evaluate(
        count, d, [&](std::uint64_t i, std::span<double> p) { sample(first + i, p); }, g);
    r.model_calls += count;
    for (std::uint64_t i = 0; i < count; ++i) {  // in index order: the sums are reproducible
      if (!(values[i].g < 0)) continue;
      sample(first + i, u);
      const double w = std::exp(half_cc - dot(u, c));
      ++s.hits;
      s.sum_w += w;
      s.sum_w2 += w * w;
      if (!values[i].ok()) s.solver_failures.push_back({first + i, u, values[i].error});
    }
    s.samples += count;
    if (on_batch) on_batch(s);
    if (progress)
      progress(s.samples, options.max_samples, s.sum_w / static_cast<double>(s.samples));
  }
  double se;
  estimate(r.p_failure, r.cov, se);
  const double z = z_two_sided(0.95);
  r.ci_low = std::max(0.0, r.p_failure - z * se);
  r.ci_high = std::min(1.0, r.p_failure + z * se);
  r.reached_target_cov = options.target_cov > 0 && r.cov <= options.target_cov;
  return r;
}

// ---------------------------------------------------------------------------------------
// Subset simulation
// ---------------------------------------------------------------------------------------

bool SubsetOptions::valid() const {
  if (!(p0 > 0 && p0 < 1 && samples_per_level > 1 && max_levels >= 1 && proposal_width > 0))
    return false;
  const double chains = static_cast<double>(samples_per_level) * p0;
  const double length = 1 / p0;
  return chains >= 1 && std::abs(chains - std::round(chains)) < 1e-9 &&
         std::abs(length - std::round(length)) < 1e-9;
}

SubsetResult subset_simulation(int d, const LimitStateFunction& g, const Evaluator& evaluator,
                               const SubsetOptions& options, const ProgressFunction& progress) {
  if (!options.valid())
    throw std::invalid_argument("SubsetOptions: p0 in (0, 1) with N p0 and 1/p0 integers");
  const std::uint64_t n = options.samples_per_level;
  const std::uint64_t chains = static_cast<std::uint64_t>(std::llround(n * options.p0));
  const std::uint64_t length = n / chains;  // states per chain, the seed included
  SubsetResult r;

  // Level 0: direct Monte Carlo.
  const PhiloxStream start(options.seed, kStreamSubsetStart);
  const PhiloxStream moves(options.seed, kStreamSubsetChains);
  std::vector<std::vector<double>> points(n, std::vector<double>(d));
  std::vector<double> values(n);
  {
    const auto ev = evaluator.evaluate(
        n, d, [&](std::uint64_t i, std::span<double> u) { start.normals(i, u); }, g);
    r.model_calls += n;
    for (std::uint64_t i = 0; i < n; ++i) {
      start.normals(i, points[i]);
      values[i] = ev[i].g;
      if (!ev[i].ok()) r.solver_failures.push_back({i, points[i], ev[i].error});
    }
  }
  double p = 1, cov2 = 0;
  double acceptance = 0;
  // The correlation factor gamma of a level from the chain indicators (Au & Beck eq. 29);
  // chain c's states are at indices c*length .. c*length + length - 1.
  auto gamma_of = [&](const std::vector<char>& ind, double pj, bool from_chains) {
    if (!from_chains) return 0.0;
    double gamma = 0;
    const double r0 = pj * (1 - pj);
    if (!(r0 > 0)) return 0.0;
    for (std::uint64_t tau = 1; tau < length; ++tau) {
      double sum = 0;
      for (std::uint64_t c = 0; c < chains; ++c)
        for (std::uint64_t k = 0; k + tau < length; ++k)
          sum += ind[c * length + k] * ind[c * length + k + tau];
      const double rt = sum / static_cast<double>(n - tau * chains) - pj * pj;
      gamma += 2 * (1 - static_cast<double>(tau * chains) / static_cast<double>(n)) * rt / r0;
    }
    return std::max(0.0, gamma);
  };

  for (int level = 0;; ++level) {
    // Sort by g (stable on the index: ties keep the order, reproducibly).
    std::vector<std::uint64_t> order(n);
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(),
                     [&](std::uint64_t a, std::uint64_t b) { return values[a] < values[b]; });
    const double b = 0.5 * (values[order[chains - 1]] + values[order[chains]]);
    const bool last = !(b > 0) || level + 1 >= options.max_levels;
    const double threshold = last ? 0.0 : b;
    std::vector<char> ind(n);
    std::uint64_t below = 0;
    for (std::uint64_t i = 0; i < n; ++i) {
      ind[i] = values[i] < threshold || (threshold > 0 && values[i] == kMinusInf) ? 1 : 0;
      below += ind[i];
    }
    const double pj = last ? static_cast<double>(below) / static_cast<double>(n) : options.p0;
    const double gamma = gamma_of(ind, pj, level > 0);
    const double cj2 = pj > 0 ? (1 - pj) / (static_cast<double>(n) * pj) * (1 + gamma)
                              : std::numeric_limits<double>::infinity();
    r.levels.push_back({threshold, pj, std::sqrt(cj2), level > 0 ? acceptance : 0.0});
    p *= pj;
    cov2 += cj2;
    if (progress) progress(r.model_calls, 0, p);
    if (last) {
      r.reached_failure_domain = !(b > 0);
      break;
    }

    // Seeds: the N p0 lowest; chain c starts at seed c and makes length - 1 moves.
    std::vector<std::vector<double>> next_points(n, std::vector<double>(d));
    std::vector<double> next_values(n);
    for (std::uint64_t c = 0; c < chains; ++c) {
      next_points[c * length] = points[order[c]];
      next_values[c * length] = values[order[c]];
    }
    std::uint64_t accepted = 0;
    const double w = options.proposal_width;
    for (std::uint64_t k = 1; k < length; ++k) {
      // Candidate of chain c at step k: modified Metropolis, component by component, on the
      // standard normal target; counter (step k, level, chain c), 2d uniforms.
      auto candidate = [&](std::uint64_t c, std::span<double> out) {
        const std::vector<double>& cur = next_points[c * length + k - 1];
        std::vector<double> rnd(2 * d);
        moves.uniforms(k, rnd, static_cast<std::uint32_t>(level), static_cast<std::uint32_t>(c));
        for (int i = 0; i < d; ++i) {
          const double xi = cur[i] + w * (2 * rnd[i] - 1);
          const double ratio = std::exp(0.5 * (cur[i] * cur[i] - xi * xi));
          out[i] = rnd[d + i] < ratio ? xi : cur[i];
        }
      };
      // Chains whose candidate equals the current state need no evaluation; evaluating them
      // anyway keeps the batch simple and the call count an upper bound of the real need.
      std::vector<std::vector<double>> cand(chains, std::vector<double>(d));
      std::vector<char> moved(chains);
      for (std::uint64_t c = 0; c < chains; ++c) {
        candidate(c, cand[c]);
        moved[c] = cand[c] != next_points[c * length + k - 1];
      }
      std::vector<std::uint64_t> to_eval;
      for (std::uint64_t c = 0; c < chains; ++c)
        if (moved[c]) to_eval.push_back(c);
      const auto ev = evaluator.evaluate(
          to_eval.size(), d,
          [&](std::uint64_t i, std::span<double> u) {
            std::copy(cand[to_eval[i]].begin(), cand[to_eval[i]].end(), u.begin());
          },
          g);
      r.model_calls += to_eval.size();
      std::vector<char> stay(chains, 1);
      std::vector<double> cand_value(chains);
      for (std::size_t j = 0; j < to_eval.size(); ++j) {
        const std::uint64_t c = to_eval[j];
        if (!ev[j].ok())
          r.solver_failures.push_back(
              {(static_cast<std::uint64_t>(level + 1) << 40) | (c << 8) | k, cand[c], ev[j].error});
        if (ev[j].g <= b) {
          stay[c] = 0;
          cand_value[c] = ev[j].g;
        }
      }
      for (std::uint64_t c = 0; c < chains; ++c) {
        const std::uint64_t at = c * length + k;
        if (stay[c]) {
          next_points[at] = next_points[at - 1];
          next_values[at] = next_values[at - 1];
        } else {
          next_points[at] = cand[c];
          next_values[at] = cand_value[c];
          ++accepted;
        }
      }
    }
    acceptance = static_cast<double>(accepted) / static_cast<double>(chains * (length - 1));
    points.swap(next_points);
    values.swap(next_values);
  }
  r.p_failure = p;
  r.cov = std::sqrt(cov2);
  // Lognormal 95 % interval: ln P ~ N(ln P, ln(1 + cov^2)).
  const double s = std::sqrt(std::log1p(cov2));
  const double z = z_two_sided(0.95);
  r.ci_low = p * std::exp(-z * s);
  r.ci_high = std::min(1.0, p * std::exp(z * s));
  return r;
}

// ---------------------------------------------------------------------------------------
// Sobol indices
// ---------------------------------------------------------------------------------------

bool SobolOptions::valid() const {
  return samples >= 2;
}

SobolResult sobol_indices(int d, const LimitStateFunction& g, const Evaluator& evaluator,
                          const SobolOptions& options, const ProgressFunction& progress) {
  if (!options.valid()) throw std::invalid_argument("SobolOptions: samples >= 2");
  const std::uint64_t n = options.samples;
  const PhiloxStream sa(options.seed, kStreamSobolA), sb(options.seed, kStreamSobolB);
  // Point j of row i: j = 0 A, 1 B, 2 + k A with column k from B.
  const std::uint64_t per_row = static_cast<std::uint64_t>(d) + 2;
  auto point = [&](std::uint64_t idx, std::span<double> u) {
    const std::uint64_t i = idx / per_row, j = idx % per_row;
    if (j == 1) {
      sb.normals(i, u);
      return;
    }
    sa.normals(i, u);
    if (j >= 2) {
      std::vector<double> bu(d);
      sb.normals(i, bu);
      u[j - 2] = bu[j - 2];
    }
  };
  SobolResult r;
  std::vector<double> fa(n), fb(n), fab(n * d);
  // In batches of rows, for progress and memory of the evaluations.
  const std::uint64_t rows_per_batch = 256;
  for (std::uint64_t row0 = 0; row0 < n; row0 += rows_per_batch) {
    const std::uint64_t rows = std::min(rows_per_batch, n - row0);
    const auto ev = evaluator.evaluate(
        rows * per_row, d,
        [&](std::uint64_t i, std::span<double> u) { point(row0 * per_row + i, u); }, g);
    r.model_calls += rows * per_row;
    for (std::uint64_t i = 0; i < rows * per_row; ++i) {
      if (!ev[i].ok()) {
        std::vector<double> u(d);
        point(row0 * per_row + i, u);
        std::string where;
        for (double x : u) where += (where.empty() ? "" : ", ") + std::to_string(x);
        throw NumericalError("Sobol: the limit state failed at sample " +
                             std::to_string(row0 * per_row + i) + ", u = (" + where +
                             "): " + ev[i].error);
      }
      const std::uint64_t row = row0 + i / per_row, j = i % per_row;
      if (j == 0)
        fa[row] = ev[i].g;
      else if (j == 1)
        fb[row] = ev[i].g;
      else
        fab[row * d + (j - 2)] = ev[i].g;
    }
    if (progress) progress(row0 + rows, n, 0);
  }
  // Mean and variance over A and B together (2N values), by a shifted sum for accuracy.
  const double shift = fa[0];
  double s1 = 0, s2 = 0;
  for (std::uint64_t i = 0; i < n; ++i) {
    s1 += (fa[i] - shift) + (fb[i] - shift);
    s2 += (fa[i] - shift) * (fa[i] - shift) + (fb[i] - shift) * (fb[i] - shift);
  }
  const double m = 2.0 * static_cast<double>(n);
  r.mean = shift + s1 / m;
  r.variance = (s2 - s1 * s1 / m) / (m - 1);
  if (!(r.variance > 0)) throw NumericalError("Sobol: the limit state has zero variance");
  r.first.resize(d);
  r.total.resize(d);
  r.first_se.resize(d);
  r.total_se.resize(d);
  const double nd = static_cast<double>(n);
  for (int k = 0; k < d; ++k) {
    double sf = 0, sf2 = 0, st = 0, st2 = 0;
    for (std::uint64_t i = 0; i < n; ++i) {
      const double yf = fb[i] * (fab[i * d + k] - fa[i]);  // Saltelli 2010 (b)
      const double yt = 0.5 * (fa[i] - fab[i * d + k]) * (fa[i] - fab[i * d + k]);  // Jansen
      sf += yf, sf2 += yf * yf, st += yt, st2 += yt * yt;
    }
    r.first[k] = sf / nd / r.variance;
    r.total[k] = st / nd / r.variance;
    r.first_se[k] = std::sqrt(std::max(0.0, sf2 / nd - (sf / nd) * (sf / nd)) / nd) / r.variance;
    r.total_se[k] = std::sqrt(std::max(0.0, st2 / nd - (st / nd) * (st / nd)) / nd) / r.variance;
  }
  return r;
}

// ---------------------------------------------------------------------------------------
// Evidence
// ---------------------------------------------------------------------------------------

bool EvidenceOptions::valid() const {
  return trials > 0 && successes <= trials && confidence > 0 && confidence < 1 &&
         std::isfinite(prior_weight) && prior_weight >= 0;
}

EvidenceResult combine_evidence(double model_p_failure, const EvidenceOptions& o) {
  if (!o.valid())
    throw std::invalid_argument(
        "evidence: expected 0 <= successes <= trials, trials > 0, confidence in (0, 1), prior "
        "weight >= 0");
  if (!(model_p_failure >= 0 && model_p_failure <= 1))
    throw std::invalid_argument("evidence: the model's P_f must be in [0, 1]");
  EvidenceResult e;
  e.successes = o.successes;
  e.trials = o.trials;
  e.confidence = o.confidence;
  const double s = static_cast<double>(o.successes), n = static_cast<double>(o.trials);
  const double f = n - s;
  const double alpha = 1 - o.confidence;
  // One-sided Clopper-Pearson: R_L = Beta^-1(alpha; s, f + 1); s = n gives alpha^(1/n).
  e.reliability_lower_bound = o.successes == 0 ? 0.0 : beta_quantile(alpha, s, f + 1);
  const double r_model = 1 - model_p_failure;
  e.prior_a = 1 + o.prior_weight * r_model;
  e.prior_b = 1 + o.prior_weight * model_p_failure;
  e.posterior_a = e.prior_a + s;
  e.posterior_b = e.prior_b + f;
  e.posterior_mean = e.posterior_a / (e.posterior_a + e.posterior_b);
  e.posterior_lower_bound = beta_quantile(alpha, e.posterior_a, e.posterior_b);
  // P(X <= f), X ~ Binomial(n, P_f): a record at least this good under the model.
  e.record_probability =
      gsl_cdf_binomial_P(static_cast<unsigned>(f), model_p_failure, static_cast<unsigned>(n));
  e.contradicts_model = e.record_probability < alpha;
  return e;
}

}  // namespace soilpen
