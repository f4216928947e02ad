// The lean serial-vector operations of src/numerics/ode.cpp (installed by OdeSolver by default) must
// give results bit-identical to SUNDIALS' own serial vector: the same ODE with root-finding,
// solved step by step with both, must produce the same step times, states and roots to the
// last bit (EXPECT_EQ on doubles), for CVODE Adams (whose Nordsieck update uses every case of
// the linear sum: a = b, a = -b, a = +-1, general) and ARKODE ERK. A nonlinear damped
// oscillator with a third (energy-like) component and two root functions, run over many
// steps and restarted at each root as the trajectory does.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "numerics/ode.hpp"

namespace {

using soilpen::detail::OdeMethod;
using soilpen::detail::OdeOptions;
using soilpen::detail::OdeSolver;

struct SolveRecord {
  std::vector<double> values;  // t, y0, y1, y2 and the interpolant at mid-step, per step
  int roots = 0;
};

SolveRecord solve_recorded(OdeMethod method, bool lean) {
  OdeSolver solver(3, 2, method, lean);
  auto rhs = [](double t, const double* y, double* dy) {
    dy[0] = y[1];
    dy[1] = -y[0] - 0.3 * y[1] * std::abs(y[1]) + 0.1 * std::sin(3 * t);
    dy[2] = y[1] * y[1];
    return 0;
  };
  auto roots = [](double, const double* y, double* g) {
    g[0] = y[0];
    g[1] = y[1] - 0.5;
  };
  OdeOptions options;
  options.rel_tol = 1e-9;
  options.abs_tol = {1e-10, 1e-10, 1e-10};
  const double y0[3] = {1.0, 0.0, 0.0};
  solver.reset(0, y0, rhs, roots, options);
  SolveRecord out;
  double t = 0;
  for (int i = 0; i < 5000 && t < 20; ++i) {
    const auto step = solver.step(20);
    const double previous = t;
    t = step.t;
    const double* y = solver.state();
    out.values.insert(out.values.end(), {t, y[0], y[1], y[2]});
    double mid[3];
    solver.interpolate(0.5 * (previous + t), mid);
    out.values.insert(out.values.end(), {mid[0], mid[1], mid[2]});
    if (step.stop_time_reached) break;
    if (step.root_found) {
      ++out.roots;
      std::vector<double> here(y, y + 3);
      OdeOptions restart = options;
      restart.initial_step = 0.5 * solver.last_step();
      solver.reset(t, here.data(), rhs, roots, restart);
    }
  }
  return out;
}

}  // namespace

TEST(OdeLeanVector, BitIdenticalToSundialsSerialVector) {
  for (const OdeMethod method :
       {OdeMethod::cvode_adams, OdeMethod::arkode_erk, OdeMethod::arkode_erk_dormand_prince}) {
    const SolveRecord stock = solve_recorded(method, false);
    const SolveRecord lean = solve_recorded(method, true);
    EXPECT_GT(stock.roots, 5);  // the restarts are exercised
    EXPECT_GT(stock.values.size(), 7u * 200);
    ASSERT_EQ(stock.values.size(), lean.values.size());
    EXPECT_EQ(stock.roots, lean.roots);
    for (std::size_t i = 0; i < stock.values.size(); ++i)
      ASSERT_EQ(stock.values[i], lean.values[i]) << "at value " << i;
  }
}
