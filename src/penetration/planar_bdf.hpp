// Private to the planar model: CVODE's BDF integrator behind the interface of
// detail::OdeSolver.
#pragma once

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include "numerics/ode.hpp"
#include "soilpen/errors.hpp"

namespace soilpen::planar_detail {

// CVODE's BDF method with a dense Newton solver (difference-quotient Jacobian), owned by
// RAII, with the interface of detail::OdeSolver (which offers only non-stiff methods). For
// soils with static strength: the body's lateral static resistance, ramped in over
// static_onset_speed_mps, is a stiff damping (time constant m v_e / (2 a R L), ~3 us for
// R = 0.6 MPa, v_e = 0.01 m/s), which limits the explicit Adams step.
class BdfSolver {
 public:
  BdfSolver(int dimension, int root_count) : dimension_(dimension), root_count_(root_count) {
    check(SUNContext_Create(nullptr, &context_), "SUNContext_Create");
    y_ = N_VNew_Serial(dimension, context_);
    abs_tol_ = N_VNew_Serial(dimension, context_);
    work_ = N_VNew_Serial(dimension, context_);
    mem_ = CVodeCreate(CV_BDF, context_);
    if (y_ && mem_) matrix_ = SUNDenseMatrix(dimension, dimension, context_);
    if (matrix_) solver_ = SUNLinSol_Dense(y_, matrix_, context_);
    if (!y_ || !abs_tol_ || !work_ || !mem_ || !matrix_ || !solver_) {
      release();
      throw NumericalError("CVODE BDF: out of memory");
    }
    root_info_.assign(static_cast<std::size_t>(root_count), 0);
  }
  ~BdfSolver() { release(); }
  BdfSolver(const BdfSolver&) = delete;
  BdfSolver& operator=(const BdfSolver&) = delete;

  void reset(double t0, const double* y0, detail::OdeRhs rhs, detail::OdeRoots roots,
             const detail::OdeOptions& options) {
    rhs_ = std::move(rhs);
    roots_ = std::move(roots);
    double* y = N_VGetArrayPointer(y_);
    double* atol = N_VGetArrayPointer(abs_tol_);
    for (int i = 0; i < dimension_; ++i) {
      y[i] = y0[i];
      atol[i] = i < static_cast<int>(options.abs_tol.size())
                    ? options.abs_tol[static_cast<std::size_t>(i)]
                    : 1e-12;
    }
    if (!initialised_) {
      check(CVodeInit(mem_, rhs_trampoline, t0, y_), "CVodeInit");
      check(CVodeSetUserData(mem_, this), "CVodeSetUserData");
      check(CVodeSetErrHandlerFn(mem_, error_handler, this), "CVodeSetErrHandlerFn");
      check(CVodeSetLinearSolver(mem_, solver_, matrix_), "CVodeSetLinearSolver");
      if (root_count_ > 0)
        check(CVodeRootInit(mem_, root_count_, root_trampoline), "CVodeRootInit");
      initialised_ = true;
    } else {
      check(CVodeReInit(mem_, t0, y_), "CVodeReInit");
    }
    check(CVodeSVtolerances(mem_, options.rel_tol, abs_tol_), "CVodeSVtolerances");
    check(CVodeSetMaxNumSteps(mem_, options.max_steps), "CVodeSetMaxNumSteps");
    check(CVodeSetInitStep(mem_, options.initial_step), "CVodeSetInitStep");
    last_error_.clear();
  }
  detail::OdeStep step(double t_stop) {
    check(CVodeSetStopTime(mem_, t_stop), "CVodeSetStopTime");
    double t = 0;
    const int flag = CVode(mem_, t_stop, y_, &t, CV_ONE_STEP);
    check(flag, "CVode");
    detail::OdeStep out;
    out.t = t;
    out.stop_time_reached = flag == CV_TSTOP_RETURN;
    out.root_found = flag == CV_ROOT_RETURN;
    if (out.root_found) {
      CVodeGetRootInfo(mem_, root_info_.data());
      out.root_direction = root_info_;
    }
    return out;
  }
  const double* state() const { return N_VGetArrayPointer(y_); }
  void interpolate(double t, double* y) const {
    check(CVodeGetDky(mem_, t, 0, work_), "CVodeGetDky");
    const double* w = N_VGetArrayPointer(work_);
    std::copy(w, w + dimension_, y);
  }
  double last_step() const {
    double h = 0;
    CVodeGetLastStep(mem_, &h);
    return h;
  }

 private:
  int dimension_, root_count_;
  SUNContext context_ = nullptr;
  N_Vector y_ = nullptr, abs_tol_ = nullptr, work_ = nullptr;
  void* mem_ = nullptr;
  SUNMatrix matrix_ = nullptr;
  SUNLinearSolver solver_ = nullptr;
  bool initialised_ = false;
  detail::OdeRhs rhs_;
  detail::OdeRoots roots_;
  std::vector<int> root_info_;
  std::string last_error_;

  void check(int flag, const char* what) const {
    if (flag < 0)
      throw NumericalError(std::string(what) + " failed (flag " + std::to_string(flag) + ")" +
                           (last_error_.empty() ? "" : ": " + last_error_));
  }
  void release() {
    if (mem_) CVodeFree(&mem_);
    if (solver_) SUNLinSolFree(solver_);
    if (matrix_) SUNMatDestroy(matrix_);
    for (N_Vector* v : {&y_, &abs_tol_, &work_})
      if (*v) N_VDestroy(*v);
    if (context_) SUNContext_Free(&context_);
  }
  static int rhs_trampoline(double t, N_Vector y, N_Vector ydot, void* user) {
    auto* self = static_cast<BdfSolver*>(user);
    return self->rhs_(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
  }
  static int root_trampoline(double t, N_Vector y, double* g, void* user) {
    static_cast<BdfSolver*>(user)->roots_(t, N_VGetArrayPointer(y), g);
    return 0;
  }
  static void error_handler(int code, const char* module, const char* function, char* msg,
                            void* user) {
    static_cast<BdfSolver*>(user)->last_error_ =
        std::string(module) + "::" + function + " (" + std::to_string(code) + "): " + msg;
  }
};

}  // namespace soilpen::planar_detail
