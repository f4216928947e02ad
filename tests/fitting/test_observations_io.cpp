// Readers of measured data: observations (with text and covariate columns), force histories
// and shot histories; each bad input names the file, line and column.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "soilpen/errors.hpp"
#include "soilpen/fitting/observations.hpp"
#include "test_support.hpp"

namespace soilpen {
namespace {

using test::spit;
using test::TempDir;

template <class Reader>
InputError error_of(Reader read) {
  try {
    read();
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "expected an InputError";
  return InputError("", 0, "", "");
}

TEST(ObservationsIo, ReadsTextColumnsCovariatesAndOptionalColumns) {
  const TempDir dir;
  spit(dir / "o.csv",
       "# generated for a test\nshot,velocity_mps,angle_deg,depth_m,sigma_m,mass_kg,soil,moisture\n"
       "a1,45,80,0.21,0.004,3.1,dry sand,0.05\n\nb2,57,60,0.3,0.006,3.2,wet,0.12\n");
  const ObservationSet set = read_observations(dir / "o.csv");
  ASSERT_EQ(set.rows.size(), 2u);
  EXPECT_TRUE(set.has_sigma);
  EXPECT_EQ(set.covariate_names, std::vector<std::string>{"moisture"});
  EXPECT_EQ(set.rows[0].shot, "a1");
  EXPECT_EQ(set.rows[0].soil, "dry sand");
  EXPECT_DOUBLE_EQ(set.rows[1].covariates.at("moisture"), 0.12);
  EXPECT_DOUBLE_EQ(set.rows[1].mass_kg, 3.2);
  EXPECT_EQ(set.rows[1].line, 5);
  spit(dir / "p.csv", "velocity_mps,angle_deg,depth_m\n45,80,0.2\n");
  const ObservationSet plain = read_observations(dir / "p.csv");
  EXPECT_FALSE(plain.has_sigma);
  EXPECT_TRUE(std::isnan(plain.rows[0].sigma_m));
  EXPECT_TRUE(std::isnan(plain.rows[0].mass_kg));
}

TEST(ObservationsIo, BadCellsNameLineAndColumn) {
  const TempDir dir;
  const auto check = [&](const std::string& csv, int line, const std::string& key) {
    spit(dir / "bad.csv", csv);
    const InputError e = error_of([&] { read_observations(dir / "bad.csv"); });
    EXPECT_EQ(e.line(), line) << csv;
    EXPECT_EQ(e.key(), key) << csv;
    EXPECT_EQ(e.file(), (dir / "bad.csv").string());
  };
  check("velocity_mps,angle_deg,depth_m,moisture\n45,80,0.2,wet\n", 2, "moisture");
  check("velocity_mps,angle_deg,depth_m\n45,80,0.2\n-1,80,0.2\n", 3, "velocity_mps");
  check("velocity_mps,angle_deg,depth_m\n45,95,0.2\n", 2, "angle_deg");
  check("velocity_mps,angle_deg,depth_m\n45,80,-0.2\n", 2, "depth_m");
  check("velocity_mps,angle_deg,depth_m,sigma_m\n45,80,0.2,0\n", 2, "sigma_m");
  check("velocity_mps,angle_deg\n45,80\n", 1, "depth_m");
}

TEST(ObservationsIo, ForceAndShotHistories) {
  const TempDir dir;
  spit(dir / "f.csv", "t_s,force_N\n0,0\n0.001,100\n0.002,50\n");
  const ForceHistory f = read_force_history(dir / "f.csv");
  EXPECT_EQ(f.t_s.size(), 3u);
  EXPECT_TRUE(f.depth_m.empty());
  spit(dir / "g.csv", "t_s,force_N\n0,0\n0.001,100\n0.001,50\n");
  EXPECT_EQ(error_of([&] { read_force_history(dir / "g.csv"); }).line(), 4);
  spit(dir / "n.csv", "force_N\n1\n2\n3\n");
  EXPECT_EQ(error_of([&] { read_force_history(dir / "n.csv"); }).key(), "t_s");

  spit(dir / "h.csv",
       "shot,depth_m,force_N,sigma_N\nv45_1,0.01,100,5\nv45_1,0.02,150,5\nv45_1,0.03,120,5\n");
  const ShotHistory h = read_shot_history(dir / "h.csv");
  EXPECT_EQ(h.shot, "v45_1");
  EXPECT_EQ(h.kind, HistoryKind::force_vs_depth);
  EXPECT_EQ(h.y[1], 150);
  spit(dir / "v.csv",
       "shot,t_s,velocity_mps,sigma_mps\na,0,45,0.5\nb,0.001,40,0.5\na,0.002,35,0.5\n");
  EXPECT_EQ(error_of([&] { read_shot_history(dir / "v.csv"); }).line(), 3);
  spit(dir / "s.csv", "shot,t_s,velocity_mps\na,0,45\na,0.001,40\na,0.002,35\n");
  EXPECT_EQ(error_of([&] { read_shot_history(dir / "s.csv"); }).key(), "sigma_mps");
}

}  // namespace
}  // namespace soilpen
