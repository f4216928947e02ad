// `soilpen reliability`: parses the options, runs the method of reliability.hpp on the cap
// limit state of an uncertainty spec, prints text or JSON; checkpoints and a progress bar.
#include "reliability.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "common.hpp"
#include "soilpen/io/io.hpp"
#include "soilpen/reliability/checkpoint.hpp"
#include "soilpen/reliability/reliability.hpp"
#include "soilpen/reliability/uncertainty.hpp"

namespace soilpen::cli {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

namespace {


/// True when started by mpirun/mpiexec (OpenMPI, MPICH/PMI or PMIx environments).
bool launched_by_mpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"})
    if (std::getenv(v)) return true;
  return false;
}

struct Evidence {
  std::uint64_t successes = 0, trials = 0;
};

Evidence parse_evidence(const std::string& text) {
  const auto slash = text.find('/');
  Evidence e;
  try {
    if (slash == std::string::npos) throw std::invalid_argument("");
    std::size_t used = 0;
    const std::string s = text.substr(0, slash), n = text.substr(slash + 1);
    if (s.empty() || n.empty() || s[0] == '-' || n[0] == '-') throw std::invalid_argument("");
    e.successes = std::stoull(s, &used);
    if (used != s.size()) throw std::invalid_argument("");
    e.trials = std::stoull(n, &used);
    if (used != n.size()) throw std::invalid_argument("");
  } catch (const std::exception&) {
    bad_option("--evidence", "SUCCESSES/TRIALS, e.g. 100/100", "'" + text + "'");
  }
  if (e.trials == 0 || e.successes > e.trials)
    bad_option("--evidence", "0 <= successes <= trials and trials > 0", "'" + text + "'");
  return e;
}

/// A progress line on stderr, redrawn in place; only when stderr is a terminal.
class ProgressBar {
 public:
  explicit ProgressBar(bool enabled) : enabled_(enabled), start_(Clock::now()) {}
  ~ProgressBar() {
    if (enabled_ && drawn_) std::fputs("\n", stderr);
  }
  void operator()(std::uint64_t done, std::uint64_t total, double estimate) {
    if (!enabled_) return;
    drawn_ = true;
    const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
    if (!started_) first_ = done, started_ = true;  // a resumed run starts past 0
    const double rate = elapsed > 0 ? static_cast<double>(done - first_) / elapsed : 0;
    std::string line;
    if (total > 0) {
      const double f = std::min(1.0, static_cast<double>(done) / static_cast<double>(total));
      const int width = 24, full = static_cast<int>(f * width);
      const double eta = rate > 0 ? static_cast<double>(total - std::min(done, total)) / rate : 0;
      line = fmt::format("\r[{}{}] {}/{} samples  {:.0f}/s  ETA {:.0f} s  P_f {:.4g}   ",
                         std::string(full, '#'), std::string(width - full, ' '), done, total, rate,
                         eta, estimate);
    } else {
      line = fmt::format("\r{} model calls  {:.0f}/s  P_f {:.4g}   ", done, rate, estimate);
    }
    std::fputs(line.c_str(), stderr);
    std::fflush(stderr);
  }

