// Bounded minimisation over NLopt: a global stage (seeded, with an evaluation budget)
// polished by a local one. The objective is a plain function of the constants in physical
// units, so every target - the hydrostat, penetration depths, force histories, the cap -
// goes through the same code. A model failure (NumericalError) inside the objective stops
// the optimiser and is rethrown with the constants at which it happened; it is never turned
// into a number.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace soilpen {

/// One free constant. The optimiser works in x = value / scale, or x = log10(value) for a
/// logarithmic constant (one that spans decades, e.g. a modulus; then lower > 0).
struct FreeConstant {
  std::string name;
  double initial = 0;
  double lower = 0;
  double upper = 1;
  double scale = 1;  ///< a typical magnitude (> 0); unused when logarithmic
  bool logarithmic = false;
  bool valid() const;
  double to_x(double value) const;
  double from_x(double x) const;
};

enum class GlobalMethod { none, direct_l, crs2_lm, mlsl_lds };
const char* to_string(GlobalMethod method);
/// "none", "direct_l" (GN_DIRECT_L), "crs2_lm" (GN_CRS2_LM), "mlsl_lds" (G_MLSL_LDS with
/// the local method as its sub-optimiser); throws std::invalid_argument otherwise.
GlobalMethod parse_global_method(std::string_view text);

enum class LocalMethod { bobyqa, cobyla, neldermead, sbplx };
const char* to_string(LocalMethod method);
/// "bobyqa" (LN_BOBYQA), "cobyla", "neldermead", "sbplx"; std::invalid_argument otherwise.
LocalMethod parse_local_method(std::string_view text);

struct OptimizerOptions {
  GlobalMethod global = GlobalMethod::direct_l;
  LocalMethod local = LocalMethod::bobyqa;
  int global_evaluations = 150;  ///< maxeval of the global stage
  int local_evaluations = 400;   ///< maxeval of the local stage (0: no polish)
  double local_xtol_rel = 1e-9;  ///< relative step tolerance of the local stage (in x)
  double local_ftol_abs = 0;     ///< absolute objective tolerance of the local stage (0: off)
  /// Stop as soon as the objective reaches this value (-inf: never).
  double stop_value = -1e300;
  std::uint32_t seed = 20261216;  ///< nlopt::srand before the global stage
  /// Throws std::invalid_argument naming the first field out of its range (and the range).
  void validate() const;
  bool valid() const;  ///< validate() as a bool
};

/// Objective of the constants in physical units. May throw NumericalError.
using Objective = std::function<double(const std::vector<double>& constants)>;

struct OptimizationReport {
  std::vector<std::string> names;
  std::vector<double> values;  ///< the best point, physical units
  double objective = 0;
  int evaluations = 0;  ///< of the objective, both stages
  int global_evaluations = 0;
  int local_evaluations = 0;
  std::string global_result;  ///< NLopt's result code as text ("" when there was no stage)
  std::string local_result;
};

/// Minimises `objective` within the constants' bounds: global stage, then local polish
/// from the global best. Throws std::invalid_argument for invalid constants or options,
/// and rethrows a NumericalError raised by the objective (with the constants appended).
OptimizationReport minimize(const std::vector<FreeConstant>& constants, const Objective& objective,
                            const OptimizerOptions& options = {});

/// "name = value, ..." of a point, for error messages.
std::string constants_text(const std::vector<FreeConstant>& constants,
                           const std::vector<double>& values);

/// Throws std::invalid_argument for an empty list or naming the first invalid constant.
void check_constants(const std::vector<FreeConstant>& constants);

}  // namespace soilpen
