// The check of FORM's premises along rays (reliability.hpp).
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include "methods_detail.hpp"
#include "soilpen/reliability/reliability.hpp"

namespace soilpen {

using namespace reliability_detail;

// ---------------------------------------------------------------------------------------
// FORM check
// ---------------------------------------------------------------------------------------

void FormCheckOptions::validate() const {
  check_option(points_per_ray >= 3, "FormCheckOptions.points_per_ray", ">= 3", points_per_ray);
  check_option(refine_points >= 4 && refine_points % 2 == 0, "FormCheckOptions.refine_points",
               "an even number >= 4", refine_points);
  check_option(levels >= 1, "FormCheckOptions.levels", ">= 1", levels);
  check_option(std::isfinite(smooth_ratio) && smooth_ratio > 1, "FormCheckOptions.smooth_ratio",
               "a finite ratio > 1", smooth_ratio);
  check_option(std::isfinite(floor) && floor > 0, "FormCheckOptions.floor", "a finite floor > 0",
               floor);
}

bool FormCheckOptions::valid() const { return valid_options(*this); }

FormCheck check_form(int d, const LimitStateFunction& g, const Evaluator& evaluator,
                     const FormResult& result, const FormCheckOptions& options) {
  options.validate();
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

}  // namespace soilpen
