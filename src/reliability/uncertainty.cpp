#include "soilpen/reliability/uncertainty.hpp"

#include <Random123/philox.h>
#include <fmt/format.h>
#include <gsl/gsl_cdf.h>
#include <toml++/toml.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string_view>

#include "soilpen/errors.hpp"
#include "soilpen/flight/table.hpp"
#include "soilpen/io/toml_nesting.hpp"

namespace soilpen {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------
// Distributions
// ---------------------------------------------------------------------------------------

const char* to_string(DistributionKind kind) {
  switch (kind) {
    case DistributionKind::normal:
      return "normal";
    case DistributionKind::lognormal:
      return "lognormal";
    case DistributionKind::uniform:
      return "uniform";
    case DistributionKind::truncated_normal:
      return "truncated_normal";
    case DistributionKind::weibull:
      return "weibull";
  }
  return "unknown";
}

double standard_normal_quantile(double p) {
  return gsl_cdf_ugaussian_Pinv(p);
}
double standard_normal_cdf(double u) {
  return gsl_cdf_ugaussian_P(u);
}

namespace {

bool finite(double x) {
  return std::isfinite(x);
}

// Lognormal parameters of ln X from the mean m and sd s of X:
// zeta^2 = ln(1 + (s/m)^2), lambda = ln m - zeta^2/2.
void lognormal_parameters(double m, double s, double& lambda, double& zeta) {
  zeta = std::sqrt(std::log1p((s / m) * (s / m)));
  lambda = std::log(m) - 0.5 * zeta * zeta;
}

}  // namespace

// Each reason starts with the parameter it is about (the reader names that key).
const char* Distribution::invalid_reason() const {
  // Moments: a variance (sd^2) and means up to 1e150 stay finite in every formula here.
  constexpr double kMaxMoment = 1e150;
  auto moment = [](double x) { return finite(x) && std::abs(x) <= kMaxMoment; };
  switch (kind) {
    case DistributionKind::normal:
      if (!moment(mean)) return "mean must be finite, |mean| <= 1e150";
      if (!(moment(sd) && sd > 0)) return "sd must be > 0 and <= 1e150 (a finite variance)";
      break;
    case DistributionKind::lognormal: {
      if (!(moment(mean) && mean > 0)) return "mean must be > 0 and <= 1e150";
      if (!(moment(sd) && sd > 0)) return "sd must be > 0 and <= 1e150 (a finite variance)";
      break;
    }
    case DistributionKind::uniform:
      if (!moment(lower)) return "lower must be finite, |lower| <= 1e150";
      if (!moment(upper)) return "upper must be finite, |upper| <= 1e150";
      if (!(lower < upper)) return "upper must be > lower";
      break;
    case DistributionKind::truncated_normal:
      if (!moment(mean)) return "mean must be finite, |mean| <= 1e150";
      if (!(moment(sd) && sd > 0)) return "sd must be > 0 and <= 1e150 (a finite variance)";
      if (!moment(lower)) return "lower must be finite, |lower| <= 1e150";
      if (!moment(upper)) return "upper must be finite, |upper| <= 1e150";
      if (!(lower < upper)) return "upper must be > lower";
      // Both cut points more than 37 sd out on one side leave no representable mass.
      if (gsl_cdf_ugaussian_P((upper - mean) / sd) - gsl_cdf_ugaussian_P((lower - mean) / sd) <=
              0 &&
          gsl_cdf_ugaussian_Q((lower - mean) / sd) - gsl_cdf_ugaussian_Q((upper - mean) / sd) <= 0)
        return "lower and upper must hold probability of the parent normal";
      break;
    case DistributionKind::weibull:
      if (!(moment(scale) && scale > 0)) return "scale must be > 0 and <= 1e150";
      // Shape k in [0.1, 1e4]: the moments scale^n Gamma(1 + n/k) are finite (k > 0.012 for
      // the variance), and x = scale (-ln(1 - p))^(1/k) neither overflows nor underflows to 0
      // over the sampled range |u| <= 8 (k >= 0.1: factors 4e15 and 8e-154) nor collapses
      // to a point (k <= 1e4: a relative spread of 1e-3).
      if (!(finite(shape) && shape >= 0.1 && shape <= 1e4))
        return "shape must be in [0.1, 1e4] (finite moments, a transform accurate to |u| = 8)";
      break;
    default:
      return "distribution unknown";
  }
  // The transform over the sampled range: Philox normals reach |u| = 8.3 (uniforms of
  // 2^-54); at |u| = 8 the values must be finite, distinct (the spread resolved at the
  // median's precision) and, for the positive distributions, > 0. (Not 9: Phi(9) rounds to
  // 1, where the truncated normal's transform returns its upper bound whatever sd is.)
  const double lo = from_standard_normal(-8), hi = from_standard_normal(8);
  const bool positive = kind == DistributionKind::lognormal || kind == DistributionKind::weibull;
  const char* spread = kind == DistributionKind::uniform   ? "upper"
                       : kind == DistributionKind::weibull ? "shape"
                                                           : "sd";
  if (!(finite(lo) && finite(hi) && lo < hi && (!positive || lo > 0))) {
    if (std::string_view(spread) == "upper")
      return "upper must differ from lower at their precision";
    if (std::string_view(spread) == "shape")
      return "shape and scale must give finite, positive quantiles at |u| = 8";
    return kind == DistributionKind::lognormal
               ? "sd must be small enough against mean for finite, positive quantiles at |u| = 8"
               : "sd must be resolvable at the precision of mean (quantiles at |u| = 8 distinct)";
  }
  return nullptr;
}

double Distribution::quantile(double p) const {
  if (!(p > 0 && p < 1)) throw std::invalid_argument("quantile: p must be in (0, 1)");
  return from_standard_normal(gsl_cdf_ugaussian_Pinv(p));
}

double Distribution::from_standard_normal(double u) const {
  switch (kind) {
    case DistributionKind::normal:
      return mean + sd * u;
    case DistributionKind::lognormal: {
      double lambda, zeta;
      lognormal_parameters(mean, sd, lambda, zeta);
      return std::exp(lambda + zeta * u);
    }
    case DistributionKind::uniform:
      // Through the upper tail for u > 0 so that p near 1 keeps its digits.
      return u <= 0 ? gsl_cdf_flat_Pinv(gsl_cdf_ugaussian_P(u), lower, upper)
                    : gsl_cdf_flat_Qinv(gsl_cdf_ugaussian_Q(u), lower, upper);
    case DistributionKind::truncated_normal: {
      // x = mean + sd Phi^-1(Phi(a) + Phi(u) (Phi(b) - Phi(a))), a, b the standardised
      // bounds; computed on the side of the mass (upper tails by Q) to avoid cancellation.
      const double a = (lower - mean) / sd, b = (upper - mean) / sd;
      double z;
      if (a > 0) {  // all mass in the upper tail: work with Q
        const double qa = gsl_cdf_ugaussian_Q(a), qb = gsl_cdf_ugaussian_Q(b);
        z = gsl_cdf_ugaussian_Qinv(qa - gsl_cdf_ugaussian_P(u) * (qa - qb));
      } else {
        const double pa = gsl_cdf_ugaussian_P(a), pb = gsl_cdf_ugaussian_P(b);
        z = gsl_cdf_ugaussian_Pinv(pa + gsl_cdf_ugaussian_P(u) * (pb - pa));
      }
      return std::clamp(mean + sd * z, lower, upper);
    }
    case DistributionKind::weibull:
      return u <= 0 ? gsl_cdf_weibull_Pinv(gsl_cdf_ugaussian_P(u), scale, shape)
                    : gsl_cdf_weibull_Qinv(gsl_cdf_ugaussian_Q(u), scale, shape);
  }
  throw std::logic_error("Distribution: unknown kind");
}

double Distribution::to_standard_normal(double x) const {
  switch (kind) {
    case DistributionKind::normal:
      return (x - mean) / sd;
    case DistributionKind::lognormal: {
      double lambda, zeta;
      lognormal_parameters(mean, sd, lambda, zeta);
      return (std::log(x) - lambda) / zeta;
    }
    case DistributionKind::uniform: {
      const double p = gsl_cdf_flat_P(x, lower, upper);
      return p <= 0.5 ? gsl_cdf_ugaussian_Pinv(p)
                      : gsl_cdf_ugaussian_Qinv(gsl_cdf_flat_Q(x, lower, upper));
    }
    case DistributionKind::truncated_normal: {
      const double a = (lower - mean) / sd, b = (upper - mean) / sd, z = (x - mean) / sd;
      const double pa = gsl_cdf_ugaussian_P(a), pb = gsl_cdf_ugaussian_P(b);
      return gsl_cdf_ugaussian_Pinv((gsl_cdf_ugaussian_P(z) - pa) / (pb - pa));
    }
    case DistributionKind::weibull: {
      const double p = gsl_cdf_weibull_P(x, scale, shape);
      return p <= 0.5 ? gsl_cdf_ugaussian_Pinv(p)
                      : gsl_cdf_ugaussian_Qinv(gsl_cdf_weibull_Q(x, scale, shape));
    }
  }
  throw std::logic_error("Distribution: unknown kind");
}

// ---------------------------------------------------------------------------------------
// Input names
// ---------------------------------------------------------------------------------------

const char* to_string(InputName name) {
  switch (name) {
    case InputName::impact_velocity_mps:
      return "impact_velocity_mps";
    case InputName::impact_angle_deg:
      return "impact_angle_deg";
    case InputName::soil_density_kg_m3:
      return "soil_density_kg_m3";
    case InputName::law_static_scale:
      return "law_static_scale";
    case InputName::law_inertial_scale:
      return "law_inertial_scale";
    case InputName::law_linear_scale:
      return "law_linear_scale";
    case InputName::friction_soil:
      return "friction_soil";
    case InputName::friction_body_cap:
      return "friction_body_cap";
    case InputName::cap_yield_stress_MPa:
      return "cap_yield_stress_MPa";
    case InputName::zone_thickness_scale:
      return "zone_thickness_scale";
    case InputName::cut_depth_mm:
      return "cut_depth_mm";
    case InputName::energy_threshold_J:
      return "energy_threshold_J";
  }
  return "unknown";
}

std::optional<InputName> parse_input_name(const std::string& name) {
  for (int i = 0; i < kInputNameCount; ++i)
    if (name == to_string(static_cast<InputName>(i))) return static_cast<InputName>(i);
  return std::nullopt;
}

// ---------------------------------------------------------------------------------------
// Spec reader
// ---------------------------------------------------------------------------------------

namespace {

int line_of(const toml::node& node) {
  return static_cast<int>(node.source().begin.line);
}

std::string all_input_names() {
  std::string s;
  for (int i = 0; i < kInputNameCount; ++i) {
    if (i) s += ", ";
    s += to_string(static_cast<InputName>(i));
  }
  return s;
}

class SpecReader {
 public:
  explicit SpecReader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(int line, const std::string& key, const std::string& expected) const {
    throw InputError(file_, line, key, expected);
  }

