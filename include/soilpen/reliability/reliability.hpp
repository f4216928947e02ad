// Reliability methods for a limit state g(u) of a standard-normal vector u (failure: g < 0),
// and the combination of a prediction with field test evidence.
//
// Every method evaluates g through an Evaluator: a batch of points, each a deterministic
// function of its index (Philox counter = index, uncertainty.hpp), comes back in index
// order, and every reduction runs sequentially over that order. So the answer is the same
// bit for bit for any number of threads or MPI ranks, and a run resumed from a checkpoint
// (which stores the running tallies at a batch boundary) ends where an uninterrupted one
// does.
//
// Solver failures: a point whose evaluation throws NumericalError is never dropped. It is
// listed (index, u, message) and counted as a failure of the limit state (g = -inf: no
// initiation), the conservative reading; FORM and Sobol cannot use such a point and throw.
//
// Methods (u-space; P_f = P(g(U) < 0)):
//  - crude Monte Carlo: P = k/N, Clopper-Pearson two-sided interval (exact binomial),
//    CoV = sqrt((1 - P)/(N P)); stops at the sample limit or when CoV <= target.
//  - FORM: improved HL-RF (Zhang & Der Kiureghian 1995: HL-RF direction, Armijo step on the
//    merit 1/2 |u|^2 + c |g|), central finite-difference gradients; beta = sign(g(0)) |u*|,
//    P = Phi(-beta), importance factors alpha = -grad g/|grad g| at u* (alpha_i^2 sum to 1).
//  - importance sampling: density phi(u - u*) centred at the design point, weight
//    w = phi(u)/phi(u - u*) = exp(|u*|^2/2 - u.u*); P = mean(1[g<0] w), CoV from the sample
//    variance, normal 95 % interval.
//  - subset simulation (Au & Beck 2001, Prob. Eng. Mech. 16:263): levels of conditional
//    probability p0, modified Metropolis (component-wise uniform proposal of half-width
//    `proposal_width`), CoV from their eq. (29) with the chain correlation factor gamma,
//    summed over levels (uncorrelated levels); interval lognormal at 95 %.
//  - Sobol indices of g (Saltelli 2010, Comput. Phys. Commun. 181:259: first order by his
//    eq. (b), total by Jansen's estimator), N (d + 2) evaluations; standard errors from the
//    sample variance of the summands (variance of the denominator neglected).
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace soilpen {

namespace detail {
class WorkerPool;  // src/numerics/worker_pool.hpp
}

/// g(u); failure when g < 0. May throw NumericalError (a solver failure).
using LimitStateFunction = std::function<double(std::span<const double>)>;

/// A point whose evaluation failed: its index in the method's stream (subset simulation:
/// level 0 the sample index, chain moves (level + 1) << 40 | chain << 8 | step), where it
/// was, why.
struct SolverFailure {
  std::uint64_t index = 0;
  std::vector<double> u;
  std::string message;
};

/// One evaluated point: g, or the failure message (g = -inf then).
struct Evaluation {
  double g = 0;
  std::string error;  ///< empty when it succeeded
  bool ok() const { return error.empty(); }
};

/// Fills u (size d) with point number i of a batch.
using PointFunction = std::function<void(std::uint64_t i, std::span<double> u)>;

/// Evaluates batches of points; results in index order whatever the split.
class Evaluator {
 public:
  virtual ~Evaluator() = default;
  virtual std::vector<Evaluation> evaluate(std::uint64_t count, int dimension,
                                           const PointFunction& point,
                                           const LimitStateFunction& g) const = 0;
  /// Processes x threads taking part (for reports).
  virtual int threads() const = 0;
  virtual int ranks() const { return 1; }
  /// True on the process that prints and writes files (rank 0).
  virtual bool is_root() const { return true; }
};

/// Threads of this process: threads - 1 workers that live as long as the evaluator, and the
/// calling thread. They take the points of a batch in chunks from a shared counter (8 at a
/// time, fewer towards the end of the batch so that no thread is left idle for long); each
/// result lands at its own index, so the split does not change what is computed. One
/// evaluate() at a time on one evaluator (a concurrent call waits).
class ThreadEvaluator : public Evaluator {
 public:
  explicit ThreadEvaluator(int threads = 1);
  ~ThreadEvaluator() override;
  ThreadEvaluator(const ThreadEvaluator&) = delete;
  ThreadEvaluator& operator=(const ThreadEvaluator&) = delete;
  std::vector<Evaluation> evaluate(std::uint64_t count, int dimension, const PointFunction& point,
                                   const LimitStateFunction& g) const override;
  int threads() const override { return threads_; }

 private:
  int threads_;
  std::unique_ptr<detail::WorkerPool> pool_;
};

/// An evaluator that splits each batch over the MPI ranks (contiguous index ranges), threads
/// inside each rank, and gathers every result on every rank. Only in a build with
/// -DSOILPEN_WITH_MPI=ON; elsewhere it throws std::invalid_argument. MPI must have been
/// initialised (MpiSession).
std::unique_ptr<Evaluator> make_mpi_evaluator(int threads);
bool mpi_available();

/// MPI_Init/MPI_Finalize for the lifetime of the object (no-op without MPI).
class MpiSession {
 public:
  MpiSession(int* argc, char*** argv);
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  int rank() const { return rank_; }
  int size() const { return size_; }

 private:
  int rank_ = 0, size_ = 1;
  bool active_ = false;
};

/// Called after every batch: samples done so far and the running estimate.
using ProgressFunction =
    std::function<void(std::uint64_t done, std::uint64_t total, double estimate)>;

// ---- crude Monte Carlo -----------------------------------------------------------------

struct MonteCarloOptions {
  std::uint64_t seed = 1;
  std::uint64_t max_samples = 100000;
  double target_cov = 0;       ///< stop when CoV <= target (checked per batch); 0: none
  std::uint64_t batch = 2048;  ///< samples per batch (stopping rule and checkpoints)
  double confidence = 0.95;    ///< of the two-sided interval
  /// Throws std::invalid_argument naming the first wrong field, what it expects, its value.
  void validate() const;
  bool valid() const;  ///< validate() without the reason
};

/// The running tallies (a checkpoint).
struct MonteCarloState {
  std::uint64_t samples = 0;
  std::uint64_t failures = 0;  ///< g < 0, solver failures included
  std::vector<SolverFailure> solver_failures;
};

struct MonteCarloResult {
  MonteCarloState state;
  double p_failure = 0;
  double ci_low = 0, ci_high = 0;
  double cov = std::numeric_limits<double>::infinity();  ///< inf while no failure is seen
  bool reached_target_cov = false;
  std::uint64_t model_calls = 0;  ///< in this run (not counting a resumed part)
};

/// Philox stream 0: sample i is normals(i). `on_batch` sees the state after each batch (for
/// checkpoints); `resume` continues from a saved state.
MonteCarloResult crude_monte_carlo(int dimension, const LimitStateFunction& g,
                                   const Evaluator& evaluator, const MonteCarloOptions& options,
                                   const MonteCarloState* resume = nullptr,
                                   const std::function<void(const MonteCarloState&)>& on_batch = {},
                                   const ProgressFunction& progress = {});

/// Clopper-Pearson two-sided interval of a binomial proportion k/n.
void clopper_pearson(std::uint64_t k, std::uint64_t n, double confidence, double& low,
                     double& high);

// ---- FORM ------------------------------------------------------------------------------

struct FormOptions {
  double gradient_step = 1e-2;  ///< central-difference step in u
  int max_iterations = 100;
  double tolerance_u = 1e-6;  ///< |u_k+1 - u_k| for convergence
  double tolerance_g = 1e-6;  ///< |g(u*)| / |g(0)|
  /// Throws std::invalid_argument naming the first wrong field, what it expects, its value.
  void validate() const;
  bool valid() const;  ///< validate() without the reason
};

struct FormResult {
  double beta = 0;
  double p_failure = 0;              ///< Phi(-beta)
  std::vector<double> design_point;  ///< u*
  std::vector<double> alpha;         ///< importance: -grad g/|grad g| at u*
  double g_at_origin = 0;
  double g_at_design_point = 0;
  int iterations = 0;
  bool converged = false;
  std::uint64_t model_calls = 0;
};

/// Throws NumericalError when g cannot be evaluated at a point FORM needs, or the gradient
/// vanishes.
FormResult form(int dimension, const LimitStateFunction& g, const Evaluator& evaluator,
                const FormOptions& options = {});

/// A check of FORM's premise that g is smooth and that u* is the nearest failure point: g is
/// probed along rays from the origin (to u*, and both ways along every axis) at
/// `points_per_ray` radii up to |beta| (at least 3). Where the second difference of g is
/// largest, the probe is refined `levels` times (`refine_points` sub-steps over the two
/// steps about it, step / (refine_points / 2)). For smooth g the largest second difference
/// falls like step^2 (by (refine_points/2)^2 = 64 per level), for a kink (slope jump) like
/// step (8), for a jump not at all (1): a ray is non-smooth when it falls by less than
/// `smooth_ratio` at every level while staying above the noise floor
/// `floor` (|g(0)| + range of g on the ray). Independent of form(): it does not change FORM's
/// numbers, and its model calls are its own.
struct FormCheckOptions {
  int points_per_ray = 8;
  int refine_points = 16;  ///< even, >= 4
  int levels = 2;
  double smooth_ratio = 20;  ///< between the kink's 8 and the smooth 64 of the defaults
  double floor = 1e-4;
  /// Throws std::invalid_argument naming the first wrong field, what it expects, its value.
  void validate() const;
  bool valid() const;  ///< validate() without the reason
};

struct FormCheckFinding {
  enum class Kind { slope_jump, nearer_failure, solver_failure };
  Kind kind = Kind::slope_jump;
  int axis = -1;      ///< -1: the ray to the design point
  int sign = 1;       ///< direction along the axis
  double radius = 0;  ///< |u| where it was found
  double g = 0;       ///< g there (slope_jump: at the refined stencil's centre)
  /// slope_jump: the largest second difference at the finest level and the factor by which
  /// it fell over the last refinement.
  double second_difference = 0, fall_ratio = 0;
  std::string message;  ///< solver_failure: the solver's message
};

struct FormCheck {
  std::vector<FormCheckFinding> findings;
  std::uint64_t model_calls = 0;
  bool smooth() const { return findings.empty(); }
};

/// Probes g about a FORM result (see FormCheckOptions). A probe whose solve fails is a
/// finding (solver_failure), not an exception.
FormCheck check_form(int dimension, const LimitStateFunction& g, const Evaluator& evaluator,
                     const FormResult& result, const FormCheckOptions& options = {});

/// A search for the nearest failure point beyond HL-RF's reach. HL-RF follows the gradient
/// from the median and converges to a *local* design point; where g has kinks (the cap's
/// limit state: a zone's crush starting or stopping) a failure region nearer to the origin
/// can lie behind a kink that the gradient at the median does not see (README, 45 m/s).
/// The search, in the spirit of directional simulation (Bjerager 1988, J. Eng. Mech.
/// 114:1285) used for optimisation rather than integration:
///  1. scan: unit directions -- the ray to the local u*, +-e_k, and
///     `directions_per_dimension` x d uniform on the sphere (normalised Philox normals,
///     stream 6, key `seed`) -- are probed at `radii` equal radii up to r_max =
///     min(|beta_local|, max_radius) (max_radius when HL-RF did not converge); the scan stops
///     at the first radius where some direction fails (g < 0);
///  2. bracket: each failing direction's radius is bisected `bisections` times between the
///     last safe radius and the failing one;
///  3. polish: from the nearest bracketed failure point, NLopt's COBYLA (derivative-free, so
///     indifferent to kinks) minimises |u|^2/2 subject to g(u) <= 0, budget
///     `polish_evaluations_per_dimension` x d; the nearest point with g <= 0 it evaluates is
///     kept.
/// When a failure point nearer than |beta_local| - `move_tolerance` is found the result is
/// that point: beta = |u*|, P = Phi(-beta), alpha = u*/beta (the direction to it: at a kink
/// the gradient is not defined; at a smooth design point the two agree). Otherwise the
/// local result is returned unchanged. No search when g(0) <= 0 (the median already fails).
/// Every batch goes through the Evaluator in index order: bit-identical for any number of
/// threads or ranks. A probe whose solve fails is listed and its direction dropped (the
/// polish stops at such a point, keeping its best): it is not taken as a failure point.
/// A search, not a proof: a failure region no direction meets before r_max is missed.
struct DesignPointSearchOptions {
  std::uint64_t seed = 1;
  int directions_per_dimension = 20;
  int radii = 16;
  int bisections = 12;
  int polish_evaluations_per_dimension = 40;
  double polish_tolerance_u = 1e-5;  ///< COBYLA's absolute tolerance on u
  double move_tolerance = 1e-3;      ///< in u
  double max_radius = 8;
  /// Throws std::invalid_argument naming the first wrong field, what it expects, its value.
  void validate() const;
  bool valid() const;  ///< validate() without the reason
};

struct DesignPointSearch {
  FormResult result;  ///< the nearest failure point found, or the local result unchanged
  bool moved = false;
  int directions = 0;
  int failing_directions = 0;       ///< directions failing at the first failing scan radius
  double first_failing_radius = 0;  ///< that radius (0: no direction failed)
  double scan_radius = 0;           ///< r_max
  std::string polish_status;        ///< NLopt's result, empty when no polish ran
  std::uint64_t model_calls = 0;
  std::vector<SolverFailure> solver_failures;
};

/// See DesignPointSearchOptions. Throws std::invalid_argument for invalid options or a
/// `local` of another dimension.
DesignPointSearch search_design_point(int dimension, const LimitStateFunction& g,
                                      const Evaluator& evaluator, const FormResult& local,
                                      const DesignPointSearchOptions& options = {});

// ---- importance sampling ---------------------------------------------------------------

struct ImportanceOptions {
  std::uint64_t seed = 1;
  std::uint64_t max_samples = 10000;
  double target_cov = 0;
  std::uint64_t batch = 1024;
  /// Throws std::invalid_argument naming the first wrong field, what it expects, its value.
  void validate() const;
  bool valid() const;  ///< validate() without the reason
};

struct ImportanceState {
  std::uint64_t samples = 0;
  std::uint64_t hits = 0;  ///< points in the failure domain
  double sum_w = 0, sum_w2 = 0;
  std::vector<SolverFailure> solver_failures;
};

struct ImportanceResult {
  ImportanceState state;
  double p_failure = 0;
  double cov = std::numeric_limits<double>::infinity();
  double ci_low = 0, ci_high = 0;  ///< normal approximation at 95 %
  bool reached_target_cov = false;
  std::uint64_t model_calls = 0;
};

/// Philox stream 1, centred at `centre` (FORM's u*).
ImportanceResult importance_sampling(
    int dimension, const LimitStateFunction& g, const Evaluator& evaluator,
    std::span<const double> centre, const ImportanceOptions& options,
    const ImportanceState* resume = nullptr,
    const std::function<void(const ImportanceState&)>& on_batch = {},
    const ProgressFunction& progress = {});

// ---- subset simulation -----------------------------------------------------------------

struct SubsetOptions {
  std::uint64_t seed = 1;
  std::uint64_t samples_per_level = 2000;
  double p0 = 0.1;  ///< conditional probability of a level; N p0 and 1/p0 integers
  int max_levels = 30;
  double proposal_width = 1.0;  ///< half-width of the uniform component proposal
  /// Throws std::invalid_argument naming the first wrong field, what it expects, its value.
  void validate() const;
  bool valid() const;  ///< validate() without the reason
};

struct SubsetLevel {
  double threshold = 0;  ///< b_j (0 for the last)
  double conditional_probability = 0;
  double cov = 0;              ///< of this level's estimate
  double acceptance_rate = 0;  ///< of the Markov chains that generated the level (0: MC)
};

struct SubsetResult {
  double p_failure = 0;
  double cov = 0;
  double ci_low = 0, ci_high = 0;
  std::vector<SubsetLevel> levels;
  std::vector<SolverFailure> solver_failures;
  std::uint64_t model_calls = 0;
  bool reached_failure_domain = true;  ///< false: stopped at max_levels
};

/// Philox streams 2 (level 0) and 3 (chains: counter = step, level, chain).
SubsetResult subset_simulation(int dimension, const LimitStateFunction& g,
                               const Evaluator& evaluator, const SubsetOptions& options,
                               const ProgressFunction& progress = {});

// ---- Sobol indices ---------------------------------------------------------------------

struct SobolOptions {
  std::uint64_t seed = 1;
  std::uint64_t samples = 1000;  ///< N: N (d + 2) evaluations
  /// Throws std::invalid_argument naming the first wrong field, what it expects, its value.
  void validate() const;
  bool valid() const;  ///< validate() without the reason
};

struct SobolResult {
  std::vector<double> first, total;        ///< S_i, S_Ti
  std::vector<double> first_se, total_se;  ///< standard errors
  double mean = 0, variance = 0;
  std::uint64_t model_calls = 0;
};

/// Philox streams 4 (matrix A) and 5 (matrix B). Throws NumericalError on a solver failure
/// (naming the point), since a missing value would bias every index.
SobolResult sobol_indices(int dimension, const LimitStateFunction& g, const Evaluator& evaluator,
                          const SobolOptions& options, const ProgressFunction& progress = {});

// ---- test evidence ---------------------------------------------------------------------

struct EvidenceOptions {
  std::uint64_t successes = 0;
  std::uint64_t trials = 0;
  double confidence = 0.95;
  /// n0: the model enters as n0 pseudo-trials on a uniform prior,
  /// Beta(1 + n0 R_model, 1 + n0 (1 - R_model)); 0 gives the uniform prior.
  double prior_weight = 10;
  /// Throws std::invalid_argument naming the first wrong field, what it expects, its value.
  void validate() const;
  bool valid() const;  ///< validate() without the reason
};

struct EvidenceResult {
  std::uint64_t successes = 0, trials = 0;
  double confidence = 0.95;
  /// One-sided Clopper-Pearson lower bound on reliability from the tests alone.
  double reliability_lower_bound = 0;
  double prior_a = 1, prior_b = 1;
  double posterior_a = 1, posterior_b = 1;
  double posterior_mean = 0;
  double posterior_lower_bound = 0;  ///< the (1 - confidence) quantile of the posterior
  /// P(at most the observed failures in n trials | the model's P_f) (binomial); for 0
  /// failures (1 - P_f)^n.
  double record_probability = 0;
  bool contradicts_model = false;  ///< record_probability < 1 - confidence
};

/// Throws std::invalid_argument for successes > trials, trials = 0, or a probability outside
/// [0, 1].
EvidenceResult combine_evidence(double model_p_failure, const EvidenceOptions& options);

}  // namespace soilpen
