#include "numerics/ode.hpp"

#include <arkode/arkode_erkstep.h>
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <cmath>
#include <string>

#include "soilpen/errors.hpp"

namespace soilpen::detail {

namespace {
bool is_cvode(OdeMethod method) {
  return method == OdeMethod::cvode_adams || method == OdeMethod::cvode_bdf;
}
}  // namespace

struct OdeSolver::Impl {
  SUNContext context = nullptr;
  void* cvode = nullptr;
  N_Vector y = nullptr;
  N_Vector abs_tol = nullptr;
  N_Vector work = nullptr;
  SUNNonlinearSolver nonlinear = nullptr;
  SUNMatrix matrix = nullptr;        // cvode_bdf
  SUNLinearSolver linear = nullptr;  // cvode_bdf
  OdeRhs rhs;
  OdeRoots roots;
  std::string last_error;
  bool initialised = false;
  std::vector<int> root_info;

  static int rhs_trampoline(realtype t, N_Vector y, N_Vector ydot, void* user) {
    auto* self = static_cast<Impl*>(user);
    return self->rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
  }
  static int root_trampoline(realtype t, N_Vector y, realtype* g, void* user) {
    auto* self = static_cast<Impl*>(user);
    self->roots(t, N_VGetArrayPointer(y), g);
    return 0;
  }
  static void error_handler(int code, const char* module, const char* function, char* msg,
                            void* user) {
    auto* self = static_cast<Impl*>(user);
    self->last_error =
        std::string(module) + "::" + function + " (" + std::to_string(code) + "): " + msg;
  }
};

namespace {

// Lean replacements for the serial vector's hottest operations. CVODE calls them ~40 times
// per step (the Nordsieck prediction alone is q(q+1)/2 linear sums at order q), and on the
// 3-5 components here SUNDIALS' generic versions spend most of their ~200 instructions per
// call choosing among special cases. Each replacement computes, element by element, the same
// floating-point operations in the same order as N_VLinearSum_Serial etc. of SUNDIALS 6
// (whose special cases differ from a*x + b*y only for a == b, computed as a*(x + y), and
// a == -b, a*(x - y); every other case, including the axpy ones, equals a*x + b*y bit for bit
// since multiplying by +-1 is exact), so results are bit-identical to the stock vector.
// (This relies on no floating-point contraction into FMAs here, as for SUNDIALS' own build:
// the project builds for baseline x86-64, which has none.)
void lean_linear_sum(realtype a, N_Vector x, realtype b, N_Vector y, N_Vector z) {
  const sunindextype n = NV_LENGTH_S(x);
  const realtype *xd = NV_DATA_S(x), *yd = NV_DATA_S(y);
  realtype* zd = NV_DATA_S(z);
  if (a == b) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = a * (xd[i] + yd[i]);
  } else if (a == -b) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = a * (xd[i] - yd[i]);
  } else {
    for (sunindextype i = 0; i < n; ++i) zd[i] = a * xd[i] + b * yd[i];
  }
}

