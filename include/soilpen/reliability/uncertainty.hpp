// Uncertainty: the random inputs of a reliability run (a spec file, data/uncertainty/), their
// distributions, the counter-based random stream, and the map from a standard-normal vector
// to the forward model's limit state g = E_cap - E_threshold.
//
// Distributions map to standard-normal space one input at a time (the inputs are taken as
// independent): x = F^-1(Phi(u)) (Rosenblatt / Nataf without correlation). Quantile
// functions are GSL's gsl_cdf_*_Pinv; the normal and lognormal use the closed forms
// mean + sd u and exp(lambda + zeta u), exact into the far tails.
//
// Random numbers: Random123 Philox4x64-10 (Salmon et al., SC'11), key = (seed, stream),
// counter = (sample index, block of 4 dimensions, level, chain). A sample's numbers depend on
// its index only, so any split of the index range (threads, MPI ranks, a resumed run) draws
// the same numbers. Uniforms take the top 53 bits, (k + 0.5) 2^-53, in (0, 1) exclusive;
// normals are Phi^-1(u) by GSL's gsl_cdf_ugaussian_Pinv (Wichura AS241, 1e-16 relative), no
// std:: distributions (their output differs between standard libraries).
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "soilpen/body/imitator.hpp"
#include "soilpen/penetration/trajectory.hpp"
#include "soilpen/soil/resistance_law.hpp"
#include "soilpen/soil/soil.hpp"

namespace soilpen {

enum class DistributionKind { normal, lognormal, uniform, truncated_normal, weibull };
const char* to_string(DistributionKind kind);

/// One input's distribution. Parameters in the input's own unit (as in the spec file):
///   normal(mean, sd); lognormal(mean, sd) of the variable itself (not of its log);
///   uniform(lower, upper); truncated_normal(mean, sd, lower, upper): the parent normal's
///   mean and sd cut to [lower, upper]; weibull(scale, shape) on x >= 0, F = 1 -
///   exp(-(x/scale)^shape).
struct Distribution {
  DistributionKind kind = DistributionKind::normal;
  double mean = 0, sd = 0;      ///< normal, lognormal, truncated normal (parent)
  double lower = 0, upper = 0;  ///< uniform, truncated normal
  double scale = 0, shape = 0;  ///< weibull
  /// nullptr when the parameters are valid, else what is wrong.
  const char* invalid_reason() const;

  /// x = F^-1(p) for p in (0, 1).
  double quantile(double p) const;
  /// x = F^-1(Phi(u)): the input's value at the standard-normal coordinate u.
  double from_standard_normal(double u) const;
  /// u = Phi^-1(F(x)).
  double to_standard_normal(double x) const;
  double median() const { return from_standard_normal(0.0); }
};

/// The inputs a spec may make random, in the order of the standard-normal vector (a spec's
/// inputs are sorted into this order, whatever the file's order).
enum class InputName {
  impact_velocity_mps,
  impact_angle_deg,
  soil_density_kg_m3,
  law_static_scale,    ///< multiplies the law's R
  law_inertial_scale,  ///< multiplies the law's B
  law_linear_scale,    ///< multiplies the law's C
  friction_soil,       ///< nose/body - soil Coulomb friction
  friction_body_cap,
  cap_yield_stress_MPa,
  zone_thickness_scale,  ///< multiplies all three zone thicknesses (one wall gauge)
  cut_depth_mm,
  energy_threshold_J,
};
inline constexpr int kInputNameCount = 12;
const char* to_string(InputName name);
std::optional<InputName> parse_input_name(const std::string& name);

struct RandomInput {
  InputName name;
  Distribution distribution;
};

/// A reliability spec: the files of the forward model, the nominal impact, the random inputs.
struct UncertaintySpec {
  std::string file;  ///< where it was read from
  std::string name;
  std::filesystem::path soil_file;      ///< resolved (relative to the spec's folder)
  std::filesystem::path imitator_file;  ///< resolved
  ImpactConditions nominal_impact;      ///< used for inputs that are not random
  std::vector<RandomInput> inputs;      ///< in InputName order
  int dimension() const { return static_cast<int>(inputs.size()); }
};

/// Reads a spec (format in data/uncertainty/README.md). Throws InputError naming the file,
/// line and key: unknown input name, unknown distribution, a negative or zero sd, lower >=
/// upper, a missing parameter, an unknown key.
UncertaintySpec read_uncertainty_spec(const std::filesystem::path& path);

/// Philox4x64-10 counter-based generator: key (seed, stream).
class PhiloxStream {
 public:
  PhiloxStream(std::uint64_t seed, std::uint32_t stream) : seed_(seed), stream_(stream) {}
  /// Four uniforms in (0, 1) at counter (index, block, level, chain).
  void uniforms4(std::uint64_t index, std::uint32_t block, std::uint32_t level, std::uint32_t chain,
                 double out[4]) const;
  /// The first out.size() uniforms (dims 0..d-1) of sample `index`.
  void uniforms(std::uint64_t index, std::span<double> out, std::uint32_t level = 0,
                std::uint32_t chain = 0) const;
  /// Standard normals Phi^-1(u) of the same counters.
  void normals(std::uint64_t index, std::span<double> out, std::uint32_t level = 0,
               std::uint32_t chain = 0) const;
  std::uint64_t seed() const { return seed_; }

