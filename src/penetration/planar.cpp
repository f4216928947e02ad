// Planar model: surface-element loads with a free surface, and the 3-DOF trajectory on CVODE
// (the derivations are in include/soilpen/penetration/planar.hpp).
//
// Kinematics of a surface point at station s (from the tip), radius r and circumferential
// angle psi (c = cos psi; psi = 0 on the underside, towards n): relative to the centre of
// mass G at s_c it sits at alpha = s_c - s along e and beta = r c along n, so with pitch rate
// w its velocity is V_P = V_G + w (alpha n - beta e). With the profile slope angle b
// (tan b = r'(s)), the outward normal is N = cos b (c n + sin psi y) + sin b e, and
//     vn = V_P . N = sin b (u_a - w r c) + cos b c (u_n + w alpha),
// u_a = V_G . e, u_n = V_G . n. Depth of the point: z_G + alpha sin(theta) + r c cos(theta).
// On a straight segment (cone, table segment, cylinder, tip disc) both are linear in the
// segment's parameter; on an ogive arc, s = L - Ro cos(phi), r = Ro sin(phi) - (Ro - a),
// sin b = cos(phi), cos b = sin(phi), and both are sinusoids p + q cos(phi) + w sin(phi):
//     depth = [z_G + (s_c - L) sin(theta) - (Ro - a) c cos(theta)] + Ro sin(theta) cos(phi)
//             + Ro c cos(theta) sin(phi),
//     vn    = (u_a + w c (Ro - a)) cos(phi) + c (u_n + w (s_c - L)) sin(phi),
// so the wetted (depth >= 0) and loaded (vn > 0) parts of every segment are found in closed
// form. The element's force is -sigma dA (N + mu k t), t the unit slip direction; its moment
// about G is alpha F_n - beta F_e (from the power F . V_P = F . V_G + w (alpha F_n - beta F_e)),
// its power -F . V_P = sigma dA (vn + mu k |V_t|), |V_t|^2 = |V_P|^2 - vn^2.
#include "soilpen/penetration/planar.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>

#include "numerics/ode.hpp"
#include "numerics/option_check.hpp"
#include "penetration/planar_bdf.hpp"
#include "penetration/planar_load.hpp"
#include "penetration/sample_bound.hpp"
#include "soilpen/body/nose.hpp"
#include "soilpen/errors.hpp"
#include "soilpen/penetration/invariants.hpp"