  void only_keys(const toml::table& t, const std::string& prefix,
                 const std::vector<std::string>& allowed) const {
    for (const auto& [k, node] : t) {
      const std::string name(k.str());
      if (std::find(allowed.begin(), allowed.end(), name) == allowed.end()) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        fail(line_of(node), prefix + name, "one of the keys " + list);
      }
    }
  }

  double number(const toml::table& t, const std::string& prefix, const std::string& key) const {
    const toml::node* node = t.get(key);
    if (!node) fail(line_of(t), prefix + key, "a number (missing)");
    std::optional<double> v;
    if (auto f = node->as_floating_point()) v = f->get();
    if (auto i = node->as_integer()) v = static_cast<double>(i->get());
    if (!v) fail(line_of(*node), prefix + key, "a number");
    if (!std::isfinite(*v)) fail(line_of(*node), prefix + key, "a finite number");
    return *v;
  }

  std::string string(const toml::table& t, const std::string& prefix,
                     const std::string& key) const {
    const toml::node* node = t.get(key);
    if (!node) fail(line_of(t), prefix + key, "a string (missing)");
    auto s = node->as_string();
    if (!s) fail(line_of(*node), prefix + key, "a string");
    return s->get();
  }

  int line(const toml::table& t, const std::string& key) const {
    const toml::node* node = t.get(key);
    return node ? line_of(*node) : line_of(t);
  }

