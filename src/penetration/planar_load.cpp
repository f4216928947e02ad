// The planar model's load integrator: the wetted and loaded parts of every profile segment
// in closed form, integrated by Gauss-Legendre rings (the kinematics are derived in
// planar.cpp, the law in planar.hpp).
#include "penetration/planar_load.hpp"

#include <gsl/gsl_integration.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>

#include "soilpen/errors.hpp"

namespace soilpen::planar_detail {

namespace {

// Ramp k(x) = x (2 - x) on [0, 1), 1 beyond: C1, exactly 1 from x = 1 on.
double ramp(double x) {
  return x >= 1 ? 1.0 : (x <= 0 ? 0.0 : x * (2 - x));
}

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

}  // namespace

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
Sums LoadIntegrator::sector(const Motion& m, double c, double weight) const {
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

void LoadIntegrator::integrate_part(const Motion& m, const Segment& g, double c, double weight,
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
}  // namespace soilpen::planar_detail
