// Checkpoints of the sampling methods (checkpoint.hpp).
#include "soilpen/reliability/checkpoint.hpp"

#include <fmt/format.h>
#include <sys/stat.h>

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <system_error>

#include "soilpen/errors.hpp"
#include "soilpen/io/io.hpp"
#include "soilpen/soil/soil.hpp"

namespace soilpen {

namespace {

using json = nlohmann::ordered_json;
namespace fs = std::filesystem;

constexpr const char* kFormat = "soilpen-reliability-checkpoint-2";
constexpr const char* kOldFormat = "soilpen-reliability-checkpoint-1";
// Counts up to 2^53 convert to double exactly (P_f = k / N); no run comes near it.
constexpr std::uint64_t kMaxCount = std::uint64_t{1} << 53;
// Bound on the file read: a checkpoint holds the tallies and the listed solver failures.
constexpr std::uintmax_t kMaxBytes = std::uintmax_t{256} << 20;

std::string hex(double x) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%a", x);
  return buffer;
}

// The identity of a run: the caller's items, then the method's options.
RunIdentity identity_of(const CheckpointOptions& c, const char* method, int dimension,
                        std::uint64_t seed, std::uint64_t batch) {
  RunIdentity id = c.identity;
  id.emplace_back("method", method);
  id.emplace_back("dimension", std::to_string(dimension));
  id.emplace_back("seed", std::to_string(seed));
  id.emplace_back("batch", std::to_string(batch));
  return id;
}

RunIdentity identity_of(const CheckpointOptions& c, const MonteCarloOptions& o, int d) {
  RunIdentity id = identity_of(c, "mc", d, o.seed, o.batch);
  id.emplace_back("confidence", hex(o.confidence));
  return id;
}

RunIdentity identity_of(const CheckpointOptions& c, const ImportanceOptions& o, int d,
                        std::span<const double> centre) {
  RunIdentity id = identity_of(c, "is", d, o.seed, o.batch);
  std::string text;
  for (double x : centre) {  // piece by piece: GCC 12 warns falsely (-Wrestrict) on "" + string
    if (!text.empty()) text += ' ';
    text += hex(x);
  }
  id.emplace_back("centre_u", text);
  return id;
}

// Reads a checkpoint's fields, naming the file and the dotted key of what is wrong.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}
  [[noreturn]] void fail(const std::string& key, const std::string& expected) const {
    throw InputError(file_, 0, key, expected);
  }
  const json& at(const json& j, const std::string& prefix, const char* key,
                 const char* what) const {
    const std::string name = prefix.empty() ? key : prefix + "." + key;
    if (!j.is_object() || !j.contains(key)) fail(name, fmt::format("{} (missing)", what));
    return j[key];
  }
  std::uint64_t count(const json& j, const std::string& prefix, const char* key) const {
    const json& v = at(j, prefix, key, "a count");
    if (!v.is_number_unsigned() || v.get<std::uint64_t>() > kMaxCount)
      fail(prefix + "." + key, fmt::format("a whole number in [0, 2^53], got {}", v.dump()));
    return v.get<std::uint64_t>();
  }
  double sum(const json& j, const std::string& prefix, const char* key) const {
    const json& v = at(j, prefix, key, "a sum");
    if (!v.is_number() || !std::isfinite(v.get<double>()) || v.get<double>() < 0)
      fail(prefix + "." + key, fmt::format("a finite sum >= 0, got {}", v.dump()));
    return v.get<double>();
  }
  // The listed solver failures: indices increasing and below `samples`, u of the dimension.
  std::vector<SolverFailure> failures(const json& j, std::uint64_t samples, int d) const {
    const json& list = at(j, "state", "solver_failures", "a list of solver failures");
    if (!list.is_array()) fail("state.solver_failures", "a list of solver failures");
    std::vector<SolverFailure> out;
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string p = fmt::format("state.solver_failures[{}]", i);
      SolverFailure f;
      f.index = count(list[i], p, "index");
      if (f.index >= samples || (!out.empty() && f.index <= out.back().index))
        fail(p + ".index",
             fmt::format("an index increasing over the list and below samples = {}, got {}",
                         samples, f.index));
      const json& u = at(list[i], p, "u", "the point u");
      if (!u.is_array() || u.size() != static_cast<std::size_t>(d))
        fail(p + ".u", fmt::format("{} finite numbers", d));
      for (const json& x : u) {
        if (!x.is_number() || !std::isfinite(x.get<double>()))
          fail(p + ".u", fmt::format("{} finite numbers", d));
        f.u.push_back(x.get<double>());
      }
      const json& m = at(list[i], p, "message", "the solver's message");
      if (!m.is_string()) fail(p + ".message", "the solver's message (a string)");
      f.message = m.get<std::string>();
      out.push_back(std::move(f));
    }
    return out;
  }
  // The sample count: a whole number of batches, or the sample limit of the run that wrote it
  // (its last batch may be short), and at most that limit.
  std::uint64_t samples(const json& state, std::uint64_t batch) const {
    const std::uint64_t n = count(state, "state", "samples");
    const std::uint64_t limit = count(state, "state", "max_samples");
    if (n == 0 || n > limit || (n % batch != 0 && n != limit))
      fail("state.samples",
           fmt::format("a count > 0 of whole batches of {} or the run's limit max_samples = {}, "
                       "got {}",
                       batch, limit, n));
    return n;
  }

 private:
  std::string file_;
};