 private:
  std::string file_;
};

}  // namespace

UncertaintySpec read_uncertainty_spec(const fs::path& path) {
  UncertaintySpec spec;
  spec.file = path.string();
  std::ifstream in(path, std::ios::binary);
  std::error_code ec;
  if (!in || fs::is_directory(path, ec)) throw InputError(spec.file, 0, "", "a readable file");
  std::ostringstream text;
  text << in.rdbuf();
  check_toml_nesting(text.str(), spec.file);
  toml::table root;
  try {
    root = toml::parse(text.str(), spec.file);
  } catch (const toml::parse_error& e) {
    throw InputError(spec.file, static_cast<int>(e.source().begin.line), "",
                     fmt::format("valid TOML ({})", e.description()));
  }
  const SpecReader r(spec.file);
  r.only_keys(root, "", {"name", "soil", "imitator", "impact", "input"});
  spec.name = r.string(root, "", "name");
  const fs::path folder = path.parent_path();
  spec.soil_file = folder / r.string(root, "", "soil");
  spec.imitator_file = folder / r.string(root, "", "imitator");

  if (const toml::node* node = root.get("impact")) {
    const toml::table* impact = node->as_table();
    if (!impact) r.fail(line_of(*node), "impact", "a table [impact]");
    r.only_keys(*impact, "impact.", {"velocity_mps", "angle_deg"});
    spec.nominal_impact.velocity_mps = r.number(*impact, "impact.", "velocity_mps");
    spec.nominal_impact.angle_deg = r.number(*impact, "impact.", "angle_deg");
    if (!spec.nominal_impact.valid())
      r.fail(line_of(*impact), "impact", "velocity_mps > 0 and angle_deg in (0, 90]");
  } else {
    r.fail(0, "impact", "an [impact] table with velocity_mps and angle_deg");
  }

  const toml::node* inputs_node = root.get("input");
  if (!inputs_node) r.fail(0, "input", "at least one [input.NAME] table");
  const toml::table* inputs = inputs_node->as_table();
  if (!inputs || inputs->empty())
    r.fail(line_of(*inputs_node), "input", "at least one [input.NAME] table");
  for (const auto& [k, node] : *inputs) {
    const std::string name(k.str());
    const std::string prefix = "input." + name + ".";
    const auto input_name = parse_input_name(name);
    if (!input_name)
      r.fail(line_of(node), "input." + name, "a known input name (" + all_input_names() + ")");
    const toml::table* t = node.as_table();
    if (!t) r.fail(line_of(node), "input." + name, "a table");
    const std::string kind = r.string(*t, prefix, "distribution");
    Distribution d;
    std::vector<std::string> keys{"distribution"};
    if (kind == "normal" || kind == "lognormal") {
      d.kind = kind == "normal" ? DistributionKind::normal : DistributionKind::lognormal;
      keys.insert(keys.end(), {"mean", "sd"});
    } else if (kind == "uniform") {
      d.kind = DistributionKind::uniform;
      keys.insert(keys.end(), {"lower", "upper"});
    } else if (kind == "truncated_normal") {
      d.kind = DistributionKind::truncated_normal;
      keys.insert(keys.end(), {"mean", "sd", "lower", "upper"});
    } else if (kind == "weibull") {
      d.kind = DistributionKind::weibull;
      keys.insert(keys.end(), {"scale", "shape"});
    } else {
      r.fail(r.line(*t, "distribution"), prefix + "distribution",
             "normal, lognormal, uniform, truncated_normal or weibull");
    }
    r.only_keys(*t, prefix, keys);
    auto has = [&](const char* key) {
      return std::find(keys.begin(), keys.end(), key) != keys.end();
    };
    if (has("mean")) d.mean = r.number(*t, prefix, "mean");
    if (has("sd")) {
      d.sd = r.number(*t, prefix, "sd");
      if (!(d.sd > 0)) r.fail(r.line(*t, "sd"), prefix + "sd", "a standard deviation > 0");
    }
    if (has("lower")) d.lower = r.number(*t, prefix, "lower");
    if (has("upper")) {
      d.upper = r.number(*t, prefix, "upper");
      if (!(d.lower < d.upper))
        r.fail(r.line(*t, "upper"), prefix + "upper",
               fmt::format("upper > lower (lower = {}, upper = {})", d.lower, d.upper));
    }
    if (has("scale")) d.scale = r.number(*t, prefix, "scale");
    if (has("shape")) d.shape = r.number(*t, prefix, "shape");
    if (const char* why = d.invalid_reason()) {
      // The reason starts with the key it is about.
      const std::string reason(why), key = reason.substr(0, reason.find(' '));
      const int line = has(key.c_str()) ? r.line(*t, key.c_str()) : line_of(*t);
      r.fail(line, has(key.c_str()) ? prefix + key : "input." + name,
             fmt::format("valid {} parameters ({})", kind, reason));
    }
    spec.inputs.push_back({*input_name, d});
  }
  std::sort(spec.inputs.begin(), spec.inputs.end(),
            [](const RandomInput& a, const RandomInput& b) { return a.name < b.name; });
  return spec;
}