 private:
  using Clock = std::chrono::steady_clock;
  bool enabled_, drawn_ = false, started_ = false;
  Clock::time_point start_;
  std::uint64_t first_ = 0;
};

json named_values(const CapLimitState& g, std::span<const double> u) {
  json j = json::object();
  for (const auto& [name, value] : g.named(g.physical(u))) j[name] = value;
  return j;
}

json failures_json(const CapLimitState& g, const std::vector<SolverFailure>& failures) {
  json list = json::array();
  for (const SolverFailure& f : failures)
    list.push_back({{"index", f.index}, {"inputs", named_values(g, f.u)}, {"message", f.message}});
  return list;
}

/// The estimate's keys, in the order every sampling method records them.
void put_estimate(json& j, double p_failure, double ci_low, double ci_high, double confidence,
                  double cov) {
  j["p_initiation"] = 1 - p_failure;
  j["p_failure"] = p_failure;
  j["ci_low"] = ci_low;
  j["ci_high"] = ci_high;
  j["confidence"] = confidence;
  j["cov"] = number_or_null(cov);
}

/// The checkpoint of a sampling run (checkpoint.hpp): no file on the ranks that do not write.
CheckpointOptions checkpoint_options(const ReliabilityArgs& args, const UncertaintySpec& spec,
                                     bool root) {
  CheckpointOptions c;
  if (args.checkpoint.empty() || !root) return c;
  c.file = args.checkpoint;
  c.strict = args.checkpoint_strict;
  c.identity = spec_identity(spec);
  // Importance sampling is centred on the design point, which --local-form changes.
  if (args.method == "is") c.identity.emplace_back("local_form", args.local_form ? "1" : "0");
  c.inputs = {spec.file, spec.soil_file, spec.imitator_file};
  return c;
}

/// What the checkpoint said, on stderr and in the report; the samples it was resumed from.
template <class State>
std::uint64_t report_checkpoint(const Resume<State>& cp, std::uint64_t asked, json& j) {
  for (const std::string& w : cp.warnings) std::cerr << "soilpen: warning: " << w << "\n";
  j["checkpoint_warnings"] = cp.warnings;
  if (cp.holds_more_than_asked) j["samples_requested"] = asked;
  return cp.state ? cp.state->samples : 0;
}

void print_text(const json& j, std::ostream& out) {
  for (const auto& [key, value] : j.items()) {
    if (value.is_object() || value.is_array()) {
      if (value.empty()) {
        out << fmt::format("{:<22}  none\n", key);
        continue;
      }
      out << key << ":\n";
      if (value.is_array()) {
        for (const json& item : value) out << "  " << item.dump() << "\n";
      } else {
        for (const auto& [k, v] : value.items())
          out << fmt::format(
              "  {:<24}  {}\n", k,
              v.is_number_float() ? fmt::format("{:.6g}", v.get<double>()) : v.dump());
      }
    } else if (value.is_number_float()) {
      out << fmt::format("{:<22}  {:.6g}\n", key, value.get<double>());
    } else {
      out << fmt::format("{:<22}  {}\n", key,
                         value.is_string() ? value.get<std::string>() : value.dump());
    }
  }
}

/// What every method's run shares: the options, the spec and its limit state, where the
/// limit state is evaluated, and the checkpoint of a sampling run.
struct MethodRun {
  const ReliabilityArgs& args;
  const UncertaintySpec& spec;
  const CapLimitState& model;
  const LimitStateFunction& g;
  Evaluator& evaluator;
  const ProgressFunction& progress;
  const CheckpointOptions& checkpoint;
  bool root = true;
  int d = 0;
};

/// Checks the options that do not need the spec; returns the parsed --evidence.
std::optional<Evidence> validate_args(const ReliabilityArgs& args) {
  const std::string& method = args.method;
  if (method != "mc" && method != "form" && method != "is" && method != "subset" &&
      method != "sobol")
    bad_option("--method", "mc, form, is, subset or sobol", "'" + method + "'");
  if (args.threads < 1 || args.threads > 1024)
    bad_option("--threads", "a thread count in [1, 1024]", std::to_string(args.threads));
  if (!(std::isfinite(args.target_cov) && args.target_cov >= 0))
    bad_option("--target-cov", "a coefficient of variation >= 0",
               fmt::format("{}", args.target_cov));
  if (!(std::isfinite(args.prior_weight) && args.prior_weight >= 0))
    bad_option("--prior-weight", "a weight >= 0 (pseudo-trials)",
               fmt::format("{}", args.prior_weight));
  if (!args.checkpoint.empty() && method != "mc" && method != "is")
    bad_option("--checkpoint", "--method mc or is (the sampling methods)", method);
  if (args.format != "text" && args.format != "json")
    bad_option("--format", "text or json", "'" + args.format + "'");
  std::optional<Evidence> evidence;
  if (!args.evidence.empty()) evidence = parse_evidence(args.evidence);
  if (evidence && method == "sobol")
    bad_option("--evidence", "a method that estimates P_f (mc, form, is, subset)", "sobol");
  return evidence;
}

/// Crude Monte Carlo; returns P_f.
double run_mc(const MethodRun& r, json& j) {
  const ReliabilityArgs& args = r.args;
  MonteCarloOptions o;
  o.seed = args.seed;
  // With a target CoV and no limit: up to 1e6 samples.
  o.max_samples = args.samples ? args.samples : args.target_cov > 0 ? 1000000 : 10000;
  o.target_cov = args.target_cov;
  const auto cp = load_checkpoint(r.checkpoint, o, r.d);
  const auto save = [&](const MonteCarloState& s) { save_checkpoint(r.checkpoint, o, r.d, s); };
  const MonteCarloResult m = crude_monte_carlo(r.d, r.g, r.evaluator, o,
                                               cp.state ? &*cp.state : nullptr, save, r.progress);
  put_estimate(j, m.p_failure, m.ci_low, m.ci_high, o.confidence, m.cov);
  j["samples"] = m.state.samples;
  j["failures"] = m.state.failures;
  j["target_cov"] = args.target_cov;
  j["reached_target_cov"] = m.reached_target_cov;
  j["model_calls"] = m.model_calls;
  j["resumed_from"] = r.checkpoint.file.empty() ? 0 : report_checkpoint(cp, o.max_samples, j);
  j["solver_failure_count"] = m.state.solver_failures.size();
  j["solver_failures"] = failures_json(r.model, m.state.solver_failures);
  return m.p_failure;
}

/// The design-point search's keys (unless --local-form) and its warnings.
json put_design_point_search(const MethodRun& r, const FormResult& local,
                             const DesignPointSearch& search, json& j) {
  json warnings = json::array();
  if (r.args.local_form) return warnings;
  const FormResult& f = search.result;
  j["design_point_search"] = {{"moved", search.moved},
                              {"directions", search.directions},
                              {"scan_radius_u", search.scan_radius},
                              {"failing_directions", search.failing_directions},
                              {"first_failing_radius_u", search.first_failing_radius},
                              {"polish_status", search.polish_status},
                              {"model_calls", search.model_calls},
                              {"solver_failure_count", search.solver_failures.size()},
                              {"solver_failures", failures_json(r.model, search.solver_failures)}};
  if (search.moved) {
    j["form_local"] = {{"beta", local.beta},
                       {"p_failure", local.p_failure},
                       {"converged", local.converged},
                       {"iterations", local.iterations},
                       {"g_at_design_point_J", local.g_at_design_point},
                       {"design_point", named_values(r.model, local.design_point)},
                       {"design_point_u", local.design_point}};
    warnings.push_back(fmt::format(
        "HL-RF converged to a local design point (beta = {:.4g}); the search over {} "
        "directions found a failure point at |u| = {:.4g} (g = {:.4g} J): beta, the design "
        "point and importance (u*/beta) are that point's, HL-RF's are under form_local",
        local.beta, search.directions, f.beta, f.g_at_design_point));
  }
  if (!search.solver_failures.empty())
    warnings.push_back(fmt::format(
        "{} solves of the design-point search failed (listed under design_point_search); "
        "their directions were not searched further",
        search.solver_failures.size()));
  return warnings;
}

/// FORM's check of its own assumptions (form_check) with a warning per finding appended to
/// `warnings`; returns the check's model calls.
std::uint64_t put_form_check(const MethodRun& r, const FormResult& f, json& warnings, json& j) {
  const UncertaintySpec& spec = r.spec;
  // FORM assumes a smooth g whose nearest failure point is u*: probe that (the default
  // cap's limit state has kinks where a zone's crush starts or stops).
  const FormCheck check = check_form(r.d, r.g, r.evaluator, f);
  auto ray_name = [&](const FormCheckFinding& x) {
    return x.axis < 0 ? std::string("the ray to the design point")
                      : fmt::format("the {}{} axis", x.sign < 0 ? "-" : "+",
                                    to_string(spec.inputs[x.axis].name));
  };
  json findings = json::array();
  for (const FormCheckFinding& x : check.findings) {
    const char* kind = x.kind == FormCheckFinding::Kind::slope_jump       ? "slope_jump"
                       : x.kind == FormCheckFinding::Kind::nearer_failure ? "nearer_failure"
                                                                          : "solver_failure";
    json item = {
        {"kind", kind},
        {"ray", x.axis < 0 ? std::string("design_point") : to_string(spec.inputs[x.axis].name)},
        {"sign", x.sign},
        {"radius_u", x.radius},
        {"g_J", number_or_null(x.g)}};
    if (x.kind == FormCheckFinding::Kind::slope_jump) {
      item["second_difference_J"] = x.second_difference;
      item["fall_ratio"] = number_or_null(x.fall_ratio);
    }
    if (!x.message.empty()) item["message"] = x.message;
    findings.push_back(item);
    if (x.kind == FormCheckFinding::Kind::slope_jump)
      warnings.push_back(fmt::format(
          "the limit state is not smooth: along {} its slope jumps at |u| = {:.3g} (g = "
          "{:.4g} J): FORM's beta is not reliable here, use mc, is or subset",
          ray_name(x), x.radius, x.g));
    else if (x.kind == FormCheckFinding::Kind::nearer_failure)
      warnings.push_back(fmt::format(
          "along {} the limit state fails at |u| = {:.3g} < beta = {:.3g} (g = {:.4g} J): "
          "the design point is not the nearest failure point, FORM's beta is not reliable "
          "here, use mc, is or subset",
          ray_name(x), x.radius, f.beta, x.g));
    else
      warnings.push_back(fmt::format("the check's solve failed along {} at |u| = {:.3g}: {}",
                                     ray_name(x), x.radius, x.message));
  }
  j["form_check"] = {
      {"smooth", check.smooth()}, {"model_calls", check.model_calls}, {"findings", findings}};
  return check.model_calls;
}

/// FORM, or importance sampling centred on FORM's design point; returns P_f.
double run_form_or_is(const MethodRun& r, json& j) {
  const ReliabilityArgs& args = r.args;
  const std::string& method = args.method;
  // HL-RF's local design point, then (unless --local-form) the search for a nearer failure
  // point behind a kink (reliability.hpp); f is the nearest found.
  const FormResult local = form(r.d, r.g, r.evaluator);
  DesignPointSearch search;
  search.result = local;
  if (!args.local_form) {
    DesignPointSearchOptions so;
    so.seed = args.seed;
    search = search_design_point(r.d, r.g, r.evaluator, local, so);
  }
  const FormResult& f = search.result;
  json design = named_values(r.model, f.design_point), importance = json::object(),
       alpha = json::object();
  for (int k = 0; k < r.d; ++k) {
    importance[to_string(r.spec.inputs[k].name)] = f.alpha[k] * f.alpha[k];
    alpha[to_string(r.spec.inputs[k].name)] = f.alpha[k];
  }
  double p_failure = 0;
  if (method == "form") {
    p_failure = f.p_failure;
    j["p_initiation"] = 1 - f.p_failure;
    j["p_failure"] = f.p_failure;
    j["ci_low"] = nullptr;  // FORM is an approximation, not an estimate with an interval
    j["ci_high"] = nullptr;
    j["cov"] = nullptr;
  }
  j["beta"] = f.beta;
  j["form_p_failure"] = f.p_failure;
  j["form_converged"] = f.converged;
  j["form_iterations"] = f.iterations;
  j["g_at_median_J"] = f.g_at_origin;
  j["g_at_design_point_J"] = f.g_at_design_point;
  j["design_point"] = design;
  j["design_point_u"] = f.design_point;
  j["importance"] = importance;
  j["alpha"] = alpha;
  std::uint64_t calls = f.model_calls + search.model_calls;
  json warnings = put_design_point_search(r, local, search, j);
  if (method == "form") calls += put_form_check(r, f, warnings, j);
  j["warnings"] = warnings;
  std::vector<SolverFailure> failures;
  if (method == "is") {
    ImportanceOptions o;
    o.seed = args.seed;
    o.max_samples = args.samples ? args.samples : args.target_cov > 0 ? 100000 : 2000;
    o.target_cov = args.target_cov;
    const auto cp = load_checkpoint(r.checkpoint, o, r.d, f.design_point);
    const auto save = [&](const ImportanceState& s) {
      save_checkpoint(r.checkpoint, o, r.d, f.design_point, s);
    };
    const ImportanceResult s =
        importance_sampling(r.d, r.g, r.evaluator, f.design_point, o,
                            cp.state ? &*cp.state : nullptr, save, r.progress);
    p_failure = s.p_failure;
    put_estimate(j, s.p_failure, s.ci_low, s.ci_high, 0.95, s.cov);
    j["samples"] = s.state.samples;
    j["hits"] = s.state.hits;
    j["target_cov"] = args.target_cov;
    j["reached_target_cov"] = s.reached_target_cov;
    j["resumed_from"] = r.checkpoint.file.empty() ? 0 : report_checkpoint(cp, o.max_samples, j);
    calls += s.model_calls;
    failures = s.state.solver_failures;
  }
  j["model_calls"] = calls;
  j["solver_failure_count"] = failures.size();
  j["solver_failures"] = failures_json(r.model, failures);
  return p_failure;
}

/// Subset simulation; returns P_f.
double run_subset(const MethodRun& r, json& j) {
  SubsetOptions o;
  o.seed = r.args.seed;
  o.samples_per_level = r.args.samples ? r.args.samples : 1000;
  if (!o.valid())
    bad_option("--samples", "samples per level, a multiple of 10 (p0 = 0.1)",
               std::to_string(o.samples_per_level));
  const SubsetResult s = subset_simulation(r.d, r.g, r.evaluator, o, r.progress);
  put_estimate(j, s.p_failure, s.ci_low, s.ci_high, 0.95, s.cov);
  j["samples_per_level"] = o.samples_per_level;
  j["reached_failure_domain"] = s.reached_failure_domain;
  json levels = json::array();
  for (const SubsetLevel& l : s.levels)
    levels.push_back({{"threshold_J", l.threshold},
                      {"conditional_probability", l.conditional_probability},
                      {"cov", number_or_null(l.cov)},
                      {"acceptance_rate", l.acceptance_rate}});
  j["levels"] = levels;
  j["model_calls"] = s.model_calls;
  j["solver_failure_count"] = s.solver_failures.size();
  j["solver_failures"] = failures_json(r.model, s.solver_failures);
  return s.p_failure;
}

/// Sobol indices of the margin (no P_f: returns 0).
double run_sobol(const MethodRun& r, json& j) {
  SobolOptions o;
  o.seed = r.args.seed;
  o.samples = r.args.samples ? r.args.samples : 500;
  if (!o.valid()) bad_option("--samples", "N >= 2", std::to_string(o.samples));
  const SobolResult s = sobol_indices(r.d, r.g, r.evaluator, o, r.progress);
  json indices = json::object();
  for (int k = 0; k < r.d; ++k)
    indices[to_string(r.spec.inputs[k].name)] = {{"first", s.first[k]},
                                                 {"first_se", s.first_se[k]},
                                                 {"total", s.total[k]},
                                                 {"total_se", s.total_se[k]}};
  j["quantity"] = "margin_J";
  j["margin_mean_J"] = s.mean;
  j["margin_variance_J2"] = s.variance;
  j["samples"] = o.samples;
  j["sobol"] = indices;
  j["model_calls"] = s.model_calls;
  j["solver_failure_count"] = 0;
  j["solver_failures"] = json::array();
  return 0;
}

/// The field record combined with the model's P_f (the "evidence" key).
json evidence_json(const Evidence& evidence, double p_failure, double prior_weight) {
  EvidenceOptions eo;
  eo.successes = evidence.successes;
  eo.trials = evidence.trials;
  eo.prior_weight = prior_weight;
  const EvidenceResult e = combine_evidence(p_failure, eo);
  return {{"successes", e.successes},
          {"trials", e.trials},
          {"confidence", e.confidence},
          {"reliability_lower_bound", e.reliability_lower_bound},
          {"prior_weight", prior_weight},
          {"prior_a", e.prior_a},
          {"prior_b", e.prior_b},
          {"posterior_a", e.posterior_a},
          {"posterior_b", e.posterior_b},
          {"posterior_mean", e.posterior_mean},
          {"posterior_lower_bound", e.posterior_lower_bound},
          {"record_probability", e.record_probability},
          {"contradicts_model", e.contradicts_model}};
}

}  // namespace

