#include "soilpen/fitting/cap_pareto.hpp"

#include <algorithm>
#include <numeric>
#include <optional>
#include <random>
#include <stdexcept>
#include <string_view>

#include "cap_problem.hpp"
#include "numerics/option_check.hpp"
#include "soilpen/numerics/optimize.hpp"

namespace soilpen {

void CapParetoOptions::validate() const {
  constexpr std::string_view type = "CapParetoOptions";
  calibration.validate();
  detail::require_option(samples >= 1 && samples <= 1000000, type, "samples", samples,
                         "1 to 1000000 points");
  detail::require_option(refinements >= 0 && refinements <= 10000, type, "refinements", refinements,
                         "0 to 10000 runs");
  detail::require_option(local_evaluations >= 1, type, "local_evaluations", local_evaluations,
                         "a budget >= 1");
}

int CapParetoPoint::met() const {
  return static_cast<int>(std::count(violation.begin(), violation.end(), 0.0));
}

std::string CapParetoPoint::met_ids() const {
  std::string ids;
  for (std::size_t i = 0; i < violation.size(); ++i)
    if (violation[i] == 0) ids += (ids.empty() ? "S" : " S") + std::to_string(i + 1);
  return ids.empty() ? "none" : ids;
}

double CapParetoPoint::total() const {
  return std::accumulate(violation.begin(), violation.end(), 0.0);
}

bool dominates(const std::array<double, 6>& a, const std::array<double, 6>& b) {
  bool better = false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i] > b[i]) return false;
    better = better || a[i] < b[i];
  }
  return better;
}

int CapParetoFront::best_met() const {
  int best = 0;
  for (const CapParetoPoint& p : points) best = std::max(best, p.met());
  return best;
}

namespace {

// A uniform double in [0, 1) from 53 bits of the engine (portable: the standard's
// distributions are not specified bit for bit).
double unit(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

// The non-dominated subset of `archive`, sorted by results met (most first), then total
// violation, then the order found (a stable sort: the same archive, the same front).
std::vector<CapParetoPoint> non_dominated(const std::vector<CapParetoPoint>& archive) {
  std::vector<CapParetoPoint> front;
  for (std::size_t i = 0; i < archive.size(); ++i) {
    bool dominated = false;
    for (std::size_t j = 0; j < archive.size() && !dominated; ++j)
      dominated = j != i && dominates(archive[j].violation, archive[i].violation);
    // Equal violation vectors: keep the first found only.
    for (std::size_t j = 0; j < i && !dominated; ++j)
      dominated = archive[j].violation == archive[i].violation;
    if (!dominated) front.push_back(archive[i]);
  }
  std::stable_sort(front.begin(), front.end(),
                   [](const CapParetoPoint& a, const CapParetoPoint& b) {
                     if (a.met() != b.met()) return a.met() > b.met();
                     return a.total() < b.total();
                   });
  return front;
}

// Weights of refinement r: S(k+1) weighted 10 for k = r mod 7 < 6, all alike for k = 6.
std::array<double, 6> refinement_weights(int r) {
  std::array<double, 6> w{1, 1, 1, 1, 1, 1};
  if (r % 7 < 6) w[r % 7] = 10;
  return w;
}

double weighted(const std::array<double, 6>& w, const std::array<double, 6>& v) {
  double sum = 0;
  for (std::size_t i = 0; i < v.size(); ++i) sum += w[i] * v[i];
  return sum;
}

}  // namespace

CapParetoFront cap_pareto_front(const Imitator& imitator, const ResistanceLaw& law,
                                const CapParetoOptions& options) {
  if (!imitator.cap) throw std::invalid_argument("cap_pareto_front: the imitator has no cap");
  options.validate();
  const CapCalibrationOptions& cal = options.calibration;
  const cap_detail::CalibrationProblem problem{&imitator, &law, &cal};
  const std::vector<FreeConstant> constants = cap_detail::cap_free_constants(imitator, cal.checks);
  CapParetoFront out;
  for (const FreeConstant& c : constants) {
    out.free_names.push_back(c.name);
    out.lower.push_back(c.lower);
    out.upper.push_back(c.upper);
  }
  std::vector<CapParetoPoint> archive;
  // Evaluates a cap, archives it when it meets the handling constraint, and returns its
  // violations, or nothing for an unsafe cap.
  const auto evaluate = [&](const std::vector<double>& x) -> std::optional<CapParetoPoint> {
    const Imitator candidate = problem.imitator_for(x);
    const cap_detail::CapAssessment assessed =
        cap_detail::assess_cap(candidate, law, cal.checks, cal.handling);
    const StudyChecks& checks = assessed.checks;
    const HandlingCheck& handling = assessed.handling;
    ++out.evaluations;
    if (!handling.met()) return std::nullopt;
    ++out.feasible;
    CapParetoPoint p{x, *candidate.cap, {}, handling.crush_onset_mps};
    for (std::size_t i = 0; i < 6; ++i) p.violation[i] = checks.checks[i].violation;
    archive.push_back(p);
    return p;
  };

  // Latin hypercube: per dimension a seeded permutation of the n strata, a uniform point in
  // each (Fisher-Yates with the engine's raw output: the same seed, the same screen).
  const std::size_t n = static_cast<std::size_t>(options.samples), d = constants.size();
  std::mt19937_64 rng(options.seed);
  std::vector<std::vector<std::size_t>> strata(d, std::vector<std::size_t>(n));
  for (auto& perm : strata) {
    std::iota(perm.begin(), perm.end(), std::size_t{0});
    for (std::size_t i = n; i > 1; --i) std::swap(perm[i - 1], perm[rng() % i]);
  }
  for (std::size_t i = 0; i < n; ++i) {
    std::vector<double> x(d);
    for (std::size_t j = 0; j < d; ++j) {
      const double u = (static_cast<double>(strata[j][i]) + unit(rng)) / static_cast<double>(n);
      x[j] = constants[j].lower + u * (constants[j].upper - constants[j].lower);
    }
    evaluate(x);
  }

  // Local refinements of weighted sums, each from the best front point for its weights not
  // yet used as a start (unsafe caps score above every safe one, as in calibrate_cap).
  std::vector<std::vector<double>> used;
  for (int r = 0; r < options.refinements; ++r) {
    const std::array<double, 6> w = refinement_weights(r);
    const std::vector<CapParetoPoint> front = non_dominated(archive);
    const CapParetoPoint* start = nullptr;
    for (const CapParetoPoint& p : front) {
      if (std::find(used.begin(), used.end(), p.values) != used.end()) continue;
      if (!start || weighted(w, p.violation) < weighted(w, start->violation)) start = &p;
    }
    if (!start) break;
    used.push_back(start->values);
    std::vector<FreeConstant> from = constants;
    // A point the local optimizer evaluated can lie past a bound by a rounding of its scaling
    // (80.36000000000001 for an upper bound of 80.36), which no start may.
    for (std::size_t j = 0; j < d; ++j)
      from[j].initial = std::clamp(start->values[j], from[j].lower, from[j].upper);
    OptimizerOptions local;
    local.global = GlobalMethod::none;
    local.local_evaluations = options.local_evaluations;
    local.local_xtol_rel = 1e-6;
    local.stop_value = 0;
    minimize(
        from,
        [&](const std::vector<double>& x) {
          const std::optional<CapParetoPoint> p = evaluate(x);
          return p ? weighted(w, p->violation) : kInfeasiblePenalty;
        },
        local);
  }
  out.points = non_dominated(archive);
  return out;
}

}  // namespace soilpen
