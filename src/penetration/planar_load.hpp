// Private to the planar model: the load integrator over the body's surface (rings x
// sectors, planar.hpp) and the geometry helpers the trajectory's events use.
#pragma once

#include <cmath>
#include <numbers>
#include <utility>
#include <vector>

#include "soilpen/penetration/planar.hpp"
#include "soilpen/soil/resistance_law.hpp"

namespace soilpen::planar_detail {

inline constexpr double kPi = std::numbers::pi;

struct GaussRule {
  std::vector<double> x, w;  // on [-1, 1]
};
// n-point Gauss-Legendre rule on [-1, 1] from GSL's fixed-order tables.
GaussRule gauss_rule(int n);

// Exact sin/cos of an angle in degrees at the multiples of 90 deg (so that a 90 deg impact has
// cos(theta) = 0 exactly and the planar model is exactly symmetric there).
void sincos_deg(double deg, double& s, double& c);

struct Interval {
  double a, b;
};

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

  Sums sector(const Motion& m, double c, double weight) const;
  void integrate_part(const Motion& m, const Segment& g, double c, double weight,
                      const Interval& part, Sums& sums) const;
};

// max over the body's surface of sign * (depth - tip depth) at pitch (sin_t, cos_t): the
// lowest point (sign +1) or minus the highest (sign -1). On each segment the offset
// -s sin(theta) + r c cos(theta) is largest at c = sign(cos theta) for sign +1.
double extreme_offset(const std::vector<Segment>& segments, double sin_t, double cos_t, int sign);

// Deepest and shallowest depth of the ring at station s (radius r), relative to the tip.
void ring_offsets(double s, double r, double sin_t, double cos_t, double& low, double& high);

}  // namespace soilpen::planar_detail
