// The parametric bootstrap of a diagnosis's choice (discrepancy.hpp, confirm_choice).
#include <fmt/format.h>

#include <algorithm>
#include <stdexcept>

#include "soilpen/diagnosis/discrepancy.hpp"
#include "soilpen/diagnosis/synthetic.hpp"

namespace soilpen {

Confirmation confirm_choice(const ForwardSetup& setup, const DiagnosisData& data,
                            const Diagnosis& diagnosis, int runs, std::uint64_t seed,
                            const DiagnoseOptions& options) {
  if (runs < 1)
    throw std::invalid_argument(fmt::format("confirm_choice: runs: expected >= 1, got {}", runs));
  Confirmation c;
  c.runs = runs;
  c.seed = seed;
  c.answer = diagnosis.cause;
  // The winner's model: the named cause's; for ambiguous or unexplained the best candidate's;
  // for none the baseline. The runner-up: the lowest BIC among the other fitted models.
  const CandidateResult* winner = &diagnosis.baseline;
  if (diagnosis.cause != "none" && diagnosis.best >= 0)
    winner = &diagnosis.candidates[static_cast<std::size_t>(diagnosis.best)];
  const CandidateResult* runner = nullptr;
  const auto consider = [&](const CandidateResult& r) {
    if (r.fitted && &r != winner && (!runner || r.bic < runner->bic)) runner = &r;
  };
  consider(diagnosis.baseline);
  for (const CandidateResult& r : diagnosis.candidates) consider(r);
  if (!runner)
    throw std::invalid_argument("confirm_choice: no fitted runner-up model to simulate from");
  c.runner_up = runner->name;
  // The depth noise as the diagnosis modelled it: the file's sigma_m, else the noise model
  // at the runner-up's predicted depth.
  const auto& rows = data.observations.rows;
  std::vector<double> sigma;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const NoiseModel& m = diagnosis.noise_model;
    const double s =
        m.source == "sigma_m" ? rows[i].sigma_m : m.sigma_m(runner->report.predicted[i]);
    sigma.push_back(std::max(s, 1e-9));
  }
  DiagnoseOptions quiet = options;
  quiet.discrepancy_map = false;
  quiet.suggest = false;
  NormalStream normal(seed);
  for (int k = 0; k < runs; ++k) {
    DiagnosisData sim = data;
    std::size_t j = 0;
    for (std::size_t i = 0; i < rows.size(); ++i, ++j) {
      // A depth must stay > 0 (the model's depths are, the noise's tail may not be).
      sim.observations.rows[i].depth_m =
          std::max(runner->report.predicted[j] + sigma[i] * normal.next(), 1e-4);
    }
    for (ShotHistory& h : sim.histories) {
      for (std::size_t p = 0; p < h.y.size(); ++p, ++j)
        h.y[p] = runner->report.predicted[j] + h.sigma[p] * normal.next();
    }
    const std::string answer = diagnose(setup, sim, quiet).cause;
    if (answer == c.answer) ++c.same_answer;
    ++c.answers[answer];
  }
  c.error_rate = static_cast<double>(c.same_answer) / runs;
  return c;
}

}  // namespace soilpen