namespace soilpen {

using planar_detail::BdfSolver;
using planar_detail::extreme_offset;
using planar_detail::gauss_rule;
using planar_detail::GaussRule;
using planar_detail::kPi;
using planar_detail::LoadIntegrator;
using planar_detail::Motion;
using planar_detail::ring_offsets;
using planar_detail::Segment;
using planar_detail::sincos_deg;
using planar_detail::Sums;

void PlanarOptions::validate() const {
  constexpr std::string_view type = "PlanarOptions";
  detail::require_option(sectors >= 2 && sectors <= 256 && sectors % 2 == 0, type, "sectors",
                         sectors, "even and in [2, 256]");
  detail::require_option(rings >= 2 && rings <= 64, type, "rings", rings, "in [2, 64]");
  detail::require_option(std::isfinite(static_onset_speed_mps) && static_onset_speed_mps > 0, type,
                         "static_onset_speed_mps", static_onset_speed_mps, "finite and > 0 m/s");
  detail::require_option(std::isfinite(friction_slip_speed_mps) && friction_slip_speed_mps > 0,
                         type, "friction_slip_speed_mps", friction_slip_speed_mps,
                         "finite and > 0 m/s");
  detail::require_option(std::isfinite(stop_velocity_mps) && stop_velocity_mps > 0, type,
                         "stop_velocity_mps", stop_velocity_mps, "finite and > 0 m/s");
  detail::require_option(std::isfinite(t_max_s) && t_max_s > 0, type, "t_max_s", t_max_s,
                         "finite and > 0 s");
  detail::require_option(std::isfinite(gravity_mps2) && gravity_mps2 >= 0, type, "gravity_mps2",
                         gravity_mps2, "finite and >= 0 m/s^2");
  detail::require_option(rel_tol > 0 && rel_tol <= 1e-4, type, "rel_tol", rel_tol, "in (0, 1e-4]");
  detail::require_option(std::isfinite(abs_tol_scale) && abs_tol_scale > 0, type, "abs_tol_scale",
                         abs_tol_scale, "finite and > 0");
  detail::require_option(max_steps > 0, type, "max_steps", max_steps, "> 0");
  detail::require_option(max_samples >= 2, type, "max_samples", max_samples, ">= 2");
  detail::require_option(std::isfinite(sample_rate_hz) && sample_rate_hz > 0, type,
                         "sample_rate_hz", sample_rate_hz, "finite and > 0 Hz");
  detail::require_option(sample_forces || !record_history, type, "sample_forces", sample_forces,
                         "true when record_history is set (the history is the samples)");
}

bool PlanarOptions::valid() const {
  return detail::valid_options(*this);
}

const char* to_string(PlanarStop reason) {
  switch (reason) {
    case PlanarStop::stop_velocity:
      return "stop_velocity";
    case PlanarStop::t_max:
      return "t_max";
    case PlanarStop::left_soil:
      return "left_soil";
  }
  return "unknown";
}

namespace {

// The volume moments of the body's shape (PlanarModel::VolumeMoments): the cylinder in closed
// form, the nose by composite Gauss-Legendre (panels split at the table's corners, where r is
// only C0). Validates the profile and the length.
PlanarModel::VolumeMoments volume_moments(const Imitator& imitator) {
  const NoseGeometry nose(imitator, 8);  // validates the profile
  const double a = nose.radius_m(), len = nose.nose_length_m();
  if (!(imitator.length_m >= len) || !std::isfinite(imitator.length_m))
    throw std::invalid_argument("mass_properties: overall length " +
                                std::to_string(imitator.length_m) +
                                " m is shorter than the nose (" + std::to_string(len) + " m)");
  double vol = 0, s1 = 0, j = 0;
  std::vector<double> nodes;
  constexpr int kPanels = 64;
  for (int i = 0; i <= kPanels; ++i) nodes.push_back(len * i / kPanels);
  if (imitator.nose.shape == NoseShape::tabulated)
    for (const auto& p : imitator.nose.table) nodes.push_back(p.first);
  std::sort(nodes.begin(), nodes.end());
  const GaussRule rule = gauss_rule(8);
  for (std::size_t k = 1; k < nodes.size(); ++k) {
    const double lo = nodes[k - 1], hi = std::min(len, nodes[k]);
    if (!(hi > lo)) continue;
    for (std::size_t i = 0; i < rule.x.size(); ++i) {
      const double s = 0.5 * (lo + hi) + 0.5 * (hi - lo) * rule.x[i];
      const double r = nose.profile_radius(s);
      const double dv = kPi * r * r * 0.5 * (hi - lo) * rule.w[i];
      vol += dv;
      s1 += dv * s;
      j += dv * (0.25 * r * r + s * s);
    }
  }
  const double lc = imitator.length_m - len, area = kPi * a * a;
  vol += area * lc;
  s1 += area * lc * (len + 0.5 * lc);
  j += area * (lc * 0.25 * a * a + (std::pow(imitator.length_m, 3) - std::pow(len, 3)) / 3);
  if (!(vol > 0)) throw std::invalid_argument("mass_properties: the body has no volume");
  return {vol, s1, j};
}

// Mass, centre of mass and pitch inertia from the shape's volume moments and the imitator's
// mass and given values.
MassProperties assemble_mass(const Imitator& imitator, const PlanarModel::VolumeMoments& v) {
  if (!(imitator.mass_kg > 0) || !std::isfinite(imitator.mass_kg))
    throw std::invalid_argument("mass_properties: mass must be positive");
  const double vol = v.volume_m3, s1 = v.first_m4, j = v.second_m5;
  MassProperties mp;
  mp.mass_kg = imitator.mass_kg;
  const double density = imitator.mass_kg / vol;
  const double sc_uniform = s1 / vol;
  mp.centre_of_mass_given = imitator.centre_of_mass_from_tip_m.has_value();
  mp.centre_of_mass_from_tip_m =
      mp.centre_of_mass_given ? *imitator.centre_of_mass_from_tip_m : sc_uniform;
  mp.pitch_inertia_given = imitator.pitch_inertia_kg_m2.has_value();
  // Parallel axes: I_G = J rho - m s_c^2 for the uniform body about its own centre of mass;
  // with a given centre of mass the same distribution about that point.
  const double sc = mp.centre_of_mass_from_tip_m;
  mp.pitch_inertia_kg_m2 = mp.pitch_inertia_given ? *imitator.pitch_inertia_kg_m2
                                                  : density * (j - 2 * sc * s1 + sc * sc * vol);
  if (!(mp.centre_of_mass_from_tip_m > 0 && mp.centre_of_mass_from_tip_m < imitator.length_m))
    throw std::invalid_argument("mass_properties: centre of mass outside the body");
  if (!(mp.pitch_inertia_kg_m2 > 0))
    throw std::invalid_argument("mass_properties: pitch inertia must be positive");
  return mp;
}

}  // namespace

MassProperties mass_properties(const Imitator& imitator) {
  return assemble_mass(imitator, volume_moments(imitator));
}

PlanarModel::PlanarModel(const Imitator& imitator, const ResistanceLaw& law)
    : imitator_(imitator),
      law_(law),
      moments_(volume_moments(imitator)),
      mass_(assemble_mass(imitator, moments_)) {
  if (!law_.valid()) throw std::invalid_argument("PlanarModel: invalid resistance law");
  const NoseGeometry nose(imitator_, 8);
  const double a = nose.radius_m();
  nose_length_ = nose.nose_length_m();
  const NoseProfile& profile = imitator_.nose;
  auto straight = [&](double s0, double s1, double r0, double r1, bool body) {
    Segment g{};
    g.kind = Segment::straight;
    g.t0 = s0;
    g.t1 = s1;
    g.s0 = s0;
    g.r0 = r0;
    g.slope = (r1 - r0) / (s1 - s0);
    g.sec = std::sqrt(1 + g.slope * g.slope);
    g.sin_b = g.slope / g.sec;
    g.cos_b = 1 / g.sec;
    g.body = body || g.slope == 0;
    segments_.push_back(g);
  };
  auto disc = [&](double radius) {
    Segment g{};
    g.kind = Segment::disc;
    g.t0 = 0;
    g.t1 = radius;
    segments_.push_back(g);
  };
  switch (profile.shape) {
    case NoseShape::ogive:
    case NoseShape::hemisphere: {
      const double psi = profile.shape == NoseShape::hemisphere ? 0.5 : profile.crh;
      Segment g{};
      g.kind = Segment::arc;
      g.ro = 2 * psi * a;
      g.offset = g.ro - a;
      g.length = nose_length_;
      g.t0 = std::atan2(g.offset, nose_length_);
      g.t1 = kPi / 2;
      segments_.push_back(g);
      break;
    }
    case NoseShape::cone:
      straight(0, nose_length_, 0, a, false);
      break;
    case NoseShape::flat:
      disc(a);
      break;
    case NoseShape::tabulated: {
      const auto& t = profile.table;
      if (t.front().second > 0) disc(t.front().second);
      for (std::size_t i = 1; i < t.size(); ++i) {
        const double r1 = i + 1 == t.size() ? a : t[i].second;
        straight(t[i - 1].first, t[i].first, t[i - 1].second, r1, false);
      }
      break;
    }
  }
  if (imitator_.length_m > nose_length_) straight(nose_length_, imitator_.length_m, a, a, true);
}

PlanarModel PlanarModel::with(const Imitator& imitator, const ResistanceLaw& law) const {
  const NoseProfile &mine = imitator_.nose, &theirs = imitator.nose;
  if (imitator.diameter_m != imitator_.diameter_m || imitator.length_m != imitator_.length_m ||
      theirs.shape != mine.shape || theirs.crh != mine.crh ||
      theirs.cone_length_m != mine.cone_length_m || theirs.table != mine.table)
    throw std::invalid_argument(
        "PlanarModel::with: another nose, diameter or length needs a new model");
  if (!law.valid()) throw std::invalid_argument("PlanarModel: invalid resistance law");
  PlanarModel out = *this;
  out.mass_ = assemble_mass(imitator, moments_);
  out.imitator_ = imitator;
  out.law_ = law;
  return out;
}

double PlanarModel::lowest_point_below_tip(double pitch_rad) const {
  return extreme_offset(segments_, std::sin(pitch_rad), std::cos(pitch_rad), +1);
}

PlanarLoad PlanarModel::load(const PlanarState& state, const PlanarOptions& options) const {
  options.validate();
  const LoadIntegrator integrator(segments_, law_, imitator_.friction_soil, options);
  Motion m{};
  m.sin_t = std::sin(state.pitch_rad);
  m.cos_t = std::cos(state.pitch_rad);
  m.s_c = mass_.centre_of_mass_from_tip_m;
  m.z_g = state.z_m - m.s_c * m.sin_t;
  m.u_a = state.u_mps * m.cos_t + state.w_mps * m.sin_t;
  m.u_n = -state.u_mps * m.sin_t + state.w_mps * m.cos_t;
  m.omega = state.pitch_rate_rad_s;
  const Sums sums = integrator.integrate(m);
  PlanarLoad load;
  load.force_axial_N = sums.fe;
  load.force_normal_N = sums.fn;
  load.force_x_N = sums.fe * m.cos_t - sums.fn * m.sin_t;
  load.force_z_N = sums.fe * m.sin_t + sums.fn * m.cos_t;
  load.moment_N_m = sums.moment;
  load.power_W = sums.power;
  load.wetted_area_m2 = sums.area;
  return load;
}

namespace {
// State: centre of mass x, z; pitch offset from the impact angle; velocities u, w; pitch
// rate; soil work; tip path.
enum { kX = 0, kZ, kPitch, kU, kW, kOmega, kWork, kPath, kDim };
// Roots: 0 stop speed; 1 the lowest point of the body rises through the surface (left the
// soil); 2 the tip's vertical velocity changes sign (deepest point); 3, 4 the shoulder ring
// starts / ends wetting (force kinks: restart); 5 the whole body below the surface.
enum {
  kRootStop = 0,
  kRootExit,
  kRootUp,
  kRootShoulderLow,
  kRootShoulderHigh,
  kRootBuried,
  kRoots
};

// The planar equations of one solve: the right-hand side, the events and the samples.
class PlanarEquations {
 public:
  PlanarEquations(const std::vector<Segment>& segments, double nose_length,
                  const MassProperties& mass, const Imitator& imitator, const ResistanceLaw& law,
                  const ImpactConditions& impact, const PlanarOptions& options)
      : segments_(segments),
        integrator_(segments, law, imitator.friction_soil, options),
        mass_(mass.mass_kg),
        inertia_(mass.pitch_inertia_kg_m2),
        sc_(mass.centre_of_mass_from_tip_m),
        g_(options.gravity_mps2),
        v_stop_(options.stop_velocity_mps),
        a_(0.5 * imitator.diameter_m),
        nose_length_(nose_length) {
    sincos_deg(impact.angle_deg, sin0_, cos0_);
  }