void lean_scale(realtype c, N_Vector x, N_Vector z) {
  const sunindextype n = NV_LENGTH_S(x);
  const realtype* xd = NV_DATA_S(x);
  realtype* zd = NV_DATA_S(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = c * xd[i];  // c = +-1: exact copy/negation
}

realtype lean_wrms_norm(N_Vector x, N_Vector w) {
  const sunindextype n = NV_LENGTH_S(x);
  const realtype *xd = NV_DATA_S(x), *wd = NV_DATA_S(w);
  realtype sum = 0;
  for (sunindextype i = 0; i < n; ++i) {
    const realtype p = xd[i] * wd[i];
    sum += p * p;
  }
  const realtype mean = sum / static_cast<realtype>(n);
  return mean <= 0 ? 0 : std::sqrt(mean);
}

// z = c0 X0 + c1 X1 + ...: SUNDIALS' branches (in place with c0 == 1, in place, out of place)
// all perform z_j = c0 x0_j, then z_j += c_i x_ij for i = 1, 2, ... in turn (c0 z_j = z_j for
// c0 = 1); two vectors are a linear sum. Vector by vector, as there, in case z is some X_i.
int lean_linear_combination(int nvec, realtype* c, N_Vector* X, N_Vector z) {
  if (nvec < 1) return -1;
  if (nvec == 1) {
    lean_scale(c[0], X[0], z);
    return 0;
  }
  if (nvec == 2) {
    lean_linear_sum(c[0], X[0], c[1], X[1], z);
    return 0;
  }
  const sunindextype n = NV_LENGTH_S(z);
  realtype* zd = NV_DATA_S(z);
  const realtype* x0 = NV_DATA_S(X[0]);
  // Element by element, the same operations in the same order (z_j = c0 x0_j, then + c_i x_ij
  // for i = 1, 2, ...) with the sum in a register, unless z is one of X_1, X_2, ...: then
  // vector by vector as in SUNDIALS, where the first pass has already overwritten that X_i.
  constexpr int kMaxVectors = 16;
  const realtype* xd[kMaxVectors];
  bool aliased = nvec > kMaxVectors;
  for (int i = 1; i < nvec && !aliased; ++i) {
    xd[i] = NV_DATA_S(X[i]);
    aliased = xd[i] == zd;
  }
  if (!aliased) {
    for (sunindextype j = 0; j < n; ++j) {
      realtype sum = c[0] * x0[j];
      for (int i = 1; i < nvec; ++i) sum += c[i] * xd[i][j];
      zd[j] = sum;
    }
    return 0;
  }
  for (sunindextype j = 0; j < n; ++j) zd[j] = c[0] * x0[j];
  for (int i = 1; i < nvec; ++i) {
    const realtype* x = NV_DATA_S(X[i]);
    for (sunindextype j = 0; j < n; ++j) zd[j] += c[i] * x[j];
  }
  return 0;
}

// Z_i = a_i x + Y_i (in place when Y == Z); one vector is the linear sum a0 x + 1 Y0, which
// equals a0 x + Y0 bit for bit (a0 = +-1 included).
int lean_scale_add_multi(int nvec, realtype* a, N_Vector x, N_Vector* Y, N_Vector* Z) {
  if (nvec < 1) return -1;
  const sunindextype n = NV_LENGTH_S(x);
  const realtype* xd = NV_DATA_S(x);
  for (int i = 0; i < nvec; ++i) {
    const realtype* yd = NV_DATA_S(Y[i]);
    realtype* zd = NV_DATA_S(Z[i]);
    for (sunindextype j = 0; j < n; ++j) zd[j] = a[i] * xd[j] + yd[j];
  }
  return 0;
}

// Z_i = c_i X_i (SUNDIALS: in place when X == Z, one vector a scale: the same products).
int lean_scale_vector_array(int nvec, realtype* c, N_Vector* X, N_Vector* Z) {
  if (nvec < 1) return -1;
  for (int i = 0; i < nvec; ++i) lean_scale(c[i], X[i], Z[i]);
  return 0;
}

// Installs the lean operations on v (integrators' clones of v copy its operation table).
void use_lean_operations(N_Vector v) {
  v->ops->nvlinearsum = lean_linear_sum;
  v->ops->nvscale = lean_scale;
  v->ops->nvwrmsnorm = lean_wrms_norm;
  v->ops->nvlinearcombination = lean_linear_combination;
  v->ops->nvscaleaddmulti = lean_scale_add_multi;
  v->ops->nvscalevectorarray = lean_scale_vector_array;
}

void check(int flag, const char* what, const std::string& detail) {
  if (flag < 0)
    throw NumericalError(std::string(what) + " failed (flag " + std::to_string(flag) + ")" +
                         (detail.empty() ? "" : ": " + detail));
}
}  // namespace

OdeSolver::OdeSolver(int dimension, int root_count, OdeMethod method, bool lean_vector_operations)
    : impl_(std::make_unique<Impl>()),
      dimension_(dimension),
      root_count_(root_count),
      method_(method) {
  check(SUNContext_Create(nullptr, &impl_->context), "SUNContext_Create", "");
  impl_->y = N_VNew_Serial(dimension, impl_->context);
  // Fused vector operations (one call for a linear combination of the Nordsieck columns
  // instead of a chain of N_VLinearSum calls): on these 3-8 component systems the per-call
  // overhead is most of CVODE's cost per step. The integrators clone y, so they inherit it.
  if (impl_->y) N_VEnableFusedOps_Serial(impl_->y, SUNTRUE);
  if (impl_->y && lean_vector_operations) use_lean_operations(impl_->y);
  impl_->abs_tol = N_VNew_Serial(dimension, impl_->context);
  impl_->work = N_VNew_Serial(dimension, impl_->context);
  if (method_ == OdeMethod::cvode_adams) impl_->cvode = CVodeCreate(CV_ADAMS, impl_->context);
  if (method_ == OdeMethod::cvode_bdf) impl_->cvode = CVodeCreate(CV_BDF, impl_->context);
  if (!impl_->y || !impl_->abs_tol || !impl_->work || (is_cvode(method_) && !impl_->cvode))
    throw NumericalError("CVODE: out of memory");
  impl_->root_info.assign(static_cast<std::size_t>(root_count), 0);
}

