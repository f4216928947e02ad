// Synthetic data from the forward model: observation sets on a shot design with seeded
// Gaussian noise, for recovery tests, examples and (later) hidden-effect tests. Generated
// data are labelled as such wherever they are written; they are never measurements.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "soilpen/fitting/fit.hpp"
#include "soilpen/fitting/observations.hpp"

namespace soilpen {

/// Standard normal deviates from std::mt19937_64 (whose output sequence the C++ standard
/// fixes) by the Box-Muller transform, so a seed gives the same numbers with every standard
/// library (std:: distributions do not).
class NormalStream {
 public:
  explicit NormalStream(std::uint64_t seed) : engine_(seed) {}
  double next();
  /// Uniform in (0, 1): 53 random bits, never 0.
  double uniform();

 private:
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0;
};

/// Shots: every velocity x angle, `replicates` times. The default is the trainer's field
/// batch (docs/physics.md, diagnosis): 35, 45, 52, 57 m/s x 45, 60, 80 deg x 4 shots = 48.
struct ShotDesign {
  std::vector<double> velocities_mps{35, 45, 52, 57};
  std::vector<double> angles_deg{45, 60, 80};
  int replicates = 4;
  /// Throws std::invalid_argument naming the first wrong field and what it expects.
  void validate() const;
  bool valid() const;
};

/// depth_obs = depth_model (1 + relative z1) + absolute_m z2, z ~ N(0, 1) independent.
struct DepthNoise {
  double relative = 0.02;
  double absolute_m = 0;
  std::uint64_t seed = 20261216;
  /// Throws std::invalid_argument naming the first wrong field and what it expects.
  void validate() const;
  bool valid() const;
  /// The noise's standard deviation at a model depth.
  double sigma_m(double depth_m) const;
};

/// The model's depths on the design, with noise. sigma_m is set to the noise's standard
/// deviation when the noise is not zero (has_sigma). A model failure throws NumericalError.
ObservationSet generate_observations(const ForwardSetup& setup, const ShotDesign& design,
                                     const DepthNoise& noise);

/// The set as an observations CSV (data/observations/README.md), `header` lines first as
/// '#' comments.
std::string observations_csv(const ObservationSet& set, const std::vector<std::string>& header);

/// A shot history as CSV in the layout read_shot_history reads (shot and the kind's x, y,
/// sigma columns), with the header lines as `# ` comments.
std::string shot_history_csv(const ShotHistory& history, const std::vector<std::string>& header);

}  // namespace soilpen