  double sin0() const { return sin0_; }
  double cos0() const { return cos0_; }
  double mass() const { return mass_; }
  double inertia() const { return inertia_; }
  double centre_of_mass() const { return sc_; }
  long evaluations() const { return evaluations_; }

  Motion motion(const double* y) const {
    Motion m{};
    const double cd = std::cos(y[kPitch]), sd = std::sin(y[kPitch]);
    m.sin_t = sin0_ * cd + cos0_ * sd;
    m.cos_t = cos0_ * cd - sin0_ * sd;
    m.s_c = sc_;
    m.z_g = y[kZ];
    m.u_a = y[kU] * m.cos_t + y[kW] * m.sin_t;
    m.u_n = -y[kU] * m.sin_t + y[kW] * m.cos_t;
    m.omega = y[kOmega];
    return m;
  }
  static void world_force(const Motion& m, const Sums& s, double& fx, double& fz) {
    fx = s.fe * m.cos_t - s.fn * m.sin_t;
    fz = s.fe * m.sin_t + s.fn * m.cos_t;
  }
  double tip_depth(const Motion& m) const { return m.z_g + sc_ * m.sin_t; }

  int rhs(const double* y, double* dy) {
    ++evaluations_;
    const Motion m = motion(y);
    const Sums s = integrator_.integrate(m);
    double fx = 0, fz = 0;
    world_force(m, s, fx, fz);
    dy[kX] = y[kU];
    dy[kZ] = y[kW];
    dy[kPitch] = y[kOmega];
    dy[kU] = fx / mass_;
    dy[kW] = fz / mass_ + g_;
    dy[kOmega] = s.moment / inertia_;
    dy[kWork] = s.power;
    const double tx = y[kU] - y[kOmega] * sc_ * m.sin_t, tz = y[kW] + y[kOmega] * sc_ * m.cos_t;
    dy[kPath] = std::hypot(tx, tz);
    return 0;
  }
  void roots(const double* y, double* gr) const {
    const Motion m = motion(y);
    const double zt = tip_depth(m);
    gr[kRootStop] = y[kU] * y[kU] + y[kW] * y[kW] - v_stop_ * v_stop_;
    gr[kRootExit] = zt + extreme_offset(segments_, m.sin_t, m.cos_t, +1);
    gr[kRootUp] = y[kW] + y[kOmega] * sc_ * m.cos_t;
    double low = 0, high = 0;
    ring_offsets(nose_length_, a_, m.sin_t, m.cos_t, low, high);
    gr[kRootShoulderLow] = zt + low;
    gr[kRootShoulderHigh] = zt + high;
    gr[kRootBuried] = zt - extreme_offset(segments_, m.sin_t, m.cos_t, -1);
  }
  detail::OdeRhs rhs_function() {
    return [this](double, const double* y, double* dy) { return rhs(y, dy); };
  }
  detail::OdeRoots roots_function() const {
    return [this](double, const double* y, double* gr) { roots(y, gr); };
  }