OdeSolver::~OdeSolver() {
  if (impl_->cvode) {
    if (is_cvode(method_))
      CVodeFree(&impl_->cvode);
    else
      ERKStepFree(&impl_->cvode);
  }
  if (impl_->nonlinear) SUNNonlinSolFree(impl_->nonlinear);
  if (impl_->linear) SUNLinSolFree(impl_->linear);
  if (impl_->matrix) SUNMatDestroy(impl_->matrix);
  if (impl_->y) N_VDestroy(impl_->y);
  if (impl_->abs_tol) N_VDestroy(impl_->abs_tol);
  if (impl_->work) N_VDestroy(impl_->work);
  if (impl_->context) SUNContext_Free(&impl_->context);
}

void OdeSolver::reset(double t0, const double* y0, OdeRhs rhs, OdeRoots roots,
                      const OdeOptions& options) {
  impl_->rhs = std::move(rhs);
  impl_->roots = std::move(roots);
  double* y = N_VGetArrayPointer(impl_->y);
  double* atol = N_VGetArrayPointer(impl_->abs_tol);
  for (int i = 0; i < dimension_; ++i) {
    y[i] = y0[i];
    atol[i] = i < static_cast<int>(options.abs_tol.size()) ? options.abs_tol[i] : 1e-12;
  }
  if (!is_cvode(method_)) {
    if (!impl_->initialised) {
      impl_->cvode = ERKStepCreate(Impl::rhs_trampoline, t0, impl_->y, impl_->context);
      if (!impl_->cvode) throw NumericalError("ERKStepCreate failed");
      void* mem = impl_->cvode;
      check(ERKStepSetUserData(mem, impl_.get()), "ERKStepSetUserData", "");
      check(ERKStepSetErrHandlerFn(mem, Impl::error_handler, impl_.get()), "ERKStepSetErrHandlerFn",
            "");
      check(ERKStepSetTableNum(mem, method_ == OdeMethod::arkode_erk ? ARKODE_VERNER_8_5_6
                                                                     : ARKODE_DORMAND_PRINCE_7_4_5),
            "ERKStepSetTableNum", "");
      // Up to 20 error test failures per step (ARKODE's default: 7, each cutting the step by
      // at most 0.3): where the cap's face force law has a jump inside a step (a static
      // strength so large that the face crushes the cap at a vanishing face speed,
      // RobustnessSweep) the step must shrink by more than 0.3^7 to pass it; CVODE passes it
      // by dropping its order. ERKStepReInit keeps the options set here.
      check(ERKStepSetMaxErrTestFails(mem, 20), "ERKStepSetMaxErrTestFails", "");
      if (root_count_ > 0)
        check(ERKStepRootInit(mem, root_count_, Impl::root_trampoline), "ERKStepRootInit", "");
      impl_->initialised = true;
    } else {
      check(ERKStepReInit(impl_->cvode, Impl::rhs_trampoline, t0, impl_->y), "ERKStepReInit",
            impl_->last_error);
    }
    void* mem = impl_->cvode;
    check(ERKStepSVtolerances(mem, options.rel_tol, impl_->abs_tol), "ERKStepSVtolerances", "");
    check(ERKStepSetMaxNumSteps(mem, options.max_steps), "ERKStepSetMaxNumSteps", "");
    check(ERKStepSetMaxStep(mem, options.max_step), "ERKStepSetMaxStep", "");
    check(ERKStepSetInitStep(mem, options.initial_step), "ERKStepSetInitStep", "");
    impl_->last_error.clear();
    return;
  }
  void* mem = impl_->cvode;
  if (!impl_->initialised) {
    check(CVodeInit(mem, Impl::rhs_trampoline, t0, impl_->y), "CVodeInit", "");
    check(CVodeSetUserData(mem, impl_.get()), "CVodeSetUserData", "");
    check(CVodeSetErrHandlerFn(mem, Impl::error_handler, impl_.get()), "CVodeSetErrHandlerFn", "");
    if (method_ == OdeMethod::cvode_bdf) {
      // Newton's method (CVODE's default) on a dense Jacobian by difference quotients.
      impl_->matrix = SUNDenseMatrix(dimension_, dimension_, impl_->context);
      impl_->linear = SUNLinSol_Dense(impl_->y, impl_->matrix, impl_->context);
      if (!impl_->matrix || !impl_->linear) throw NumericalError("CVODE: out of memory");
      check(CVodeSetLinearSolver(mem, impl_->linear, impl_->matrix), "CVodeSetLinearSolver", "");
    } else {
      impl_->nonlinear = SUNNonlinSol_FixedPoint(impl_->y, 0, impl_->context);
      check(CVodeSetNonlinearSolver(mem, impl_->nonlinear), "CVodeSetNonlinearSolver", "");
    }
    if (root_count_ > 0)
      check(CVodeRootInit(mem, root_count_, Impl::root_trampoline), "CVodeRootInit", "");
    impl_->initialised = true;
  } else {
    check(CVodeReInit(mem, t0, impl_->y), "CVodeReInit", impl_->last_error);
  }
  check(CVodeSVtolerances(mem, options.rel_tol, impl_->abs_tol), "CVodeSVtolerances", "");
  if (options.max_order > 0) check(CVodeSetMaxOrd(mem, options.max_order), "CVodeSetMaxOrd", "");
  check(CVodeSetMaxNumSteps(mem, options.max_steps), "CVodeSetMaxNumSteps", "");
  check(CVodeSetMaxStep(mem, options.max_step), "CVodeSetMaxStep", "");
  check(CVodeSetInitStep(mem, options.initial_step), "CVodeSetInitStep", "");
  impl_->last_error.clear();
}