 private:
  std::uint64_t seed_;
  std::uint32_t stream_;
};

/// Phi^-1(p) (GSL), for p in (0, 1).
double standard_normal_quantile(double p);
/// Phi(u) and Phi(-u) without cancellation (GSL).
double standard_normal_cdf(double u);

/// The physical inputs of one evaluation (every InputName; the non-random at nominal).
struct PhysicalInputs {
  double values[kInputNameCount];
  double& operator[](InputName n) { return values[static_cast<int>(n)]; }
  double operator[](InputName n) const { return values[static_cast<int>(n)]; }
};

/// The forward model behind a spec: g(u) = E_cap(x(u)) - E_threshold(x(u)), with x(u) the
/// physical inputs. The soil law is derived once (cached_soil_law); R and B scale with
/// law_*_scale (R, B, C); the soil density enters the law's inertial term B rho v^2 only (R, B and
/// C stay those derived for the soil file's density). evaluate() is const and thread-safe.
class CapLimitState {
 public:
  /// Reads the soil and imitator the spec names; the imitator must have a [cap] table.
  explicit CapLimitState(const UncertaintySpec& spec, TrajectoryOptions options = {});
  CapLimitState(const UncertaintySpec& spec, const Imitator& imitator, const ResistanceLaw& law,
                TrajectoryOptions options = {});

  int dimension() const { return spec_.dimension(); }
  const UncertaintySpec& spec() const { return spec_; }
  /// Physical inputs at standard-normal point u (size dimension()).
  PhysicalInputs physical(std::span<const double> u) const;
  /// The nominal values (imitator and law as read, the spec's nominal impact).
  const PhysicalInputs& nominal() const { return nominal_; }
  /// g at physical inputs x; throws NumericalError when the solve fails.
  double margin(const PhysicalInputs& x) const;
  double operator()(std::span<const double> u) const { return margin(physical(u)); }
  /// Random inputs as (name, value) pairs of x, for reports.
  std::vector<std::pair<std::string, double>> named(const PhysicalInputs& x) const;

  /// The same limit state about other impact conditions and soil density (a table row):
  /// the spec's scatter of impact velocity, angle and density moved to centre on these
  /// values (x -> x - median + value; a shifted angle is capped at 90 deg), their nominal
  /// values replaced when they are not random.
  CapLimitState recentred(const ImpactConditions& impact, double density_kg_m3) const;

 private:
  UncertaintySpec spec_;
  Imitator imitator_;
  ResistanceLaw law_;
  TrajectoryOptions options_;
  PhysicalInputs nominal_{};
  double velocity_offset_ = 0, angle_offset_ = 0, density_offset_ = 0;
  // Names this limit state's nominal model, which each thread builds once and every sample
  // reuses the nose rings of (with_imitator; src/reliability/uncertainty.cpp thread_model).
  std::uint64_t model_id_ = 0;
};

}  // namespace soilpen
