// check_form (reliability.hpp): FORM's premise (a smooth g whose nearest failure point is
// the design point) probed along rays. Limit states with known answers: linear and smooth
// nonlinear g give no finding; a linear g plus a step (a jump) or plus a hinge (a slope
// jump, the kind the cap's zone transitions give) off FORM's search direction is found at
// its known place, and so is the failure domain FORM misses. FORM's own numbers are those
// of form() whatever the check says.
#include <gsl/gsl_cdf.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <memory>
#include <vector>

#include "soilpen/errors.hpp"
#include "soilpen/reliability/reliability.hpp"

namespace soilpen {
namespace {

using Kind = FormCheckFinding::Kind;

// g = b - u0 + extra(u), counting calls.
struct Counted {
  std::function<double(std::span<const double>)> f;
  std::shared_ptr<std::atomic<long>> calls = std::make_shared<std::atomic<long>>(0);
  double operator()(std::span<const double> u) const {
    ++*calls;
    return f(u);
  }
};

const FormCheckFinding* find(const FormCheck& c, Kind kind, int axis, int sign) {
  for (const FormCheckFinding& x : c.findings)
    if (x.kind == kind && x.axis == axis && x.sign == sign) return &x;
  return nullptr;
}

TEST(FormCheck, LinearLimitStateIsSmooth) {
  // g = 3.5 - alpha.u, alpha along (1, 2, 3, 4, 5)/|.|.
  std::vector<double> alpha(5);
  double norm = 0;
  for (int i = 0; i < 5; ++i) norm += (i + 1.0) * (i + 1.0);
  for (int i = 0; i < 5; ++i) alpha[i] = (i + 1) / std::sqrt(norm);
  const Counted g{[alpha](std::span<const double> u) {
    double s = 3.5;
    for (int i = 0; i < 5; ++i) s -= alpha[i] * u[i];
    return s;
  }};
  const FormResult f = form(5, g, ThreadEvaluator(1));
  const long form_calls = *g.calls;
  const FormCheck c = check_form(5, g, ThreadEvaluator(2), f);
  EXPECT_TRUE(c.smooth());
  EXPECT_TRUE(c.findings.empty());
  // Coarse probes only (second differences at the rounding level): 11 rays x 8 points.
  EXPECT_EQ(c.model_calls, 11u * 8u);
  EXPECT_EQ(static_cast<long>(c.model_calls), *g.calls - form_calls);
  EXPECT_NEAR(f.beta, 3.5, 1e-9);  // form() as before
}

TEST(FormCheck, SmoothNonlinearLimitStateIsSmooth) {
  // Curvature in every probed direction (quadratic, exponential, quartic), no kink.
  const Counted g{[](std::span<const double> u) {
    return 3 - u[0] + 0.3 * u[1] * u[1] - 0.1 * std::exp(u[2]) + 0.01 * std::pow(u[0] + u[2], 4);
  }};
  const FormResult f = form(3, g, ThreadEvaluator(1));
  ASSERT_TRUE(f.converged);
  const FormCheck c = check_form(3, g, ThreadEvaluator(1), f);
  EXPECT_TRUE(c.smooth()) << c.findings.size() << " findings, first on axis "
                          << (c.findings.empty() ? 0 : c.findings[0].axis);
}

TEST(FormCheck, StepOffTheSearchDirectionIsFoundWithTheFailureFormMisses) {
  // g = 3 - u0 - 10 [u1 < -2]: FORM sees only the linear part (zero gradient in u1 away from
  // the step): beta = 3, P = Phi(-3) = 1.35e-3, while P_f = 1 - Phi(3) Phi(2) = 0.0241.
  const Counted g{[](std::span<const double> u) { return 3 - u[0] - (u[1] < -2 ? 10.0 : 0.0); }};
  const FormResult f = form(3, g, ThreadEvaluator(1));
  ASSERT_TRUE(f.converged);
  EXPECT_NEAR(f.beta, 3, 1e-9);
  const FormCheck c = check_form(3, g, ThreadEvaluator(1), f);
  EXPECT_FALSE(c.smooth());
  const FormCheckFinding* jump = find(c, Kind::slope_jump, 1, -1);
  ASSERT_NE(jump, nullptr);
  // Two refinements of the 3/8 coarse step by 8: the stencil centre within one fine step
  // (3/8/64 = 0.0059) of the step at |u| = 2; the second difference stays ~10 (a jump).
  EXPECT_NEAR(jump->radius, 2, 3.0 / 8 / 64 + 1e-12);
  EXPECT_GT(jump->second_difference, 5);
  EXPECT_LT(jump->fall_ratio, 3);
  const FormCheckFinding* nearer = find(c, Kind::nearer_failure, 1, -1);
  ASSERT_NE(nearer, nullptr);
  EXPECT_DOUBLE_EQ(nearer->radius, 3.0 * 6 / 8);  // the first coarse probe past 2
  EXPECT_DOUBLE_EQ(nearer->g, -7);
  // Only the ray that crosses the step.
  EXPECT_EQ(c.findings.size(), 2u);
}

TEST(FormCheck, HingeIsFoundAsASlopeJump) {
  // g = 3 - u0 - 4 max(0, -u1 - 1): continuous, slope 0 -> 4 at u1 = -1, failure for
  // u1 < -1.75 (|u| = 1.75 < beta = 3) -- the shape of the cap's zone transition.
  const Counted g{
      [](std::span<const double> u) { return 3 - u[0] - 4 * std::max(0.0, -u[1] - 1); }};
  const FormResult f = form(2, g, ThreadEvaluator(1));
  ASSERT_TRUE(f.converged);
  EXPECT_NEAR(f.beta, 3, 1e-9);
  const FormCheck c = check_form(2, g, ThreadEvaluator(1), f);
  const FormCheckFinding* kink = find(c, Kind::slope_jump, 1, -1);
  ASSERT_NE(kink, nullptr);
  EXPECT_NEAR(kink->radius, 1, 3.0 / 8 / 64 + 1e-12);
  // A kink's second difference falls like the step (by <= 16 per refinement by 8), not like
  // its square (64).
  EXPECT_LT(kink->fall_ratio, 20);
  const FormCheckFinding* nearer = find(c, Kind::nearer_failure, 1, -1);
  ASSERT_NE(nearer, nullptr);
  EXPECT_DOUBLE_EQ(nearer->radius, 3.0 * 5 / 8);  // 1.875, the first probe past 1.75
  EXPECT_NEAR(nearer->g, 3 - 4 * 0.875, 1e-12);
}

TEST(FormCheck, SolverFailureIsAFinding) {
  const Counted g{[](std::span<const double> u) {
    if (u[1] > 1.5) throw NumericalError("no convergence");
    return 3 - u[0];
  }};
  FormResult f;
  f.beta = 3;
  f.design_point = {3, 0};
  f.g_at_origin = 3;
  const FormCheck c = check_form(2, g, ThreadEvaluator(1), f);
  const FormCheckFinding* x = find(c, Kind::solver_failure, 1, 1);
  ASSERT_NE(x, nullptr);
  EXPECT_DOUBLE_EQ(x->radius, 3.0 * 5 / 8);
  EXPECT_EQ(x->message, "no convergence");
}

TEST(FormCheck, BadOptionsThrow) {
  FormResult f;
  f.design_point = {1};
  FormCheckOptions o;
  o.refine_points = 5;
  EXPECT_THROW(check_form(
                   1, [](std::span<const double>) { return 1.0; }, ThreadEvaluator(1), f, o),
               std::invalid_argument);
  EXPECT_THROW(check_form(
                   2, [](std::span<const double>) { return 1.0; }, ThreadEvaluator(1), f),
               std::invalid_argument);
}

}  // namespace
}  // namespace soilpen
