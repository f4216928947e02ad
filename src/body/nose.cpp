// Nose force of a body of revolution: Gauss-Legendre discretisation of the nose surface into
// rings and the direct and moment-based (fast) sums of the cavity-expansion stress.
//
// Per ring (Forrestal & Luk 1992, Int. J. Impact Eng. 12:427; friction mu * sigma_n along the
// surface): dF = 2 pi r (r' + mu) sigma_n(v sin beta) ds, tan beta = r'(s).
//   normal   : sigma_n dA sin(beta)        = sigma_n 2 pi r r' ds
//   friction : mu sigma_n dA cos(beta)     = mu sigma_n 2 pi r ds,  dA = 2 pi r ds / cos(beta)
// The tangent ogive and the hemisphere (the ogive with psi = 1/2) are integrated in the angle
// phi of the ogive arc, s = L - Ro cos(phi), r = Ro sin(phi) - (Ro - a), phi0 <= phi <= pi/2,
// sin(phi0) = (Ro - a)/Ro, where r, r', ds/dphi are all smooth (for the hemisphere r' is
// infinite at the tip but r r' ds = a r cos(phi) dphi is not). Cone and tabulated segments
// have a constant slope and are integrated in s.
#include "soilpen/body/nose.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>

namespace soilpen {

const char* to_string(NoseShape shape) {
  switch (shape) {
    case NoseShape::ogive:
      return "ogive";
    case NoseShape::cone:
      return "cone";
    case NoseShape::hemisphere:
      return "hemisphere";
    case NoseShape::flat:
      return "flat";
    case NoseShape::tabulated:
      return "tabulated";
  }
  return "unknown";
}

namespace {

constexpr double kPi = std::numbers::pi;
constexpr int kGaussOrder = 8;            // nominal points per Gauss-Legendre panel
constexpr double kTableRadiusTol = 1e-9;  // m, last table radius vs. body radius

struct GaussRule {
  std::vector<double> x;  // nodes on [-1, 1], ascending
  std::vector<double> w;  // weights, sum 2
};

// n-point Gauss-Legendre rule on [-1, 1]: Newton iteration on P_n from the asymptotic guess
// x_i ~ cos(pi (i + 3/4) / (n + 1/2)), P_n by the three-term recurrence, weights
// w_i = 2 / ((1 - x_i^2) P_n'(x_i)^2) (Abramowitz & Stegun 25.4.29; Numerical Recipes gauleg).
GaussRule gauss_legendre(int n) {
  GaussRule rule;
  rule.x.assign(static_cast<std::size_t>(n), 0.0);
  rule.w.assign(static_cast<std::size_t>(n), 0.0);
  for (int i = 0; i < (n + 1) / 2; ++i) {
    double z = std::cos(kPi * (i + 0.75) / (n + 0.5));
    double dp = 0;
    for (int iter = 0; iter < 100; ++iter) {
      double p1 = 1, p2 = 0;
      for (int j = 1; j <= n; ++j) {
        const double p3 = p2;
        p2 = p1;
        p1 = ((2.0 * j - 1.0) * z * p2 - (j - 1.0) * p3) / j;
      }
      dp = n * (z * p1 - p2) / (z * z - 1.0);
      const double dz = p1 / dp;
      z -= dz;
      if (std::abs(dz) < 1e-15) break;
    }
    const auto lo = static_cast<std::size_t>(i);
    const auto hi = static_cast<std::size_t>(n - 1 - i);
    rule.x[lo] = -z;
    rule.x[hi] = z;
    rule.w[lo] = rule.w[hi] = 2.0 / ((1.0 - z * z) * dp * dp);
  }
  if (n % 2 == 1) rule.x[static_cast<std::size_t>(n / 2)] = 0.0;
  return rule;
}

// Local state of a profile at parameter t, with the ring weights per unit t.
struct ProfilePoint {
  double s;           // axial distance from the tip
  double r;           // radius
  double sin_beta;    // sine of the slope angle
  double d_normal;    // 2 pi r r' ds/dt
  double d_friction;  // 2 pi r ds/dt
  double d_area;      // 2 pi r dl/dt (dl: arc length)
};

// Appends rings for parameter interval [t0, t1] split into panels of ~kGaussOrder points
// (exactly n rings). The boundaries between rings within a panel are at the cumulative
// Gauss weights, which bracket the nodes (Chebyshev-Markov-Stieltjes separation theorem), so
// the node s is inside its ring. `boundaries` receives the s of every ring's upper boundary.
template <class Map>
void add_rings(double t0, double t1, int n, const Map& map, std::map<int, GaussRule>& rules,
               std::vector<SurfaceElement>& elements, std::vector<double>& boundaries) {
  const int panels = std::max(1, n / kGaussOrder);
  const double panel_width = (t1 - t0) / panels;
  for (int p = 0; p < panels; ++p) {
    const int order = n / panels + (p < n % panels ? 1 : 0);
    auto it = rules.find(order);
    if (it == rules.end()) it = rules.emplace(order, gauss_legendre(order)).first;
    const GaussRule& rule = it->second;
    const double a = t0 + p * panel_width;
    const double b = (p + 1 == panels) ? t1 : a + panel_width;
    const double half = 0.5 * (b - a);
    double cum = 0;  // cumulative weight on [-1, 1]
    for (std::size_t i = 0; i < rule.x.size(); ++i) {
      const ProfilePoint pt = map(a + half * (1.0 + rule.x[i]));
      const double dt = half * rule.w[i];
      elements.push_back(SurfaceElement{pt.s, pt.r, pt.sin_beta, pt.d_normal * dt,
                                        pt.d_friction * dt, pt.d_area * dt});
      cum += rule.w[i];
      const bool last = (i + 1 == rule.x.size());
      boundaries.push_back(map(last ? b : a + half * cum).s);
    }
  }
}

// Straight segment from (s0, r0) to (s1, r1), parameter s: r' constant.
ProfilePoint straight_point(double s0, double r0, double s1, double r1, double s) {
  const double slope = (r1 - r0) / (s1 - s0);
  const double r = r0 + slope * (s - s0);
  const double sec = std::sqrt(1.0 + slope * slope);
  return ProfilePoint{s, r, slope / sec, 2 * kPi * r * slope, 2 * kPi * r, 2 * kPi * r * sec};
}

}  // namespace

NoseGeometry::NoseGeometry(const Imitator& imitator, int rings)
    : radius_(0.5 * imitator.diameter_m),
      nose_length_(0),
      friction_(imitator.friction_soil),
      profile_(imitator.nose) {
  if (!(imitator.diameter_m > 0) || !std::isfinite(imitator.diameter_m))
    throw std::invalid_argument("NoseGeometry: diameter must be positive and finite");
  if (!(friction_ >= 0) || !std::isfinite(friction_))
    throw std::invalid_argument("NoseGeometry: friction coefficient must be >= 0 and finite");
  if (rings < 1) throw std::invalid_argument("NoseGeometry: need at least one ring");

  const double a = radius_;
  double tip_radius = 0;
  std::map<int, GaussRule> rules;
  std::vector<SurfaceElement> rings_out;
  std::vector<double> bounds;

  switch (profile_.shape) {
    case NoseShape::ogive:
    case NoseShape::hemisphere: {
      if (profile_.shape == NoseShape::hemisphere) profile_.crh = 0.5;
      const double psi = profile_.crh;
      if (!(psi >= 0.5) || !std::isfinite(psi))
        throw std::invalid_argument("NoseGeometry: ogive CRH must be >= 0.5, got " +
                                    std::to_string(psi));
      // Tangent ogive: Ro = 2 psi a, L = a sqrt(4 psi - 1), sin(phi0) = (2 psi - 1)/(2 psi).
      const double ro = 2 * psi * a;
      nose_length_ = a * std::sqrt(4 * psi - 1);
      const double offset = ro - a;
      const double phi0 = std::atan2(offset, nose_length_);
      const double len = nose_length_;
      auto map = [ro, offset, len](double phi) {
        const double r = ro * std::sin(phi) - offset;
        const double c = std::cos(phi);
        // ds/dphi = Ro sin(phi), r' = cot(phi), dl/dphi = Ro, sin(beta) = cos(phi).
        const double ds_dphi = ro * std::sin(phi);
        return ProfilePoint{.s = len - ro * c,
                            .r = r,
                            .sin_beta = c,
                            .d_normal = 2 * kPi * r * ro * c,  // 2 pi r (dr/dphi)
                            .d_friction = 2 * kPi * r * ds_dphi,
                            .d_area = 2 * kPi * r * ro};
      };
      add_rings(phi0, kPi / 2, rings, map, rules, rings_out, bounds);
      bounds.back() = nose_length_;
      break;
    }
    case NoseShape::cone: {
      const double len = profile_.cone_length_m;
      if (!(len > 0) || !std::isfinite(len))
        throw std::invalid_argument("NoseGeometry: cone length must be positive");
      nose_length_ = len;
      auto map = [a, len](double s) { return straight_point(0, 0, len, a, s); };
      add_rings(0, len, rings, map, rules, rings_out, bounds);
      break;
    }
    case NoseShape::flat:
      nose_length_ = 0;
      tip_radius = a;
      break;
    case NoseShape::tabulated: {
      const auto& t = profile_.table;
      if (t.size() < 2) throw std::invalid_argument("NoseGeometry: table needs >= 2 points");
      if (t.front().first != 0)
        throw std::invalid_argument("NoseGeometry: table must start at s = 0");
      if (!(t.front().second >= 0))
        throw std::invalid_argument("NoseGeometry: table radius must be >= 0");
      for (std::size_t i = 1; i < t.size(); ++i) {
        if (!(t[i].first > t[i - 1].first) || !std::isfinite(t[i].first))
          throw std::invalid_argument("NoseGeometry: table s must be strictly increasing");
        if (!(t[i].second >= t[i - 1].second) || !std::isfinite(t[i].second))
          throw std::invalid_argument("NoseGeometry: table r must be non-decreasing");
      }
      if (!(std::abs(t.back().second - a) <= kTableRadiusTol))
        throw std::invalid_argument("NoseGeometry: table must end at the body radius");
      nose_length_ = t.back().first;
      tip_radius = t.front().second;
      // Rings shared out in proportion to segment length, >= 1 per segment; r is linear in
      // each segment, so the ring sums are exact for any number of points.
      for (std::size_t i = 1; i < t.size(); ++i) {
        const double s0 = t[i - 1].first, s1 = t[i].first;
        const double r0 = t[i - 1].second, r1 = (i + 1 == t.size()) ? a : t[i].second;
        const int n = std::max(1, static_cast<int>(std::lround(rings * (s1 - s0) / nose_length_)));
        auto map = [s0, r0, s1, r1](double s) { return straight_point(s0, r0, s1, r1, s); };
        add_rings(s0, s1, n, map, rules, rings_out, bounds);
        bounds.back() = s1;
      }
      break;
    }
    default:
      throw std::invalid_argument("NoseGeometry: unknown nose shape");
  }

  // Tip disc first (s = 0, sin(beta) = 1, weight pi r0^2, no friction), then the rings.
  auto elements = std::make_shared<std::vector<SurfaceElement>>();
  if (tip_radius > 0) {
    tip_disc_weight_ = kPi * tip_radius * tip_radius;
    elements->push_back(
        SurfaceElement{0.0, tip_radius, 1.0, tip_disc_weight_, 0.0, tip_disc_weight_});
  }
  elements->insert(elements->end(), rings_out.begin(), rings_out.end());
  elements_ = std::move(elements);

  build_moment_table();
}

NoseGeometry NoseGeometry::with_friction(double friction_soil) const {
  if (!(friction_soil >= 0) || !std::isfinite(friction_soil))
    throw std::invalid_argument("NoseGeometry: friction coefficient must be >= 0 and finite");
  NoseGeometry copy = *this;
  if (friction_soil == friction_) return copy;
  copy.friction_ = friction_soil;
  copy.build_moment_table();
  return copy;
}

bool NoseGeometry::same_shape(const Imitator& imitator) const {
  // The constructor halves the diameter and may rewrite the CRH of a hemisphere: compare
  // against what it would have stored.
  NoseProfile p = imitator.nose;
  if (p.shape == NoseShape::hemisphere) p.crh = 0.5;
  return 0.5 * imitator.diameter_m == radius_ && p.shape == profile_.shape &&
         p.crh == profile_.crh && p.cone_length_m == profile_.cone_length_m &&
         p.table == profile_.table;
}

void NoseGeometry::moment_density(double s, bool from_left, double normal[3],
                                  double friction[3]) const {
  for (int k = 0; k < 3; ++k) normal[k] = friction[k] = 0;
  if (nose_length_ <= 0) return;
  const double a = radius_;
  double w_normal = 0, w_friction = 0, sin_beta = 0;  // w = w_normal + mu w_friction
  switch (profile_.shape) {
    case NoseShape::ogive:
    case NoseShape::hemisphere: {
      // u = L - s = Ro cos(phi), sin(beta) = u/Ro, r r' = r u / sqrt(Ro^2 - u^2).
      const double ro = 2 * profile_.crh * a;
      const double offset = ro - a;
      const double u = std::clamp(nose_length_ - s, 0.0, ro);
      const double root = std::sqrt(std::max(0.0, ro * ro - u * u));  // = r + offset
      const double r = std::max(0.0, root - offset);
      const double r_over_root = offset == 0 ? 1.0 : (root > 0 ? r / root : 0.0);
      sin_beta = u / ro;
      w_normal = 2 * kPi * r_over_root * u;
      w_friction = 2 * kPi * r;
      break;
    }
    case NoseShape::cone: {
      const double slope = a / nose_length_;
      sin_beta = slope / std::sqrt(1 + slope * slope);
      w_friction = 2 * kPi * (a * s / nose_length_);
      w_normal = w_friction * slope;
      break;
    }
    case NoseShape::tabulated: {
      const auto& t = profile_.table;
      // Segment containing s; at a corner, the one on the requested side.
      std::size_t i = 1;
      while (i + 1 < t.size() && (from_left ? t[i].first < s : t[i].first <= s)) ++i;
      const double s0 = t[i - 1].first, s1 = t[i].first;
      const double r0 = t[i - 1].second, r1 = (i + 1 == t.size()) ? a : t[i].second;
      const double slope = (r1 - r0) / (s1 - s0);
      sin_beta = slope / std::sqrt(1 + slope * slope);
      const double r = r0 + slope * (std::clamp(s, s0, s1) - s0);
      if (sin_beta > 0) {
        w_friction = 2 * kPi * r;
        w_normal = w_friction * slope;
      }
      break;
    }
    case NoseShape::flat:
      return;
  }
  normal[0] = w_normal;
  normal[1] = w_normal * sin_beta;
  normal[2] = w_normal * sin_beta * sin_beta;
  friction[0] = w_friction;
  friction[1] = w_friction * sin_beta;
  friction[2] = w_friction * sin_beta * sin_beta;
}

// Straight segments (cone, table): the density is linear in s between corners (the nodes
// include the corners), so a Gauss rule in s is exact.
void NoseGeometry::moment_integral(double s0, double s1, double normal[3],
                                   double friction[3]) const {
  for (int k = 0; k < 3; ++k) normal[k] = friction[k] = 0;
  static const GaussRule rule = gauss_legendre(kGaussOrder);
  const double half = 0.5 * (s1 - s0);
  for (std::size_t i = 0; i < rule.x.size(); ++i) {
    double dn[3], df[3];
    moment_density(s0 + half * (1 + rule.x[i]), false, dn, df);
    for (int k = 0; k < 3; ++k) {
      normal[k] += dn[k] * half * rule.w[i];
      friction[k] += df[k] * half * rule.w[i];
    }
  }
}

// The normal and friction parts of the load moments between stations s0 < s1 of one smooth
// segment: ogive and hemisphere by Gauss-Legendre in the arc angle, in which
// s = L - Ro cos(phi) and the integrand 2 pi r (u + mu Ro sin(phi)) sin^k(beta) (dphi/2) is
// smooth even at a hemisphere's tip; cone and table by moment_integral.
void NoseGeometry::segment_integral(double s0, double s1, double pn[3], double pf[3]) const {
  const bool in_phi = profile_.shape == NoseShape::ogive || profile_.shape == NoseShape::hemisphere;
  if (!in_phi) {
    moment_integral(s0, s1, pn, pf);
    return;
  }
  for (int k = 0; k < 3; ++k) pn[k] = pf[k] = 0;
  static const GaussRule rule = gauss_legendre(kGaussOrder);
  const double ro = 2 * profile_.crh * radius_;
  const double offset = ro - radius_;
  auto phi_of = [&](double s) { return std::acos(std::clamp((nose_length_ - s) / ro, -1.0, 1.0)); };
  const double p0 = phi_of(s0), p1 = phi_of(s1);
  const double half = 0.5 * (p1 - p0);
  for (std::size_t i = 0; i < rule.x.size(); ++i) {
    const double phi = p0 + half * (1 + rule.x[i]);
    const double u = ro * std::cos(phi);
    const double sin_phi = std::sin(phi);
    const double two_pi_r = 2 * kPi * (ro * sin_phi - offset);
    const double sin_beta = u / ro;
    const double scale = two_pi_r * half * rule.w[i];
    const double wn = scale * u, wf = scale * ro * sin_phi;
    pn[0] += wn;
    pn[1] += wn * sin_beta;
    pn[2] += wn * sin_beta * sin_beta;
    pf[0] += wf;
    pf[1] += wf * sin_beta;
    pf[2] += wf * sin_beta * sin_beta;
  }
}

NoseGeometry::MomentQuadrature NoseGeometry::make_quadrature() const {
  constexpr int kIntervals = 128;
  std::vector<double> nodes;
  for (int i = 0; i <= kIntervals; ++i) nodes.push_back(nose_length_ * i / kIntervals);
  if (profile_.shape == NoseShape::tabulated)
    for (const auto& p : profile_.table) nodes.push_back(p.first);
  // A hemisphere's friction density 2 pi r mu grows as sqrt(s) from the tip (r ~ sqrt(2 a s)),
  // which the cubic Hermite on uniform nodes misses in the first intervals (the force was
  // off by 4e-3 at 10 um and 1e-3 at 0.1 mm on a 20 mm radius, a depth at rest of 2 mm by
  // 5e-6): nodes graded geometrically towards the tip, ratio 1.1 (Hermite error ~ (0.1)^4
  // of s^1.5 per interval), down to 1e-7 L.
  if (profile_.shape == NoseShape::hemisphere) {
    for (double s = nose_length_ / kIntervals / 1.1; s > 1e-7 * nose_length_; s /= 1.1)
      nodes.push_back(s);
  }
  std::sort(nodes.begin(), nodes.end());
  nodes.erase(std::unique(nodes.begin(), nodes.end(),
                          [&](double x, double y) { return y - x < 1e-12 * nose_length_; }),
              nodes.end());
  nodes.back() = nose_length_;
  MomentQuadrature q;
  q.nodes.reserve(nodes.size());
  for (std::size_t j = 0; j < nodes.size(); ++j) {
    MomentParts node{};
    node.s = nodes[j];
    if (j > 0) {
      double pn[3], pf[3];
      segment_integral(nodes[j - 1], nodes[j], pn, pf);
      const MomentParts& prev = q.nodes.back();
      for (int k = 0; k < 3; ++k) {
        node.g_normal[k] = prev.g_normal[k] + pn[k];
        node.g_friction[k] = prev.g_friction[k] + pf[k];
      }
    }
    moment_density(node.s, true, node.left_normal, node.left_friction);
    moment_density(node.s, false, node.right_normal, node.right_friction);
    q.nodes.push_back(node);
  }
  return q;
}

void NoseGeometry::build_moment_table() {
  auto nodes = std::make_shared<std::vector<MomentNode>>();
  moment_nodes_ = nodes;
  if (nose_length_ <= 0) return;
  if (!quadrature_) {
    MomentQuadrature q = make_quadrature();
    q.coarse = fit_coarse(q.nodes);
    quadrature_ = std::make_shared<const MomentQuadrature>(std::move(q));
  }
  nodes->reserve(quadrature_->nodes.size());
  const double mu = friction_;
  for (const MomentParts& p : quadrature_->nodes) {
    MomentNode node{};
    node.s = p.s;
    for (int k = 0; k < 3; ++k) {
      node.g[k] = p.g_normal[k] + mu * p.g_friction[k];
      node.density_left[k] = p.left_normal[k] + mu * p.left_friction[k];
      node.density_right[k] = p.right_normal[k] + mu * p.right_friction[k];
    }
    nodes->push_back(node);
  }
  auto coarse = std::make_shared<std::vector<CoarsePiece>>();
  coarse->reserve(quadrature_->coarse.size());
  for (const CoarseParts& p : quadrature_->coarse) {
    CoarsePiece piece{p.s0, p.s1, p.degree, {}};
    for (int k = 0; k < 3; ++k)
      for (int n = 0; n <= p.degree; ++n) piece.c[k][n] = p.c[k][n] + mu * p.c[3 + k][n];
    coarse->push_back(piece);
  }
  coarse_ = std::move(coarse);
}

void NoseGeometry::moments_at(double z, double g[3]) const {
  g[0] = g[1] = g[2] = 0;
  const std::vector<MomentNode>& nodes = *moment_nodes_;
  if (nodes.empty() || !(z > 0)) return;
  if (z >= nodes.back().s) {
    for (int k = 0; k < 3; ++k) g[k] = nodes.back().g[k];
    return;
  }
  const auto it = std::upper_bound(nodes.begin(), nodes.end(), z,
                                   [](double x, const MomentNode& n) { return x < n.s; });
  const MomentNode& hi = *it;
  const MomentNode& lo = *(it - 1);
  const double h = hi.s - lo.s;
  const double t = (z - lo.s) / h;
  // Cubic Hermite basis with the exact densities as slopes.
  const double t2 = t * t, t3 = t2 * t;
  const double h00 = 2 * t3 - 3 * t2 + 1, h10 = t3 - 2 * t2 + t;
  const double h01 = -2 * t3 + 3 * t2, h11 = t3 - t2;
  for (int k = 0; k < 3; ++k)
    g[k] = h00 * lo.g[k] + h10 * h * lo.density_right[k] + h01 * hi.g[k] +
           h11 * h * hi.density_left[k];
}

void NoseGeometry::moment_piece(std::size_t i, double& s0, double& s1, double c[3][4]) const {
  const MomentNode& lo = (*moment_nodes_)[i];
  const MomentNode& hi = (*moment_nodes_)[i + 1];
  s0 = lo.s;
  s1 = hi.s;
  const double h = hi.s - lo.s;
  // The Hermite basis of moments_at expanded in powers of t.
  for (int k = 0; k < 3; ++k) {
    const double g0 = lo.g[k], g1 = hi.g[k], d0 = h * lo.density_right[k],
                 d1 = h * hi.density_left[k];
    c[k][0] = g0;
    c[k][1] = d0;
    c[k][2] = 3 * (g1 - g0) - 2 * d0 - d1;
    c[k][3] = 2 * (g0 - g1) + d0 + d1;
  }
}

double NoseGeometry::axial_force_between(const ResistanceLaw& law, double s_from, double s_to,
                                         double speed_mps) const {
  if (!(speed_mps > 0) || !(s_to > s_from)) return 0;
  double a[3];
  moments_at(s_from, a);
  return axial_force_between(law, s_from, a, s_to, speed_mps);
}

double NoseGeometry::axial_force_between(const ResistanceLaw& law, double s_from, const double a[3],
                                         double s_to, double speed_mps) const {
  if (!(speed_mps > 0) || !(s_to > s_from)) return 0;
  double b[3];
  moments_at(s_to, b);
  const double v = speed_mps;
  return law.static_Pa * (b[0] - a[0]) +
         law.inertial_B * law.density_kg_m3 * v * v * (b[2] - a[2]) +
         law.linear_Pa_s_per_m * v * (b[1] - a[1]);
}

double NoseGeometry::station_at_radius(double radius_m) const {
  if (profile_radius(0) >= radius_m || nose_length_ <= 0) return 0;
  if (radius_m >= radius_) return nose_length_;
  double lo = 0, hi = nose_length_;
  for (int i = 0; i < 100 && hi - lo > 1e-15 * nose_length_; ++i) {
    const double mid = 0.5 * (lo + hi);
    (profile_radius(mid) >= radius_m ? hi : lo) = mid;
  }
  return hi;
}

double NoseGeometry::profile_radius(double s_m) const {
  if (s_m < 0) return 0;
  if (s_m >= nose_length_) return radius_;
  const double a = radius_;
  switch (profile_.shape) {
    case NoseShape::ogive:
    case NoseShape::hemisphere: {
      // r(s) = sqrt(Ro^2 - (L - s)^2) - (Ro - a)
      const double ro = 2 * profile_.crh * a;
      const double u = nose_length_ - s_m;
      return std::max(0.0, std::sqrt(std::max(0.0, ro * ro - u * u)) - (ro - a));
    }
    case NoseShape::cone:
      return a * s_m / nose_length_;
    case NoseShape::flat:
      return a;
    case NoseShape::tabulated: {
      const auto& t = profile_.table;
      auto it = std::upper_bound(t.begin(), t.end(), s_m,
                                 [](double s, const auto& p) { return s < p.first; });
      const auto& p1 = *it;
      const auto& p0 = *(it - 1);
      const double r1 = (it + 1 == t.end()) ? a : p1.second;
      return p0.second + (r1 - p0.second) * (s_m - p0.first) / (p1.first - p0.first);
    }
  }
  return a;
}

double NoseGeometry::axial_force(const ResistanceLaw& law, double embedment_m,
                                 double speed_mps) const {
  if (!(speed_mps > 0)) return 0;
  double force = 0;
  for (const SurfaceElement& e : *elements_) {
    if (e.s_m > embedment_m) continue;  // not yet below the surface
    force += (e.normal_weight + friction_ * e.friction_weight) *
             law.normal_stress(speed_mps * e.sin_beta);
  }
  return force;
}

double NoseGeometry::axial_force_fast(const ResistanceLaw& law, double embedment_m,
                                      double speed_mps) const {
  if (!(speed_mps > 0) || !(embedment_m >= 0)) return 0;
  const double v = speed_mps;
  double force = tip_disc_weight_ * law.normal_stress(v);
  if (moment_nodes_->empty() || embedment_m == 0) return force;
  double g[3];
  moments_at(embedment_m, g);
  const double g0 = g[0], g1 = g[1], g2 = g[2];
  // Sum over rings of w (R + B rho (v sin)^2 + C v sin) = R G0 + B rho v^2 G2 + C v G1.
  force += law.static_Pa * g0 + law.inertial_B * law.density_kg_m3 * v * v * g2 +
           law.linear_Pa_s_per_m * v * g1;
  return force;
}

}  // namespace soilpen
