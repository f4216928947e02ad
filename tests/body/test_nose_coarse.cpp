// NoseGeometry::coarse_pieces: the load-moment table regrouped into a few pieces of higher
// degree (src/body/nose_coarse.cpp). Each piece is kept only where it reproduces the exact
// moments to 1e-12 of the largest part's moment at the knots and mid-knots of its run. At
// the table's knots, where the table holds the exact moments (between them its cubic
// Hermite pieces are off by up to ~1e-8 of the largest moment near a hemisphere's tip), the
// pieces of every nose are required within 1e-11 of the largest moment (normal and friction
// parts combined, 1 + mu times the fit's bound, and round-off). The pieces tile the nose, end
// at the corners of a tabulated profile, and the smooth ogive needs a few of them, not 128.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "soilpen/body/nose.hpp"

namespace {

using soilpen::Imitator;
using soilpen::NoseGeometry;
using soilpen::NoseShape;

Imitator nose_of(NoseShape shape, double mu) {
  Imitator im;
  im.diameter_m = 0.082;
  im.friction_soil = mu;
  im.nose.shape = shape;
  return im;
}

double piece_value(const NoseGeometry::CoarsePiece& p, int k, double s) {
  const double t = (s - p.s0) / (p.s1 - p.s0);
  double value = p.c[k][p.degree];
  for (int n = p.degree - 1; n >= 0; --n) value = value * t + p.c[k][n];
  return value;
}

// The largest deviation of the pieces from load_moments at the table's 128 equal knots
// (a tabulated nose has its corners besides), relative to the largest moment at full
// embedment; checks the tiling on the way.
double deviation(const NoseGeometry& nose) {
  const auto& pieces = nose.coarse_pieces();
  EXPECT_FALSE(pieces.empty());
  EXPECT_EQ(pieces.front().s0, 0.0);
  EXPECT_EQ(pieces.back().s1, nose.nose_length_m());
  for (std::size_t i = 1; i < pieces.size(); ++i) EXPECT_EQ(pieces[i].s0, pieces[i - 1].s1);
  double full[3], scale = 0;
  nose.load_moments(nose.nose_length_m(), full);
  for (double g : full) scale = std::max(scale, std::abs(g));
  double worst = 0;
  const int points = 128;
  for (int i = 1; i < points; ++i) {
    const double s = nose.nose_length_m() * i / points;
    const auto it = std::find_if(pieces.begin(), pieces.end(),
                                 [&](const NoseGeometry::CoarsePiece& p) { return s <= p.s1; });
    double g[3];
    nose.load_moments(s, g);
    for (int k = 0; k < 3; ++k)
      worst = std::max(worst, std::abs(piece_value(*it, k, s) - g[k]) / scale);
  }
  return worst;
}

TEST(NoseCoarse, ReproducesTheMomentTableOnEveryShape) {
  std::vector<std::pair<const char*, Imitator>> noses;
  for (double psi : {0.75, 1.5, 3.0, 6.0}) {
    Imitator im = nose_of(NoseShape::ogive, 0.4);
    im.nose.crh = psi;
    noses.emplace_back("ogive", im);
  }
  Imitator cone = nose_of(NoseShape::cone, 0.2);
  cone.nose.cone_length_m = 0.06;
  noses.emplace_back("cone", cone);
  noses.emplace_back("hemisphere", nose_of(NoseShape::hemisphere, 0.3));
  Imitator table = nose_of(NoseShape::tabulated, 0.3);
  table.nose.table = {{0.0, 0.005}, {0.01, 0.02}, {0.04, 0.041}};
  noses.emplace_back("tabulated", table);
  for (const auto& [name, im] : noses) {
    const NoseGeometry nose(im);
    EXPECT_LE(deviation(nose), 1e-11) << name << " crh " << im.nose.crh;
    EXPECT_LT(nose.coarse_pieces().size(), nose.moment_pieces()) << name;
  }
}

// The trainer's ogive (CRH 1.5, 82 mm, friction 0.4) is analytic over the nose: a few
// pieces. Its moments' nearest singularity is at s = L - Ro, a third of the nose ahead of
// the tip, so one polynomial of degree 15 does not reach 1e-12 over the whole nose.
TEST(NoseCoarse, TheSmoothOgiveNeedsFewPieces) {
  Imitator im = nose_of(NoseShape::ogive, 0.4);
  im.nose.crh = 1.5;
  const NoseGeometry nose(im);
  EXPECT_LE(nose.coarse_pieces().size(), 8u);
  EXPECT_EQ(nose.moment_pieces(), 128u);
}

TEST(NoseCoarse, PiecesEndAtTheCornersOfATable) {
  Imitator im = nose_of(NoseShape::tabulated, 0.3);
  im.nose.table = {{0.0, 0.0}, {0.01, 0.02}, {0.04, 0.041}};
  const NoseGeometry nose(im);
  bool corner = false;
  for (const auto& p : nose.coarse_pieces()) {
    EXPECT_FALSE(p.s0 < 0.01 && p.s1 > 0.01) << p.s0 << " .. " << p.s1;
    corner = corner || p.s1 == 0.01;
  }
  EXPECT_TRUE(corner);
}

// with_friction combines the shared parts as the constructor does: bit-identical pieces.
TEST(NoseCoarse, WithFrictionIsBitIdenticalToANewNose) {
  Imitator im = nose_of(NoseShape::ogive, 0.4);
  im.nose.crh = 1.5;
  const NoseGeometry base(im);
  im.friction_soil = 0.15;
  const NoseGeometry fresh(im);
  const NoseGeometry copy = base.with_friction(0.15);
  ASSERT_EQ(copy.coarse_pieces().size(), fresh.coarse_pieces().size());
  for (std::size_t i = 0; i < fresh.coarse_pieces().size(); ++i) {
    const auto &a = copy.coarse_pieces()[i], &b = fresh.coarse_pieces()[i];
    EXPECT_EQ(a.s0, b.s0);
    EXPECT_EQ(a.s1, b.s1);
    ASSERT_EQ(a.degree, b.degree);
    for (int k = 0; k < 3; ++k)
      for (int n = 0; n <= a.degree; ++n) EXPECT_EQ(a.c[k][n], b.c[k][n]);
  }
}

}  // namespace
