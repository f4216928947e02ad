// Sobol indices (reliability.hpp).
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "methods_detail.hpp"
#include "soilpen/errors.hpp"
#include "soilpen/reliability/reliability.hpp"
#include "soilpen/reliability/uncertainty.hpp"

namespace soilpen {

using namespace reliability_detail;

// ---------------------------------------------------------------------------------------
// Sobol indices
// ---------------------------------------------------------------------------------------

void SobolOptions::validate() const {
  check_option(samples >= 2, "SobolOptions.samples", "N >= 2", samples);
}

bool SobolOptions::valid() const { return valid_options(*this); }

SobolResult sobol_indices(int d, const LimitStateFunction& g, const Evaluator& evaluator,
                          const SobolOptions& options, const ProgressFunction& progress) {
  options.validate();
  const std::uint64_t n = options.samples;
  const PhiloxStream sa(options.seed, kStreamSobolA), sb(options.seed, kStreamSobolB);
  // Point j of row i: j = 0 A, 1 B, 2 + k A with column k from B.
  const std::uint64_t per_row = static_cast<std::uint64_t>(d) + 2;
  auto point = [&](std::uint64_t idx, std::span<double> u) {
    const std::uint64_t i = idx / per_row, j = idx % per_row;
    if (j == 1) {
      sb.normals(i, u);
      return;
    }
    sa.normals(i, u);
    if (j >= 2) {
      std::vector<double> bu(d);
      sb.normals(i, bu);
      u[j - 2] = bu[j - 2];
    }
  };
  SobolResult r;
  std::vector<double> fa(n), fb(n), fab(n * d);
  // In batches of rows, for progress and memory of the evaluations.
  const std::uint64_t rows_per_batch = 256;
  for (std::uint64_t row0 = 0; row0 < n; row0 += rows_per_batch) {
    const std::uint64_t rows = std::min(rows_per_batch, n - row0);
    const auto ev = evaluator.evaluate(
        rows * per_row, d,
        [&](std::uint64_t i, std::span<double> u) { point(row0 * per_row + i, u); }, g);
    r.model_calls += rows * per_row;
    for (std::uint64_t i = 0; i < rows * per_row; ++i) {
      if (!ev[i].ok()) {
        std::vector<double> u(d);
        point(row0 * per_row + i, u);
        std::string where;
        for (double x : u) where += (where.empty() ? "" : ", ") + std::to_string(x);
        throw NumericalError("Sobol: the limit state failed at sample " +
                             std::to_string(row0 * per_row + i) + ", u = (" + where +
                             "): " + ev[i].error);
      }
      const std::uint64_t row = row0 + i / per_row, j = i % per_row;
      if (j == 0)
        fa[row] = ev[i].g;
      else if (j == 1)
        fb[row] = ev[i].g;
      else
        fab[row * d + (j - 2)] = ev[i].g;
    }
    if (progress) progress(row0 + rows, n, 0);
  }
  // Mean and variance over A and B together (2N values), by a shifted sum for accuracy.
  const double shift = fa[0];
  double s1 = 0, s2 = 0;
  for (std::uint64_t i = 0; i < n; ++i) {
    s1 += (fa[i] - shift) + (fb[i] - shift);
    s2 += (fa[i] - shift) * (fa[i] - shift) + (fb[i] - shift) * (fb[i] - shift);
  }
  const double m = 2.0 * static_cast<double>(n);
  r.mean = shift + s1 / m;
  r.variance = (s2 - s1 * s1 / m) / (m - 1);
  if (!(r.variance > 0)) throw NumericalError("Sobol: the limit state has zero variance");
  r.first.resize(d);
  r.total.resize(d);
  r.first_se.resize(d);
  r.total_se.resize(d);
  const double nd = static_cast<double>(n);
  for (int k = 0; k < d; ++k) {
    double sf = 0, sf2 = 0, st = 0, st2 = 0;
    for (std::uint64_t i = 0; i < n; ++i) {
      const double yf = fb[i] * (fab[i * d + k] - fa[i]);  // Saltelli 2010 (b)
      const double yt = 0.5 * (fa[i] - fab[i * d + k]) * (fa[i] - fab[i * d + k]);  // Jansen
      sf += yf, sf2 += yf * yf, st += yt, st2 += yt * yt;
    }
    r.first[k] = sf / nd / r.variance;
    r.total[k] = st / nd / r.variance;
    r.first_se[k] = std::sqrt(std::max(0.0, sf2 / nd - (sf / nd) * (sf / nd)) / nd) / r.variance;
    r.total_se[k] = std::sqrt(std::max(0.0, st2 / nd - (st / nd) * (st / nd)) / nd) / r.variance;
  }
  return r;
}

}  // namespace soilpen
