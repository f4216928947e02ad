#include "numerics/roots.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>

#include <cmath>
#include <exception>
#include <memory>
#include <string>

#include "soilpen/errors.hpp"

namespace soilpen::detail {

namespace {
struct SolverDeleter {
  void operator()(gsl_root_fsolver* s) const { gsl_root_fsolver_free(s); }
};

struct Callback {
  const std::function<double(double)>* f;
  std::exception_ptr error;
};

double trampoline(double x, void* params) {
  auto* cb = static_cast<Callback*>(params);
  if (cb->error) return NAN;
  try {
    return (*cb->f)(x);
  } catch (...) {
    cb->error = std::current_exception();
    return NAN;
  }
}
}  // namespace

double brent_root(const std::function<double(double)>& f, double lo, double hi, double rel_tol,
                  double abs_tol, int max_iterations) {
  const double flo = f(lo), fhi = f(hi);
  if (flo == 0) return lo;
  if (fhi == 0) return hi;
  if (!(std::isfinite(flo) && std::isfinite(fhi)) || (flo > 0) == (fhi > 0))
    throw NumericalError("root not bracketed on [" + std::to_string(lo) + ", " +
                         std::to_string(hi) + "]: f = " + std::to_string(flo) + ", " +
                         std::to_string(fhi));
  // GSL's default handler aborts; errors are reported through return codes instead.
  gsl_set_error_handler_off();
  std::unique_ptr<gsl_root_fsolver, SolverDeleter> solver(
      gsl_root_fsolver_alloc(gsl_root_fsolver_brent));
  if (!solver) throw NumericalError("GSL: cannot allocate the Brent solver");
  Callback cb{&f, nullptr};
  gsl_function fn{&trampoline, &cb};
  if (gsl_root_fsolver_set(solver.get(), &fn, lo, hi) != GSL_SUCCESS)
    throw NumericalError("GSL Brent: bad bracket");
  for (int i = 0; i < max_iterations; ++i) {
    const int status = gsl_root_fsolver_iterate(solver.get());
    if (cb.error) std::rethrow_exception(cb.error);
    if (status != GSL_SUCCESS)
      throw NumericalError(std::string("GSL Brent: ") + gsl_strerror(status));
    const double a = gsl_root_fsolver_x_lower(solver.get());
    const double b = gsl_root_fsolver_x_upper(solver.get());
    if (gsl_root_test_interval(a, b, abs_tol, rel_tol) == GSL_SUCCESS)
      return gsl_root_fsolver_root(solver.get());
  }
  throw NumericalError("GSL Brent: no convergence in " + std::to_string(max_iterations) +
                       " iterations");
}

}  // namespace soilpen::detail
