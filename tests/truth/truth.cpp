// The independent truth (truth.hpp): profiles, the surface quadrature of the force, RK4 in
// path and the generator. Written from the formulas in truth.hpp, not from soilpen's code.
#include "truth.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace truth {
namespace {

constexpr double kPi = std::numbers::pi;

// The nose profile r(s), r'(s) on [0, L] (L = 0 for the flat nose, whose disc is separate).
struct Profile {
  Nose nose;
  double a, length, ogive_radius;
  explicit Profile(const Body& b)
      : nose(b.nose), a(0.5 * b.diameter_m), length(0), ogive_radius(0) {
    if (nose == Nose::cone) length = b.cone_length_m;
    if (nose == Nose::hemisphere) length = a;  // integrated in its arc angle (force())
    if (nose == Nose::ogive) {
      // Tangent ogive of CRH psi: arc radius Ro = 2 psi a centred on the shoulder's plane at
      // Ro - a off the axis; tip where the arc meets the axis: L = sqrt(Ro^2 - (Ro - a)^2).
      ogive_radius = 2 * b.crh * a;
      length = std::sqrt(ogive_radius * ogive_radius - (ogive_radius - a) * (ogive_radius - a));
    }
  }
  void at(double s, double& r, double& slope) const {
    if (nose == Nose::cone) {
      r = a * s / length;
      slope = a / length;
      return;
    }
    const double x = length - s;  // axial distance to the shoulder
    const double root = std::sqrt(ogive_radius * ogive_radius - x * x);
    r = root - (ogive_radius - a);
    slope = x / root;
  }
};

struct Rule {
  std::vector<double> x, w;
};
const Rule& rule(int n) {
  static thread_local std::vector<std::pair<int, Rule>> cache;
  for (const auto& [m, r] : cache)
    if (m == n) return r;
  Rule r;
  gauss_legendre(n, r.x, r.w);
  cache.emplace_back(n, std::move(r));
  return cache.back().second;
}

// The static strength of an element at vertical depth d, with every effect on it.
double strength(const Soil& soil, const Effects& e, double moisture, double d) {
  double strength = std::max(0.0, soil.static_Pa + e.moisture_Pa_per_unit * moisture);
  strength += e.overburden_k * soil.density_kg_m3 * 9.80665 * d;
  if (e.power15_Pa_per_m15 != 0) strength += e.power15_Pa_per_m15 * std::pow(std::max(d, 0.0), 1.5);
  if (e.layer_Pa != 0 && d < e.layer_thickness_m) strength += e.layer_Pa;
  return strength;
}

// Normal stress on an element at normal speed vn and vertical depth d.
double stress(const Soil& soil, const Effects& e, double moisture, double vn, double d) {
  if (vn <= 0) return 0;
  return strength(soil, e, moisture, d) + soil.inertial_B * soil.density_kg_m3 * vn * vn +
         (soil.linear_Pa_s_per_m + e.rate_Pa_s_per_m) * vn + e.velocity_depth_Pa_s_per_m2 * vn * d;
}

// The stress continued to un = vn^2 <= 0 (a stop velocity of 0, truth.hpp): the polynomial
// part in un; the terms in vn, zero at rest, are dropped.
double stress_continued(const Soil& soil, const Effects& e, double moisture, double un, double d) {
  return strength(soil, e, moisture, d) + soil.inertial_B * soil.density_kg_m3 * un;
}

struct Shot {
  const Body& body;
  const Soil& soil;
  const Effects& effects;
  double moisture, sin_theta;
  const Options& options;
  Profile profile;
};

// The speed of a force evaluation: v and u = v^2, or (continued) a u <= 0 past rest.
struct Speed {
  double v, u;
  bool continued;
};

double force(const Shot& c, double z, const Speed& speed) {
  if ((!speed.continued && speed.v <= 0) || z < 0) return 0;
  const Profile& p = c.profile;
  const auto sigma = [&](double sin_beta, double d) {
    return speed.continued
               ? stress_continued(c.soil, c.effects, c.moisture, speed.u * sin_beta * sin_beta, d)
               : stress(c.soil, c.effects, c.moisture, speed.v * sin_beta, d);
  };
  if (p.nose == Nose::flat) return kPi * p.a * p.a * sigma(1.0, z * c.sin_theta);
  const double wetted = std::min(z, p.length);
  if (wetted <= 0) return 0;
  // Panels split where the integrand jumps (a layer's base, d = h at s = z - h / sin).
  std::vector<double> cuts{0.0, wetted};
  if (c.effects.layer_Pa != 0 && c.effects.layer_thickness_m > 0) {
    const double s_base = z - c.effects.layer_thickness_m / c.sin_theta;
    if (s_base > 0 && s_base < wetted) cuts.insert(cuts.begin() + 1, s_base);
  }
  const Rule& q = rule(c.options.quadrature_points);
  double f = 0;
  for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
    if (p.nose == Nose::hemisphere) {
      // In the arc angle phi (truth.hpp): cos phi = 1 - s / a.
      const auto phi_of = [&](double s) { return std::acos(std::clamp(1 - s / p.a, -1.0, 1.0)); };
      const double lo = phi_of(cuts[k]), hi = phi_of(cuts[k + 1]);
      const double half = 0.5 * (hi - lo), mid = 0.5 * (hi + lo);
      for (std::size_t i = 0; i < q.x.size(); ++i) {
        const double phi = mid + half * q.x[i], sin_phi = std::sin(phi), cos_phi = std::cos(phi);
        const double s = p.a * (1 - cos_phi);
        f += half * q.w[i] * 2 * kPi * p.a * p.a *
             (sin_phi * cos_phi + c.body.friction * sin_phi * sin_phi) *
             sigma(cos_phi, (z - s) * c.sin_theta);
      }
      continue;
    }
    const double lo = cuts[k], hi = cuts[k + 1], half = 0.5 * (hi - lo), mid = 0.5 * (hi + lo);
    for (std::size_t i = 0; i < q.x.size(); ++i) {
      const double s = mid + half * q.x[i];
      double r, slope;
      p.at(s, r, slope);
      const double sin_beta = slope / std::sqrt(1 + slope * slope);
      f += half * q.w[i] * 2 * kPi * r * (slope + c.body.friction) *
           sigma(sin_beta, (z - s) * c.sin_theta);
    }
  }
  return f;
}

