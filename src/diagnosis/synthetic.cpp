#include "soilpen/diagnosis/synthetic.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "numerics/option_check.hpp"

namespace soilpen {

double NormalStream::uniform() {
  // (k + 0.5) / 2^53 for k the top 53 bits: in (0, 1), symmetric.
  return (static_cast<double>(engine_() >> 11) + 0.5) * 0x1.0p-53;
}

double NormalStream::next() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  const double u1 = uniform();
  const double u2 = uniform();
  const double radius = std::sqrt(-2 * std::log(u1));
  spare_ = radius * std::sin(2 * std::numbers::pi * u2);
  has_spare_ = true;
  return radius * std::cos(2 * std::numbers::pi * u2);
}

void ShotDesign::validate() const {
  if (velocities_mps.empty())
    throw std::invalid_argument("ShotDesign.velocities_mps: expected at least one velocity");
  if (angles_deg.empty())
    throw std::invalid_argument("ShotDesign.angles_deg: expected at least one angle");
  if (replicates < 1)
    throw std::invalid_argument(
        fmt::format("ShotDesign.replicates: expected >= 1, got {}", replicates));
  for (const double v : velocities_mps)
    if (!(std::isfinite(v) && v > 0))
      throw std::invalid_argument(
          fmt::format("ShotDesign.velocities_mps: expected velocities > 0 m/s, got {}", v));
  for (const double a : angles_deg)
    if (!(std::isfinite(a) && a > 0 && a <= 90))
      throw std::invalid_argument(
          fmt::format("ShotDesign.angles_deg: expected angles in (0, 90] deg, got {}", a));
}

bool ShotDesign::valid() const {
  return detail::valid_options(*this);
}

void DepthNoise::validate() const {
  if (!(std::isfinite(relative) && relative >= 0 && relative < 0.5))
    throw std::invalid_argument(
        fmt::format("DepthNoise.relative: expected a value in [0, 0.5), got {}", relative));
  if (!(std::isfinite(absolute_m) && absolute_m >= 0))
    throw std::invalid_argument(
        fmt::format("DepthNoise.absolute_m: expected a value >= 0 m, got {}", absolute_m));
}

bool DepthNoise::valid() const {
  return detail::valid_options(*this);
}

double DepthNoise::sigma_m(double depth_m) const {
  return std::hypot(relative * depth_m, absolute_m);
}

ObservationSet generate_observations(const ForwardSetup& setup, const ShotDesign& design,
                                     const DepthNoise& noise) {
  design.validate();
  noise.validate();
  if (!setup.valid()) throw std::invalid_argument("ForwardSetup: invalid");
  const PenetrationModel model(setup.imitator, setup.law);
  NormalStream normal(noise.seed);
  ObservationSet set;
  set.file = "(generated)";
  set.has_sigma = noise.relative > 0 || noise.absolute_m > 0;
  for (const double v : design.velocities_mps) {
    for (const double angle : design.angles_deg) {
      const double depth = model.solve({v, angle}, setup.trajectory).depth_m;
      for (int k = 0; k < design.replicates; ++k) {
        Observation o;
        o.velocity_mps = v;
        o.angle_deg = angle;
        const double z1 = normal.next();
        const double z2 = normal.next();
        o.depth_m = depth * (1 + noise.relative * z1) + noise.absolute_m * z2;
        if (!(o.depth_m > 0)) {
          throw std::invalid_argument(fmt::format(
              "generated depth {} m <= 0 at {} m/s, {} deg: the noise is too large for the "
              "depth {} m",
              o.depth_m, v, angle, depth));
        }
        if (set.has_sigma) o.sigma_m = noise.sigma_m(depth);
        o.shot = fmt::format("v{}_a{}_{}", v, angle, k + 1);
        set.rows.push_back(std::move(o));
      }
    }
  }
  return set;
}

std::string observations_csv(const ObservationSet& set, const std::vector<std::string>& header) {
  std::string csv;
  for (const std::string& line : header) csv += "# " + line + "\n";
  csv += "shot,velocity_mps,angle_deg,depth_m";
  if (set.has_sigma) csv += ",sigma_m";
  for (const std::string& name : set.covariate_names) csv += "," + name;
  csv += "\n";
  for (const Observation& o : set.rows) {
    csv += fmt::format("{},{},{},{:.9g}", o.shot, o.velocity_mps, o.angle_deg, o.depth_m);
    if (set.has_sigma) csv += fmt::format(",{:.6g}", o.sigma_m);
    for (const std::string& name : set.covariate_names)
      csv += fmt::format(",{}", o.covariates.at(name));
    csv += "\n";
  }
  return csv;
}

std::string shot_history_csv(const ShotHistory& history, const std::vector<std::string>& header) {
  std::string csv;
  for (const std::string& line : header) csv += "# " + line + "\n";
  switch (history.kind) {
    case HistoryKind::force_vs_depth:
      csv += "shot,depth_m,force_N,sigma_N\n";
      break;
    case HistoryKind::velocity_vs_time:
      csv += "shot,t_s,velocity_mps,sigma_mps\n";
      break;
    case HistoryKind::deceleration_vs_time:
      csv += "shot,t_s,deceleration_mps2,sigma_mps2\n";
      break;
  }
  for (std::size_t i = 0; i < history.x.size(); ++i) {
    csv += fmt::format("{},{:.9g},{:.9g},{:.6g}\n", history.shot, history.x[i], history.y[i],
                       history.sigma[i]);
  }
  return csv;
}

}  // namespace soilpen
