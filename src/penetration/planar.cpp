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

#include <cvode/cvode.h>
#include <gsl/gsl_integration.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>

#include "numerics/ode.hpp"
#include "soilpen/body/nose.hpp"
#include "soilpen/errors.hpp"

namespace soilpen {

namespace {

constexpr double kPi = std::numbers::pi;

struct GaussRule {
  std::vector<double> x, w;  // on [-1, 1]
};

// n-point Gauss-Legendre rule on [-1, 1] from GSL's fixed-order tables.
GaussRule gauss_rule(int n) {
  std::unique_ptr<gsl_integration_glfixed_table, decltype(&gsl_integration_glfixed_table_free)>
      table(gsl_integration_glfixed_table_alloc(static_cast<std::size_t>(n)),
            &gsl_integration_glfixed_table_free);
  if (!table) throw NumericalError("gsl_integration_glfixed_table_alloc failed");
  GaussRule rule;
  for (int i = 0; i < n; ++i) {
    double x = 0, w = 0;
    gsl_integration_glfixed_point(-1, 1, static_cast<std::size_t>(i), &x, &w, table.get());
    rule.x.push_back(x);
    rule.w.push_back(w);
  }
  std::sort(rule.x.begin(), rule.x.end());  // ascending; then exactly mirror-symmetric
  for (int i = 0; i < n / 2; ++i) {
    const auto lo = static_cast<std::size_t>(i), hi = static_cast<std::size_t>(n - 1 - i);
    rule.x[hi] = -rule.x[lo];
  }
  if (n % 2 == 1) rule.x[static_cast<std::size_t>(n / 2)] = 0;
  // GSL's weights are symmetric already; recompute the order-matched ones from its table.
  std::vector<double> w(rule.w.size());
  for (int i = 0; i < n; ++i) {
    double x = 0, wi = 0;
    gsl_integration_glfixed_point(-1, 1, static_cast<std::size_t>(i), &x, &wi, table.get());
    for (int j = 0; j < n; ++j)
      if (std::abs(rule.x[static_cast<std::size_t>(j)] - x) < 1e-14)
        w[static_cast<std::size_t>(j)] = wi;
  }
  rule.w = w;
  return rule;
}

// Ramp k(x) = x (2 - x) on [0, 1), 1 beyond: C1, exactly 1 from x = 1 on.
double ramp(double x) {
  return x >= 1 ? 1.0 : (x <= 0 ? 0.0 : x * (2 - x));
}

// Exact sin/cos of an angle in degrees at the multiples of 90 deg (so that a 90 deg impact has
// cos(theta) = 0 exactly and the planar model is exactly symmetric there).
void sincos_deg(double deg, double& s, double& c) {
  if (deg == 90) {
    s = 1;
    c = 0;
    return;
  }
  s = std::sin(deg * kPi / 180);
  c = std::cos(deg * kPi / 180);
}

struct Interval {
  double a, b;
};
// At most 4 intervals arise (two sinusoid arcs, each split once): a fixed-size list, so that
// the right-hand side allocates nothing.
struct Intervals {
  std::array<Interval, 8> items;
  int count = 0;
  void clear() { count = 0; }
  bool empty() const { return count == 0; }
  void push_back(const Interval& i) {
    if (count < static_cast<int>(items.size())) items[static_cast<std::size_t>(count++)] = i;
  }
  const Interval* begin() const { return items.data(); }
  const Interval* end() const { return items.data() + count; }
};

// {t in [t0, t1] : f(t) > 0} (or >= 0 when `closed`) for f linear with f(t0) = f0, f(t1) = f1.
void linear_positive(double f0, double f1, double t0, double t1, bool closed, Intervals& out) {
  const bool p0 = closed ? f0 >= 0 : f0 > 0;
  const bool p1 = closed ? f1 >= 0 : f1 > 0;
  if (p0 && p1) {
    out.push_back({t0, t1});
  } else if (p0 != p1) {
    const double t = std::clamp(t0 + (t1 - t0) * f0 / (f0 - f1), t0, t1);
    if (p0)
      out.push_back({t0, t});
    else
      out.push_back({t, t1});
  }
}

// {phi in [t0, t1] : p + q cos(phi) + w sin(phi) > 0} (>= 0 when closed), t1 - t0 < pi.
void sinusoid_positive(double p, double q, double w, double t0, double t1, bool closed,
                       Intervals& out) {
  const double amp = std::sqrt(q * q + w * w);
  if (amp == 0 || (closed ? p >= amp : p > amp)) {
    if (closed ? p >= 0 : p > 0) out.push_back({t0, t1});
    return;
  }
  if (closed ? p < -amp : p <= -amp) return;
  // cos(phi - m) > -p/amp on (m - d, m + d) mod 2 pi.
  const double m = std::atan2(w, q);
  const double d = std::acos(std::clamp(-p / amp, -1.0, 1.0));
  for (int k = -1; k <= 1; ++k) {
    const double a = std::max(t0, m + 2 * kPi * k - d);
    const double b = std::min(t1, m + 2 * kPi * k + d);
    if (b > a) out.push_back({a, b});
  }
}

void intersect(const Intervals& x, const Intervals& y, Intervals& out) {
  out.clear();
  for (const Interval& i : x)
    for (const Interval& j : y) {
      const double a = std::max(i.a, j.a), b = std::min(i.b, j.b);
      if (b > a) out.push_back({a, b});
    }
}

// The body's motion at one instant, in body axes.
struct Motion {
  double sin_t, cos_t;  // pitch
  double z_g;           // depth of the centre of mass
  double u_a, u_n;      // centre of mass velocity along e and n
  double omega;
  double s_c;
};

struct Sums {
  double fe = 0, fn = 0, moment = 0, power = 0, area = 0;
  void add(const Sums& o) {
    fe += o.fe;
    fn += o.fn;
    moment += o.moment;
    power += o.power;
    area += o.area;
  }
};

using Segment = PlanarModel::Segment;

// The integration kernel: sectors x segments x wetted-and-loaded parts x rings.
class LoadIntegrator {
 public:
  LoadIntegrator(const std::vector<Segment>& segments, const ResistanceLaw& law, double mu,
                 const PlanarOptions& options)
      : segments_(segments),
        law_(law),
        mu_(mu),
        v_onset_(options.static_onset_speed_mps),
        v_slip_(options.friction_slip_speed_mps),
        inv_onset_(1 / options.static_onset_speed_mps),
        inv_slip_(1 / options.friction_slip_speed_mps),
        rings_(gauss_rule(options.rings)) {
    // Sectors: Gauss-Legendre on [0, pi/2] (psi = pi/4 (1 + x)), mirrored to [pi/2, pi] by
    // psi -> pi - psi, i.e. c -> -c exactly, with the same weight. The split at psi = pi/2
    // puts a node-free boundary where the body's rings change from loaded to unloaded
    // (vn = (lateral speed) cos(psi) changes sign at cos(psi) = 0 whatever the motion), so
    // each half is smooth there. Weight (pi/4) w, times 2 for the half psi in [-pi, 0].
    const GaussRule psi = gauss_rule(options.sectors / 2);
    for (std::size_t k = 0; k < psi.x.size(); ++k)
      pairs_.push_back({std::cos(0.25 * kPi * (1 + psi.x[k])), 0.5 * kPi * psi.w[k]});
  }

