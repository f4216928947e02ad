// The candidate causes of the diagnosis (discrepancy.hpp): one small type per physical
// extension of the baseline, and the link of shot histories to their observations.
#include <fmt/format.h>

#include <algorithm>
#include <limits>
#include <memory>
#include <stdexcept>

#include "soilpen/diagnosis/discrepancy.hpp"
#include "soilpen/errors.hpp"
#include "soilpen/penetration/planar.hpp"

namespace soilpen {

// ---- Candidates --------------------------------------------------------------------------

std::string Candidate::not_applicable(const DiagnosisData&) const {
  return {};
}

std::vector<std::vector<double>> Candidate::starts(const DiagnosisData& data,
                                                   const ForwardSetup& setup) const {
  std::vector<double> start;
  for (const FreeConstant& c : constants(data, setup)) start.push_back(c.initial);
  return {start};
}

std::string Candidate::effect_error(const std::vector<double>& values,
                                    const ForwardSetup& setup) const {
  const std::size_t need = constants(DiagnosisData{}, setup).size();
  if (values.size() == need) return {};
  return fmt::format("hidden effect '{}' needs {} value(s), got {}", name(), need, values.size());
}

namespace {

constexpr double kGravity = 9.80665;

double max_depth(const DiagnosisData& data) {
  double m = 0;
  for (const Observation& o : data.observations.rows) m = std::max(m, o.depth_m);
  return m;
}

/// rate: a velocity-linear resistance C vn added to the law (strain-rate effects).
class RateCandidate final : public Candidate {
 public:
  std::string name() const override { return "rate"; }
  std::string physics() const override {
    return "velocity-linear (strain-rate) resistance C vn; signature: a trend with velocity";
  }
  std::vector<FreeConstant> constants(const DiagnosisData&,
                                      const ForwardSetup& setup) const override {
    // C may also be below the base law's value (down to 0 in all).
    return {{"C_Pa_s_per_m", 0.0, -setup.law.linear_Pa_s_per_m, 1e6, 1e4}};
  }
  void apply(const std::vector<double>& extra, const Observation&, ShotModel& m) const override {
    m.law.linear_Pa_s_per_m += extra[0];
  }
};

/// moisture_cohesion: wet soil gains cohesion, R + c moisture.
class MoistureCandidate final : public Candidate {
 public:
  std::string name() const override { return "moisture_cohesion"; }
  std::string physics() const override {
    return "static strength grows with the moisture covariate, R + c moisture; signature: "
           "residuals correlate with moisture";
  }
  std::vector<FreeConstant> constants(const DiagnosisData&, const ForwardSetup&) const override {
    return {{"c_Pa_per_moisture", 0.0, 0.0, 5e7, 1e5}};
  }
  std::string not_applicable(const DiagnosisData& data) const override {
    const auto& names = data.observations.covariate_names;
    if (std::find(names.begin(), names.end(), "moisture") == names.end())
      return "the observations have no 'moisture' column";
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const Observation& o : data.observations.rows) {
      lo = std::min(lo, o.covariates.at("moisture"));
      hi = std::max(hi, o.covariates.at("moisture"));
    }
    if (!(hi > lo)) return "the 'moisture' column is the same for every shot";
    return {};
  }
  void apply(const std::vector<double>& extra, const Observation& shot,
             ShotModel& m) const override {
    // R stays >= 0: a negative total static strength is not a resistance.
    m.law.static_Pa = std::max(0.0, m.law.static_Pa + extra[0] * shot.covariates.at("moisture"));
  }
};

/// datum_offset: depths measured from a shifted datum (e.g. to the tail): depth + d.
class DatumCandidate final : public Candidate {
 public:
  std::string name() const override { return "datum_offset"; }
  std::string physics() const override {
    return "depths read from a shifted datum, depth + d; signature: a constant offset";
  }
  std::vector<FreeConstant> constants(const DiagnosisData& data,
                                      const ForwardSetup&) const override {
    const double span = std::max(0.05, max_depth(data));
    return {{"d_m", 0.0, -span, span, 0.01}};
  }
  void apply(const std::vector<double>& extra, const Observation&, ShotModel& m) const override {
    m.depth_offset_m += extra[0];
  }
};

/// overburden: static strength grows with depth, R(z) = R + k rho g z (z the depth of each
/// surface element; confinement by the soil's own weight).
class OverburdenCandidate final : public Candidate {
 public:
  std::string name() const override { return "overburden"; }
  std::string physics() const override {
    return "static strength grows with depth, R + k rho g z; signature: deep shots "
           "over-predicted";
  }
  std::vector<FreeConstant> constants(const DiagnosisData&, const ForwardSetup&) const override {
    return {{"k", 0.0, 0.0, 5000.0, 10.0}};
  }
  void apply(const std::vector<double>& extra, const Observation&, ShotModel& m) const override {
    m.law.static_gradient_Pa_per_m += extra[0] * m.law.density_kg_m3 * kGravity;
  }
};

/// surface_layer: a top layer (crust, root mat) of thickness h with its own extra static
/// strength.
class SurfaceLayerCandidate final : public Candidate {
 public:
  std::string name() const override { return "surface_layer"; }
  std::string physics() const override {
    return "a top layer of thickness h with extra static strength; signature: an offset, "
           "largest at low velocity";
  }
  std::vector<FreeConstant> constants(const DiagnosisData& data,
                                      const ForwardSetup&) const override {
    const double depth = std::max(0.05, max_depth(data));
    return {{"h_m", 0.25 * depth, 0.002, depth, 0.01}, {"layer_Pa", 0.0, 0.0, 2e7, 1e5}};
  }
  std::vector<std::vector<double>> starts(const DiagnosisData& data,
                                          const ForwardSetup&) const override {
    const double depth = std::max(0.05, max_depth(data));
    return {{0.1 * depth, 0.0}, {0.3 * depth, 0.0}, {0.6 * depth, 0.0}};
  }
  void apply(const std::vector<double>& extra, const Observation&, ShotModel& m) const override {
    m.law.layer_thickness_m = extra[0];
    m.law.layer_static_Pa = extra[1];
  }
  std::size_t size_index() const override { return 0; }
};

/// oblique_rotation: the body pitches at oblique entry - the planar (3-DOF) model instead
/// of the straight path, with the same R and B and the body's centre of mass G (from the
/// tip) free. G is what the pitching depends on most and what the imitator files least
/// know (planar.hpp: derived for a uniform solid unless given), so it is fitted; it starts
/// at the imitator's own value. Bounds 0.2 - 0.8 of the overall length: G inside the front
/// fifth would put most of the mass in the nose tip (the trainer's ogive ends at 0.28 of
/// the length), inside the rear fifth most of it in the tail, where a finned round with its
/// centre of pressure at the fins would be statically unstable in flight; the bounds also
/// keep G off the body's ends, where mass_properties refuses it.
class ObliqueRotationCandidate final : public Candidate {
 public:
  static constexpr double kForward = 0.2, kAft = 0.8;  // of the overall length