// ---------------------------------------------------------------------------------------
// Philox stream
// ---------------------------------------------------------------------------------------

void PhiloxStream::uniforms4(std::uint64_t index, std::uint32_t block, std::uint32_t level,
                             std::uint32_t chain, double out[4]) const {
  using Rng = r123::Philox4x64;
  const Rng rng;
  const Rng::ctr_type ctr = {{index, block, level, chain}};
  const Rng::key_type key = {{seed_, stream_}};
  const Rng::ctr_type r = rng(ctr, key);
  for (int i = 0; i < 4; ++i)
    out[i] = (static_cast<double>(r.v[i] >> 11) + 0.5) * 0x1p-53;  // (k + 1/2) 2^-53
}

void PhiloxStream::uniforms(std::uint64_t index, std::span<double> out, std::uint32_t level,
                            std::uint32_t chain) const {
  double four[4];
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (i % 4 == 0) uniforms4(index, static_cast<std::uint32_t>(i / 4), level, chain, four);
    out[i] = four[i % 4];
  }
}

void PhiloxStream::normals(std::uint64_t index, std::span<double> out, std::uint32_t level,
                           std::uint32_t chain) const {
  uniforms(index, out, level, chain);
  for (double& x : out) x = gsl_cdf_ugaussian_Pinv(x);
}

