// Fit of the resistance law to a cavity-stress table (resistance_law.hpp).
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "soilpen/soil/resistance_law.hpp"

namespace soilpen {

ResistanceFit fit_resistance_law(const std::vector<double>& velocity,
                                 const std::vector<double>& stress, double density,
                                 bool with_linear_term) {
  const std::size_t n = velocity.size();
  if (n != stress.size() || n < 3)
    throw std::invalid_argument("fit_resistance_law: need >= 3 (velocity, stress) pairs");
  // Columns: R (1), B (rho v^2), C (v). Active set: start with all, drop any negative one.
  std::vector<bool> active{true, true, with_linear_term};
  Eigen::Vector3d coef = Eigen::Vector3d::Zero();
  for (int pass = 0; pass < 3; ++pass) {
    std::vector<int> cols;
    for (int j = 0; j < 3; ++j)
      if (active[j]) cols.push_back(j);
    Eigen::MatrixXd a(n, cols.size());
    Eigen::VectorXd b(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double v = velocity[i];
      const double basis[3] = {1.0, density * v * v, v};
      const double w = 1.0 / stress[i];  // relative error
      for (std::size_t k = 0; k < cols.size(); ++k) a(i, k) = basis[cols[k]] * w;
      b(i) = 1.0;
    }
    const Eigen::VectorXd x = a.colPivHouseholderQr().solve(b);
    coef.setZero();
    bool negative = false;
    int most_negative = -1;
    for (std::size_t k = 0; k < cols.size(); ++k) {
      coef(cols[k]) = x(k);
      if (x(k) < 0 && (most_negative < 0 || x(k) < coef(most_negative))) {
        negative = true;
        most_negative = cols[k];
      }
    }
    if (!negative) break;
    active[most_negative] = false;
    coef(most_negative) = 0;
  }
  ResistanceFit fit;
  fit.law.static_Pa = std::max(0.0, coef(0));
  fit.law.inertial_B = std::max(0.0, coef(1));
  fit.law.linear_Pa_s_per_m = std::max(0.0, coef(2));
  fit.law.density_kg_m3 = density;
  fit.with_linear_term = with_linear_term;
  fit.points = static_cast<int>(n);
  double sum2 = 0, max_rel = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double rel = fit.law.normal_stress(velocity[i]) / stress[i] - 1;
    sum2 += rel * rel;
    max_rel = std::max(max_rel, std::abs(rel));
  }
  fit.rms_relative_error = std::sqrt(sum2 / static_cast<double>(n));
  fit.max_relative_error = max_rel;
  return fit;
}

}  // namespace soilpen