void run_reliability(const ReliabilityArgs& args, std::ostream& out) {
  const std::string method = args.method;
  const std::optional<Evidence> evidence = validate_args(args);

  const std::string spec_file =
      args.spec_file.empty()
          ? (default_data_dir() / "uncertainty" / "trainer_default.toml").string()
          : args.spec_file;
  refuse_overwriting_inputs({{"--checkpoint", args.checkpoint}}, {{"--spec", spec_file}});
  const UncertaintySpec spec = read_uncertainty_spec(spec_file);
  const CapLimitState model(spec);
  const int d = spec.dimension();
  const LimitStateFunction g = [&model](std::span<const double> u) { return model(u); };

  std::unique_ptr<MpiSession> mpi;
  std::unique_ptr<Evaluator> evaluator;
  if (mpi_available() && launched_by_mpi()) {
    mpi = std::make_unique<MpiSession>(nullptr, nullptr);
    evaluator = make_mpi_evaluator(args.threads);
  } else {
    evaluator = std::make_unique<ThreadEvaluator>(args.threads);
  }
  // Under MPI only rank 0 would read a checkpoint: the others could not start from it.
  if (evaluator->ranks() > 1 && !args.checkpoint.empty())
    bad_option("--checkpoint", "a run without MPI ranks", "mpirun");
  const bool root = evaluator->is_root();
  ProgressBar bar(root && ::isatty(2));
  const ProgressFunction progress = [&bar](std::uint64_t done, std::uint64_t total, double p) {
    bar(done, total, p);
  };

  json j;
  j["method"] = method;
  j["spec"] = spec_file;
  j["spec_name"] = spec.name;
  const CheckpointOptions checkpoint = checkpoint_options(args, spec, root);
  const MethodRun run{args, spec, model, g, *evaluator, progress, checkpoint, root, d};
  const double p_failure = method == "mc"                       ? run_mc(run, j)
                           : method == "form" || method == "is" ? run_form_or_is(run, j)
                           : method == "subset"                 ? run_subset(run, j)
                                                                : run_sobol(run, j);
  j["seed"] = args.seed;
  j["threads"] = args.threads;
  j["ranks"] = evaluator->ranks();
  if (evidence) j["evidence"] = evidence_json(*evidence, p_failure, args.prior_weight);
  require_finite(j, "");
  if (!root) return;
  if (args.format == "json") {
    out << j.dump(2) << "\n";
    return;
  }
  print_text(j, out);
  if (evidence) {
    const json& e = j["evidence"];
    out << fmt::format(
        "The record {}/{} {} the model (probability {:.3g} of a record at least this good "
        "under P_f = {:.4g}).\n",
        evidence->successes, evidence->trials,
        e["contradicts_model"].get<bool>() ? "contradicts" : "is consistent with",
        e["record_probability"].get<double>(), p_failure);
    if (e["contradicts_model"].get<bool>()) {
      // Why, in the record's own terms: the failures the model expects against those seen.
      // Which of its parts is off (the threshold's calibration, the spec's scatter, the
      // model) the record cannot say.
      out << fmt::format(
          "Why: the model expects {:.3g} failures in {} trials and the record has {}; the "
          "model's P_f is too high for it: its threshold calibration, the spec's scatter or "
          "the model differ from the tested rounds.\n",
          p_failure * static_cast<double>(evidence->trials), evidence->trials,
          evidence->trials - evidence->successes);
    }
  }
}

