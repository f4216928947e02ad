// The coarse pieces of the load moments (nose.hpp, NoseGeometry::coarse_pieces): the load
// moments over runs of the table's pieces as polynomials of higher degree, so that a solver
// stepping piece by piece (the series entry, trajectory_series.cpp) takes a few long steps
// instead of one per table piece. The moments are analytic between the profile's corners
// except where the profile is not (the hemisphere's tip, r ~ sqrt(s)); a run of table pieces
// is replaced by the interpolant of the exact moments (the knot's value and the Gauss
// integral beyond it, as the table is built) at the Chebyshev points of the run (degree
// kCoarseDegree) when that interpolant reproduces the exact moments at the run's knots and
// mid-knots to 1e-12 of the table's largest moment (the Hermite table between its knots is
// within ~1e-10 of them, nose.cpp), and its power
// coefficients in t = (s - s0)/(s1 - s0) do not cancel (a Taylor series about s0 with a
// radius below the run's length would). Fitted once per nose shape, for the normal and the
// friction part of the moments separately (the friction enters linearly), and shared.
#include <algorithm>
#include <cmath>
#include <numbers>

#include "soilpen/body/nose.hpp"

namespace soilpen {

namespace {

constexpr int kDegree = NoseGeometry::kCoarseDegree;
constexpr int kPoints = kDegree + 1;
constexpr double kFitTol = 1e-12;  // of the table's largest moment
constexpr double kCancellation = 4;

double horner(const double* c, int degree, double t) {
  double value = c[degree];
  for (int n = degree - 1; n >= 0; --n) value = value * t + c[n];
  return value;
}

// The Chebyshev interpolant on t in [0, 1] of the values f at the points
// t_j = (1 + cos(pi (j + 1/2)/kPoints))/2, in powers of t: its Chebyshev coefficients
// a_n = (2/N) sum_j f_j cos(n pi (j + 1/2)/N) (a_0 halved), then T_n(2t - 1) by the
// three-term recurrence in powers of t.
void chebyshev_to_power(const double f[kPoints], double out[kPoints]) {
  double a[kPoints];
  for (int n = 0; n < kPoints; ++n) {
    double sum = 0;
    for (int j = 0; j < kPoints; ++j)
      sum += f[j] * std::cos(std::numbers::pi * n * (j + 0.5) / kPoints);
    a[n] = (n == 0 ? 1.0 : 2.0) * sum / kPoints;
  }
  double previous[kPoints] = {1}, current[kPoints] = {-1, 2};  // T_0, T_1 = 2t - 1
  for (int n = 0; n < kPoints; ++n) out[n] = 0;
  for (int n = 0; n < kPoints; ++n) {
    const double* tn = n == 0 ? previous : current;
    for (int m = 0; m <= n; ++m) out[m] += a[n] * tn[m];
    if (n >= 1 && n + 1 < kPoints) {
      double next[kPoints];  // T_(n+1) = 2 (2t - 1) T_n - T_(n-1)
      for (int m = 0; m <= n + 1; ++m)
        next[m] = (m <= n ? -2 * current[m] : 0.0) + (m >= 1 ? 4 * current[m - 1] : 0.0) -
                  (m <= n - 1 ? previous[m] : 0.0);
      std::copy(current, current + kPoints, previous);
      std::copy(next, next + kPoints, current);
    }
  }
}

}  // namespace

std::vector<NoseGeometry::CoarseParts> NoseGeometry::fit_coarse(
    const std::vector<MomentParts>& nodes) const {
  std::vector<CoarseParts> out;
  if (nodes.size() < 2) return out;
  const std::size_t pieces = nodes.size() - 1;
  // The six parts (normal k, friction k) of node j, its densities and the table's Hermite
  // value at s on the piece [j, j + 1], as in moments_at.
  auto value = [&](std::size_t j, int p) {
    return p < 3 ? nodes[j].g_normal[p] : nodes[j].g_friction[p - 3];
  };
  auto left = [&](std::size_t j, int p) {
    return p < 3 ? nodes[j].left_normal[p] : nodes[j].left_friction[p - 3];
  };
  auto right = [&](std::size_t j, int p) {
    return p < 3 ? nodes[j].right_normal[p] : nodes[j].right_friction[p - 3];
  };
  // The exact parts at s on the piece [j, j + 1]: the knot's value and the integral beyond.
  auto exact = [&](std::size_t j, double s, double g[6]) {
    double pn[3] = {0, 0, 0}, pf[3] = {0, 0, 0};
    if (s > nodes[j].s) segment_integral(nodes[j].s, s, pn, pf);
    for (int p = 0; p < 3; ++p) {
      g[p] = value(j, p) + pn[p];
      g[3 + p] = value(j, 3 + p) + pf[p];
    }
  };
  double scale = 0;
  for (int p = 0; p < 6; ++p) scale = std::max(scale, std::abs(value(pieces, p)));
  const double tol = kFitTol * scale;
  auto corner = [&](std::size_t j) {
    for (int p = 0; p < 6; ++p)
      if (left(j, p) != right(j, p)) return true;
    return false;
  };
  // A run [i, i + span] of table pieces fitted by one polynomial, or false.
  auto fit = [&](std::size_t i, std::size_t span, CoarseParts& piece) {
    const std::size_t end = i + span;
    for (std::size_t j = i + 1; j < end; ++j)
      if (corner(j)) return false;
    const double s0 = nodes[i].s, s1 = nodes[end].s, length = s1 - s0;
    double f[6][kPoints];
    std::size_t j = i;
    for (int q = kPoints - 1; q >= 0; --q) {  // t ascending
      const double s = s0 + 0.5 * length * (1 + std::cos(std::numbers::pi * (q + 0.5) / kPoints));
      while (j + 1 < end && nodes[j + 1].s <= s) ++j;
      double g[6];
      exact(j, s, g);
      for (int p = 0; p < 6; ++p) f[p][q] = g[p];
    }
    piece = CoarseParts{s0, s1, kDegree, {}};
    for (int p = 0; p < 6; ++p) chebyshev_to_power(f[p], piece.c[p]);
    for (int p = 0; p < 6; ++p) {
      double sum = 0, largest = 0;
      for (int n = 0; n <= kDegree; ++n) sum += std::abs(piece.c[p][n]);
      for (std::size_t k = i; k < end; ++k) {
        for (const double x : {0.0, 0.5}) {
          const double s = nodes[k].s + x * (nodes[k + 1].s - nodes[k].s);
          double g[6];
          exact(k, s, g);
          largest = std::max(largest, std::abs(g[p]));
          if (!(std::abs(horner(piece.c[p], kDegree, (s - s0) / length) - g[p]) <= tol))
            return false;
        }
      }
      largest = std::max(largest, std::abs(value(end, p)));
      if (!(std::abs(horner(piece.c[p], kDegree, 1.0) - value(end, p)) <= tol)) return false;
      if (sum > kCancellation * largest + tol) return false;
    }
    return true;
  };
  std::size_t i = 0;
  while (i < pieces) {
    CoarseParts piece{};
    std::size_t span = pieces - i;
    while (span > 1 && !fit(i, span, piece)) span = std::max<std::size_t>(1, span / 2);
    if (span == 1) {
      // One table piece: its cubic (moment_piece's expansion of the Hermite basis).
      const double h = nodes[i + 1].s - nodes[i].s;
      piece = CoarseParts{nodes[i].s, nodes[i + 1].s, 3, {}};
      for (int p = 0; p < 6; ++p) {
        const double g0 = value(i, p), g1 = value(i + 1, p), d0 = h * right(i, p),
                     d1 = h * left(i + 1, p);
        piece.c[p][0] = g0;
        piece.c[p][1] = d0;
        piece.c[p][2] = 3 * (g1 - g0) - 2 * d0 - d1;
        piece.c[p][3] = 2 * (g0 - g1) + d0 + d1;
      }
    }
    out.push_back(piece);
    i += span;
  }
  return out;
}

}  // namespace soilpen