// The content the checksum covers, as written.
std::string content_text(const json& format, const json& identity, const json& state) {
  return json{{"format", format}, {"identity", identity}, {"state", state}}.dump();
}

json identity_json(const RunIdentity& id) {
  json j = json::object();
  for (const auto& [key, value] : id) j[key] = value;
  return j;
}

// Refuses a checkpoint path that is one of the run's inputs.
void refuse_input(const CheckpointOptions& c) {
  for (const fs::path& input : c.inputs) {
    std::error_code ec;
    if (fs::equivalent(c.file, input, ec) && !ec)
      throw InputError(
          c.file.string(), 0, "",
          fmt::format("a checkpoint file that is not an input of the run ({})", input.string()));
  }
}

// The parsed checkpoint: the state's JSON when it may be resumed.
struct Opened {
  std::optional<json> state;
  std::vector<std::string> warnings;
};

// Everything but the method's tallies: the file, its format, checksum and identity.
template <class ParseState>
Opened open(const CheckpointOptions& c, const RunIdentity& id, const ParseState& parse_state) {
  Opened out;
  c.validate();
  if (c.file.empty()) return out;
  refuse_input(c);
  const std::string file = c.file.string();
  const std::optional<std::string> text = read_regular_file(c.file, kMaxBytes);
  if (!text) return out;
  const Reader r(file);
  json j;
  try {
    j = json::parse(*text);
  } catch (const json::exception& e) {
    r.fail("", fmt::format("a checkpoint written by soilpen (JSON: {})", e.what()));
  }
  if (!j.is_object() || !j.contains("format"))
    r.fail("format", fmt::format("a checkpoint of format {}", kFormat));
  // A different reason to start over, or to refuse under `strict`.
  std::string changed;
  if (j["format"] == kOldFormat) {
    changed = "it is of the older format 1, which does not identify its inputs and program";
  } else if (j["format"] != kFormat) {
    r.fail("format", fmt::format("a checkpoint of format {}, got {}", kFormat, j["format"].dump()));
  } else {
    const json& identity = r.at(j, "", "identity", "the run's identity");
    if (!identity.is_object()) r.fail("identity", "the run's identity (an object of texts)");
    for (const auto& [key, value] : identity.items())
      if (!value.is_string()) r.fail("identity." + key, "a text");
    const json& state = r.at(j, "", "state", "the tallies");
    parse_state(r, state);  // malformed tallies fail here, whatever else changed
    const json& sum = r.at(j, "", "content_sha256", "the SHA-256 of the content");
    if (!sum.is_string()) r.fail("content_sha256", "the SHA-256 of the content (64 hex digits)");
    if (sum.get<std::string>() != sha256_hex(content_text(j["format"], identity, state))) {
      changed = "its content does not match its SHA-256 (edited or damaged)";
    } else {
      for (const auto& [key, value] : id) {
        if (identity.contains(key) && identity[key] == value) continue;
        changed += fmt::format("{}{}", changed.empty() ? "" : ", ", key);
      }
      for (const auto& item : identity.items()) {
        // A named copy: clang 14 cannot capture a structured binding in a lambda.
        const std::string key = item.key();
        if (std::none_of(id.begin(), id.end(), [&](const auto& p) { return p.first == key; }))
          changed += fmt::format("{}{}", changed.empty() ? "" : ", ", key);
      }
      if (!changed.empty()) changed = "it is of another run (" + changed + " differ)";
    }
    if (changed.empty()) out.state = state;
  }
  if (!changed.empty()) {
    if (c.strict)
      throw InputError(file, 0, "",
                       fmt::format("a checkpoint of this run to resume, but {}; delete it to "
                                   "start over",
                                   changed));
    out.warnings.push_back(fmt::format(
        "checkpoint {}: {}: starting over (it is replaced after the first batch)", file, changed));
  }
  return out;
}