  Sums integrate(const Motion& m) const {
    Sums total;
    for (const auto& [c, weight] : pairs_) {
      Sums pair = sector(m, c, weight);
      pair.add(sector(m, -c, weight));
      total.add(pair);
    }
    return total;
  }

 private:
  const std::vector<Segment>& segments_;
  const ResistanceLaw& law_;
  double mu_, v_onset_, v_slip_, inv_onset_, inv_slip_;
  GaussRule rings_;
  std::vector<std::pair<double, double>> pairs_;  // (cos psi, weight), psi in (0, pi/2)

  struct Point {
    double s, r, sin_b, cos_b, da;  // da: dA per unit parameter and unit psi
  };
  // The point at parameter t; on an arc sp, cp = sin(t), cos(t) are given by the caller.
  static Point point(const Segment& g, double t, double sp = 0, double cp = 0) {
    switch (g.kind) {
      case Segment::disc:
        return {0.0, t, 1.0, 0.0, t};
      case Segment::straight: {
        const double r = g.r0 + g.slope * (t - g.s0);
        return {t, r, g.sin_b, g.cos_b, r * g.sec};
      }
      case Segment::arc: {
        const double r = g.ro * sp - g.offset;
        return {g.length - g.ro * cp, r, cp, sp, r * g.ro};
      }
    }
    return {};
  }
  static double depth(const Motion& m, const Point& p, double c) {
    return m.z_g + (m.s_c - p.s) * m.sin_t + p.r * c * m.cos_t;
  }
  static double normal_speed(const Motion& m, const Point& p, double c) {
    return p.sin_b * (m.u_a - m.omega * p.r * c) + p.cos_b * c * (m.u_n + m.omega * (m.s_c - p.s));
  }