// ---------------------------------------------------------------------------------------
// The cap limit state
// ---------------------------------------------------------------------------------------

namespace {

const Imitator& require_cap(const Imitator& imitator, const std::string& file) {
  if (!imitator.cap) throw InputError(file, 0, "cap", "an imitator with a [cap] table");
  return imitator;
}

std::uint64_t next_model_id() {
  static std::atomic<std::uint64_t> next{1};
  return next++;
}

// The nominal model of limit state `id` (a CapLimitState and its copies, which share its
// imitator and law) as this thread's own object, built on the thread's first use. Copies of
// one PenetrationModel share its nose rings and tables through shared_ptr, whose reference
// counts sit in the cache lines of the vectors' headers; with every sample copying the model
// on two threads, those lines bounced between the cores: 2 threads took ~9 % more CPU per
// sample than two separate processes, 22.4 s against 19.6 s per 400 k samples of the default
// spec with a model per thread (three alternating runs each). Results are bit-identical
// (with_imitator gives what a new model gives, TrajectoryModelReuse).
const PenetrationModel& thread_model(std::uint64_t id, const Imitator& imitator,
                                     const ResistanceLaw& law) {
  thread_local std::uint64_t model_id = 0;
  thread_local std::unique_ptr<PenetrationModel> model;
  if (model_id != id) {
    model = std::make_unique<PenetrationModel>(imitator, law);
    model_id = id;
  }
  return *model;
}

}  // namespace

CapLimitState::CapLimitState(const UncertaintySpec& spec, TrajectoryOptions options)
    : CapLimitState(spec, read_imitator(spec.imitator_file),
                    cached_soil_law(read_soil(spec.soil_file)).law, options) {}

CapLimitState::CapLimitState(const UncertaintySpec& spec, const Imitator& imitator,
                             const ResistanceLaw& law, TrajectoryOptions options)
    : spec_(spec),
      imitator_(require_cap(imitator, spec.imitator_file.string())),
      law_(law),
      options_(options),
      model_id_(next_model_id()) {
  thread_model(model_id_, imitator_, law_);  // checks the imitator and law here, not per sample
  options_.record_history = false;
  options_.use_cap = true;
  // g reads the cap energy alone: end each solve where the cap has settled (bit-identical
  // cap values, a fraction of the cost).
  options_.stop_when_cap_settled = true;
  const CapSpec& cap = *imitator_.cap;
  nominal_[InputName::impact_velocity_mps] = spec_.nominal_impact.velocity_mps;
  nominal_[InputName::impact_angle_deg] = spec_.nominal_impact.angle_deg;
  nominal_[InputName::soil_density_kg_m3] = law_.density_kg_m3;
  nominal_[InputName::law_static_scale] = 1;
  nominal_[InputName::law_inertial_scale] = 1;
  nominal_[InputName::law_linear_scale] = 1;
  nominal_[InputName::friction_soil] = imitator_.friction_soil;
  nominal_[InputName::friction_body_cap] = cap.friction_body_cap;
  nominal_[InputName::cap_yield_stress_MPa] = cap.yield_stress_Pa * 1e-6;
  nominal_[InputName::zone_thickness_scale] = 1;
  nominal_[InputName::cut_depth_mm] = cap.cut_depth_m * 1e3;
  // The threshold of the imitator's criterion (the capsule's with stud_contact).
  nominal_[InputName::energy_threshold_J] = cap.initiation_threshold_J();
}

