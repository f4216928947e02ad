// Robustness sweep of the forward model: the trainer, with and without its cap, over
// a grid of extreme but legal inputs: impact speeds 0.1-200 m/s, impact angles 1-90 deg, and
// resistance laws sigma_n = R + B rho vn^2 + C vn with R, B and C each over three decades (and
// R = C = 0). Every solve must either end with a stop reason and finite numbers, conserve
// energy (impact energy + gravity work = soil work + cap energy + final kinetic energy) to
// 1e-5 of the impact energy, respect the step bound — or throw NumericalError, which none of
// these cases does today (the test requires it). Never a NaN, a hang or another exception. The stop
// velocity is the study's 2.5 m/s, or a quarter of the impact speed below 2.5 m/s so that slow
// impacts are integrated too; soils with static strength also run to rest (stop velocity 0).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "soilpen/body/imitator.hpp"
#include "soilpen/errors.hpp"
#include "soilpen/penetration/trajectory.hpp"
#include "soilpen/soil/resistance_law.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;

namespace {

using soilpen::ImpactConditions;
using soilpen::PenetrationModel;
using soilpen::ResistanceLaw;
using soilpen::StopReason;
using soilpen::TrajectoryOptions;
using soilpen::TrajectoryResult;

const fs::path kTrainer = fs::path(SOILPEN_SOURCE_DIR) / "data" / "imitators" / "trainer.toml";
const fs::path kSafeCap =
    fs::path(SOILPEN_SOURCE_DIR) / "data" / "imitators" / "trainer_cap_s2s6_safe.toml";

constexpr double kEnergyTolerance = 1e-5;
// The step bound of the sweep: well above what any converging solve here takes (the sweep
// prints its largest count), low enough to keep a runaway case cheap under the sanitizers.
constexpr long kMaxSteps = 20000;

struct Case {
  ResistanceLaw law;
  double velocity_mps, angle_deg, stop_velocity_mps;
  bool cap;
  std::string describe() const {
    return "R = " + std::to_string(law.static_Pa) + " Pa, B = " + std::to_string(law.inertial_B) +
           ", C = " + std::to_string(law.linear_Pa_s_per_m) +
           " Pa s/m, V = " + std::to_string(velocity_mps) +
           " m/s, angle = " + std::to_string(angle_deg) +
           " deg, stop = " + std::to_string(stop_velocity_mps) + " m/s, " +
           (cap ? "cap" : "no cap");
  }
};

bool finite(double x) {
  return std::isfinite(x);
}

/// Checks one solve; returns "" if it passes, else what is wrong.
std::string check(const TrajectoryResult& r, const Case& c, const TrajectoryOptions& o,
                  double stroke_m) {
  for (const double x : {r.depth_m, r.path_m, r.time_s, r.impact_energy_J, r.soil_work_J,
                         r.gravity_work_J, r.final_velocity_mps, r.final_kinetic_energy_J,
                         r.energy_balance_rel_error, r.peak_force_N, r.peak_force_filtered_N})
    if (!finite(x)) return "a non-finite result";
  if (!(r.energy_balance_rel_error <= kEnergyTolerance))
    return "energy balance error " + std::to_string(r.energy_balance_rel_error);
  if (r.steps > o.max_steps) return "more steps than the bound";
  if (!(r.time_s >= 0 && r.time_s <= o.t_max_s * (1 + 1e-12))) return "time outside [0, t_max]";
  if (!(r.path_m >= -1e-9)) return "negative path " + std::to_string(r.path_m);
  if (!(r.soil_work_J >= -1e-9 * r.impact_energy_J)) return "negative soil work";
  switch (r.stop_reason) {
    case StopReason::stop_velocity:
      if (c.velocity_mps > c.stop_velocity_mps &&
          std::abs(r.final_velocity_mps - c.stop_velocity_mps) > 1e-6 * c.velocity_mps)
        return "stopped at v = " + std::to_string(r.final_velocity_mps);
      break;
    case StopReason::at_rest:
      if (r.final_velocity_mps != 0) return "at rest with v != 0";
      break;
    case StopReason::t_max:
      if (std::abs(r.time_s - o.t_max_s) > 1e-9 * o.t_max_s) return "t_max stop before t_max";
      break;
    default:
      return "no valid stop reason";
  }
  if (c.cap) {
    if (!r.cap) return "no cap result";
    const auto& k = *r.cap;
    for (const double x : {k.energy_J, k.energy_fraction, k.crush_m, k.crush_complete_at_depth_m,
                           k.stud_velocity_mps, k.peak_face_force_N, k.margin_J})
      if (!finite(x)) return "a non-finite cap result";
    if (!(k.crush_m >= 0 && k.crush_m <= stroke_m * (1 + 1e-9)))
      return "crush " + std::to_string(k.crush_m) + " outside [0, stroke]";
    if (!(k.energy_J >= -1e-12)) return "negative cap energy";
  } else if (r.cap) {
    return "a cap result without the cap";
  }
  return "";
}

void sweep(const fs::path& imitator_file) {
  const soilpen::Imitator trainer = soilpen::read_imitator(imitator_file);
  ASSERT_TRUE(trainer.cap.has_value());
  const double stroke = trainer.cap->total_stroke_m();

  const std::vector<double> velocities{0.1, 1.0, 10.0, 60.0, 200.0};
  const std::vector<double> angles{1.0, 30.0, 90.0};
  const std::vector<double> statics{0.0, 1e4, 1e5, 1e7};       // R, Pa
  const std::vector<double> inertials{0.1, 1.0, 10.0, 100.0};  // B
  const std::vector<double> linears{0.0, 1e3, 1e4, 1e6};       // C, Pa s/m

  int solved = 0, numerical_errors = 0;
  long most_steps = 0;
  std::vector<std::string> failures, numerical;
  for (const double R : statics) {
    for (const double B : inertials) {
      for (const double C : linears) {
        ResistanceLaw law;
        law.static_Pa = R;
        law.inertial_B = B;
        law.linear_Pa_s_per_m = C;
        law.density_kg_m3 = 1700;
        const PenetrationModel model(trainer, law);
        for (const double v : velocities) {
          for (const double angle : angles) {
            std::vector<double> stops{v > 2.5 ? 2.5 : 0.25 * v};
            if (R > 0) stops.push_back(0.0);
            for (const double stop : stops) {
              for (const bool cap : {true, false}) {
                const Case c{law, v, angle, stop, cap};
                TrajectoryOptions o;
                o.max_steps = kMaxSteps;
                o.stop_velocity_mps = stop;
                o.use_cap = cap;
                try {
                  const TrajectoryResult r = model.solve(ImpactConditions{v, angle}, o);
                  const std::string what = check(r, c, o, stroke);
                  if (!what.empty()) failures.push_back(c.describe() + ": " + what);
                  ++solved;
                  most_steps = std::max(most_steps, r.steps);
                } catch (const soilpen::NumericalError& e) {
                  ++numerical_errors;
                  numerical.push_back(c.describe() + ": " + e.what());
                }
                // Any other exception escapes and fails the test.
              }
            }
          }
        }
      }
    }
  }
  for (const std::string& f : numerical) std::printf("NumericalError: %s\n", f.c_str());
  std::printf(
      "robustness sweep: %d solved (at most %ld steps), %d NumericalError, %zu failed checks\n",
      solved, most_steps, numerical_errors, failures.size());
  EXPECT_TRUE(failures.empty()) << failures.size() << " failures";
  // Every case here is legal and physical: since the stop at rest is a root (trajectory.cpp),
  // none hits the step bound either (before, 2 of them did).
  EXPECT_EQ(numerical_errors, 0);
  for (std::size_t i = 0; i < failures.size() && i < 20; ++i) ADD_FAILURE() << failures[i];
}

TEST(RobustnessSweep, ExtremeButLegalInputs) {
  sweep(kTrainer);
}

// The same sweep with the safe S2-S6 cap, whatever the default.
TEST(RobustnessSweep, ExtremeButLegalInputsSafeCap) {
  sweep(kSafeCap);
}

// The sweep's case that exposed the chattering at rest (trajectory_rhs.cpp,
// TrajectorySolve::continues_past_rest), with the safe S2-S6 cap whatever the default: soft
// static strength, a huge linear term, run to rest. The cap bottoms out (A_f R = 37 N is far
// below every zone's load) and the body comes to rest before full embedment, so no closed-form
// tail: the integrator itself must find v = 0. Before, it reached v ~ 1e-9 m/s in 125 steps
// and then chattered there past 20000; now it stops at rest in 104 (bound 1000).
TEST(RobustnessSweep, SafeCapStopsAtRestInSoftViscousSoil) {
  const soilpen::Imitator trainer = soilpen::read_imitator(kSafeCap);
  ASSERT_TRUE(trainer.cap.has_value());
  ResistanceLaw law;
  law.static_Pa = 1e4;
  law.inertial_B = 1;
  law.linear_Pa_s_per_m = 1e6;
  law.density_kg_m3 = 1700;
  const PenetrationModel model(trainer, law);
  TrajectoryOptions o;
  o.max_steps = kMaxSteps;
  o.stop_velocity_mps = 0;
  const Case c{law, 10.0, 90.0, 0.0, true};
  const TrajectoryResult r = model.solve(ImpactConditions{10.0, 90.0}, o);
  EXPECT_EQ(check(r, c, o, trainer.cap->total_stroke_m()), "");
  EXPECT_EQ(r.stop_reason, StopReason::at_rest);
  EXPECT_LT(r.steps, 1000);
  ASSERT_TRUE(r.cap.has_value());
  EXPECT_NEAR(r.cap->crush_m, trainer.cap->total_stroke_m(), 1e-12);  // bottomed out
  EXPECT_LT(r.path_m, model.nose().nose_length_m());  // at rest before full embedment
}

// The same extremes through the command line: one `simulate` over the whole speed range at a
// grazing and a vertical angle, in a stiff override soil: exit 0 and finite JSON, or exit 1
// with a numerical-failure message, never anything else.
TEST(RobustnessSweep, SimulateCliExtremes) {
  const soilpen::test::TempDir dir;
  const fs::path soil = dir / "stiff.toml";
  soilpen::test::spit(soil,
                      "name = \"stiff override\"\n"
                      "[mat14]\ndensity_kg_m3 = 2000.0\nshear_modulus_MPa = 50.0\n"
                      "bulk_unloading_MPa = 500.0\na0_MPa2 = 0.0\na1_MPa = 0.0\na2 = 0.3\n"
                      "pressure_cutoff_MPa = 0.0\nvcr = 0.0\nref = 0.0\n"
                      "[resistance]\nstatic_Pa = 1e7\ninertial_B = 100.0\n"
                      "linear_Pa_s_per_m = 1e6\n");
  for (const char* angle : {"1", "90"}) {
    for (const char* cap : {"", "--no-cap"}) {
      std::vector<std::string> args{
          "simulate", "--velocity",  "0.1,1,10,60,200", "--angle", angle,
          "--soil",   soil.string(), "--stop-velocity", "0",       "--format",
          "json"};
      if (*cap) args.push_back(cap);
      const auto run = soilpen::test::run_cli(args);
      if (run.status == 1) {
        EXPECT_NE(run.err.find("numerical failure"), std::string::npos) << run.err;
        continue;
      }
      ASSERT_EQ(run.status, 0) << soilpen::test::describe(run);
      const auto records = nlohmann::json::parse(run.out);
      ASSERT_EQ(records.size(), 5u);
      for (const auto& r : records) {
        EXPECT_LE(r.at("energy_balance_rel_error").get<double>(), kEnergyTolerance);
        EXPECT_EQ(r.at("stop_reason"), "at_rest") << r.dump();
      }
    }
  }
}

}  // namespace