  Sums sector(const Motion& m, double c, double weight) const {
    Sums sums;
    Intervals wet, loaded, parts, split;
    for (const Segment& g : segments_) {
      wet.clear();
      loaded.clear();
      if (g.kind == Segment::arc) {
        const double cz = c * m.cos_t;
        sinusoid_positive(m.z_g + (m.s_c - g.length) * m.sin_t - g.offset * cz, g.ro * m.sin_t,
                          g.ro * cz, g.t0, g.t1, true, wet);
        if (wet.empty()) continue;
        sinusoid_positive(0.0, m.u_a + m.omega * c * g.offset,
                          c * (m.u_n + m.omega * (m.s_c - g.length)), g.t0, g.t1, false, loaded);
      } else {
        const Point p0 = point(g, g.t0), p1 = point(g, g.t1);  // not arcs
        linear_positive(depth(m, p0, c), depth(m, p1, c), g.t0, g.t1, true, wet);
        if (wet.empty()) continue;
        const double v0 = normal_speed(m, p0, c), v1 = normal_speed(m, p1, c);
        linear_positive(v0, v1, g.t0, g.t1, false, loaded);
        if (g.body && !loaded.empty()) {
          // Split at vn = v_onset, where the static ramp ends (a kink in the integrand).
          split.clear();
          for (const Interval& i : loaded) {
            const double t = g.t0 + (g.t1 - g.t0) * (v_onset_ - v0) / (v1 - v0);
            if (v1 != v0 && t > i.a && t < i.b) {
              split.push_back({i.a, t});
              split.push_back({t, i.b});
            } else {
              split.push_back(i);
            }
          }
          loaded = split;
        }
      }
      intersect(wet, loaded, parts);
      for (const Interval& part : parts) integrate_part(m, g, c, weight, part, sums);
    }
    return sums;
  }

