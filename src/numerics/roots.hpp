// Internal: scalar root bracketing with GSL's Brent solver, the handle owned by RAII.
#pragma once

#include <functional>

namespace soilpen::detail {

/// Root of f on [lo, hi] where f(lo) and f(hi) differ in sign; stops when the bracket is
/// below abs_tol + rel_tol*|x|. Throws NumericalError when the bracket holds no sign change
/// or GSL fails; exceptions thrown by f propagate.
double brent_root(const std::function<double(double)>& f, double lo, double hi,
                  double rel_tol = 1e-12, double abs_tol = 0, int max_iterations = 200);

}  // namespace soilpen::detail
