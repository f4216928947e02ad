// The study's results S1-S6 (docs/validation.md, the source study) as regression tests with the
// default soil and imitator, whose [cap] holds the S2-S6 calibration of
// fits/cap_trainer_s2s6_monotone.json (`soilpen fit cap --s1-weight 0.001 --interior-margins
// --starts 8` under the handling constraint, S6 at each of 0.05-0.2 mm deeper; `soilpen fit cap
// --check` prints S1-S6 for any imitator). S2, S3, S4, S5 and S6 are met; S1 is NOT met by the
// default: its test is disabled rather than loosened. Measured with `soilpen fit cap --check`
// (default soil, 80 deg), and why:
//  - S1 vs S2 cannot both be met. While the cap crushes, the massless face transmits
//    A_f sigma_n(u) at the face speed u = v - v_c, so per unit body travel the cap absorbs
//    dE/dL = A_f sigma_n(u)(1 - u/v) <= A_f max_u sigma_n(u)(1 - u/V): a ceiling whatever
//    the zones, loads and rate law (cap_calibration.hpp; tested below). With S1's 2.5 mm
//    (vertical, 2.54 mm of travel at 80 deg) and the face at its bound 0.98 x calibre
//    (80.36 mm) the ceiling at 45 m/s is 16.4 J = 0.505 % of the impact energy, reached only
//    by a single zone crushing with the face at exactly u* = 25.5 m/s that ends exactly at
//    2.5 mm; S1 at 35, 52, 57 m/s and S4 exclude that. The default takes 0.58 % at 45 m/s
//    (S2) with the crush ending after 3.4-18.6 mm (S1 value 18.55 mm at 35 m/s), and does not
//    crush at 5 m/s (onset 9.00 m/s). The previous default, data/imitators/
//    trainer_cap_s2s6_safe.toml (fits/cap_trainer_s2s6_safe.json, the same recipe with S6 at
//    0.2 mm deeper alone), takes 0.61 % with the crush ending after 4.2-7.4 mm and misses S6
//    over the set (0.05-0.15 mm deeper lose 1.12, 1.87, 1.04 J).
//    The alternative caps show the trade: data/imitators/trainer_cap_s1.toml (designed by
//    hand) meets S1 (2.07-2.43 mm), S3, S4, S5 at 0.20 %; data/imitators/trainer_cap_s3s5.toml
//    (the cap of fits/cap_trainer.json, fitted to all six alike, a default before) meets
//    S3, S4, S5 at 0.41 % with the crush ending after 1.92-3.03 mm and misses S6 (-1.47 J);
//    data/imitators/trainer_cap_s2s6.toml (S1 weighted 0.001, no handling constraint) meets
//    S2-S6 but crushes from 2.45 m/s. The soft derived law is the cause: a flat face on it sees
//    only sigma_n(45 m/s) = 6.4 MPa.
//  - S6 (deeper cuts raise the margin at 35 m/s, at each of 0.05, 0.1, 0.15, 0.2 mm deeper).
//    The cuts thin every zone's ligament (t - d), so under the energy criterion a weakened cap
//    absorbs less in every zone it crushes through anyway (most in the thin fast zones S1
//    needs); it gains where the crush is limited by the soil's force rather than by the stroke
//    (docs/physics.md). At 35 m/s the default crushes zones 1-2 (1.70 mm) and 0.03 of zone 3's
//    0.39 mm (2.0 mm thick), which stops when the body has slowed to its onset, after 18.6 mm:
//    a weaker zone 3 crushes further (0.10, 0.24 mm at 0.05, 0.1 mm deeper; all of it from
//    0.15 mm), +0.48, +2.43, +4.40, +3.38 J at 0.05-0.2 mm deeper; past 0.15 mm the gain
//    falls, as for a zone crushed through. The previous default gains only once
//    its intact zone 3 becomes crushable (0.2 mm: +1.06 J; 0.05-0.15 mm: -1.12, -1.87,
//    -1.04 J); the cap of fits/cap_trainer.json and trainer_cap_s1 lose at every depth (least
//    gains -1.47 J, -2.67 J).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <vector>