  PlanarSample sample(double t, const double* y, double x_tip0) const {
    const Motion m = motion(y);
    const Sums s = integrator_.integrate(m);
    PlanarSample p{};
    p.t_s = t;
    p.x_m = y[kX] + sc_ * m.cos_t - x_tip0;
    p.depth_m = tip_depth(m);
    p.pitch_deg = std::atan2(m.sin_t, m.cos_t) * 180 / kPi;
    p.speed_mps = std::hypot(y[kU], y[kW]);
    p.pitch_rate_rad_s = y[kOmega];
    world_force(m, s, p.force_x_N, p.force_z_N);
    p.moment_N_m = s.moment;
    p.path_m = y[kPath];
    return p;
  }
  double force_magnitude(const double* y) const {
    const Sums s = integrator_.integrate(motion(y));
    return std::hypot(s.fe, s.fn);
  }

 private:
  const std::vector<Segment>& segments_;
  const LoadIntegrator integrator_;
  double mass_, inertia_, sc_, g_, v_stop_, a_, nose_length_;
  double sin0_ = 0, cos0_ = 0;
  long evaluations_ = 0;
};

// The integration from the first contact to a stop event or t_max, with the samples.
struct PlanarRun {
  PlanarRun(PlanarEquations& e, const PlanarOptions& o) : equations(e), options(o) {}
  PlanarEquations& equations;
  const PlanarOptions& options;
  detail::OdeOptions ode;
  double y0[kDim] = {};
  double x_tip0 = 0;
  double y_end[kDim] = {};
  double t = 0;
  double max_depth = 0;
  bool buried = false;
  PlanarStop reason = PlanarStop::t_max;
  double peak = 0;