  void integrate_part(const Motion& m, const Segment& g, double c, double weight,
                      const Interval& part, Sums& sums) const {
    const double half = 0.5 * (part.b - part.a);
    const double mid = 0.5 * (part.a + part.b);
    // On an arc, sin and cos of the nodes mid + half x_i by the addition theorem from those
    // of mid and of half x_i (one sincos per mirror pair of nodes: x_{n-1-i} = -x_i).
    const std::size_t n = rings_.x.size();
    std::array<double, 64> sn{}, cs{};
    if (g.kind == Segment::arc) {
      const double sm = std::sin(mid), cm = std::cos(mid);
      for (std::size_t i = 0; i < (n + 1) / 2; ++i) {
        const double d = half * rings_.x[i];
        const double sd = std::sin(d), cd = std::cos(d);
        sn[i] = sm * cd + cm * sd;
        cs[i] = cm * cd - sm * sd;
        sn[n - 1 - i] = sm * cd - cm * sd;
        cs[n - 1 - i] = cm * cd + sm * sd;
      }
    }
    for (std::size_t i = 0; i < n; ++i) {
      const Point p = point(g, mid + half * rings_.x[i], sn[i], cs[i]);
      const double alpha = m.s_c - p.s, beta = p.r * c;
      const double vpe = m.u_a - m.omega * beta;   // V_P . e
      const double vpn = m.u_n + m.omega * alpha;  // V_P . n
      const double vn = p.sin_b * vpe + p.cos_b * c * vpn;
      if (!(vn > 0)) continue;  // the edge of a loaded part, to rounding
      const double statics = g.body ? law_.static_Pa * ramp(vn * inv_onset_) : law_.static_Pa;
      const double sigma =
          statics + law_.inertial_B * law_.density_kg_m3 * vn * vn + law_.linear_Pa_s_per_m * vn;
      const double slip = std::sqrt(std::max(0.0, vpe * vpe + vpn * vpn - vn * vn));
      const double f = slip > 0 ? mu_ * ramp(slip * inv_slip_) / slip : 0.0;
      const double te = vpe - vn * p.sin_b, tn = vpn - vn * p.cos_b * c;  // V_t . e, V_t . n
      const double da = p.da * half * rings_.w[i] * weight;
      const double load = sigma * da;
      const double fe = -load * (p.sin_b + f * te);
      const double fn = -load * (p.cos_b * c + f * tn);
      sums.fe += fe;
      sums.fn += fn;
      sums.moment += alpha * fn - beta * fe;
      sums.power += load * (vn + f * slip * slip);
      sums.area += da;
    }
  }
};

// max over the body's surface of sign * (depth - tip depth) at pitch (sin_t, cos_t): the
// lowest point (sign +1) or minus the highest (sign -1). On each segment the offset
// -s sin(theta) + r c cos(theta) is largest at c = sign(cos theta) for sign +1.
double extreme_offset(const std::vector<Segment>& segments, double sin_t, double cos_t, int sign) {
  const double rc = sign > 0 ? std::abs(cos_t) : -std::abs(cos_t);
  double best = -std::numeric_limits<double>::infinity();
  auto consider = [&](double s, double r) { best = std::max(best, sign * (-s * sin_t + r * rc)); };
  for (const Segment& g : segments) {
    switch (g.kind) {
      case Segment::disc:
        consider(0, g.t0);
        consider(0, g.t1);
        break;
      case Segment::straight:
        consider(g.t0, g.r0 + g.slope * (g.t0 - g.s0));
        consider(g.t1, g.r0 + g.slope * (g.t1 - g.s0));
        break;
      case Segment::arc: {
        auto at = [&](double phi) {
          consider(g.length - g.ro * std::cos(phi), g.ro * std::sin(phi) - g.offset);
        };
        at(g.t0);
        at(g.t1);
        // sign (Ro sin(theta) cos(phi) + Ro rc sin(phi)): stationary at tan(phi) = rc/sin(theta)
        for (double phi :
             {std::atan2(rc, sin_t), std::atan2(rc, sin_t) + kPi, std::atan2(rc, sin_t) - kPi})
          if (phi > g.t0 && phi < g.t1) at(phi);
        break;
      }
    }
  }
  return best;
}

// Deepest and shallowest depth of the ring at station s (radius r), relative to the tip.
void ring_offsets(double s, double r, double sin_t, double cos_t, double& low, double& high) {
  low = -s * sin_t + r * std::abs(cos_t);
  high = -s * sin_t - r * std::abs(cos_t);
}

// CVODE's BDF method with a dense Newton solver (difference-quotient Jacobian), owned by
// RAII, with the interface of detail::OdeSolver (which offers only non-stiff methods). For
// soils with static strength: the body's lateral static resistance, ramped in over
// static_onset_speed_mps, is a stiff damping (time constant m v_e / (2 a R L), ~3 us for
// R = 0.6 MPa, v_e = 0.01 m/s), which limits the explicit Adams step.
class BdfSolver {
 public:
  BdfSolver(int dimension, int root_count) : dimension_(dimension), root_count_(root_count) {
    check(SUNContext_Create(nullptr, &context_), "SUNContext_Create");
    y_ = N_VNew_Serial(dimension, context_);
    abs_tol_ = N_VNew_Serial(dimension, context_);
    work_ = N_VNew_Serial(dimension, context_);
    mem_ = CVodeCreate(CV_BDF, context_);
    if (y_ && mem_) matrix_ = SUNDenseMatrix(dimension, dimension, context_);
    if (matrix_) solver_ = SUNLinSol_Dense(y_, matrix_, context_);
    if (!y_ || !abs_tol_ || !work_ || !mem_ || !matrix_ || !solver_) {
      release();
      throw NumericalError("CVODE BDF: out of memory");
    }
    root_info_.assign(static_cast<std::size_t>(root_count), 0);
  }
  ~BdfSolver() { release(); }
  BdfSolver(const BdfSolver&) = delete;
  BdfSolver& operator=(const BdfSolver&) = delete;