namespace {
// One internal step of the integrator towards t_out, not past it.
OdeStep evolve(OdeMethod method, void* mem, N_Vector y, double t_out, std::vector<int>& root_info,
               const std::string& last_error) {
  double t = 0;
  int flag = 0;
  bool root = false, tstop = false;
  if (is_cvode(method)) {
    check(CVodeSetStopTime(mem, t_out), "CVodeSetStopTime", "");
    flag = CVode(mem, t_out, y, &t, CV_ONE_STEP);
    check(flag, "CVode", last_error);
    root = flag == CV_ROOT_RETURN;
    tstop = flag == CV_TSTOP_RETURN;
    if (root) CVodeGetRootInfo(mem, root_info.data());
  } else {
    check(ERKStepSetStopTime(mem, t_out), "ERKStepSetStopTime", "");
    flag = ERKStepEvolve(mem, t_out, y, &t, ARK_ONE_STEP);
    check(flag, "ERKStepEvolve", last_error);
    root = flag == ARK_ROOT_RETURN;
    tstop = flag == ARK_TSTOP_RETURN;
    if (root) ERKStepGetRootInfo(mem, root_info.data());
  }
  OdeStep result;
  result.t = t;
  result.stop_time_reached = tstop;
  result.root_found = root;
  if (root) result.root_direction = root_info;
  return result;
}
}  // namespace

OdeStep OdeSolver::step(double t_stop) {
  return evolve(method_, impl_->cvode, impl_->y, t_stop, impl_->root_info, impl_->last_error);
}

const double* OdeSolver::state() const {
  return N_VGetArrayPointer(impl_->y);
}

void OdeSolver::interpolate(double t, double* y) const {
  if (is_cvode(method_))
    check(CVodeGetDky(impl_->cvode, t, 0, impl_->work), "CVodeGetDky", impl_->last_error);
  else
    check(ERKStepGetDky(impl_->cvode, t, 0, impl_->work), "ERKStepGetDky", impl_->last_error);
  const double* w = N_VGetArrayPointer(impl_->work);
  for (int i = 0; i < dimension_; ++i) y[i] = w[i];
}

double OdeSolver::last_step() const {
  double h = 0;
  if (is_cvode(method_))
    CVodeGetLastStep(impl_->cvode, &h);
  else
    ERKStepGetLastStep(impl_->cvode, &h);
  return h;
}

}  // namespace soilpen::detail