// State over the path: u = v^2 and the time t.
struct State {
  double u, t;
};
State derivative(const Shot& c, double z, const State& y) {
  const double v = std::sqrt(std::max(y.u, 0.0));
  const double g = c.options.gravity_mps2 * c.sin_theta;
  const bool continued = c.options.stop_velocity_mps == 0 && y.u <= 0;
  return {2 * (g - force(c, z, {v, y.u, continued}) / c.body.mass_kg), v > 0 ? 1 / v : 0};
}
State rk4(const Shot& c, double z, const State& y, double h) {
  const State k1 = derivative(c, z, y);
  const State k2 = derivative(c, z + 0.5 * h, {y.u + 0.5 * h * k1.u, y.t + 0.5 * h * k1.t});
  const State k3 = derivative(c, z + 0.5 * h, {y.u + 0.5 * h * k2.u, y.t + 0.5 * h * k2.t});
  const State k4 = derivative(c, z + h, {y.u + h * k3.u, y.t + h * k3.t});
  return {y.u + h / 6 * (k1.u + 2 * k2.u + 2 * k3.u + k4.u),
          y.t + h / 6 * (k1.t + 2 * k2.t + 2 * k3.t + k4.t)};
}

}  // namespace

void gauss_legendre(int n, std::vector<double>& nodes, std::vector<double>& weights) {
  if (n < 1) throw std::invalid_argument("gauss_legendre: n < 1");
  nodes.assign(static_cast<std::size_t>(n), 0);
  weights.assign(static_cast<std::size_t>(n), 0);
  for (int i = 0; i < n; ++i) {
    double x = std::cos(kPi * (i + 0.75) / (n + 0.5));
    double dp = 1;
    for (int it = 0; it < 100; ++it) {
      // P_n(x) by the three-term recurrence, P_n' from (x^2 - 1) P_n' = n (x P_n - P_{n-1}).
      double p0 = 1, p1 = x;
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2 * k - 1) * x * p1 - (k - 1) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      if (n == 1) p0 = 1;
      dp = n * (x * p1 - p0) / (x * x - 1);
      const double dx = p1 / dp;
      x -= dx;
      if (std::abs(dx) < 1e-16) break;
    }
    nodes[static_cast<std::size_t>(i)] = x;
    weights[static_cast<std::size_t>(i)] = 2 / ((1 - x * x) * dp * dp);
  }
}

double axial_force(const Body& body, const Soil& soil, const Effects& effects, double moisture,
                   double path_m, double speed_mps, double sin_theta, const Options& options) {
  const Shot c{body, soil, effects, moisture, sin_theta, options, Profile(body)};
  return force(c, path_m, {speed_mps, speed_mps * speed_mps, false});
}

