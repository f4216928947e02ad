// The options of every reliability method validate() themselves: the message names the
// struct, the wrong field, what it expects and the value; valid() agrees; the methods throw
// that message for invalid options; the defaults are valid.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "soilpen/reliability/reliability.hpp"

namespace soilpen {
namespace {

struct Case {
  std::string field;  // "Struct.field"
  std::function<void()> validate;
  std::function<bool()> valid;
};

template <class Options, class Edit>
Case make(const std::string& field, Edit edit) {
  Options o;
  edit(o);
  return {field, [o] { o.validate(); }, [o] { return o.valid(); }};
}

TEST(OptionsValidate, NamesTheWrongFieldAndItsValue) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<Case> cases = {
      make<MonteCarloOptions>("MonteCarloOptions.max_samples", [](auto& o) { o.max_samples = 0; }),
      make<MonteCarloOptions>("MonteCarloOptions.batch", [](auto& o) { o.batch = 0; }),
      make<MonteCarloOptions>("MonteCarloOptions.target_cov", [](auto& o) { o.target_cov = -1; }),
      make<MonteCarloOptions>("MonteCarloOptions.confidence", [](auto& o) { o.confidence = 1; }),
      make<FormOptions>("FormOptions.gradient_step", [&](auto& o) { o.gradient_step = nan; }),
      make<FormOptions>("FormOptions.max_iterations", [](auto& o) { o.max_iterations = 0; }),
      make<FormOptions>("FormOptions.tolerance_u", [](auto& o) { o.tolerance_u = 0; }),
      make<FormOptions>("FormOptions.tolerance_g", [](auto& o) { o.tolerance_g = -1; }),
      make<FormCheckOptions>("FormCheckOptions.points_per_ray",
                             [](auto& o) { o.points_per_ray = 2; }),
      make<FormCheckOptions>("FormCheckOptions.refine_points",
                             [](auto& o) { o.refine_points = 5; }),
      make<FormCheckOptions>("FormCheckOptions.levels", [](auto& o) { o.levels = 0; }),
      make<FormCheckOptions>("FormCheckOptions.smooth_ratio", [](auto& o) { o.smooth_ratio = 1; }),
      make<FormCheckOptions>("FormCheckOptions.floor", [](auto& o) { o.floor = 0; }),
      make<DesignPointSearchOptions>("DesignPointSearchOptions.directions_per_dimension",
                                     [](auto& o) { o.directions_per_dimension = -1; }),
      make<DesignPointSearchOptions>("DesignPointSearchOptions.radii",
                                     [](auto& o) { o.radii = 1; }),
      make<DesignPointSearchOptions>("DesignPointSearchOptions.bisections",
                                     [](auto& o) { o.bisections = -1; }),
      make<DesignPointSearchOptions>("DesignPointSearchOptions.polish_evaluations_per_dimension",
                                     [](auto& o) { o.polish_evaluations_per_dimension = -1; }),
      make<DesignPointSearchOptions>("DesignPointSearchOptions.polish_tolerance_u",
                                     [](auto& o) { o.polish_tolerance_u = 0; }),
      make<DesignPointSearchOptions>("DesignPointSearchOptions.move_tolerance",
                                     [&](auto& o) { o.move_tolerance = nan; }),
      make<DesignPointSearchOptions>("DesignPointSearchOptions.max_radius",
                                     [](auto& o) { o.max_radius = 0; }),
      make<ImportanceOptions>("ImportanceOptions.max_samples", [](auto& o) { o.max_samples = 0; }),
      make<ImportanceOptions>("ImportanceOptions.batch", [](auto& o) { o.batch = 0; }),
      make<ImportanceOptions>("ImportanceOptions.target_cov",
                              [](auto& o) { o.target_cov = INFINITY; }),
      make<SubsetOptions>("SubsetOptions.p0", [](auto& o) { o.p0 = 1; }),
      make<SubsetOptions>("SubsetOptions.p0", [](auto& o) { o.p0 = 0.3; }),  // 1/p0 not whole
      make<SubsetOptions>("SubsetOptions.samples_per_level",
                          [](auto& o) { o.samples_per_level = 1; }),
      make<SubsetOptions>("SubsetOptions.samples_per_level",
                          [](auto& o) { o.samples_per_level = 1005; }),  // N p0 not whole
      make<SubsetOptions>("SubsetOptions.max_levels", [](auto& o) { o.max_levels = 0; }),
      make<SubsetOptions>("SubsetOptions.proposal_width", [](auto& o) { o.proposal_width = 0; }),
      make<SobolOptions>("SobolOptions.samples", [](auto& o) { o.samples = 1; }),
      make<EvidenceOptions>("EvidenceOptions.trials", [](auto& o) { o.trials = 0; }),
      make<EvidenceOptions>("EvidenceOptions.successes",
                            [](auto& o) {
                              o.trials = 3;
                              o.successes = 4;
                            }),
      make<EvidenceOptions>("EvidenceOptions.confidence",
                            [](auto& o) {
                              o.trials = 3;
                              o.confidence = 0;
                            }),
      make<EvidenceOptions>("EvidenceOptions.prior_weight",
                            [](auto& o) {
                              o.trials = 3;
                              o.prior_weight = -1;
                            }),
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.field);
    EXPECT_FALSE(c.valid());
    try {
      c.validate();
      ADD_FAILURE() << "no exception";
    } catch (const std::invalid_argument& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(c.field + ": expected "), std::string::npos) << what;
      EXPECT_NE(what.find(", got "), std::string::npos) << what;
    }
  }
}

TEST(OptionsValidate, DefaultsAreValidAndMethodsThrowTheReason) {
  EXPECT_NO_THROW(MonteCarloOptions{}.validate());
  EXPECT_NO_THROW(FormOptions{}.validate());
  EXPECT_NO_THROW(FormCheckOptions{}.validate());
  EXPECT_NO_THROW(DesignPointSearchOptions{}.validate());
  EXPECT_NO_THROW(ImportanceOptions{}.validate());
  EXPECT_NO_THROW(SubsetOptions{}.validate());
  EXPECT_NO_THROW(SobolOptions{}.validate());
  EvidenceOptions e;
  e.trials = 10;
  EXPECT_NO_THROW(e.validate());
  const ThreadEvaluator ev(1);
  const LimitStateFunction g = [](std::span<const double> u) { return 2 - u[0]; };
  MonteCarloOptions mc;
  mc.batch = 0;
  try {
    crude_monte_carlo(1, g, ev, mc);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& x) {
    EXPECT_NE(std::string(x.what()).find("MonteCarloOptions.batch"), std::string::npos);
  }
  SubsetOptions so;
  so.samples_per_level = 1005;
  EXPECT_THROW(subset_simulation(1, g, ev, so), std::invalid_argument);
}

}  // namespace
}  // namespace soilpen