  void reset(double t0, const double* y0, detail::OdeRhs rhs, detail::OdeRoots roots,
             const detail::OdeOptions& options) {
    rhs_ = std::move(rhs);
    roots_ = std::move(roots);
    double* y = N_VGetArrayPointer(y_);
    double* atol = N_VGetArrayPointer(abs_tol_);
    for (int i = 0; i < dimension_; ++i) {
      y[i] = y0[i];
      atol[i] = i < static_cast<int>(options.abs_tol.size())
                    ? options.abs_tol[static_cast<std::size_t>(i)]
                    : 1e-12;
    }
    if (!initialised_) {
      check(CVodeInit(mem_, rhs_trampoline, t0, y_), "CVodeInit");
      check(CVodeSetUserData(mem_, this), "CVodeSetUserData");
      check(CVodeSetErrHandlerFn(mem_, error_handler, this), "CVodeSetErrHandlerFn");
      check(CVodeSetLinearSolver(mem_, solver_, matrix_), "CVodeSetLinearSolver");
      if (root_count_ > 0)
        check(CVodeRootInit(mem_, root_count_, root_trampoline), "CVodeRootInit");
      initialised_ = true;
    } else {
      check(CVodeReInit(mem_, t0, y_), "CVodeReInit");
    }
    check(CVodeSVtolerances(mem_, options.rel_tol, abs_tol_), "CVodeSVtolerances");
    check(CVodeSetMaxNumSteps(mem_, options.max_steps), "CVodeSetMaxNumSteps");
    check(CVodeSetInitStep(mem_, options.initial_step), "CVodeSetInitStep");
    last_error_.clear();
  }
  detail::OdeStep step(double t_stop) {
    check(CVodeSetStopTime(mem_, t_stop), "CVodeSetStopTime");
    double t = 0;
    const int flag = CVode(mem_, t_stop, y_, &t, CV_ONE_STEP);
    check(flag, "CVode");
    detail::OdeStep out;
    out.t = t;
    out.stop_time_reached = flag == CV_TSTOP_RETURN;
    out.root_found = flag == CV_ROOT_RETURN;
    if (out.root_found) {
      CVodeGetRootInfo(mem_, root_info_.data());
      out.root_direction = root_info_;
    }
    return out;
  }
  const double* state() const { return N_VGetArrayPointer(y_); }
  void interpolate(double t, double* y) const {
    check(CVodeGetDky(mem_, t, 0, work_), "CVodeGetDky");
    const double* w = N_VGetArrayPointer(work_);
    std::copy(w, w + dimension_, y);
  }
  double last_step() const {
    double h = 0;
    CVodeGetLastStep(mem_, &h);
    return h;
  }

 private:
  int dimension_, root_count_;
  SUNContext context_ = nullptr;
  N_Vector y_ = nullptr, abs_tol_ = nullptr, work_ = nullptr;
  void* mem_ = nullptr;
  SUNMatrix matrix_ = nullptr;
  SUNLinearSolver solver_ = nullptr;
  bool initialised_ = false;
  detail::OdeRhs rhs_;
  detail::OdeRoots roots_;
  std::vector<int> root_info_;
  std::string last_error_;

