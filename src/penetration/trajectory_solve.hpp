// Private to the 1-D trajectory: one solve of PenetrationModel::solve (trajectory.hpp) as an
// object, its parts in trajectory_rhs.cpp (right-hand side and events of the ODE),
// trajectory_events.cpp (the integration loop and its events), trajectory_series.cpp (the
// rigid entry by Taylor series), tail.cpp (the closed-form tail) and sampling.cpp (the fixed-rate
// samples, the CFC filter and the result).
#pragma once

#include <optional>
#include <vector>

#include "numerics/dormand_prince.hpp"
#include "numerics/ode.hpp"
#include "penetration/depth_strength.hpp"
#include "penetration/sample_bound.hpp"
#include "soilpen/body/cap.hpp"
#include "soilpen/penetration/trajectory.hpp"

namespace soilpen::trajectory_detail {

// State: tip path z, body speed v, soil work W; with a cap also crush delta, cap energy E;
// with an inertial face (CapSpec::face_mass_kg > 0) also the face's speed u.
enum { kPath = 0, kSpeed = 1, kWork = 2, kCrush = 3, kCapEnergy = 4, kFaceSpeed = 5 };
constexpr int kMaxState = 6;

// The cap coupled to the nose (cap.hpp): the face is a flat disc at the tip; the body's nose
// starts at the station where its radius is the face radius, (stroke - delta) behind the face.
struct CapCoupling {
  CapCrushLaw law;
  double face_area;
  double face_station;    // nose station behind the cap
  double body_disc_area;  // annulus of a flat tip not covered by the face
  double stroke;
  double stud_travel;              // crush at which the stud reaches the capsule
  double face_station_moments[3];  // load moments G_k at face_station (fixed)
  double face_mass;                // m_f (0: the massless face)
  double body_mass;                // M_b = M - m_f behind the crushing wall
  double reduced_mass;             // m_f M_b / M (the bottoming-out impact)
  // Inertial face: the crush rate below which the face sticks, and the wall's load there,
  // which starts the crush (trajectory_rhs.cpp, roots()).
  static constexpr double stick_rate = 1e-4;  // m/s

  CapCoupling(const CapSpec& spec, const NoseGeometry& nose, double mass);
  bool inertial() const { return face_mass > 0; }
};

struct CapForces {
  double crush_rate = 0;
  double face = 0;  // soil force on the face (massless: = what the cap transmits)
  double body = 0;  // soil force on the body's nose
  double wall = 0;  // inertial face: the force the crushing wall carries (R or N)
};

// Massless face: A_f sigma_n(v - v_c) = resistance(zone, v_c) while crushing (v_c > 0).
double crush_rate(const CapCoupling& cap, const ResistanceLaw& soil, int zone, double v,
                  double start = 0);

class TrajectorySolve {
 public:
  /// Validates the conditions and options (std::invalid_argument) and sets up the state.
  TrajectorySolve(const PenetrationModel& model, const ImpactConditions& impact,
                  const TrajectoryOptions& options);
  TrajectoryResult run();