void check_writable(const CheckpointOptions& c) {
  struct stat st {};
  if (::lstat(c.file.c_str(), &st) == 0 && !S_ISREG(st.st_mode))
    throw InputError(c.file.string(), 0, "",
                     "a regular file to write the checkpoint to (not a link, FIFO or device)");
}

void write(const CheckpointOptions& c, const RunIdentity& id, const json& state) {
  if (c.file.empty()) return;
  check_writable(c);
  const json format = kFormat, identity = identity_json(id);
  json j = {{"format", format}, {"identity", identity}, {"state", state}};
  j["content_sha256"] = sha256_hex(content_text(format, identity, state));
  write_file_atomically(c.file, j.dump(1) + "\n");
}

json failures_json(const std::vector<SolverFailure>& failures) {
  json list = json::array();
  for (const SolverFailure& f : failures)
    list.push_back({{"index", f.index}, {"u", f.u}, {"message", f.message}});
  return list;
}

template <class State, class Options>
void note_more_than_asked(Resume<State>& out, const CheckpointOptions& c, const Options& o) {
  if (!out.state || out.state->samples <= o.max_samples) return;
  out.holds_more_than_asked = true;
  out.warnings.push_back(fmt::format(
      "checkpoint {} holds {} samples, more than the {} asked for: its tally of {} samples "
      "is reported",
      c.file.string(), out.state->samples, o.max_samples, out.state->samples));
}

}  // namespace

void CheckpointOptions::validate() const {
  for (const auto& [key, value] : identity)
    if (key.empty() || key == "method" || key == "dimension" || key == "seed" || key == "batch")
      throw std::invalid_argument(fmt::format(
          "CheckpointOptions.identity: expected keys other than the method's own, got '{}'", key));
}

RunIdentity spec_identity(const UncertaintySpec& spec) {
  const Soil soil = read_soil(spec.soil_file);
  const std::string hydrostat =
      soil.hydrostat && !soil.hydrostat->source.empty() && soil.hydrostat->source != soil.source
          ? sha256_file(soil.hydrostat->source)
          : "-";
  const std::string program = program_identity();
  return {{"spec_sha256", sha256_file(spec.file)},
          {"soil_sha256", sha256_file(spec.soil_file)},
          {"hydrostat_sha256", hydrostat},
          {"imitator_sha256", sha256_file(spec.imitator_file)},
          {"program", program.empty() ? "unknown" : program}};
}