  template <class Solver>
  void integrate(Solver& solver, PlanarResult& result) {
    const double dt = 1.0 / options.sample_rate_hz;
    solver.reset(0.0, y0, equations.rhs_function(), equations.roots_function(), ode);
    std::size_t grid_samples = 1;  // the grid's samples so far (the first at t = 0)
    double last_grid_t = 0;
    long steps = 0;
    bool done = false;
    while (!done) {
      if (++steps > options.max_steps)
        throw NumericalError("planar trajectory: more than " + std::to_string(options.max_steps) +
                             " integrator steps before a stop event");
      const auto step = solver.step(options.t_max_s);
      // The fixed-rate grid in (t, step.t]: the peak force from it (and the step ends) with
      // or without the history, so that both report the same peak.
      double ys[kDim];
      for (double ts = dt * static_cast<double>(grid_samples);
           options.sample_forces && ts <= step.t; ts += dt) {
        solver.interpolate(ts, ys);
        const PlanarSample sample = equations.sample(ts, ys, x_tip0);
        ++grid_samples;
        last_grid_t = ts;
        peak = std::max(peak, std::hypot(sample.force_x_N, sample.force_z_N));
        if (!options.record_history) continue;
        detail::check_sample_bound(result.history.size(), options.max_samples, options.t_max_s,
                                   options.sample_rate_hz);
        result.history.push_back(sample);
      }
      t = step.t;
      const double* y = solver.state();
      if (options.sample_forces) peak = std::max(peak, equations.force_magnitude(y));
      max_depth = std::max(max_depth, equations.tip_depth(equations.motion(y)));
      if (step.root_found) {
        const auto& dir = step.root_direction;
        if (dir[kRootUp] < 0) result.turned_upward = true;
        if (dir[kRootBuried] > 0) buried = true;
        if (dir[kRootStop] < 0) {
          reason = PlanarStop::stop_velocity;
          done = true;
        } else if (dir[kRootExit] < 0) {
          reason = PlanarStop::left_soil;
          done = true;
        } else if (dir[kRootShoulderLow] != 0 || dir[kRootShoulderHigh] != 0) {
          // A kink in the force: restart the multistep history here (as the 1-D model).
          std::copy(y, y + kDim, y_end);
          detail::OdeOptions restart = ode;
          restart.initial_step = 0.5 * solver.last_step();
          solver.reset(t, y_end, equations.rhs_function(), equations.roots_function(), restart);
        }
      }
      if (!done && (step.stop_time_reached || t >= options.t_max_s)) {
        reason = PlanarStop::t_max;
        done = true;
      }
    }
    std::copy(solver.state(), solver.state() + kDim, y_end);
    result.steps = steps;
    if (options.record_history && t > last_grid_t + 1e-6 * dt)
      result.history.push_back(equations.sample(t, y_end, x_tip0));
  }