PhysicalInputs CapLimitState::physical(std::span<const double> u) const {
  if (static_cast<int>(u.size()) != dimension())
    throw std::invalid_argument("CapLimitState: u has the wrong dimension");
  PhysicalInputs x = nominal_;
  for (std::size_t i = 0; i < u.size(); ++i)
    x[spec_.inputs[i].name] = spec_.inputs[i].distribution.from_standard_normal(u[i]);
  x[InputName::impact_velocity_mps] += velocity_offset_;
  if (angle_offset_ != 0)
    x[InputName::impact_angle_deg] = std::min(90.0, x[InputName::impact_angle_deg] + angle_offset_);
  x[InputName::soil_density_kg_m3] += density_offset_;
  return x;
}

CapLimitState CapLimitState::recentred(const ImpactConditions& impact, double density_kg_m3) const {
  CapLimitState c = *this;
  c.nominal_[InputName::impact_velocity_mps] = impact.velocity_mps;
  c.nominal_[InputName::impact_angle_deg] = impact.angle_deg;
  c.nominal_[InputName::soil_density_kg_m3] = density_kg_m3;
  c.velocity_offset_ = c.angle_offset_ = c.density_offset_ = 0;
  for (const RandomInput& in : spec_.inputs) {
    const double median = in.distribution.median();
    if (in.name == InputName::impact_velocity_mps)
      c.velocity_offset_ = impact.velocity_mps - median;
    if (in.name == InputName::impact_angle_deg) c.angle_offset_ = impact.angle_deg - median;
    if (in.name == InputName::soil_density_kg_m3) c.density_offset_ = density_kg_m3 - median;
  }
  return c;
}

double CapLimitState::margin(const PhysicalInputs& x) const {
  Imitator imitator = imitator_;
  ResistanceLaw law = law_;
  CapSpec& cap = *imitator.cap;
  law.density_kg_m3 = x[InputName::soil_density_kg_m3];
  law.static_Pa *= x[InputName::law_static_scale];
  law.inertial_B *= x[InputName::law_inertial_scale];
  law.linear_Pa_s_per_m *= x[InputName::law_linear_scale];
  imitator.friction_soil = x[InputName::friction_soil];
  cap.friction_body_cap = x[InputName::friction_body_cap];
  cap.yield_stress_Pa = x[InputName::cap_yield_stress_MPa] * 1e6;
  for (CapZone& z : cap.zones) z.thickness_m *= x[InputName::zone_thickness_scale];
  cap.cut_depth_m = x[InputName::cut_depth_mm] * 1e-3;
  (cap.criterion == InitiationCriterion::stud_contact ? cap.stud.capsule_threshold_J
                                                      : cap.energy_threshold_J) =
      x[InputName::energy_threshold_J];
  if (const char* why = cap.invalid_reason())
    throw NumericalError(std::string("limit state: sampled cap is not physical (") + why + ")");
  if (!law.valid()) throw NumericalError("limit state: sampled resistance law is not physical");
  const ImpactConditions impact{x[InputName::impact_velocity_mps], x[InputName::impact_angle_deg]};
  if (!impact.valid())
    throw NumericalError("limit state: sampled impact outside velocity > 0, angle (0, 90]");
  // Bit-identical to PenetrationModel(imitator, law), without rebuilding the nose's rings.
  const PenetrationModel model =
      thread_model(model_id_, imitator_, law_).with_imitator(imitator, law);
  const TrajectoryResult result = model.solve(impact, options_);
  return result.cap->margin_J;
}

std::vector<std::pair<std::string, double>> CapLimitState::named(const PhysicalInputs& x) const {
  std::vector<std::pair<std::string, double>> out;
  for (const RandomInput& in : spec_.inputs) out.emplace_back(to_string(in.name), x[in.name]);
  return out;
}

}  // namespace soilpen
