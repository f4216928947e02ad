#include "soilpen/soil/cavity_expansion.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>

#include "numerics/ode.hpp"
#include "numerics/roots.hpp"
#include "soilpen/errors.hpp"

namespace soilpen {

bool CavityExpansionOptions::valid() const {
  return std::isfinite(max_velocity_mps) && max_velocity_mps > 0 && samples >= 2 && rel_tol > 0 &&
         rel_tol < 1e-3;
}

namespace {

// State components: e_v, U, L.
enum { kStrain = 0, kVelocity = 1, kHoop = 2 };
constexpr double kWallGap = 1e-10;
constexpr double kFreezeRatio = 3;
// Relative difference of wall speeds below which two table points are the same speed.
constexpr double kSameSpeed = 1e-9;

struct Material {
  const Mat14Constants* soil;
  const HydrostatLaw* hydrostat;
  bool rigid_plastic;
  bool force_elastic = false;  ///< the elastic branch whatever the trial (locating yield)

  struct Response {
    double p, q, sigma_r;
    double d_sigma_d_strain;  // at fixed hoop stretch
    double d_sigma_d_hoop;
  };

  Response at(double strain, double hoop) const {
    const double p = hydrostat->pressure(strain);
    const double dp = hydrostat->tangent_modulus(strain);
    const double yield = soil->yield_stress_difference(p);
    const double g = soil->shear_modulus_Pa;
    const double trial = 2 * g * (strain + 3 * hoop);
    Response r{};
    r.p = p;
    if (rigid_plastic || (!force_elastic && trial >= yield)) {
      r.q = yield;
      r.d_sigma_d_strain = dp * (1 + 2.0 / 3.0 * soil->yield_slope(p));
      r.d_sigma_d_hoop = 0;
    } else {
      r.q = trial;
      r.d_sigma_d_strain = dp + 4.0 / 3.0 * g;
      r.d_sigma_d_hoop = 4 * g;
    }
    r.sigma_r = p + 2.0 / 3.0 * r.q;
    return r;
  }
};

struct WallState {
  double xi = 0;
  double sigma_r = 0;
  double strain = 0;
  double shock_xi = 0;  ///< > 0: the precursor ended in a compaction shock at this xi
};

// applies: the flow is supersonic at the yield point, so a shock stands there; wall: the
// solution behind it (none if the flow behind turns sonic before the wall).
struct YieldShock {
  bool applies = false;
  std::optional<WallState> wall;
};
YieldShock shock_at_yield(const Material& material, double density, double front_speed,
                          double xi_start, const double y_start[3], double rel_tol);

// Absolute tolerance of the hoop stretch L: 1e-8, or 1e-4 of the elastic strain at which a
// cohesive soil yields at zero pressure, Y(0)/(2G), when that is smaller (a stiff cohesive
// soil yields at strains ~1e-6: the yield point, where a shock may stand, must be resolved).
double hoop_abs_tol(const Material& material) {
  const double yield_strain =
      material.soil->yield_stress_difference(0.0) / (2 * material.soil->shear_modulus_Pa);
  return yield_strain > 0 ? std::min(1e-8, 1e-4 * yield_strain) : 1e-8;
}

// The balance laws solved for d/dxi of e_v and U at (xi, y); false outside the domain or
// where the flow is not subsonic (det >= 0: `supersonic`, with `elastic` the branch there).
struct FlowSlopes {
  double d_strain = 0, d_velocity = 0, hoop_rate = 0;
  bool supersonic = false, elastic = false;
};
bool flow_slopes(const Material& material, double density, double c2, double xi, const double* y,
                 FlowSlopes& out) {
  const double strain = y[kStrain], u = y[kVelocity], hoop = y[kHoop];
  if (!(xi > 0) || !(strain >= 0) || !std::isfinite(strain) ||
      !(strain < material.hydrostat->locking_strain))
    return false;
  const auto m = material.at(strain, hoop);
  const double rho = density * std::exp(strain);
  const double rel = u - xi;  // < 0 outside the wall
  out.hoop_rate = 1 / xi - 1 / (xi - u);
  out.elastic = m.d_sigma_d_hoop > 0;
  const double det = rho * c2 * rel * rel - m.d_sigma_d_strain;
  if (!(det < 0)) {
    out.supersonic = true;
    return false;
  }
  const double rhs_mass = -2 * u / xi;
  const double rhs_momentum = -2 * m.q / xi - m.d_sigma_d_hoop * out.hoop_rate;
  out.d_strain = (rhs_mass * rho * c2 * rel - rhs_momentum) / det;
  out.d_velocity = (rel * rhs_momentum - m.d_sigma_d_strain * rhs_mass) / det;
  return true;
}

// Integrates from xi0 (with state y0) inward to the cavity wall, U = xi. The front speed c
// scales xi = r/(c t). Returns nothing if the flow turns sonic first (no solution of this
// kind) -- the caller then tries the other regime.
// A precursor whose material yields where the plastic flow is supersonic cannot go on
// smoothly (the plastic wave is slower than the self-similar speed there): a compaction shock
// stands at the yield point (shock_at_yield). The right-hand side then fails on every trial
// state past yield and the integrator would crawl towards it; such a failure, on a step that
// starts elastic, is what hands over to shock_at_yield. Integrations behind a shock
// (allow_yield_shock false) start plastic and never hand over.
std::optional<WallState> integrate_to_wall(const Material& material, double density,
                                           double front_speed, double xi0, const double y0[3],
                                           double rel_tol, bool allow_yield_shock = true) {
  const double c2 = front_speed * front_speed;
  bool hoop_frozen = false;
  bool step_from_elastic = false;  // the last accepted state is on the elastic branch
  bool supersonic_yield = false;   // a trial state past yield was supersonic
  double last_tau = 0, last_y[3] = {y0[0], y0[1], y0[2]};
  // Independent variable tau = xi0 - xi (increasing); d/dtau = -d/dxi.
  auto rhs = [&](double tau, const double* y, double* dy) -> int {
    const double xi = xi0 - tau;
    FlowSlopes f;
    if (!flow_slopes(material, density, c2, xi, y, f)) {
      if (f.supersonic && step_from_elastic && !f.elastic) supersonic_yield = true;
      return 1;  // recoverable: CVODE retries with a smaller step
    }
    dy[kStrain] = -f.d_strain;
    dy[kVelocity] = -f.d_velocity;
    const double hoop_rate = f.hoop_rate;
    // Near the wall the hoop stretch diverges like -ln(xi - U)/3 while the material there is
    // deep in the plastic range, where L no longer enters the stresses. Once the elastic trial
    // shear exceeds kFreezeRatio x the strength on a particle stretched by e, it cannot fall
    // back below the strength before the wall (that would take the strength to triple at a
    // fixed stretch), so L is frozen: this keeps the integrator from crawling to the wall.
    // The switch is a latched mode change at a root (below), not a state test, so the
    // right-hand side stays smooth within each integration segment.
    dy[kHoop] = hoop_frozen ? 0.0 : -hoop_rate;
    return 0;
  };
  auto roots = [&](double tau, const double* y, double* g) {
    const double xi = xi0 - tau;
    // The wall is where U = xi. The hoop stretch L diverges there like -ln(xi - U)/3, which
    // would make the integrator crawl (Zeno) towards it; stop within kWallGap instead. The
    // stress gradient is finite at the wall, so the error in sigma_r is O(kWallGap).
    g[0] = xi - y[kVelocity] - kWallGap * xi;
    const auto m = material.at(std::max(0.0, y[kStrain]), y[kHoop]);
    const double rho = density * std::exp(y[kStrain]);
    const double rel = y[kVelocity] - xi;
    g[1] = rho * c2 * rel * rel - m.d_sigma_d_strain;  // reaches 0 at a sonic point
    const double trial = 2 * material.soil->shear_modulus_Pa * (y[kStrain] + 3 * y[kHoop]);
    g[2] = hoop_frozen ? 1.0 : std::min(y[kHoop] - 1.0, trial / (kFreezeRatio * m.q + 1.0) - 1.0);
  };
  // The start must be subsonic relative to the local wave speed (det < 0), or no inward
  // solution of this kind exists: e.g. a soil that yields at the first strain (2G above the
  // strength's pressure slope times K0) has no elastic precursor.
  {
    double dy[3];
    if (rhs(0.0, y0, dy) != 0) return std::nullopt;
  }
  thread_local detail::OdeSolver solver(3, 3);
  detail::OdeOptions options;
  options.rel_tol = rel_tol;
  // 1e-14 absolute in e_v and U, or 1e-4 of the starting field when it is smaller (the weak
  // precursor of a stiff soil starts at strains ~1e-14, the start must still be resolved).
  const double start_size = std::max(std::abs(y0[kStrain]), std::abs(y0[kVelocity]));
  const double field_tol = start_size > 0 ? std::min(1e-14, 1e-4 * start_size) : 1e-14;
  options.abs_tol = {field_tol, field_tol, hoop_abs_tol(material)};
  options.max_steps = 50000;
  solver.reset(0.0, y0, rhs, roots, options);
  const double tau_end = xi0;  // the centre: never reached before the wall
  auto elastic_at = [&](const double* y) {
    return allow_yield_shock && !material.rigid_plastic &&
           material.at(std::max(0.0, y[kStrain]), y[kHoop]).d_sigma_d_hoop > 0;
  };
  step_from_elastic = elastic_at(y0);
  for (long n = 0;; ++n) {
    if (n > options.max_steps)
      throw NumericalError("cavity expansion: step limit (" + std::to_string(options.max_steps) +
                           ") reached before the cavity wall");
    detail::OdeStep step;
    bool failed = false;
    try {
      step = solver.step(tau_end);
    } catch (const NumericalError&) {
      if (!supersonic_yield) throw;
      failed = true;
    }
    if (supersonic_yield) {
      // Locate yield from the last accepted (elastic) state with a separate integrator, so
      // that a false alarm (the flow at yield is subsonic after all) leaves this one as it was.
      supersonic_yield = false;
      const YieldShock shocked =
          shock_at_yield(material, density, front_speed, xi0 - last_tau, last_y, rel_tol);
      if (shocked.applies) return shocked.wall;
      if (failed) throw NumericalError("cavity expansion: integrator failed at the yield point");
    }
    last_tau = step.t;
    std::copy(solver.state(), solver.state() + 3, last_y);
    step_from_elastic = elastic_at(last_y);
    if (step.root_found) {
      if (step.root_direction[2] != 0 && step.root_direction[0] == 0 &&
          step.root_direction[1] == 0) {
        hoop_frozen = true;
        double y[3];
        std::copy(solver.state(), solver.state() + 3, y);
        solver.reset(step.t, y, rhs, roots, options);
        continue;
      }
      if (step.root_direction[0] != 0) {
        const double* y = solver.state();
        const auto m = material.at(y[kStrain], y[kHoop]);
        return WallState{xi0 - step.t, m.sigma_r, y[kStrain]};
      }
      return std::nullopt;  // sonic
    }
    if (step.stop_time_reached) return std::nullopt;
  }
}

// From an elastic state (xi_start, y_start) of a precursor field at front speed c, the point
// where the material yields, found on the elastic branch (root of trial - strength). If the
// plastic flow there is supersonic (det > 0 on the plastic branch: the plastic wave is slower
// than the self-similar speed, as in a soft or locking hydrostat under a stiff shear modulus)
// the compression cannot spread as a smooth wave and a compaction shock stands at yield.
// Jump from the state a ahead (W = xi - U_a, the inflow) to b behind, per unit c:
//   mass      rho_a W = rho_b (xi - U_b)        =>  U_b = xi - W exp(e_a - e_b)
//   momentum  sigma_b - sigma_a = rho_a c^2 W^2 (1 - exp(e_a - e_b))
// with the hoop stretch continuous (r is), sigma_b on the loading response at (e_b, L_a); the
// Rayleigh line starts below that response (det > 0) and meets it once before lock.
YieldShock shock_at_yield(const Material& material, double density, double front_speed,
                          double xi_start, const double y_start[3], double rel_tol) {
  const double c2 = front_speed * front_speed;
  Material elastic = material;
  elastic.force_elastic = true;
  const double g = material.soil->shear_modulus_Pa;
  auto rhs = [&](double tau, const double* y, double* dy) -> int {
    FlowSlopes f;
    if (!flow_slopes(elastic, density, c2, xi_start - tau, y, f)) return 1;
    dy[kStrain] = -f.d_strain;
    dy[kVelocity] = -f.d_velocity;
    dy[kHoop] = -f.hoop_rate;
    return 0;
  };
  auto roots = [&](double, const double* y, double* r) {
    const double p = material.hydrostat->pressure(std::max(0.0, y[kStrain]));
    r[0] = 2 * g * (y[kStrain] + 3 * y[kHoop]) - material.soil->yield_stress_difference(p);
  };
  thread_local detail::OdeSolver solver(3, 1);
  detail::OdeOptions options;
  options.rel_tol = rel_tol;
  const double start_size = std::max(std::abs(y_start[kStrain]), std::abs(y_start[kVelocity]));
  const double field_tol = start_size > 0 ? std::min(1e-14, 1e-4 * start_size) : 1e-14;
  options.abs_tol = {field_tol, field_tol, hoop_abs_tol(material)};
  options.max_steps = 50000;
  solver.reset(0.0, y_start, rhs, roots, options);
  double y[3];
  double xi = 0;
  for (long n = 0;; ++n) {
    if (n > options.max_steps) return {};  // no yield found: not this case
    detail::OdeStep step;
    try {
      step = solver.step(xi_start);
    } catch (const NumericalError&) {
      return {};
    }
    if (step.root_found) {
      std::copy(solver.state(), solver.state() + 3, y);
      xi = xi_start - step.t;
      break;
    }
    if (step.stop_time_reached) return {};
  }
  // Ahead of the shock: on the yield surface (the plastic branch at the yield point).
  Material plastic = material;
  plastic.rigid_plastic = true;
  const auto ahead = plastic.at(y[kStrain], y[kHoop]);
  const double rho_a = density * std::exp(y[kStrain]);
  const double inflow = xi - y[kVelocity];
  const double det = rho_a * c2 * inflow * inflow - ahead.d_sigma_d_strain;
  if (!(det > 0) || !(inflow > 0)) return {};
  YieldShock result;
  result.applies = true;
  const double e_a = y[kStrain], hoop = y[kHoop];
  auto hugoniot = [&](double e_b) {
    return material.at(e_b, hoop).sigma_r - ahead.sigma_r -
           rho_a * c2 * inflow * inflow * -std::expm1(e_a - e_b);
  };
  const double lock = material.hydrostat->locking_strain;
  double lo = e_a + 1e-9 * (lock - e_a);
  for (int i = 0; i < 20 && !(hugoniot(lo) < 0); ++i) lo = e_a + 1e-3 * (lo - e_a);
  if (!(hugoniot(lo) < 0)) return result;
  double hi = e_a + 0.5 * (lock - e_a);
  while (hugoniot(hi) < 0) hi = 0.5 * (hi + lock);
  const double e_b = detail::brent_root(hugoniot, lo, hi, 1e-14);
  const double behind[3] = {e_b, xi - inflow * std::exp(e_a - e_b), hoop};
  // Behind an admissible shock the flow is subsonic (det < 0), else no solution of this kind.
  const double rel_b = behind[kVelocity] - xi;
  if (!(density * std::exp(e_b) * c2 * rel_b * rel_b < material.at(e_b, hoop).d_sigma_d_strain))
    return result;
  result.wall = integrate_to_wall(material, density, front_speed, xi, behind, rel_tol, false);
  if (result.wall) result.wall->shock_xi = xi;
  return result;
}

// The low-amplitude front: the wave speed of the loading response at a vanishing strain
// (elastic when 2G is below the strength's growth with pressure, else the soil yields at the
// first strain and the front is a plastic wave).
struct Front {
  double speed;
  bool elastic;
};
Front front_of(const Material& material, double density) {
  // The branch from a vanishing strain (at zero both meet), the modulus at zero strain.
  const double tiny = 1e-9 * material.hydrostat->locking_strain;
  const bool elastic = material.at(tiny, 0.0).d_sigma_d_hoop > 0;
  const double k0 = material.hydrostat->initial_modulus_Pa;
  const double modulus = elastic ? k0 + 4.0 / 3.0 * material.soil->shear_modulus_Pa
                                 : k0 * (1 + 2.0 / 3.0 * material.soil->yield_slope(0.0));
  return {std::sqrt(modulus / density), elastic};
}

const char* precursor_regime(const Front& front, const WallState& wall) {
  if (wall.shock_xi > 0) return "elastic-precursor-shock";
  return front.elastic ? "elastic-precursor" : "plastic-precursor";
}

// Precursor field near the front at c, amplitude a. Elastic front: the linear elastic
// self-similar field, displacement u = a c t (1 - xi)^2 (1 + 2 xi)/xi^2 (from
// r phi = A (t - r/c)^3):
//   e_v = 6 a (1 - xi)/xi,  U = 3 a (1 - xi^2)/xi^2,  hoop = a (xi^-3 - 3/xi + 2).
// Plastic front: its leading order at the front, e_v = U = 6 a (1 - xi), hoop = 0 (the
// hoop stretch is of second order there); the nonlinear integration carries it on.
std::optional<WallState> precursor_solution(const Material& material, double density,
                                            const Front& front, double amplitude, double rel_tol) {
  // Start where the field has a strain of 1e-9: linearisation error ~ 1e-9.
  const double delta = std::min(1e-3, 1e-9 / (6 * amplitude));
  const double xi0 = 1 - delta;
  double y0[3];
  if (front.elastic) {
    y0[0] = 6 * amplitude * delta / xi0;
    y0[1] = 3 * amplitude * (1 - xi0 * xi0) / (xi0 * xi0);
    y0[2] = std::log1p(amplitude * (1 / (xi0 * xi0 * xi0) - 3 / xi0 + 2));
  } else {
    y0[0] = y0[1] = 6 * amplitude * delta;
    y0[2] = 0;
  }
  const double wave_speed = front.speed;
  return integrate_to_wall(material, density, wave_speed, xi0, y0, rel_tol);
}

// Compaction shock at speed c into undisturbed soil: mass and momentum jumps give
//   U+ = 1 - rho0/rho+ ,  sigma+ = rho0 c^2 (1 - rho0/rho+)   (Rayleigh line),
// which must meet the loading response sigma_r(e, L = 0).
std::optional<WallState> shock_solution(const Material& material, double density,
                                        double shock_speed, double rel_tol) {
  const double c2 = shock_speed * shock_speed;
  auto hugoniot = [&](double strain) {
    return material.at(strain, 0.0).sigma_r - density * c2 * (1 - std::exp(-strain));
  };
  const double lock = material.hydrostat->locking_strain;
  // Below the low-amplitude wave speed there is no compressive shock.
  const double tiny = 1e-9 * lock;
  if (!(hugoniot(tiny) < 0)) return std::nullopt;
  double hi = 0.5 * lock;
  while (hugoniot(hi) < 0) hi = 0.5 * (hi + lock);
  const double strain = detail::brent_root(hugoniot, tiny, hi, 1e-14);
  const double y0[3] = {strain, 1 - std::exp(-strain), 0.0};
  // A weak shock leaves the flow behind it (nearly) sonic: no inward solution of this kind.
  const double rel = y0[kVelocity] - 1.0;
  if (!(density * std::exp(strain) * c2 * rel * rel < material.at(strain, 0.0).d_sigma_d_strain))
    return std::nullopt;
  return integrate_to_wall(material, density, shock_speed, 1.0, y0, rel_tol);
}

// Compaction shock into undisturbed soil at wall speed V.
CavityPoint shock_point(const Material& material, double velocity,
                        const CavityExpansionOptions& options) {
  const double rho0 = material.soil->density_kg_m3;
  CavityPoint point;
  point.velocity_mps = velocity;
  // Compaction shock: the wall speed grows with the shock speed c (> V).
  auto wall_speed_error = [&](double shock_speed) {
    const auto wall = shock_solution(material, rho0, shock_speed, options.rel_tol);
    if (!wall) return -velocity;  // below the shock threshold: treat as too slow
    return shock_speed * wall->xi - velocity;
  };
  double lo = velocity * 1.0000001, hi = 2 * velocity;
  for (int i = 0; i < 200 && wall_speed_error(hi) < 0; ++i) hi *= 1.5;
  if (wall_speed_error(lo) >= 0)
    throw NumericalError("no shock into undisturbed soil reaches so low a wall speed");
  const double c = detail::brent_root(wall_speed_error, lo, hi, 1e-13);
  const auto wall = shock_solution(material, rho0, c, options.rel_tol);
  // Brent converges onto a jump as readily as onto a root: check the wall speed is V.
  if (!wall || std::abs(c * wall->xi - velocity) > 1e-6 * velocity)
    throw NumericalError("the wall speed jumps past V as the shock speed grows");
  point.radial_stress_Pa = wall->sigma_r;
  point.front_speed_mps = c;
  point.wall_strain = wall->strain;
  point.regime = "compaction-shock";
  return point;
}

}  // namespace

double locking_cavity_stress(double velocity, double rho0, double eta, double lambda, double tau0,
                             double stress_ahead) {
  const double alpha = 3 * lambda / (3 + 2 * lambda);
  const double beta = 3 * tau0 / (3 + 2 * lambda);
  const double gamma = std::pow(eta, -1.0 / 3.0);
  const double rho_locked = rho0 / (1 - eta);
  // (gamma^k - 1)/k without cancellation near k = 0, where it tends to ln(gamma).
  const double log_gamma = std::log(gamma);
  auto power_term = [&](double k) { return k == 0 ? log_gamma : std::expm1(k * log_gamma) / k; };
  const double v2 = velocity * velocity;
  const double cohesion = 2 * beta * power_term(2 * alpha);  // (beta/alpha)(gamma^2a - 1)
  const double ahead = stress_ahead == 0 ? 0.0 : stress_ahead * std::pow(gamma, 2 * alpha);
  return rho0 * v2 * std::pow(gamma, 2 * alpha - 1) + cohesion +
         2 * rho_locked * v2 * (power_term(2 * alpha - 1) - power_term(2 * alpha - 4)) + ahead;
}

CavityPoint cavity_wall_stress(const Mat14Constants& soil, const HydrostatLaw& hydrostat,
                               double velocity, const CavityExpansionOptions& options) {
  if (!options.valid()) throw std::invalid_argument("CavityExpansionOptions: invalid");
  if (!(velocity > 0)) throw std::invalid_argument("cavity velocity must be > 0");
  const Material material{&soil, &hydrostat, options.rigid_plastic};
  const double rho0 = soil.density_kg_m3;
  const Front front = front_of(material, rho0);
  const double wave_speed = front.speed;

  CavityPoint point;
  point.velocity_mps = velocity;
  std::string precursor_failure;
  if (options.elastic_precursor && !options.rigid_plastic && velocity < wave_speed) {
    // Wall speed grows with the amplitude a; small-amplitude estimate xi_wall^3 ~ 3a.
    auto wall_speed_error = [&](double log_amplitude) {
      const auto wall =
          precursor_solution(material, rho0, front, std::exp(log_amplitude), options.rel_tol);
      if (!wall) throw NumericalError("sonic point in the precursor field");
      return wave_speed * wall->xi - velocity;
    };
    try {
      const double guess = std::log(std::pow(velocity / wave_speed, 3) / 3);
      double lo = guess - 1, hi = guess + 1;
      for (int i = 0; i < 40 && wall_speed_error(lo) > 0; ++i) lo -= 2;
      for (int i = 0; i < 40 && wall_speed_error(hi) < 0; ++i) hi += 1;
      const double log_a = detail::brent_root(wall_speed_error, lo, hi, 1e-13, 1e-13);
      auto wall = precursor_solution(material, rho0, front, std::exp(log_a), options.rel_tol);
      // The yield point of a stiff cohesive soil is found to ~5e-4 in xi (its elastic field
      // is nearly incompressible, the stresses a small difference of large terms), so its
      // wall speed as a function of the amplitude is noisy at that level: such a point is
      // the solution at its own wall speed, within 2 % of V, and says so. The other regimes
      // meet V to Brent's tolerance.
      if (wall && wall->shock_xi > 0) {
        const double achieved = wave_speed * wall->xi;
        if (std::abs(achieved / velocity - 1) < 2e-2)
          point.velocity_mps = achieved;
        else
          wall.reset();
      }
      if (wall) {
        point.radial_stress_Pa = wall->sigma_r;
        point.front_speed_mps = wave_speed;
        point.wall_strain = wall->strain;
        point.regime = precursor_regime(front, *wall);
        return point;
      }
      precursor_failure = "the precursor field turns sonic before the wall";
    } catch (const NumericalError& e) {
      precursor_failure = e.what();  // fall through to the shock regime
    }
  }
  try {
    return shock_point(material, velocity, options);
  } catch (const NumericalError& e) {
    std::string what = "cavity expansion: no solution at V = " + std::to_string(velocity) +
                       " m/s: compaction-shock regime: " + e.what();
    if (!precursor_failure.empty())
      what += "; " + std::string(front.elastic ? "elastic" : "plastic") +
              "-precursor regime: " + precursor_failure;
    throw NumericalError(what);
  }
}

CavityExpansionTable cavity_expansion_table(const Mat14Constants& soil,
                                            const HydrostatLaw& hydrostat,
                                            const CavityExpansionOptions& options) {
  if (!options.valid()) throw std::invalid_argument("CavityExpansionOptions: invalid");
  // Each integration gives one (V, sigma_r) pair for its regime parameter, so the table is
  // built by sweeping the parameters (no root-finding in V): the shock speed c of the
  // compaction-shock regime, the amplitude a of the elastic-precursor regime.
  const Material material{&soil, &hydrostat, options.rigid_plastic};
  const double rho0 = soil.density_kg_m3;
  const double v_max = options.max_velocity_mps;
  const int n = options.samples;
  CavityExpansionTable table;
  table.elastic_wave_speed_mps =
      std::sqrt((hydrostat.initial_modulus_Pa + 4.0 / 3.0 * soil.shear_modulus_Pa) / rho0);
  const Front front = front_of(material, rho0);
  const double wave_speed = front.speed;

  auto make_point = [&](const WallState& wall, double c, const std::string& regime) {
    CavityPoint p;
    p.velocity_mps = c * wall.xi;
    p.radial_stress_Pa = wall.sigma_r;
    p.front_speed_mps = c;
    p.wall_strain = wall.strain;
    p.regime = regime;
    return p;
  };

  // Compaction shocks exist above the low-amplitude wave speed of the loading response.
  // (At zero strain both branches of the shear response meet; take a vanishing strain.)
  const double c_threshold =
      std::sqrt(material.at(1e-9 * hydrostat.locking_strain, 0.0).d_sigma_d_strain / rho0);
  double c_first = c_threshold * (1 + 1e-4);
  std::optional<WallState> first;
  std::string shock_failure;
  try {
    for (int i = 0; i < 400 && !(first = shock_solution(material, rho0, c_first, options.rel_tol));
         ++i)
      c_first *= 1.005;
  } catch (const NumericalError& e) {
    // E.g. a shock into undisturbed soil faster than the elastic wave of a stiff, locking
    // soil, far above the table's speeds: the precursor regimes alone may cover the table.
    first.reset();
    shock_failure = e.what();
  }
  const double v_shock_min = first ? c_first * first->xi : std::numeric_limits<double>::infinity();
  double c_last = c_first;
  std::optional<WallState> last = first;
  for (int i = 0; first && i < 60 && c_last * last->xi < v_max; ++i) {
    c_last *= 1.5;
    last = shock_solution(material, rho0, c_last, options.rel_tol);
    if (!last)
      throw NumericalError("cavity expansion: compaction-shock regime lost at c = " +
                           std::to_string(c_last) + " m/s");
  }
  std::vector<CavityPoint> shocks;
  if (v_shock_min <= v_max) {
    // Up to the first c whose wall speed passes v_max, spaced quadratically in c: V(c) is
    // steep just above the weakest shock.
    for (int k = 0; k < n; ++k) {
      const double f = static_cast<double>(k) / (n - 1);
      const double c = c_first + (c_last - c_first) * f * f;
      const auto wall = k == 0 ? first : shock_solution(material, rho0, c, options.rel_tol);
      if (!wall)
        throw NumericalError("cavity expansion: no shock solution at c = " + std::to_string(c) +
                             " m/s");
      shocks.push_back(make_point(*wall, c, "compaction-shock"));
      if (shocks.back().velocity_mps > v_max) break;
    }
  }

  std::vector<CavityPoint> precursors;
  if (options.elastic_precursor && !options.rigid_plastic) {
    // Small-amplitude estimate V ~ c_d (3a)^(1/3); sweep log a from V = v_max/n up, until
    // the field turns sonic (the precursor regime ends) or the shock regime takes over.
    const double v_top = std::min({v_shock_min, wave_speed, v_max});
    auto amplitude_for = [&](double v) { return std::pow(v / wave_speed, 3) / 3; };
    // The small-amplitude estimate is that of an elastic front; for a plastic front (or any
    // miss) lower the first amplitude until the sweep starts near v_max/n.
    double log_lo = std::log(amplitude_for(v_max / n));
    for (int i = 0; i < 8; ++i) {
      const auto wall =
          precursor_solution(material, rho0, front, std::exp(log_lo), options.rel_tol);
      if (wall && wave_speed * wall->xi <= 1.5 * v_max / n) break;
      log_lo -= std::log(30.0);
    }
    const double log_hi = std::log(amplitude_for(v_top)) + std::log(8.0);
    for (int k = 0; k < n; ++k) {
      const double a = std::exp(log_lo + (log_hi - log_lo) * k / (n - 1));
      const auto wall = precursor_solution(material, rho0, front, a, options.rel_tol);
      if (!wall) break;
      const CavityPoint p = make_point(*wall, wave_speed, precursor_regime(front, *wall));
      if (p.velocity_mps >= v_top) break;
      precursors.push_back(p);
    }
  }
  // A point at the speed of the one before (a precursor sweep that saturates) adds nothing
  // but weight in the fit: kept once.
  for (const auto& p : precursors)
    if (table.points.empty() ||
        p.velocity_mps > table.points.back().velocity_mps * (1 + kSameSpeed))
      table.points.push_back(p);
  for (const auto& p : shocks)
    if (precursors.empty() || p.velocity_mps > precursors.back().velocity_mps)
      table.points.push_back(p);
  if (table.points.empty())
    throw NumericalError(
        "cavity expansion: neither the precursor nor the compaction-shock regime gives a point" +
        (shock_failure.empty() ? std::string()
                               : " (compaction-shock regime: " + shock_failure + ")"));
  return table;
}

CavityExpansionTable cavity_expansion_table_at(const Mat14Constants& soil,
                                               const HydrostatLaw& hydrostat,
                                               const std::vector<double>& velocities,
                                               const CavityExpansionOptions& options,
                                               std::size_t min_points) {
  if (!options.valid()) throw std::invalid_argument("CavityExpansionOptions: invalid");
  CavityExpansionTable table;
  table.elastic_wave_speed_mps = std::sqrt(
      (hydrostat.initial_modulus_Pa + 4.0 / 3.0 * soil.shear_modulus_Pa) / soil.density_kg_m3);
  std::string last_failure;
  for (std::size_t i = 0; i < velocities.size(); ++i) {
    if (!(velocities[i] > 0) || (i > 0 && !(velocities[i] > velocities[i - 1])))
      throw std::invalid_argument("cavity_expansion_table_at: increasing speeds > 0");
    try {
      table.points.push_back(cavity_wall_stress(soil, hydrostat, velocities[i], options));
    } catch (const NumericalError& e) {
      last_failure = e.what();  // the transition between the regimes: no point there
    }
  }
  if (table.points.size() < min_points)
    throw NumericalError("cavity expansion: " + std::to_string(table.points.size()) + " of " +
                         std::to_string(velocities.size()) + " wall speeds solved (at least " +
                         std::to_string(min_points) + " needed; " + last_failure + ")");
  return table;
}

}  // namespace soilpen