  // The result's final state, energies and flags.
  void assemble(PlanarResult& result) const {
    const PlanarEquations& eq = equations;
    const Motion m = eq.motion(y_end);
    const double mass = eq.mass(), sc = eq.centre_of_mass();
    result.time_s = t;
    result.depth_m = eq.tip_depth(m);
    result.max_depth_m = std::max(max_depth, result.depth_m);
    result.path_m = y_end[kPath];
    result.horizontal_m = y_end[kX] + sc * m.cos_t - x_tip0;
    result.final_pitch_deg = std::atan2(m.sin_t, m.cos_t) * 180 / kPi;
    result.final_path_angle_deg = std::atan2(y_end[kW], y_end[kU]) * 180 / kPi;
    result.final_velocity_mps = std::hypot(y_end[kU], y_end[kW]);
    result.final_rotational_energy_J = 0.5 * eq.inertia() * y_end[kOmega] * y_end[kOmega];
    result.final_kinetic_energy_J =
        0.5 * mass * result.final_velocity_mps * result.final_velocity_mps +
        result.final_rotational_energy_J;
    result.soil_work_J = y_end[kWork];
    result.gravity_work_J = mass * options.gravity_mps2 * (y_end[kZ] - y0[kZ]);
    result.energy_balance_rel_error = std::abs(result.impact_energy_J + result.gravity_work_J -
                                               result.soil_work_J - result.final_kinetic_energy_J) /
                                      result.impact_energy_J;
    result.peak_force_N = peak;
    result.stop_reason = reason;
    result.load_evaluations = eq.evaluations();
    result.left_soil = reason == PlanarStop::left_soil;
    result.broached = result.left_soil && buried;
    result.ricochet = result.left_soil && !buried;
  }
};

}  // namespace

PlanarResult PlanarModel::solve(const ImpactConditions& impact,
                                const PlanarOptions& options) const {
  if (!impact.valid())
    throw std::invalid_argument("impact: expected velocity > 0 and angle in (0, 90] deg");
  options.validate();

  PlanarEquations equations(segments_, nose_length_, mass_, imitator_, law_, impact, options);
  const double mass = mass_.mass_kg, sc = mass_.centre_of_mass_from_tip_m;
  const double sin0 = equations.sin0(), cos0 = equations.cos0();

  PlanarResult result;
  result.mass = mass_;
  result.impact_velocity_mps = impact.velocity_mps;
  result.impact_angle_deg = impact.angle_deg;
  result.impact_energy_J = 0.5 * mass * impact.velocity_mps * impact.velocity_mps;

  // First contact: the lowest point of the body on the surface, velocity along the axis.
  const double z_tip0 = -extreme_offset(segments_, sin0, cos0, +1);
  PlanarRun run(equations, options);
  const double y0[kDim] = {-sc * cos0,
                           z_tip0 - sc * sin0,
                           0.0,
                           impact.velocity_mps * cos0,
                           impact.velocity_mps * sin0,
                           0.0,
                           0.0,
                           0.0};
  std::copy(y0, y0 + kDim, run.y0);
  run.ode.rel_tol = options.rel_tol;
  const double energy_floor = 1e-9 * std::max(1.0, result.impact_energy_J);
  run.ode.abs_tol = {1e-9, 1e-9, 1e-10, 1e-9, 1e-9, 1e-8, energy_floor, 1e-9};
  for (double& tol : run.ode.abs_tol) tol *= options.abs_tol_scale;

  if (options.record_history) result.history.push_back(equations.sample(0.0, run.y0, run.x_tip0));
  std::copy(run.y0, run.y0 + kDim, run.y_end);
  run.max_depth = z_tip0;
  run.peak = options.sample_forces ? equations.force_magnitude(run.y0) : 0.0;
  if (impact.velocity_mps <= options.stop_velocity_mps) {
    run.reason = PlanarStop::stop_velocity;
  } else if (options.integrator == PlanarIntegrator::bdf ||
             (options.integrator == PlanarIntegrator::automatic && law_.static_Pa > 0)) {
    run.ode.rel_tol = 0.1 * options.rel_tol;  // BDF's lower order: see PlanarIntegrator
    thread_local BdfSolver bdf(kDim, kRoots);
    run.integrate(bdf, result);
  } else {
    thread_local detail::OdeSolver adams(kDim, kRoots, detail::OdeMethod::cvode_adams);
    run.integrate(adams, result);
  }
  run.assemble(result);
  // The invariants (invariants.hpp) that apply: the deepest point of the body in the soil
  // unless it left, path, soil work, energy balance (the tip's depth may fall and rise).
  const Motion end = equations.motion(run.y_end);
  ResultInvariants invariants;
  invariants.model = "planar";
  invariants.depth_m = result.depth_m + extreme_offset(segments_, end.sin_t, end.cos_t, +1);
  invariants.depth_checked = !result.left_soil;
  invariants.path_m = result.path_m;
  invariants.soil_work_J = result.soil_work_J;
  invariants.impact_energy_J = result.impact_energy_J;
  invariants.gravity_work_J = result.gravity_work_J;
  invariants.energy_balance_rel_error = result.energy_balance_rel_error;
  invariants.energy_tolerance = energy_tolerance_for(options.rel_tol);
  check_invariants(invariants);
  return result;
}

}  // namespace soilpen
