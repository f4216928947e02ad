// The closed-form tail of the 1-D trajectory (src/penetration/tail.hpp) against a long-double
// RK4 integration of its own ODE, dv/dt = -(c2 v^2 + c1 v + c0)/m + drive, dz/dt = v, for the
// three regimes of the Riccati equation: a terminal speed (the soil's static force below the
// drive: tanh(gamma k t) saturates, where the log form of the path cancelled and went
// negative or NaN), s < 0 without a terminal speed, and s > 0. Up to t = 1e3 s (or the stop),
// path and speed within 1e-10 relative (the reference is ~1e-13). And the end-to-end case of
// the defect: the trainer in dry sand with a stop velocity below its terminal speed.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "penetration/tail.hpp"
#include "soilpen/body/imitator.hpp"
#include "soilpen/io/io.hpp"
#include "soilpen/penetration/trajectory.hpp"
#include "soilpen/soil/soil.hpp"
#include "soilpen/soil/soil_law.hpp"

namespace {

using soilpen::trajectory_detail::QuadraticTail;

struct Coefficients {
  double c0, c1, c2, mass, drive;
};

// Long-double RK4 of the tail ODE from (z, v) = (0, v0) to each time of `times` (ascending):
// the step is 1e-3 of the local time scale 1/(gamma (|v + b| + k)) until the speed has
// settled (x = gamma k t > 40), then 0.05 / (gamma k) (the speed sits on its fixed point).
struct Rk4Point {
  long double z, v;
};
std::vector<Rk4Point> rk4_reference(const Coefficients& c, double v0,
                                    const std::vector<double>& times) {
  const long double m = c.mass, c0 = c.c0, c1 = c.c1, c2 = c.c2, drive = c.drive;
  auto f = [&](long double v) { return -(c2 * v * v + c1 * v + c0) / m + drive; };
  const long double gamma = c2 / m, b = 0.5L * c1 / c2;
  const long double s = (c0 - m * drive) / c2 - b * b, k = std::sqrt(std::fabs(s));
  long double t = 0, z = 0, v = v0;
  std::vector<Rk4Point> out;
  for (const double target : times) {
    while (t < target) {
      const long double scale = gamma * (std::fabs(v + b) + k);
      long double h = gamma * k * t > 40 && s < 0 ? 0.05L / (gamma * k) : 1e-3L / scale;
      if (t + h > target) h = target - t;
      const long double k1 = f(v), k2 = f(v + 0.5L * h * k1), k3 = f(v + 0.5L * h * k2),
                        k4 = f(v + h * k3);
      // z' = v: the same stages give z's increment (the speeds at the stages).
      z += h / 6 * (v + 2 * (v + 0.5L * h * k1) + 2 * (v + 0.5L * h * k2) + (v + h * k3));
      v += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
      t += h;
    }
    out.push_back({z, v});
  }
  return out;
}

void expect_matches(const Coefficients& c, double v0, const std::vector<double>& times,
                    const char* regime) {
  const QuadraticTail tail(c.c0, c.c1, c.c2, c.mass, c.drive);
  const std::vector<Rk4Point> reference = rk4_reference(c, v0, times);
  for (std::size_t i = 0; i < times.size(); ++i) {
    const double T = tail.flow_parameter(times[i]);
    const double z = tail.path_gain(v0, T, times[i]), v = tail.speed_after(v0, T);
    const double z_ref = static_cast<double>(reference[i].z);
    const double v_ref = static_cast<double>(reference[i].v);
    EXPECT_TRUE(std::isfinite(z) && std::isfinite(v)) << regime << " t = " << times[i];
    EXPECT_NEAR(z, z_ref, 1e-10 * std::abs(z_ref)) << regime << " path at t = " << times[i];
    EXPECT_NEAR(v, v_ref, 1e-10 * std::abs(v_ref) + 1e-12)
        << regime << " speed at t = " << times[i];
  }
}

TEST(TailSaturation, TerminalSpeedMatchesLongDoubleRk4ToOneThousandSeconds) {
  // c0 < m drive: the body sinks at the terminal speed k - b (0.126 m/s and 3.06 m/s).
  // gamma k t reaches 3.2e4 and 1.4e3 at 1e3 s; tanh rounds to 1 from ~19 on.
  const std::vector<double> times = {1e-4, 1e-3, 0.01, 0.1, 0.3, 1, 3, 10, 30, 100, 300, 1e3};
  expect_matches({5, 200, 30, 3.2, 9.6577}, 40, times, "terminal, stiff");
  expect_matches({10, 5, 0.6, 3.2, 9.6577}, 45, times, "terminal, soft");
  // The speed settles on the terminal speed k - b exactly (no drift below it).
  const QuadraticTail tail(5, 200, 30, 3.2, 9.6577);
  const double b = 0.5 * 200 / 30, k = std::sqrt(b * b - (5 - 3.2 * 9.6577) / 30);
  EXPECT_NEAR(tail.speed_after(40, tail.flow_parameter(1e3)), k - b, 1e-12);
  double T1 = 0;
  EXPECT_TRUE(std::isinf(tail.time_to(40, 0.05, T1))) << "below the terminal speed: never";
}

TEST(TailSaturation, StoppingRegimesMatchLongDoubleRk4UpToTheStop) {
  for (const auto& [c, regime] : {std::pair{Coefficients{200, 400, 30, 3.2, 9.6577}, "s < 0"},
                                  std::pair{Coefficients{3000, 50, 30, 3.2, 9.6577}, "s > 0"}}) {
    const QuadraticTail tail(c.c0, c.c1, c.c2, c.mass, c.drive);
    double T1 = 0;
    const double stop = tail.time_to(45, 0.01, T1);
    ASSERT_TRUE(std::isfinite(stop)) << regime;
    expect_matches(c, 45, {1e-3 * stop, 0.1 * stop, 0.5 * stop, 0.9 * stop, 0.999 * stop}, regime);
  }
}

soilpen::PenetrationModel trainer_in_dry_sand() {
  const auto data = soilpen::default_data_dir();
  return soilpen::PenetrationModel(
      soilpen::read_imitator(data / "imitators" / "trainer.toml"),
      soilpen::derive_soil_law(soilpen::read_soil(data / "soils" / "dry_loose_sand.toml")).law);
}

// `simulate --velocity 45 --angle 80 --stop-velocity 0.05 --t-max T`: the depth grows with T
// (it went negative from T ~ 0.3 s on), the soil and gravity work stay >= 0, and the closed
// form agrees with CVODE over the whole run (closed_form_tail = false) to 1e-6 at T = 1 s.
TEST(TailSaturation, SlowStopBelowTheTerminalSpeedSinksMonotonically) {
  const soilpen::PenetrationModel model = trainer_in_dry_sand();
  for (const bool cap : {false, true}) {
    double previous = 0;
    for (const double t_max : {0.1, 0.2, 0.3, 0.5, 1.0, 5.0}) {
      soilpen::TrajectoryOptions o;
      o.use_cap = cap;
      o.stop_velocity_mps = 0.05;
      o.t_max_s = t_max;
      const soilpen::TrajectoryResult r = model.solve({45, 80}, o);
      EXPECT_GT(r.depth_m, previous) << "t_max " << t_max << " cap " << cap;
      EXPECT_GE(r.soil_work_J, 0);
      EXPECT_GE(r.gravity_work_J, 0);
      previous = r.depth_m;
    }
    soilpen::TrajectoryOptions o;
    o.use_cap = cap;
    o.stop_velocity_mps = 0.05;
    o.t_max_s = 1.0;
    const soilpen::TrajectoryResult closed = model.solve({45, 80}, o);
    o.closed_form_tail = false;
    o.max_steps = 1000000;
    const soilpen::TrajectoryResult integrated = model.solve({45, 80}, o);
    EXPECT_NEAR(closed.depth_m, integrated.depth_m, 1e-6 * integrated.depth_m) << "cap " << cap;
    EXPECT_NEAR(closed.final_velocity_mps, integrated.final_velocity_mps,
                1e-6 * integrated.final_velocity_mps)
        << "cap " << cap;
  }
  // 57 m/s at 45 deg to 0.5 s gave a NaN.
  soilpen::TrajectoryOptions o;
  o.stop_velocity_mps = 0.05;
  o.t_max_s = 0.5;
  const soilpen::TrajectoryResult r = model.solve({57, 45}, o);
  EXPECT_TRUE(std::isfinite(r.depth_m));
  EXPECT_GT(r.depth_m, 0);
}

}  // namespace
