// The 1-D trajectory's fixed-rate samples (for the CFC filter and the history), the filter
// and the result (trajectory_solve.hpp).
#include <algorithm>
#include <cmath>
#include <limits>
#include <span>

#include "penetration/sample_bound.hpp"
#include "penetration/trajectory_solve.hpp"
#include "soilpen/penetration/filter.hpp"

namespace soilpen::trajectory_detail {

void TrajectorySolve::reserve_samples() {
  if (!sampling_) return;
  // The grid up to t_max and the stop sample (growing by push_back costs ~8 reallocations
  // of each history at the default 20 ms and 10 kHz).
  // Up to 65538 samples in advance (6.5 s at 10 kHz); a longer run grows the vectors.
  const auto expected = static_cast<std::size_t>(
      std::min({options_.t_max_s / dt_ + 2, static_cast<double>(options_.max_samples), 65538.0}));
  for (auto* h : {&t_samples_, &path_samples_, &speed_samples_, &force_samples_})
    h->reserve(expected);
  if (cap_)
    for (auto* h : {&face_samples_, &crush_samples_, &cap_energy_samples_}) h->reserve(expected);
}

void TrajectorySolve::record(double t, const double* y) {
  if (sampling_)
    detail::check_sample_bound(t_samples_.size(), options_.max_samples, options_.t_max_s,
                               options_.sample_rate_hz);
  t_samples_.push_back(t);
  path_samples_.push_back(y[kPath]);
  speed_samples_.push_back(y[kSpeed]);
  if (cap_) {
    const CapForces f = cap_forces(y);
    force_samples_.push_back(f.face + f.body);
    face_samples_.push_back(f.face);
    crush_samples_.push_back(y[kCrush]);
    cap_energy_samples_.push_back(y[kCapEnergy]);
  } else {
    force_samples_.push_back(nose_force(y[kPath], y[kSpeed]));
  }
}

void TrajectorySolve::note_face_peak(double t, double path, double face) {
  if (face > cap_result_.peak_face_force_N) {
    cap_result_.peak_face_force_N = face;
    cap_result_.peak_face_force_time_s = t;
    cap_result_.peak_face_force_path_m = path;
  }
}

// The last sample: the stop itself, unless it falls on the sampling grid.
void TrajectorySolve::record_stop_sample() {
  if (reason_ == StopReason::at_rest) {  // the root, not its round-off
    y_end_[kSpeed] = 0;
    if (cap_ && cap_->inertial() && !face_sliding_) y_end_[kFaceSpeed] = 0;  // moves with it
  }
  if (!sampling_ || !(t_ > t_samples_.back() + 1e-6 * dt_)) return;
  record(t_, y_end_);
  // At rest the soil still holds the body with its static strength: the force's limit
  // as v -> 0+, not the zero of v = 0 exactly.
  if (reason_ == StopReason::at_rest) {
    double y_rest[kMaxState];
    std::copy(y_end_, y_end_ + n_, y_rest);
    y_rest[kSpeed] = std::numeric_limits<double>::min();
    force_samples_.back() = total_force(y_rest);
  }
  off_grid_stop_sample_ = true;
}

// The final state, the energies and the cap's values (from its settling point when there
// was one).
void TrajectorySolve::assemble() {
  TrajectoryResult& result = result_;
  const double crush_end = cap_ ? y_end_[kCrush] : 0.0;
  if (cap_ && cap_forces(y_end_).crush_rate > 0)  // still crushing when the run ended
    cap_result_.crush_complete_at_depth_m = (y_end_[kPath] + crush_end) * sin_angle_;
  result.time_s = t_;
  result.path_m = y_end_[kPath];
  result.depth_m = result.path_m * sin_angle_;
  result.final_velocity_mps = y_end_[kSpeed];
  result.final_kinetic_energy_J = 0.5 * mass_ * y_end_[kSpeed] * y_end_[kSpeed];
  result.soil_work_J = y_end_[kWork];
  result.gravity_work_J = mass_ * drive_ * (result.path_m + crush_end);  // the body's travel
  if (cap_ && cap_->inertial()) {  // the face travels the path, the body path + crush
    const double u = y_end_[kFaceSpeed], v = y_end_[kSpeed];
    result.final_kinetic_energy_J = 0.5 * (cap_->body_mass * v * v + cap_->face_mass * u * u);
    result.gravity_work_J -= cap_->face_mass * drive_ * crush_end;
  }
  const double cap_energy = cap_ ? y_end_[kCapEnergy] : 0.0;
  result.energy_balance_rel_error =
      std::abs(result.impact_energy_J + result.gravity_work_J - result.soil_work_J - cap_energy -
               result.final_kinetic_energy_J) /
      result.impact_energy_J;
  result.stop_reason = reason_;
  if (!cap_) return;
  const double cap_crush = cap_settled_ ? settled_crush_ : crush_end;
  const CapSpec& spec = cap_->law.spec();
  const double energy = cap_settled_ ? settled_energy_ : cap_energy;
  cap_result_.energy_J = energy;
  cap_result_.energy_fraction = energy / result.impact_energy_J;
  cap_result_.crush_m = cap_crush;
  cap_result_.stud_displacement_m = cap_crush;
  cap_result_.criterion = spec.criterion;
  cap_result_.energy_threshold_J = spec.initiation_threshold_J();
  if (spec.criterion == InitiationCriterion::stud_contact) {
    // The stud's energy at the capsule: 1/2 m_s v_contact^2 when it got there, else none.
    cap_result_.criterion_energy_J = cap_result_.stud_reached_capsule
                                         ? spec.stud.contact_energy_J(cap_result_.stud_velocity_mps)
                                         : 0.0;
    cap_result_.margin_J = cap_result_.criterion_energy_J - cap_result_.energy_threshold_J;
    cap_result_.initiated = cap_result_.stud_reached_capsule && cap_result_.margin_J >= 0;
    return;
  }
  cap_result_.criterion_energy_J = energy;
  cap_result_.margin_J = cap_result_.criterion_energy_J - cap_result_.energy_threshold_J;
  cap_result_.initiated = cap_result_.margin_J >= 0 && (spec.stud_travel_threshold_m == 0 ||
                                                        cap_crush >= spec.stud_travel_threshold_m);
}

// CFC filter on the uniformly sampled forces (without an off-grid stop sample), the peaks
// and the history.
void TrajectorySolve::filter_and_history() {
  TrajectoryResult& result = result_;
  const std::size_t uniform_count = force_samples_.size() - (off_grid_stop_sample_ ? 1 : 0);
  auto filter_uniform = [&](const std::vector<double>& samples) {
    return cfc_filter(std::span<const double>(samples.data(), uniform_count), dt_, options_.filter);
  };
  const std::vector<double> filtered =
      !sampling_ ? std::vector<double>{} : filter_uniform(force_samples_);
  for (double f : force_samples_) peak_ = std::max(peak_, f);
  result.peak_force_N = peak_;
  result.peak_force_filtered_N =
      filtered.empty() ? 0.0 : *std::max_element(filtered.begin(), filtered.end());
  std::vector<double> face_filtered;
  if (cap_) {
    if (sampling_) face_filtered = filter_uniform(face_samples_);
    result.cap = cap_result_;
  }
  if (!options_.record_history) return;
  result.history.reserve(force_samples_.size());
  for (std::size_t i = 0; i < force_samples_.size(); ++i) {
    const double f = force_samples_[i];
    const double filtered_f = i < filtered.size() ? filtered[i] : filtered.back();
    TrajectorySample sample{t_samples_[i],     path_samples_[i],    path_samples_[i] * sin_angle_,
                            speed_samples_[i], -f / mass_ + drive_, f,
                            filtered_f};
    if (cap_) {
      sample.cap_force_N = face_samples_[i];
      sample.cap_force_filtered_N =
          i < face_filtered.size() ? face_filtered[i] : face_filtered.back();
      sample.cap_crush_m = crush_samples_[i];
      sample.cap_energy_J = cap_energy_samples_[i];
    }
    result.history.push_back(sample);
  }
}

}  // namespace soilpen::trajectory_detail
