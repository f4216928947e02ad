// TrajectoryOptions::stop_when_cap_settled: the solve ends where the cap can provably no
// longer crush, and its cap values (energy, crush, stud, margin) are bit-identical to the full
// solve's, over velocities, angles, stop velocities, laws (rate-dominated like the default
// sand, purely inertial, with static strength) and cap strengths, covering caps left intact,
// crushes that stop inside a zone, at a zone end, and caps that bottom out.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "cap_test_setup.hpp"
#include "soilpen/body/cap.hpp"
#include "soilpen/io/io.hpp"
#include "soilpen/penetration/trajectory.hpp"

namespace {

using namespace soilpen;

ResistanceLaw law(double R, double B, double C) {
  ResistanceLaw l;
  l.static_Pa = R;
  l.inertial_B = B;
  l.linear_Pa_s_per_m = C;
  l.density_kg_m3 = 1700;
  return l;
}

TEST(TrajectoryCapSettled, CapValuesBitIdenticalToTheFullSolve) {
  std::vector<Imitator> imitators;
  for (double scale : {0.5, 1.0, 2.0}) {
    CapSpec spec = test::test_cap();
    for (CapZone& z : spec.zones) z.thickness_m *= scale;
    spec.cut_depth_m *= scale;
    imitators.push_back(test::trainer_with_cap(spec));
  }
  imitators.push_back(read_imitator(default_data_dir() / "imitators" / "trainer.toml"));
  // Rate-dominated (the default sand's derived law, rounded), purely inertial (the face alone
  // cannot hold the body at the stop velocity: settling waits for embedment), static.
  const std::vector<ResistanceLaw> laws = {law(0, 0.82, 7.9e4), law(0, 1.2, 0), law(2e5, 0.9, 2e4)};
  int cases = 0, settled = 0, intact = 0, inside_zone = 0, at_zone_end = 0, bottomed = 0;
  long full_steps = 0, settled_steps = 0;
  for (const Imitator& imitator : imitators) {
    const CapCrushLaw crush_law(*imitator.cap);
    for (const ResistanceLaw& l : laws) {
      const PenetrationModel model(imitator, l);
      for (double v : {3.0, 8.0, 20.0, 35.0, 45.0, 57.0, 100.0, 200.0}) {
        for (double angle : {30.0, 60.0, 80.0, 90.0}) {
          for (double v_stop : {2.5, 1.0}) {
            TrajectoryOptions full;
            full.stop_velocity_mps = v_stop;
            full.record_history = true;
            TrajectoryOptions quick = full;
            quick.record_history = false;
            quick.stop_when_cap_settled = true;
            const TrajectoryResult a = model.solve({v, angle}, full);
            const TrajectoryResult b = model.solve({v, angle}, quick);
            const std::string where = "v " + std::to_string(v) + " angle " + std::to_string(angle) +
                                      " v_stop " + std::to_string(v_stop);
            ASSERT_TRUE(a.cap && b.cap) << where;
            EXPECT_EQ(a.cap->energy_J, b.cap->energy_J) << where;
            EXPECT_EQ(a.cap->energy_fraction, b.cap->energy_fraction) << where;
            EXPECT_EQ(a.cap->crush_m, b.cap->crush_m) << where;
            EXPECT_EQ(a.cap->crush_complete_at_depth_m, b.cap->crush_complete_at_depth_m) << where;
            EXPECT_EQ(a.cap->stud_displacement_m, b.cap->stud_displacement_m) << where;
            EXPECT_EQ(a.cap->stud_velocity_mps, b.cap->stud_velocity_mps) << where;
            EXPECT_EQ(a.cap->stud_reached_capsule, b.cap->stud_reached_capsule) << where;
            EXPECT_EQ(a.cap->criterion_energy_J, b.cap->criterion_energy_J) << where;
            EXPECT_EQ(a.cap->margin_J, b.cap->margin_J) << where;
            EXPECT_EQ(a.cap->initiated, b.cap->initiated) << where;
            EXPECT_TRUE(b.history.empty());
            // The proof holds in the full run: from the settling point on its crush and cap
            // energy did not move (its last sample is its final state), to round-off.
            ASSERT_FALSE(a.history.empty());
            const TrajectorySample& last = a.history.back();
            EXPECT_NEAR(last.cap_crush_m, a.cap->crush_m, 1e-15) << where;
            EXPECT_NEAR(last.cap_energy_J, a.cap->energy_J, 1e-12 * (1 + a.cap->energy_J)) << where;
            // A settled stop is earlier: no later in time, no deeper.
            EXPECT_LE(b.time_s, a.time_s) << where;
            EXPECT_LE(b.path_m, a.path_m) << where;
            EXPECT_LE(b.steps, a.steps) << where;
            ++cases;
            full_steps += a.steps;
            settled_steps += b.steps;
            if (b.stop_reason == StopReason::cap_settled) ++settled;
            const double crush = a.cap->crush_m;
            const CapSpec& spec = *imitator.cap;
            if (crush == 0) {
              ++intact;
            } else if (crush >= spec.total_stroke_m()) {
              ++bottomed;
            } else {
              bool at_end = false;
              for (int i = 0; i < 3; ++i)
                at_end = at_end || std::abs(crush - crush_law.zone_end_m(i)) <= 1e-12;
              ++(at_end ? at_zone_end : inside_zone);
            }
          }
        }
      }
    }
  }
  // The cases cover every way a crush can end, and most runs settle early.
  EXPECT_GT(intact, 0);
  EXPECT_GT(inside_zone, 0);
  EXPECT_GT(at_zone_end, 0);
  EXPECT_GT(bottomed, 0);
  EXPECT_GT(settled, cases / 2);
  EXPECT_LT(settled_steps, full_steps);
  std::printf(
      "%d cases: %d settled early, %d intact, %d inside a zone, %d at a zone end, %d "
      "bottomed; steps %ld full, %ld settled\n",
      cases, settled, intact, inside_zone, at_zone_end, bottomed, full_steps, settled_steps);
}

// The settled stop is where the cap cannot crush again: the face force at the stop speed is at
// most the zone's static load, and the body decelerates there.
TEST(TrajectoryCapSettled, StopsWhereTheCapCanNoLongerCrush) {
  const CapSpec spec = test::test_cap();
  const PenetrationModel model(test::trainer_with_cap(spec), law(0, 0.82, 7.9e4));
  TrajectoryOptions o;
  o.stop_when_cap_settled = true;
  const TrajectoryResult r = model.solve({45, 80}, o);
  ASSERT_EQ(r.stop_reason, StopReason::cap_settled);
  EXPECT_STREQ(to_string(r.stop_reason), "cap_settled");
  const CapCrushLaw crush_law(spec);
  const double area = 0.25 * 3.14159265358979323846 * spec.face_diameter_m * spec.face_diameter_m;
  const int zone = crush_law.zone_at(r.cap->crush_m);
  if (zone < 3) {
    EXPECT_LE(area * law(0, 0.82, 7.9e4).normal_stress(r.final_velocity_mps),
              crush_law.static_resistance_zone(zone));
  }
  EXPECT_GT(r.final_velocity_mps, o.stop_velocity_mps);
  EXPECT_EQ(r.peak_force_filtered_N, 0);  // not computed: no sampling
  // The full solve goes on (to the stop velocity or t_max).
  const TrajectoryResult full = model.solve({45, 80});
  EXPECT_NE(full.stop_reason, StopReason::cap_settled);
  EXPECT_GT(full.path_m, r.path_m);
}

TEST(TrajectoryCapSettled, NotTogetherWithTheHistory) {
  TrajectoryOptions o;
  o.stop_when_cap_settled = true;
  EXPECT_TRUE(o.valid());
  o.record_history = true;
  EXPECT_FALSE(o.valid());
  const PenetrationModel model(test::trainer_with_cap(test::test_cap()), law(0, 0.82, 7.9e4));
  EXPECT_THROW(model.solve({45, 80}, o), std::invalid_argument);
}

// Without a cap (or with use_cap off) the option changes nothing.
TEST(TrajectoryCapSettled, NoEffectOnTheRigidNose) {
  const PenetrationModel model(test::trainer_with_cap(test::test_cap()), law(0, 0.82, 7.9e4));
  TrajectoryOptions a;
  a.use_cap = false;
  TrajectoryOptions b = a;
  b.stop_when_cap_settled = true;
  const TrajectoryResult ra = model.solve({45, 80}, a), rb = model.solve({45, 80}, b);
  EXPECT_EQ(ra.depth_m, rb.depth_m);
  EXPECT_EQ(ra.peak_force_filtered_N, rb.peak_force_filtered_N);
  EXPECT_EQ(ra.stop_reason, rb.stop_reason);
}

}  // namespace