void add_reliability(CLI::App& app, const Invocation& invocation) {
  const auto args = std::make_shared<ReliabilityArgs>();
  ReliabilityArgs& a = *args;
  CLI::App* sub = app.add_subcommand(
      "reliability",
      "P(initiation) of the cap under the random inputs of an uncertainty spec: crude Monte "
      "Carlo, FORM, importance sampling, subset simulation or Sobol indices; with field "
      "evidence. Same numbers for any --threads (and MPI ranks).");
  add_option(*sub, "--spec", a.spec_file,
             "Uncertainty spec TOML (default: <data>/uncertainty/trainer_default.toml)")
      ->type_name("FILE");
  add_option(*sub, "--method", a.method, "mc | form | is | subset | sobol")->capture_default_str();
  add_option(*sub, "--samples", a.samples,
             "mc/is: sample limit (10000/2000); subset: per level (1000); sobol: N "
             "(500, N (d + 2) calls)")
      ->check(count_in(1, 100000000))
      ->type_name("N");
  add_option(*sub, "--target-cov", a.target_cov,
             "mc/is: stop when the CoV of P_f is at most X (checked per batch)")
      ->type_name("X");
  add_option(*sub, "--threads", a.threads, "Worker threads")->capture_default_str();
  add_option(*sub, "--seed", a.seed, "Philox key")->capture_default_str();
  add_option(*sub, "--evidence", a.evidence, "Field record SUCCESSES/TRIALS, e.g. 100/100")
      ->type_name("S/N");
  add_option(*sub, "--prior-weight", a.prior_weight,
             "Pseudo-trials n0 of the model in the evidence prior")
      ->capture_default_str();
  sub->add_flag("--local-form", a.local_form,
                "form, is: keep HL-RF's (local) design point; no search for a nearer failure "
                "point");
  add_option(*sub, "--checkpoint", a.checkpoint,
             "mc/is: save the tallies here after each batch; resume from it")
      ->type_name("FILE");
  sub->add_flag("--checkpoint-strict", a.checkpoint_strict,
                "mc/is: refuse (exit 2) a checkpoint of another run instead of starting over");
  add_format_option(*sub, a.format, {"text", "json"});
  sub->callback([args, &invocation] { run_reliability(*args, invocation.out); });
}

}  // namespace soilpen::cli