  void check(int flag, const char* what) const {
    if (flag < 0)
      throw NumericalError(std::string(what) + " failed (flag " + std::to_string(flag) + ")" +
                           (last_error_.empty() ? "" : ": " + last_error_));
  }
  void release() {
    if (mem_) CVodeFree(&mem_);
    if (solver_) SUNLinSolFree(solver_);
    if (matrix_) SUNMatDestroy(matrix_);
    for (N_Vector* v : {&y_, &abs_tol_, &work_})
      if (*v) N_VDestroy(*v);
    if (context_) SUNContext_Free(&context_);
  }
  static int rhs_trampoline(double t, N_Vector y, N_Vector ydot, void* user) {
    auto* self = static_cast<BdfSolver*>(user);
    return self->rhs_(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
  }
  static int root_trampoline(double t, N_Vector y, double* g, void* user) {
    static_cast<BdfSolver*>(user)->roots_(t, N_VGetArrayPointer(y), g);
    return 0;
  }
  static void error_handler(int code, const char* module, const char* function, char* msg,
                            void* user) {
    static_cast<BdfSolver*>(user)->last_error_ =
        std::string(module) + "::" + function + " (" + std::to_string(code) + "): " + msg;
  }
};

}  // namespace

bool PlanarOptions::valid() const {
  return sectors >= 2 && sectors <= 256 && sectors % 2 == 0 && rings >= 2 && rings <= 64 &&
         std::isfinite(static_onset_speed_mps) && static_onset_speed_mps > 0 &&
         std::isfinite(friction_slip_speed_mps) && friction_slip_speed_mps > 0 &&
         std::isfinite(stop_velocity_mps) && stop_velocity_mps > 0 && std::isfinite(t_max_s) &&
         t_max_s > 0 && std::isfinite(gravity_mps2) && gravity_mps2 >= 0 && rel_tol > 0 &&
         rel_tol <= 1e-4 && std::isfinite(abs_tol_scale) && abs_tol_scale > 0 && max_steps > 0 &&
         std::isfinite(sample_rate_hz) && sample_rate_hz > 0;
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

MassProperties mass_properties(const Imitator& imitator) {
  const NoseGeometry nose(imitator, 8);  // validates the profile
  const double a = nose.radius_m(), len = nose.nose_length_m();
  if (!(imitator.mass_kg > 0) || !std::isfinite(imitator.mass_kg))
    throw std::invalid_argument("mass_properties: mass must be positive");
  if (!(imitator.length_m >= len) || !std::isfinite(imitator.length_m))
    throw std::invalid_argument("mass_properties: overall length " +
                                std::to_string(imitator.length_m) +
                                " m is shorter than the nose (" + std::to_string(len) + " m)");
  // Moments of the volume: V = int pi r^2 ds, S1 = int pi r^2 s ds,
  // J = int pi r^2 (r^2/4 + s^2) ds (about the tip); the cylinder in closed form, the nose by
  // composite Gauss-Legendre (panels split at the table's corners, where r is only C0).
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

PlanarModel::PlanarModel(const Imitator& imitator, const ResistanceLaw& law)
    : imitator_(imitator), law_(law), mass_(mass_properties(imitator)) {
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

double PlanarModel::lowest_point_below_tip(double pitch_rad) const {
  return extreme_offset(segments_, std::sin(pitch_rad), std::cos(pitch_rad), +1);
}

PlanarLoad PlanarModel::load(const PlanarState& state, const PlanarOptions& options) const {
  if (!options.valid()) throw std::invalid_argument("PlanarOptions: invalid");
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
}  // namespace

PlanarResult PlanarModel::solve(const ImpactConditions& impact,
                                const PlanarOptions& options) const {
  if (!impact.valid())
    throw std::invalid_argument("impact: expected velocity > 0 and angle in (0, 90] deg");
  if (!options.valid()) throw std::invalid_argument("PlanarOptions: invalid");

  const LoadIntegrator integrator(segments_, law_, imitator_.friction_soil, options);
  const double mass = mass_.mass_kg, inertia = mass_.pitch_inertia_kg_m2;
  const double sc = mass_.centre_of_mass_from_tip_m;
  const double g = options.gravity_mps2;
  const double v_stop = options.stop_velocity_mps;
  double sin0 = 0, cos0 = 0;
  sincos_deg(impact.angle_deg, sin0, cos0);
  const double a = 0.5 * imitator_.diameter_m;

  auto motion = [&](const double* y) {
    Motion m{};
    const double cd = std::cos(y[kPitch]), sd = std::sin(y[kPitch]);
    m.sin_t = sin0 * cd + cos0 * sd;
    m.cos_t = cos0 * cd - sin0 * sd;
    m.s_c = sc;
    m.z_g = y[kZ];
    m.u_a = y[kU] * m.cos_t + y[kW] * m.sin_t;
    m.u_n = -y[kU] * m.sin_t + y[kW] * m.cos_t;
    m.omega = y[kOmega];
    return m;
  };
  auto world_force = [](const Motion& m, const Sums& s, double& fx, double& fz) {
    fx = s.fe * m.cos_t - s.fn * m.sin_t;
    fz = s.fe * m.sin_t + s.fn * m.cos_t;
  };

  long evaluations = 0;
  auto rhs = [&](double, const double* y, double* dy) -> int {
    ++evaluations;
    const Motion m = motion(y);
    const Sums s = integrator.integrate(m);
    double fx = 0, fz = 0;
    world_force(m, s, fx, fz);
    dy[kX] = y[kU];
    dy[kZ] = y[kW];
    dy[kPitch] = y[kOmega];
    dy[kU] = fx / mass;
    dy[kW] = fz / mass + g;
    dy[kOmega] = s.moment / inertia;
    dy[kWork] = s.power;
    const double tx = y[kU] - y[kOmega] * sc * m.sin_t, tz = y[kW] + y[kOmega] * sc * m.cos_t;
    dy[kPath] = std::hypot(tx, tz);
    return 0;
  };
  auto tip_depth = [&](const Motion& m) { return m.z_g + sc * m.sin_t; };
  auto roots = [&](double, const double* y, double* gr) {
    const Motion m = motion(y);
    const double zt = tip_depth(m);
    gr[kRootStop] = y[kU] * y[kU] + y[kW] * y[kW] - v_stop * v_stop;
    gr[kRootExit] = zt + extreme_offset(segments_, m.sin_t, m.cos_t, +1);
    gr[kRootUp] = y[kW] + y[kOmega] * sc * m.cos_t;
    double low = 0, high = 0;
    ring_offsets(nose_length_, a, m.sin_t, m.cos_t, low, high);
    gr[kRootShoulderLow] = zt + low;
    gr[kRootShoulderHigh] = zt + high;
    gr[kRootBuried] = zt - extreme_offset(segments_, m.sin_t, m.cos_t, -1);
  };

  PlanarResult result;
  result.mass = mass_;
  result.impact_velocity_mps = impact.velocity_mps;
  result.impact_angle_deg = impact.angle_deg;
  result.impact_energy_J = 0.5 * mass * impact.velocity_mps * impact.velocity_mps;

  // First contact: the lowest point of the body on the surface, velocity along the axis.
  const double z_tip0 = -extreme_offset(segments_, sin0, cos0, +1);
  double y0[kDim] = {-sc * cos0,
                     z_tip0 - sc * sin0,
                     0.0,
                     impact.velocity_mps * cos0,
                     impact.velocity_mps * sin0,
                     0.0,
                     0.0,
                     0.0};
  const double x_tip0 = 0;

  detail::OdeOptions ode;
  ode.rel_tol = options.rel_tol;
  const double energy_floor = 1e-9 * std::max(1.0, result.impact_energy_J);
  ode.abs_tol = {1e-9, 1e-9, 1e-10, 1e-9, 1e-9, 1e-8, energy_floor, 1e-9};
  for (double& tol : ode.abs_tol) tol *= options.abs_tol_scale;

  const double dt = 1.0 / options.sample_rate_hz;
  auto sample = [&](double t, const double* y) {
    const Motion m = motion(y);
    const Sums s = integrator.integrate(m);
    PlanarSample p{};
    p.t_s = t;
    p.x_m = y[kX] + sc * m.cos_t - x_tip0;
    p.depth_m = tip_depth(m);
    p.pitch_deg = std::atan2(m.sin_t, m.cos_t) * 180 / kPi;
    p.speed_mps = std::hypot(y[kU], y[kW]);
    p.pitch_rate_rad_s = y[kOmega];
    world_force(m, s, p.force_x_N, p.force_z_N);
    p.moment_N_m = s.moment;
    p.path_m = y[kPath];
    return p;
  };
  auto force_magnitude = [&](const double* y) {
    const Motion m = motion(y);
    const Sums s = integrator.integrate(m);
    return std::hypot(s.fe, s.fn);
  };
  if (options.record_history) result.history.push_back(sample(0.0, y0));

  double y_end[kDim];
  std::copy(y0, y0 + kDim, y_end);
  double t = 0;
  double max_depth = z_tip0;
  bool buried = false;
  PlanarStop reason = PlanarStop::t_max;
  double peak = options.record_history ? force_magnitude(y0) : 0.0;
  auto integrate = [&](auto& solver) {
    solver.reset(0.0, y0, rhs, roots, ode);
    long steps = 0;
    bool done = false;
    while (!done) {
      if (++steps > options.max_steps)
        throw NumericalError("planar trajectory: more than " + std::to_string(options.max_steps) +
                             " integrator steps before a stop event");
      const auto step = solver.step(options.t_max_s);
      if (options.record_history) {
        double ys[kDim];
        for (double ts = dt * static_cast<double>(result.history.size()); ts <= step.t; ts += dt) {
          solver.interpolate(ts, ys);
          result.history.push_back(sample(ts, ys));
          peak = std::max(
              peak, std::hypot(result.history.back().force_x_N, result.history.back().force_z_N));
        }
      }
      t = step.t;
      const double* y = solver.state();
      if (options.record_history) peak = std::max(peak, force_magnitude(y));
      max_depth = std::max(max_depth, tip_depth(motion(y)));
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
          solver.reset(t, y_end, rhs, roots, restart);
        }
      }
      if (!done && (step.stop_time_reached || t >= options.t_max_s)) {
        reason = PlanarStop::t_max;
        done = true;
      }
    }
    std::copy(solver.state(), solver.state() + kDim, y_end);
    result.steps = steps;
    if (options.record_history && t > result.history.back().t_s + 1e-6 * dt)
      result.history.push_back(sample(t, y_end));
  };
  if (impact.velocity_mps <= v_stop) {
    reason = PlanarStop::stop_velocity;
  } else if (options.integrator == PlanarIntegrator::bdf ||
             (options.integrator == PlanarIntegrator::automatic && law_.static_Pa > 0)) {
    ode.rel_tol = 0.1 * options.rel_tol;  // BDF's lower order: see PlanarIntegrator
    thread_local BdfSolver bdf(kDim, kRoots);
    integrate(bdf);
  } else {
    thread_local detail::OdeSolver adams(kDim, kRoots, detail::OdeMethod::cvode_adams);
    integrate(adams);
  }

  const Motion m = motion(y_end);
  result.time_s = t;
  result.depth_m = tip_depth(m);
  result.max_depth_m = std::max(max_depth, result.depth_m);
  result.path_m = y_end[kPath];
  result.horizontal_m = y_end[kX] + sc * m.cos_t - x_tip0;
  result.final_pitch_deg = std::atan2(m.sin_t, m.cos_t) * 180 / kPi;
  result.final_path_angle_deg = std::atan2(y_end[kW], y_end[kU]) * 180 / kPi;
  result.final_velocity_mps = std::hypot(y_end[kU], y_end[kW]);
  result.final_rotational_energy_J = 0.5 * inertia * y_end[kOmega] * y_end[kOmega];
  result.final_kinetic_energy_J =
      0.5 * mass * result.final_velocity_mps * result.final_velocity_mps +
      result.final_rotational_energy_J;
  result.soil_work_J = y_end[kWork];
  result.gravity_work_J = mass * g * (y_end[kZ] - y0[kZ]);
  result.energy_balance_rel_error = std::abs(result.impact_energy_J + result.gravity_work_J -
                                             result.soil_work_J - result.final_kinetic_energy_J) /
                                    result.impact_energy_J;
  result.peak_force_N = peak;
  result.stop_reason = reason;
  result.load_evaluations = evaluations;
  result.left_soil = reason == PlanarStop::left_soil;
  result.broached = result.left_soil && buried;
  result.ricochet = result.left_soil && !buried;
  return result;
}

}  // namespace soilpen