Resume<MonteCarloState> load_checkpoint(const CheckpointOptions& c, const MonteCarloOptions& o,
                                        int d) {
  o.validate();
  MonteCarloState s;
  const auto parse = [&](const Reader& r, const json& state) {
    s.samples = r.samples(state, o.batch);
    s.failures = r.count(state, "state", "failures");
    if (s.failures > s.samples)
      r.fail("state.failures",
             fmt::format("failures <= samples = {}, got {}", s.samples, s.failures));
    s.solver_failures = r.failures(state, s.samples, d);
    if (s.solver_failures.size() > s.failures)
      r.fail("state.solver_failures",
             fmt::format("at most failures = {} solver failures (each is one), got {}", s.failures,
                         s.solver_failures.size()));
  };
  Opened opened = open(c, identity_of(c, o, d), parse);
  Resume<MonteCarloState> out;
  out.warnings = std::move(opened.warnings);
  if (opened.state) out.state = std::move(s);
  note_more_than_asked(out, c, o);
  return out;
}

Resume<ImportanceState> load_checkpoint(const CheckpointOptions& c, const ImportanceOptions& o,
                                        int d, std::span<const double> centre) {
  o.validate();
  ImportanceState s;
  const auto parse = [&](const Reader& r, const json& state) {
    s.samples = r.samples(state, o.batch);
    s.hits = r.count(state, "state", "hits");
    if (s.hits > s.samples)
      r.fail("state.hits", fmt::format("hits <= samples = {}, got {}", s.samples, s.hits));
    s.sum_w = r.sum(state, "state", "sum_w");
    s.sum_w2 = r.sum(state, "state", "sum_w2");
    // Weights are > 0 but may underflow: no hits, no weight; a weight, some hit.
    if ((s.hits == 0 && (s.sum_w > 0 || s.sum_w2 > 0)) || (s.sum_w > 0 && !(s.sum_w2 > 0)))
      r.fail("state.sum_w", "sums of the weights of the hits (0 without hits)");
    // Cauchy-Schwarz: (sum w)^2 <= hits sum w^2, up to the sums' rounding.
    const double h = static_cast<double>(s.hits);
    if (s.sum_w * s.sum_w > h * s.sum_w2 * (1 + 1e-9))
      r.fail("state.sum_w2", fmt::format("sum_w2 >= sum_w^2 / hits = {:.17g}, got {:.17g}",
                                         s.sum_w * s.sum_w / h, s.sum_w2));
    s.solver_failures = r.failures(state, s.samples, d);
    if (s.solver_failures.size() > s.hits)
      r.fail("state.solver_failures",
             fmt::format("at most hits = {} solver failures (each is a hit), got {}", s.hits,
                         s.solver_failures.size()));
  };
  Opened opened = open(c, identity_of(c, o, d, centre), parse);
  Resume<ImportanceState> out;
  out.warnings = std::move(opened.warnings);
  if (opened.state) out.state = std::move(s);
  note_more_than_asked(out, c, o);
  return out;
}

void save_checkpoint(const CheckpointOptions& c, const MonteCarloOptions& o, int d,
                     const MonteCarloState& s) {
  write(c, identity_of(c, o, d),
        {{"samples", s.samples},
         {"failures", s.failures},
         {"max_samples", std::max(o.max_samples, s.samples)},
         {"solver_failures", failures_json(s.solver_failures)}});
}

void save_checkpoint(const CheckpointOptions& c, const ImportanceOptions& o, int d,
                     std::span<const double> centre, const ImportanceState& s) {
  write(c, identity_of(c, o, d, centre),
        {{"samples", s.samples},
         {"hits", s.hits},
         {"sum_w", s.sum_w},
         {"sum_w2", s.sum_w2},
         {"max_samples", std::max(o.max_samples, s.samples)},
         {"solver_failures", failures_json(s.solver_failures)}});
}

}  // namespace soilpen