 private:
  // trajectory_rhs.cpp: forces, right-hand side, roots.
  CapForces cap_forces(const double* y) const { return cap_forces(y, crush_guess_); }
  // The same with Newton's first guess for the massless face's crush rate given; rate_slope:
  // also d(v_c)/dv (CapCrushLaw::crush_rate), bypassing the cache.
  CapForces cap_forces(const double* y, double guess, double* rate_slope = nullptr) const;
  double nose_force(double z, double v) const;
  double total_force(const double* y) const;
  // Whether the right-hand side continues the limit v -> 0+ below v = 0 (trajectory_rhs.cpp).
  bool continues_past_rest() const;
  int rhs(const double* y_in, double* dy) const;
  void inertial_rhs(const double* y, double* dy) const;
  void inertial_event(const detail::OdeStep& step);
  void roots(const double* y, double* g) const;
  detail::OdeRhs rhs_function() const;
  detail::OdeRoots roots_function() const;
  detail::OdeSolver& solver() const;
  // The massless cap's own Dormand-Prince integrator (numerics/dormand_prince.hpp) calls the
  // right-hand side and the roots directly, without SUNDIALS' vectors and std::function.
  struct RhsCall {
    const TrajectorySolve* solve;
    int operator()(const double* y, double* dy) const { return solve->rhs(y, dy); }
  };
  struct RootsCall {
    const TrajectorySolve* solve;
    void operator()(const double* y, double* g) const { solve->roots(y, g); }
  };
  using CapStepper = detail::DormandPrince<kMaxState, 8, RhsCall, RootsCall>;
  // SUNDIALS' integrators behind the same interface as CapStepper, for the loop.
  struct SundialsStepper {
    detail::OdeSolver& solver;
    const TrajectorySolve& solve;
    void reset(double t0, const double* y0, const detail::OdeOptions& options) {
      solver.reset(t0, y0, solve.rhs_function(), solve.roots_function(), options);
    }
    detail::OdeStep step(double t_stop) { return solver.step(t_stop); }
    const double* state() const { return solver.state(); }
    void interpolate(double t, double* y) const { solver.interpolate(t, y); }
    double last_step() const { return solver.last_step(); }
  };
  // Whether the cap's run takes CapStepper (the default integrator, the massless face).
  bool own_cap_stepper() const {
    return cap_ && !cap_->inertial() && options_.integrator == TrajectoryIntegrator::series;
  }
  // trajectory_events.cpp: the loop, the events, the cap's settling point.
  bool check_cap_settled(const double* y);
  void integrate();
  // The steps of one integrator from its reset on; true: the run ended in the closed-form
  // tail or at the settling point (y_end_ final), false: y_end_ is the integrator's state.
  template <class Stepper>
  bool step_loop(Stepper& stepper, long& steps);
  // An event other than the stop at state y: the cap's bookkeeping, then the settled stop or
  // the closed-form tail (true: the run is over, y_end_ final); false: restart from y_end_
  // with the options restart_options gives.
  bool on_event(const detail::OdeStep& step, const double* y);
  detail::OdeOptions restart_options(double last_step);
  void note_step_end(const double* y);
  // trajectory_series.cpp: the rigid entry by Taylor series in the path.
  enum class EntryEnd { embedded, stopped, unsupported };
  bool series_applies() const;
  EntryEnd series_entry(long& steps);
  void note_series_peak(const double* w, int terms, double H, double s_end);
  // tail.cpp
  bool try_closed_form_tail(double t0, double* y, bool embedded_now, bool uncrushing_now);
  // sampling.cpp: the samples, the filter and the result.
  void reserve_samples();
  void record(double t, const double* y);
  // A rigid-nose sample whose force the caller knows (the series' or the tail's own);
  // inline: the tail takes one per 0.1 ms.
  void record_rigid(double t, double path, double speed, double force) {
    detail::check_sample_bound(t_samples_.size(), options_.max_samples, options_.t_max_s,
                               options_.sample_rate_hz);
    t_samples_.push_back(t);
    path_samples_.push_back(path);
    speed_samples_.push_back(speed);
    force_samples_.push_back(force);
  }
  void note_face_peak(double t, double path, double face);
  // Samples inside (t_, t_end] from the integrator's interpolant.
  template <class Stepper>
  void sample_interpolant(const Stepper& stepper, double t_end) {
    double ys[kMaxState];
    for (double ts = dt_ * static_cast<double>(t_samples_.size()); sampling_ && ts <= t_end;
         ts += dt_) {
      stepper.interpolate(ts, ys);
      record(ts, ys);
      if (cap_) note_face_peak(ts, ys[kPath], face_samples_.back());
    }
  }
  void record_stop_sample();
  void assemble();
  void filter_and_history();

  const ResistanceLaw& law_;
  const NoseGeometry& nose_;
  const ImpactConditions& impact_;
  const TrajectoryOptions& options_;
  double mass_, sin_angle_, drive_, v_stop_, nose_length_;
  std::optional<CapCoupling> cap_;
  int n_;
  std::optional<DepthStaticForce> depth_terms_;
  bool extend_past_rest_;
  bool stop_when_settled_;
  bool sampling_;  // fixed-rate force samples (the CFC filter, the history)

  // Cap mode: the zone being crushed (3: bottomed out), changed only at the zone-end roots,
  // so that the right-hand side is smooth between them (trajectory_rhs.cpp).
  int zone_mode_ = 0;
  // Inertial face: whether the face slides on the crushing wall (v_c = v - u > 0), a mode
  // changed only at the crush start/stop roots and at bottoming out, like zone_mode_.
  bool face_sliding_ = false;
  // Newton's first guess for the crush rate: the rate at the last step end.
  double crush_guess_ = 0;
  // CapStepper's right-hand side starts Newton from the rate of its previous evaluation
  // instead (a stage apart, not a step: 1-2 iterations fewer). Only rhs() sets it, so that
  // the evaluations, and so the integration, do not depend on the samples taken between.
  bool own_stepper_ = false;
  mutable double stage_guess_ = 0;
  // ... extrapolated to the new speed by the rate's slope there (2-3 iterations, not 5-6).
  mutable double stage_speed_ = 0, stage_slope_ = 0;
  // The last crush rate solved, by its arguments (zone, speed, first guess): the same state
  // is evaluated more than once (the integrator's last stage and the step end's forces, the
  // settling check), and the root is a function of these alone, so reusing it is exact.
  struct CrushRateCache {
    int zone = -1;
    double v = 0, guess = 0, rate = 0;
  };
  mutable CrushRateCache crush_cache_;

  TrajectoryResult result_;
  detail::OdeOptions ode_;
  double y0_[kMaxState] = {0, 0, 0, 0, 0, 0};
  double dt_ = 0;
  std::vector<double> t_samples_, path_samples_, speed_samples_, force_samples_;
  std::vector<double> face_samples_, crush_samples_, cap_energy_samples_;
  CapResult cap_result_;
  double peak_ = 0;
  double t_ = 0;
  bool off_grid_stop_sample_ = false;
  double y_end_[kMaxState] = {0, 0, 0, 0, 0, 0};
  StopReason reason_ = StopReason::t_max;
  bool cap_settled_ = false;
  double settled_crush_ = 0, settled_energy_ = 0;
};

}  // namespace soilpen::trajectory_detail
