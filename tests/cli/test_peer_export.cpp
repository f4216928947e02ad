// `soilpen simulate --no-cap --export-ode`: the rigid 1-D problem written for an independent
// solver (tools/peer_scipy.py). The exported load moments must reproduce soilpen's own ODE
// force F = R G0 + B rho v^2 G2 + C v G1 (PenetrationModel::force) at every grid point to
// 1e-12 relative, and the record must carry soilpen's answer for the same run.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "soilpen/body/imitator.hpp"
#include "soilpen/io/io.hpp"
#include "soilpen/penetration/trajectory.hpp"
#include "soilpen/soil/soil.hpp"
#include "soilpen/soil/soil_law.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;

namespace {

TEST(PeerExport, MomentsReproduceTheOdeForce) {
  const soilpen::test::TempDir dir;
  const fs::path out = dir / "ode.json";
  const auto run =
      soilpen::test::run_cli({"simulate", "--velocity", "45", "--angle", "80", "--no-cap",
                              "--export-ode", out.string(), "--format", "json"});
  ASSERT_EQ(run.status, 0) << soilpen::test::describe(run);
  const auto p = nlohmann::json::parse(soilpen::test::slurp(out));
  const auto result = nlohmann::json::parse(run.out);
  EXPECT_DOUBLE_EQ(p.at("soilpen").at("path_m").get<double>(), result.at("path_m").get<double>());
  EXPECT_NEAR(p.at("gravity_along_path_mps2").get<double>(),
              9.80665 * std::sin(80 * std::acos(-1.0) / 180), 1e-12);

  const fs::path data = soilpen::default_data_dir();
  const soilpen::Imitator trainer = soilpen::read_imitator(data / "imitators" / "trainer.toml");
  const soilpen::ResistanceLaw law =
      soilpen::derive_soil_law(soilpen::read_soil(data / "soils" / "dry_loose_sand.toml")).law;
  const soilpen::PenetrationModel model(trainer, law);
  const auto& m = p.at("moments");
  const auto& z = m.at("z_m");
  ASSERT_GT(z.size(), 1000u);
  EXPECT_NEAR(z.back().get<double>(), p.at("nose_length_m").get<double>(), 1e-15);
  for (std::size_t i = 0; i < z.size(); i += 97) {
    for (const double v : {3.0, 45.0}) {
      const double expected = model.force(z[i].get<double>(), v);
      const double from_moments =
          law.static_Pa * m.at("G0_m2")[i].get<double>() +
          law.inertial_B * law.density_kg_m3 * v * v * m.at("G2_m2")[i].get<double>() +
          law.linear_Pa_s_per_m * v * m.at("G1_m2")[i].get<double>();
      EXPECT_NEAR(from_moments, expected, 1e-12 * std::abs(expected) + 1e-300)
          << "z = " << z[i] << ", v = " << v;
    }
  }
}

TEST(PeerExport, NeedsOneVelocityAndNoCap) {
  const soilpen::test::TempDir dir;
  const auto with_cap = soilpen::test::run_cli(
      {"simulate", "--velocity", "45", "--angle", "80", "--export-ode", (dir / "a.json").string()});
  EXPECT_EQ(with_cap.status, 2) << soilpen::test::describe(with_cap);
  const auto two = soilpen::test::run_cli({"simulate", "--velocity", "35,45", "--angle", "80",
                                           "--no-cap", "--export-ode", (dir / "b.json").string()});
  EXPECT_EQ(two.status, 2) << soilpen::test::describe(two);
}

}  // namespace
