#include "ode.hpp"

#include <arkode/arkode_erkstep.h>
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <cmath>
#include <string>

#include "soilpen/io.hpp"

namespace soilpen::detail {

struct OdeSolver::Impl {
  SUNContext context = nullptr;
  void* cvode = nullptr;
  N_Vector y = nullptr;
  N_Vector abs_tol = nullptr;
  N_Vector work = nullptr;
  SUNNonlinearSolver nonlinear = nullptr;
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
void check(int flag, const char* what, const std::string& detail) {
  if (flag < 0)
    throw NumericalError(std::string(what) + " failed (flag " + std::to_string(flag) + ")" +
                         (detail.empty() ? "" : ": " + detail));
}
}  // namespace

OdeSolver::OdeSolver(int dimension, int root_count, OdeMethod method)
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
  impl_->abs_tol = N_VNew_Serial(dimension, impl_->context);
  impl_->work = N_VNew_Serial(dimension, impl_->context);
  if (method_ == OdeMethod::cvode_adams) impl_->cvode = CVodeCreate(CV_ADAMS, impl_->context);
  if (!impl_->y || !impl_->abs_tol || !impl_->work ||
      (method_ == OdeMethod::cvode_adams && !impl_->cvode))
    throw NumericalError("CVODE: out of memory");
  impl_->root_info.assign(static_cast<std::size_t>(root_count), 0);
}

OdeSolver::~OdeSolver() {
  if (impl_->cvode) {
    if (method_ == OdeMethod::cvode_adams)
      CVodeFree(&impl_->cvode);
    else
      ERKStepFree(&impl_->cvode);
  }
  if (impl_->nonlinear) SUNNonlinSolFree(impl_->nonlinear);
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
  if (method_ == OdeMethod::arkode_erk) {
    if (!impl_->initialised) {
      impl_->cvode = ERKStepCreate(Impl::rhs_trampoline, t0, impl_->y, impl_->context);
      if (!impl_->cvode) throw NumericalError("ERKStepCreate failed");
      void* mem = impl_->cvode;
      check(ERKStepSetUserData(mem, impl_.get()), "ERKStepSetUserData", "");
      check(ERKStepSetErrHandlerFn(mem, Impl::error_handler, impl_.get()), "ERKStepSetErrHandlerFn",
            "");
      check(ERKStepSetTableNum(mem, ARKODE_VERNER_8_5_6), "ERKStepSetTableNum", "");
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
    impl_->nonlinear = SUNNonlinSol_FixedPoint(impl_->y, 0, impl_->context);
    check(CVodeSetNonlinearSolver(mem, impl_->nonlinear), "CVodeSetNonlinearSolver", "");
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
  if (method == OdeMethod::cvode_adams) {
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
  if (method_ == OdeMethod::cvode_adams)
    check(CVodeGetDky(impl_->cvode, t, 0, impl_->work), "CVodeGetDky", impl_->last_error);
  else
    check(ERKStepGetDky(impl_->cvode, t, 0, impl_->work), "ERKStepGetDky", impl_->last_error);
  const double* w = N_VGetArrayPointer(impl_->work);
  for (int i = 0; i < dimension_; ++i) y[i] = w[i];
}

double OdeSolver::last_step() const {
  double h = 0;
  if (method_ == OdeMethod::cvode_adams)
    CVodeGetLastStep(impl_->cvode, &h);
  else
    ERKStepGetLastStep(impl_->cvode, &h);
  return h;
}

}  // namespace soilpen::detail