#include "soilpen/fitting/cap_calibration.hpp"
#include "soilpen/io/io.hpp"
#include "soilpen/penetration/trajectory.hpp"
#include "soilpen/soil/soil_law.hpp"

namespace {

using namespace soilpen;

const StudyChecks& default_checks() {
  static const StudyChecks checks = [] {
    const Soil soil = read_soil(default_data_dir() / "soils" / "dry_loose_sand.toml");
    const Imitator imitator = read_imitator(default_data_dir() / "imitators" / "trainer.toml");
    return evaluate_study_checks(imitator, derive_soil_law(soil).law);
  }();
  return checks;
}

const StudyCheck& check(const std::string& id) {
  for (const auto& c : default_checks().checks)
    if (c.id == id) return c;
  throw std::out_of_range(id);
}

// S1: the cap's crush ends within the first 2.0-2.5 mm of penetration at 35-57 m/s.
TEST(CapStudy, DISABLED_S1_CrushEndsWithinFirstTwoAndAHalfMillimetres) {
  for (double d : default_checks().complete_depth_m) {
    EXPECT_GE(d, 2.0e-3);
    EXPECT_LE(d, 2.5e-3);
  }
}

// S2: the cap takes 0.5-2 % of the impact energy at 45 m/s (the default: 0.58 %).
TEST(CapStudy, S2_CapTakesAboutOnePercentAt45) {
  EXPECT_GE(default_checks().energy_fraction_45, 0.005);
  EXPECT_LE(default_checks().energy_fraction_45, 0.02);
}

// S3: the contact force on the cap peaks within the first 10 % of the final path.
TEST(CapStudy, S3_CapForcePeaksAtTheBeginning) {
  EXPECT_TRUE(check("S3").met()) << check("S3").value;
  EXPECT_LE(check("S3").value, 0.1);
}

// S4: the final crush differs by < 20 % across the four velocities, the depth clearly.
TEST(CapStudy, S4_CrushAlikeDepthNot) {
  const auto& c = default_checks();
  EXPECT_LT(check("S4").value, 0.2);
  EXPECT_GT(c.depth_m[3], 1.1 * c.depth_m[0]);
}

// S5: on the limit at 35 m/s (|margin| <= 10 % of the threshold), >= +20 % at 45-57 m/s.
TEST(CapStudy, S5_OnTheLimitAt35PositiveAbove) {
  const auto& c = default_checks();
  const double threshold = c.energy_J[0] - c.margin_J[0];
  ASSERT_GT(threshold, 0);
  EXPECT_LE(std::abs(c.margin_J[0]), 0.1 * threshold);
  for (int i = 1; i < 4; ++i) EXPECT_GE(c.margin_J[i], 0.2 * threshold) << c.velocities[i];
}

// S6: a weakened cap (deeper cuts, each of the check's 0.05, 0.1, 0.15, 0.2 mm) raises the
// margin at 35 m/s (the default: +0.48, +2.43, +4.40, +3.38 J, from 0 on the limit; the
// fit's interior margin aims the least gain at 5 % of the 9.53 J threshold). Asked: >= 0.3 J
// at every depth.
TEST(CapStudy, S6_DeeperCutsRaiseTheMarginAt35) {
  EXPECT_TRUE(check("S6").met()) << check("S6").value;
  const auto& c = default_checks();
  ASSERT_EQ(c.weakened_margins_35_J.size(), 4u);
  for (std::size_t k = 0; k < 4; ++k)
    EXPECT_GT(c.weakened_margins_35_J[k], c.margin_J[0] + 0.3) << c.weakened_extra_cuts_m[k];
  EXPECT_GT(c.weakened_least_gain_J, 0.3);
}

// The lowest impact speed (80 deg) in [lo, hi] at which `imitator` initiates, by bisection to
// 1e-3 m/s, assuming the margin rises with speed (true of both criteria here: the crush rate
// and the crushed stroke rise with the body's speed); hi when it initiates nowhere below.
double initiation_speed(const Imitator& imitator, const ResistanceLaw& law, double lo, double hi) {
  const PenetrationModel model(imitator, law);
  while (hi - lo > 1e-3) {
    const double mid = 0.5 * (lo + hi);
    (model.solve({mid, 80}).cap->initiated ? hi : lo) = mid;
  }
  return hi;
}

// S6 under the default criterion (cap_energy): the default cap with deeper cuts initiates at
// a lower speed, with a larger margin at 35 m/s. Its zone 3 crushes at 35 m/s until the body
// has slowed to the zone's onset (a soil-limited crush, ending after 18.6 mm), and a weaker
// zone crushes further. Cuts 0.1 mm deeper (the form; cut depth 0.1 -> 0.2 mm):
// margin at 35 m/s 0 -> +2.43 J, initiation 35.00 -> 34.21 m/s; 0.2 mm deeper: +3.38 J,
// 32.79 m/s. (The previous default, trainer_cap_s2s6_safe.toml, met the 0.2 mm form only:
// 0.1 mm deeper gave -1.87 J and 36.41 m/s.) The test asks >= +0.5 J and >= 0.3 m/s lower
// (figures printed).
void expect_deeper_cuts_initiate_lower(double deeper_m) {
  const Soil soil = read_soil(default_data_dir() / "soils" / "dry_loose_sand.toml");
  const ResistanceLaw law = derive_soil_law(soil).law;
  const Imitator imitator = read_imitator(default_data_dir() / "imitators" / "trainer.toml");
  Imitator weakened = imitator;
  weakened.cap->cut_depth_m += deeper_m;
  const CapResult d = *PenetrationModel(imitator, law).solve({35, 80}).cap;
  const CapResult w = *PenetrationModel(weakened, law).solve({35, 80}).cap;
  const double v_default = initiation_speed(imitator, law, 5, 60);
  const double v_weakened = initiation_speed(weakened, law, 5, 60);
  std::printf("cuts +%.2f mm: margin at 35 m/s %.4g -> %.4g J, initiation %.3f -> %.3f m/s\n",
              deeper_m * 1e3, d.margin_J, w.margin_J, v_default, v_weakened);
  EXPECT_GE(w.margin_J, d.margin_J + 0.5);
  EXPECT_TRUE(w.initiated);
  EXPECT_NEAR(v_default, 35, 0.05);  // calibrated on the limit at 35 m/s (S5)
  EXPECT_LE(v_weakened, v_default - 0.3);
}

TEST(CapStudy, S6_CutsTwoTenthsDeeperInitiateAtALowerSpeed) {
  expect_deeper_cuts_initiate_lower(0.2e-3);
}

TEST(CapStudy, S6_CutsOneTenthDeeperInitiateAtALowerSpeed) {
  expect_deeper_cuts_initiate_lower(0.1e-3);
}

// S6 under the stud-capsule criterion (criterion = "stud_contact"): the default cap with cuts
// 0.1 mm deeper initiates at a lower speed, with a larger margin at 35 m/s. The stud values
// are test assumptions (2 g; gaps in zone 1, 2 and late in zone 2), each with the capsule
// threshold put, like the calibrated energy threshold, at the default's figure at 35 m/s (on
// the limit there, S5). Why it holds: the contact speed is the crush rate, the root v_c of
// A_f sigma_n(v - v_c) = P(v_c); lower collapse loads give a faster crush at the same body
// speed, so the weakened stud strikes harder at every speed. Measured (default -> weakened):
// contact energy at 35 m/s x1.20 at each gap (0.2, 0.45, 0.8 mm: the stud meets the capsule
// in the first zone's crush, 1.5 mm long); initiation speed 35.00 -> 32.75 m/s. (The previous
// default: x1.28, x1.79, x1.82; 31.60 m/s with the gap 0.8 mm.) The test asks >= x1.15 and
// >= 1 m/s lower.
TEST(CapStudy, S6_UnderStudContactDeeperCutsInitiateAtALowerSpeed) {
  const Soil soil = read_soil(default_data_dir() / "soils" / "dry_loose_sand.toml");
  const ResistanceLaw law = derive_soil_law(soil).law;
  for (double gap_mm : {0.2, 0.45, 0.8}) {
    Imitator imitator = read_imitator(default_data_dir() / "imitators" / "trainer.toml");
    imitator.cap->criterion = InitiationCriterion::stud_contact;
    imitator.cap->stud = StudContact{2e-3, gap_mm * 1e-3, 1.0};
    const double at_35 = PenetrationModel(imitator, law).solve({35, 80}).cap->criterion_energy_J;
    ASSERT_GT(at_35, 0) << gap_mm;
    imitator.cap->stud.capsule_threshold_J = at_35;
    Imitator weakened = imitator;
    weakened.cap->cut_depth_m += 0.1e-3;
    const CapResult d = *PenetrationModel(imitator, law).solve({35, 80}).cap;
    const CapResult w = *PenetrationModel(weakened, law).solve({35, 80}).cap;
    EXPECT_GE(w.criterion_energy_J, 1.15 * d.criterion_energy_J) << gap_mm;
    EXPECT_GT(w.margin_J, d.margin_J) << gap_mm;
    EXPECT_TRUE(w.initiated) << gap_mm;
    const double v_default = initiation_speed(imitator, law, 5, 60);
    const double v_weakened = initiation_speed(weakened, law, 5, 60);
    EXPECT_NEAR(v_default, 35, 2e-3) << gap_mm;  // on the limit at 35 m/s by construction
    EXPECT_LE(v_weakened, v_default - 1) << gap_mm;
    std::printf(
        "gap %.2f mm: contact energy at 35 m/s %.4g -> %.4g J, initiation %.2f -> %.2f m/s\n",
        gap_mm, d.criterion_energy_J, w.criterion_energy_J, v_default, v_weakened);
  }
}

// The closed-form maximiser u* of f(u) = sigma_n(u) (1 - u/V) (cap_calibration.hpp) against a
// dense grid on [0+, V], for laws with and without static, linear and inertial terms
// (including one whose maximum is at the end u = 0+). Tolerance: f(u*) within 1e-12 of the
// grid's best (which cannot exceed the true maximum), u* within two grid steps.
TEST(CapStudy, MasslessFaceCeilingSpeedIsTheMaximiser) {
  const Soil soil = read_soil(default_data_dir() / "soils" / "dry_loose_sand.toml");
  std::vector<ResistanceLaw> laws{derive_soil_law(soil).law};
  const auto make = [](double R, double B, double C) {
    ResistanceLaw law;
    law.static_Pa = R;
    law.inertial_B = B;
    law.linear_Pa_s_per_m = C;
    law.density_kg_m3 = 1700;
    return law;
  };
  laws.push_back(make(2e5, 0.9, 0));
  laws.push_back(make(1e5, 0, 8e4));
  laws.push_back(make(5e6, 0.8, 0));  // R dominates: the maximum is at u = 0+
  for (const ResistanceLaw& law : laws) {
    for (double V : {20.0, 35.0, 45.0, 57.0}) {
      const auto f = [&](double u) {
        return (law.static_Pa +
                (law.linear_Pa_s_per_m + law.inertial_B * law.density_kg_m3 * u) * u) *
               (1 - u / V);
      };
      const int n = 200000;
      double best = f(0), best_u = 0;
      for (int i = 1; i <= n; ++i) {
        const double u = V * i / n;
        if (f(u) > best) best = f(u), best_u = u;
      }
      const double u_star = massless_face_ceiling_speed_mps(law, V);
      EXPECT_GE(f(u_star), best * (1 - 1e-12)) << V;
      EXPECT_NEAR(u_star, best_u, 2 * V / n) << V;
      EXPECT_NEAR(massless_face_energy_ceiling_J(2.0, law, V, 3e-3), 2.0 * 3e-3 * f(u_star),
                  1e-12 * f(u_star));
    }
  }
}

// The ceiling is a theorem of the massless-face balance: the model's cap energy never
// exceeds A_f L max_u sigma_n(u)(1 - u/V), L the body travel at which the crush ended, for
// the calibrated cap, the assumed one and the S1 design, at slow to fast impacts and two
// angles. Tolerance 1e-7 relative (the trajectory runs at rel_tol 1e-9). It is why S1 and S2
// cannot both be met: see the header comment.
TEST(CapStudy, CapEnergyNeverExceedsTheMasslessFaceCeiling) {
  const Soil soil = read_soil(default_data_dir() / "soils" / "dry_loose_sand.toml");
  const ResistanceLaw law = derive_soil_law(soil).law;
  int crushed = 0;
  for (const char* file : {"trainer.toml", "trainer_assumed_cap.toml", "trainer_cap_s1.toml"}) {
    const Imitator imitator = read_imitator(default_data_dir() / "imitators" / file);
    const double d = imitator.cap->face_diameter_m;
    const double area = 0.25 * std::numbers::pi * d * d;
    const PenetrationModel model(imitator, law);
    for (double angle : {80.0, 45.0}) {
      const double sin_angle = std::sin(angle * std::numbers::pi / 180);
      for (double v : {20.0, 35.0, 45.0, 52.0, 57.0, 80.0}) {
        const CapResult cap = *model.solve({v, angle}).cap;
        if (cap.crush_m == 0) {
          EXPECT_EQ(cap.energy_J, 0.0) << file << " " << v;
          continue;
        }
        ++crushed;
        const double travel = cap.crush_complete_at_depth_m / sin_angle;
        const double ceiling = massless_face_energy_ceiling_J(area, law, v, travel);
        EXPECT_LE(cap.energy_J, ceiling * (1 + 1e-7)) << file << " " << v << " " << angle;
        EXPECT_GT(cap.energy_J, 0.0) << file << " " << v;
      }
    }
  }
  EXPECT_GE(crushed, 20);  // the check ran on crushing caps, not on intact ones
}

// S1 can be met with the assumed geometry, at the cost of S2: the hand-designed cap of
// data/imitators/trainer_cap_s1.toml (thin fast zones 1-2, a thick short zone 3 intact at
// 35 m/s) meets S1, S3, S4 and S5, and takes only 0.20 % of the impact energy at 45 m/s.
TEST(CapStudy, AnS1CapMeetsS1S3S4S5ButNotS2) {
  const Soil soil = read_soil(default_data_dir() / "soils" / "dry_loose_sand.toml");
  const Imitator imitator = read_imitator(default_data_dir() / "imitators" / "trainer_cap_s1.toml");
  const StudyChecks c = evaluate_study_checks(imitator, derive_soil_law(soil).law);
  for (const StudyCheck& k : c.checks) {
    const bool expect_met = k.id == "S1" || k.id == "S3" || k.id == "S4" || k.id == "S5";
    EXPECT_EQ(k.met(), expect_met) << k.id << " " << k.value;
  }
  for (double d : c.complete_depth_m) {
    EXPECT_GE(d, 2.0e-3);
    EXPECT_LE(d, 2.5e-3);
  }
  EXPECT_LT(c.energy_fraction_45, 0.005);
}

// The cap calibrated to S2-S6 (`soilpen fit cap --s1-weight 0.001 --interior-margins`,
// fits/cap_trainer_s2s6.json, pasted into data/imitators/trainer_cap_s2s6.toml) meets S2,
// S3, S4, S5 and S6 with the default soil, not S1 (and the file holds the record's cap), with
// S6 as the record was fitted: `depths` deeper cuts to 0.2 mm (1: the 0.2 mm cut alone, the
// records written before S6's set).
void expect_s2_to_s6_not_s1(const std::string& file, const std::string& record, int depths) {
  SCOPED_TRACE(file);
  const Soil soil = read_soil(default_data_dir() / "soils" / "dry_loose_sand.toml");
  const Imitator imitator = read_imitator(default_data_dir() / "imitators" / file);
  StudyCheckOptions options;
  options.weakened_depths = depths;
  const StudyChecks c = evaluate_study_checks(imitator, derive_soil_law(soil).law, options);
  for (const StudyCheck& k : c.checks) EXPECT_EQ(k.met(), k.id != "S1") << k.id << " " << k.value;
  EXPECT_GE(c.energy_fraction_45, 0.005);  // S2
  EXPECT_LE(c.energy_fraction_45, 0.02);
  EXPECT_GT(c.weakened_least_gain_J, 0);  // S6 at every depth fitted
  const double threshold = c.energy_J[0] - c.margin_J[0];
  EXPECT_LE(std::abs(c.margin_J[0]), 0.1 * threshold);  // S5
  for (int i = 1; i < 4; ++i) EXPECT_GE(c.margin_J[i], 0.2 * threshold);

  std::ifstream in(std::filesystem::path(SOILPEN_SOURCE_DIR) / "fits" / record);
  const nlohmann::json cap = nlohmann::json::parse(in).at("cap");
  EXPECT_DOUBLE_EQ(imitator.cap->collapse_coefficient, cap.at("collapse_coefficient"));
  EXPECT_DOUBLE_EQ(imitator.cap->energy_threshold_J, cap.at("energy_threshold_J"));
  EXPECT_DOUBLE_EQ(imitator.cap->face_diameter_m * 1e3, cap.at("face_diameter_mm"));
  for (int i = 0; i < 3; ++i) {
    EXPECT_DOUBLE_EQ(imitator.cap->zones[i].thickness_m * 1e3, cap.at("zone_thickness_mm")[i]);
    EXPECT_DOUBLE_EQ(imitator.cap->zones[i].stroke_m * 1e3, cap.at("zone_stroke_mm")[i]);
  }
}

TEST(CapStudy, CapCalibratedToS2ToS6MeetsThemNotS1) {
  expect_s2_to_s6_not_s1("trainer_cap_s2s6.toml", "cap_trainer_s2s6.json", 1);
}

// The same recipe under the handling constraint (`soilpen fit cap --s1-weight 0.001
// --interior-margins --starts 8`, fits/cap_trainer_s2s6_safe.json, pasted into
// data/imitators/trainer_cap_s2s6_safe.toml) meets S2-S6 too, not S1, and does not crush at
// 5 m/s (the test ShippedCaps.ShippedCapsFromAConstrainedFitAreIntactAtFiveMetresPerSecond).
// Measured: S2 0.61 %, S4 spread 0.162, S5 +66 % at 45 m/s, S6 at 0.2 mm +1.06 J (5 % of the
// threshold's 0.2 would be 0.59 J), the crush ending after 4.2-7.4 mm.
TEST(CapStudy, CapCalibratedToS2ToS6UnderTheHandlingConstraintMeetsThemNotS1) {
  expect_s2_to_s6_not_s1("trainer_cap_s2s6_safe.toml", "cap_trainer_s2s6_safe.json", 1);
}

// The default: the same recipe under the handling constraint with S6 at each of 0.05, 0.1,
// 0.15, 0.2 mm deeper (`soilpen fit cap --imitator data/imitators/trainer_assumed_cap.toml
// --soil data/soils/dry_loose_sand.toml --s1-weight 0.001 --interior-margins --starts 8 --out
// fits/cap_trainer_s2s6_monotone.json`, pasted into data/imitators/trainer.toml) meets S2-S6,
// not S1. Measured: S2 0.58 %, S4 spread 0.171, S5 +97 % at 45 m/s, S6 least gain +0.48 J
// (0.05 mm deeper), the crush ending after 3.4-18.6 mm; crush onset 9.00 m/s.
TEST(CapStudy, TheDefaultCapMeetsS2ToS6AtEveryDeeperCutNotS1) {
  expect_s2_to_s6_not_s1("trainer.toml", "cap_trainer_s2s6_monotone.json", 4);
}

}  // namespace