Result penetrate(const Body& body, const Soil& soil, const Effects& effects, double velocity_mps,
                 double angle_deg, double moisture, const Options& options) {
  if (!(velocity_mps > options.stop_velocity_mps) || !(angle_deg > 0 && angle_deg <= 90) ||
      !(body.mass_kg > 0) || !(options.max_step_m > 0) || !(options.stop_velocity_mps >= 0) ||
      (options.stop_velocity_mps == 0 && !(soil.static_Pa > 0))) {
    throw std::invalid_argument("truth::penetrate: bad input");
  }
  const double sin_theta = std::sin(angle_deg * kPi / 180);
  const Shot c{body, soil, effects, moisture, sin_theta, options, Profile(body)};
  // Step ends on the force's kinks and jumps: the nose fully embedded (z = L), the tip at a
  // layer's base (z1 = h / sin) and the shoulder leaving it (z1 + L).
  std::vector<double> breaks;
  if (c.profile.length > 0) breaks.push_back(c.profile.length);
  // The hemisphere's friction load density grows as sqrt(z) from the tip (r ~ sqrt(2 a s)),
  // which costs RK4 its order at the first steps: steps graded towards the tip, ends at
  // a 2^-k, restore it.
  if (c.profile.nose == Nose::hemisphere)
    for (int k = 1; k <= 24; ++k) breaks.push_back(std::ldexp(c.profile.a, -k));
  if (effects.layer_Pa != 0 && effects.layer_thickness_m > 0) {
    const double z1 = effects.layer_thickness_m / sin_theta;
    breaks.push_back(z1);
    if (c.profile.length > 0) breaks.push_back(z1 + c.profile.length);
  }
  std::sort(breaks.begin(), breaks.end());
  const double u_stop = options.stop_velocity_mps * options.stop_velocity_mps;
  double z = 0;
  State y{velocity_mps * velocity_mps, 0};
  Result out;
  std::size_t next = 0;
  while (z < options.max_path_m) {
    while (next < breaks.size() && breaks[next] <= z * (1 + 1e-15)) ++next;
    double h = options.max_step_m;
    if (next < breaks.size()) {
      // Equal steps up to the next break, none longer than max_step.
      const double span = breaks[next] - z;
      h = span / std::ceil(span / options.max_step_m * (1 - 1e-12));
    }
    const State y1 = rk4(c, z, y, h);
    ++out.steps;
    if (y1.u > u_stop) {
      z = (next < breaks.size() && std::abs(z + h - breaks[next]) < 1e-12 * h) ? breaks[next]
                                                                               : z + h;
      y = y1;
      continue;
    }
    // The last step: its length where u reaches u_stop, by bisection (u of the RK4 step is
    // monotone in its length here, since the body decelerates).
    double lo = 0, hi = h;
    for (int it = 0; it < 200 && hi - lo > 1e-16 * std::max(1.0, z); ++it) {
      const double m = 0.5 * (lo + hi);
      (rk4(c, z, y, m).u > u_stop ? lo : hi) = m;
    }
    const double h_end = 0.5 * (lo + hi);
    const State end = rk4(c, z, y, h_end);
    out.path_m = z + h_end;
    out.depth_m = out.path_m * sin_theta;
    const double cos_theta = std::cos(angle_deg * kPi / 180);
    out.observed_depth_m = out.depth_m * (1 - effects.oblique_shortening * cos_theta * cos_theta) +
                           effects.datum_offset_m;
    out.time_s = end.t;
    out.final_velocity_mps = std::sqrt(std::max(end.u, 0.0));
    return out;
  }
  throw std::runtime_error("truth::penetrate: the body does not stop within max_path_m");
}

namespace {
// Standard normal deviates: std::mt19937_64 (its sequence fixed by the C++ standard), 53-bit
// uniforms in (0, 1), Box-Muller.
class Normals {
 public:
  explicit Normals(std::uint64_t seed) : engine_(seed) {}
  double uniform() { return (static_cast<double>(engine_() >> 11) + 0.5) * 0x1p-53; }
  double next() {
    if (spare_) {
      spare_ = false;
      return saved_;
    }
    const double r = std::sqrt(-2 * std::log(uniform())), phi = 2 * kPi * uniform();
    saved_ = r * std::sin(phi);
    spare_ = true;
    return r * std::cos(phi);
  }

 private:
  std::mt19937_64 engine_;
  bool spare_ = false;
  double saved_ = 0;
};
}  // namespace

std::vector<Row> generate(const Body& body, const Soil& soil, const Effects& effects,
                          const Design& design, const Noise& noise, double moisture_max,
                          const Options& options) {
  Normals normal(noise.seed);
  std::vector<Row> rows;
  for (const double v : design.velocities_mps) {
    for (const double angle : design.angles_deg) {
      for (int k = 0; k < design.replicates; ++k) {
        Row row;
        std::ostringstream id;
        id << "v" << v << "_a" << angle << "_" << (k + 1);
        row.shot = id.str();
        row.velocity_mps = v;
        row.angle_deg = angle;
        if (moisture_max > 0) row.moisture = moisture_max * normal.uniform();
        const double exact =
            penetrate(body, soil, effects, v, angle, std::max(row.moisture, 0.0), options)
                .observed_depth_m;
        const double z1 = normal.next(), z2 = normal.next();
        row.depth_m = exact * (1 + noise.relative * z1) + noise.absolute_m * z2;
        row.sigma_m = std::hypot(noise.relative * exact, noise.absolute_m);
        rows.push_back(row);
      }
    }
  }
  return rows;
}

}  // namespace truth
