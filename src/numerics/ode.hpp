// Internal: RAII owner of a SUNDIALS integrator for the non-stiff problems of this project,
// with root-finding: CVODE (variable-order Adams-Moulton, fixed-point iteration) or ARKODE's
// explicit Runge-Kutta stepper (ERKStep) with the Verner 8(5,6) or the Dormand-Prince 5(4)
// table. A one-step method restarts at full order after an event, where CVODE's Adams method
// climbs back from order 1 over ~10 steps. One object owns
// one SUNContext, so an object must be used by one thread at a time; reuse it across solves
// (reset() calls CVodeReInit instead of rebuilding the solver).
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace soilpen::detail {

enum class OdeMethod {
  cvode_adams,
  cvode_bdf,                  ///< stiff: BDF, Newton on a dense difference-quotient Jacobian
  arkode_erk,                 ///< Verner 8(5,6)
  arkode_erk_dormand_prince,  ///< Dormand-Prince 5(4), 7 stages (first same as last)
};

struct OdeOptions {
  double rel_tol = 1e-10;
  std::vector<double> abs_tol;  ///< one per component
  long max_steps = 20000;       ///< bound on internal steps per solve (never hang)
  double max_step = 0;          ///< 0: unlimited
  double initial_step = 0;      ///< 0: the integrator's estimate
  int max_order = 0;            ///< CVODE Adams: highest order (0: CVODE's default, 12)
};

/// y' = f(t, y); writes dydt. Returns 0 on success, > 0 for a recoverable failure (CVODE
/// retries with a smaller step), < 0 for an unrecoverable one.
using OdeRhs = std::function<int(double t, const double* y, double* dydt)>;
/// Root functions g_i(t, y); CVODE locates their sign changes.
using OdeRoots = std::function<void(double t, const double* y, double* g)>;

struct OdeStep {
  double t = 0;
  bool root_found = false;
  std::vector<int> root_direction;  ///< per root function: +1 rising, -1 falling, 0 not hit
  bool stop_time_reached = false;
};

class OdeSolver {
 public:
  /// lean_vector_operations: the serial vector's hottest operations replaced by lean
  /// versions with bit-identical results (ode.cpp); false keeps SUNDIALS' own (for the test
  /// that compares them).
  OdeSolver(int dimension, int root_count, OdeMethod method = OdeMethod::cvode_adams,
            bool lean_vector_operations = true);
  ~OdeSolver();
  OdeSolver(const OdeSolver&) = delete;
  OdeSolver& operator=(const OdeSolver&) = delete;

  /// Starts a new solve at (t0, y0); options apply from this solve on.
  void reset(double t0, const double* y0, OdeRhs rhs, OdeRoots roots, const OdeOptions& options);
  /// Advances by one internal step, not past t_stop. Throws NumericalError on failure.
  OdeStep step(double t_stop);
  /// Current solution.
  const double* state() const;
  /// Solution interpolated at t inside the last step (CVodeGetDky).
  void interpolate(double t, double* y) const;
  /// Size of the last internal step taken (0 before the first).
  double last_step() const;
  int dimension() const { return dimension_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int dimension_;
  int root_count_;
  OdeMethod method_;
};

}  // namespace soilpen::detail