  std::string name() const override { return "oblique_rotation"; }
  std::string physics() const override {
    return "the body pitches at oblique entry (planar model, centre of mass free); signature: "
           "a trend with angle, shallow angles over-predicted";
  }
  std::vector<FreeConstant> constants(const DiagnosisData&,
                                      const ForwardSetup& setup) const override {
    const double length = setup.imitator.length_m;
    const double lower = kForward * length, upper = kAft * length;
    const double own = mass_properties(setup.imitator).centre_of_mass_from_tip_m;
    return {
        {"centre_of_mass_from_tip_m", std::clamp(own, lower, upper), lower, upper, 0.1 * length}};
  }
  std::string not_applicable(const DiagnosisData& data) const override {
    const auto& rows = data.observations.rows;
    for (const Observation& o : rows) {
      if (o.angle_deg != rows.front().angle_deg) return {};
    }
    return fmt::format(
        "every shot is at {} deg: the planar and the straight model then differ only by a "
        "factor the fitted R and B absorb (shots at two or more angles are needed)",
        rows.empty() ? 0.0 : rows.front().angle_deg);
  }
  /// No value: the imitator's own centre of mass; one: a centre of mass inside the bounds.
  std::string effect_error(const std::vector<double>& values,
                           const ForwardSetup& setup) const override {
    if (values.empty()) return {};
    if (values.size() > 1) {
      return fmt::format(
          "hidden effect 'oblique_rotation' takes one value (the centre of mass from the tip, "
          "m) or none (the imitator's own), got {}",
          values.size());
    }
    const FreeConstant c = constants(DiagnosisData{}, setup).front();
    if (values[0] >= c.lower && values[0] <= c.upper) return {};
    return fmt::format(
        "hidden effect 'oblique_rotation': centre_of_mass_from_tip_m = {} m is outside the "
        "body: expected {} to {} m ({} to {} of the imitator's length {} m)",
        values[0], c.lower, c.upper, kForward, kAft, setup.imitator.length_m);
  }
  void apply(const std::vector<double>& extra, const Observation&, ShotModel& m) const override {
    m.planar = true;
    if (!extra.empty()) m.centre_of_mass_from_tip_m = extra[0];
  }
};

}  // namespace

const std::vector<std::string>& candidate_names() {
  static const std::vector<std::string> names{"overburden",        "rate",
                                              "oblique_rotation",  "surface_layer",
                                              "moisture_cohesion", "datum_offset"};
  return names;
}

std::unique_ptr<Candidate> make_candidate(const std::string& name) {
  if (name == "rate") return std::make_unique<RateCandidate>();
  if (name == "moisture_cohesion") return std::make_unique<MoistureCandidate>();
  if (name == "datum_offset") return std::make_unique<DatumCandidate>();
  if (name == "overburden") return std::make_unique<OverburdenCandidate>();
  if (name == "surface_layer") return std::make_unique<SurfaceLayerCandidate>();
  if (name == "oblique_rotation") return std::make_unique<ObliqueRotationCandidate>();
  std::string known;
  for (const auto& n : candidate_names()) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument(
      fmt::format("unknown candidate cause '{}': expected one of {}", name, known));
}

// ---- Data --------------------------------------------------------------------------------

DiagnosisData link_histories(ObservationSet observations, std::vector<ShotHistory> histories) {
  DiagnosisData data;
  for (const ShotHistory& h : histories) {
    std::vector<std::size_t> matches;
    for (std::size_t i = 0; i < observations.rows.size(); ++i) {
      if (observations.rows[i].shot == h.shot) matches.push_back(i);
    }
    if (matches.size() != 1) {
      throw InputError(h.file, 0, "shot",
                       fmt::format("a shot id found exactly once in the observations ({}), "
                                   "got '{}' {} times",
                                   observations.file, h.shot, matches.size()));
    }
    data.history_shot.push_back(matches.front());
  }
  data.observations = std::move(observations);
  data.histories = std::move(histories);
  return data;
}

}  // namespace soilpen
