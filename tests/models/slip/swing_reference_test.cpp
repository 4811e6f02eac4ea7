// Swing-leg references of Visser et al.: the minimum-jerk q3*(t) of Sec. IV-C (boundary
// conditions, footnote 5) and the quadratic retraction q4*(t) of Sec. V-C; the HipReference
// adapter of the V-SLIP reference gait.

#include "stride/models/slip/swing_reference.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace stride::models::slip {
namespace {

// (q, q̇, q̈) = (start, 0, 0) at τ = 0 and (end, 0, 0) at τ = T; the polynomial of the coefficients
// is the one evaluated; the derivatives are those of the value (central differences).
TEST(SlipSwingReference, MinimumJerkBoundaryConditionsAndDerivatives) {
  const double start = 1.05, end = std::numbers::pi - 1.0908, T = 0.41;
  const MinimumJerk q(start, end, T);
  EXPECT_NEAR(q(0.0).value, start, 1e-15);
  EXPECT_NEAR(q(0.0).rate, 0.0, 1e-15);
  EXPECT_NEAR(q(0.0).acceleration, 0.0, 1e-15);
  const ReferenceSample e = q(T * (1 - 1e-12));
  EXPECT_NEAR(e.value, end, 1e-10);
  EXPECT_NEAR(e.rate, 0.0, 1e-9);
  EXPECT_NEAR(e.acceleration, 0.0, 1e-7);
  EXPECT_NEAR(q(T / 2).value, 0.5 * (start + end), 1e-14);  // symmetric about mid-swing
  for (double tau : {0.03, 0.17, 0.33}) {
    double poly = 0.0;
    for (int i = 5; i >= 0; --i) poly = poly * tau + q.coefficient(i);
    EXPECT_NEAR(q(tau).value, poly, 1e-13);
    const double h = 1e-5;
    EXPECT_NEAR(q(tau).rate, (q(tau + h).value - q(tau - h).value) / (2 * h), 1e-8);
    EXPECT_NEAR(q(tau).acceleration, (q(tau + h).rate - q(tau - h).rate) / (2 * h), 1e-6);
  }
  // Held outside [0, T] (documented choice).
  EXPECT_EQ(q(T + 0.1).value, end);
  EXPECT_EQ(q(T + 0.1).rate, 0.0);
  EXPECT_EQ(q(-0.1).value, start);
  EXPECT_THROW(MinimumJerk(0.0, 1.0, 0.0), std::invalid_argument);
  EXPECT_THROW((void)q.coefficient(6), std::invalid_argument);
}

// q4*(0) = q4(t_lo), q4*(T/2) = L0 − Δ, q4*(T) = L0; constant second derivative 2 b2.
TEST(SlipSwingReference, QuadraticRetractionThroughItsThreePoints) {
  const double l0 = 1.0, delta = 0.075, T = 0.41;
  for (double start : {1.0, 0.995}) {
    const QuadraticRetraction q(start, l0, delta, T);
    EXPECT_NEAR(q(0.0).value, start, 1e-15);
    EXPECT_NEAR(q(T / 2).value, l0 - delta, 1e-14);
    EXPECT_NEAR(q(T * (1 - 1e-13)).value, l0, 1e-12);
    EXPECT_NEAR(q(0.1).acceleration, 2 * q.coefficient(2), 1e-15);
    EXPECT_NEAR(q(0.1).rate, q.coefficient(1) + 2 * q.coefficient(2) * 0.1, 1e-14);
    EXPECT_LT(q(0.01).rate, 0.0);              // the leg starts retracting at lift-off
    EXPECT_EQ(q(0.0).rate, q.coefficient(1));  // at τ = 0 the parabola, not the hold
    EXPECT_EQ(q(T + 0.2).value, l0);
    EXPECT_EQ(q(T + 0.2).acceleration, 0.0);
  }
  // Symmetric parabola when starting at rest length: b2 = 4Δ/T².
  EXPECT_NEAR(QuadraticRetraction(l0, l0, delta, T).coefficient(2), 4 * delta / (T * T), 1e-12);
  EXPECT_THROW(QuadraticRetraction(1.0, 1.0, -0.1, T), std::invalid_argument);
}

TEST(SlipSwingReference, CosineAndGaitReferences) {
  const HipReference r = cosine_hip_reference(0.9, 0.04, 1.1, 0.1, 0.7, 0.4);
  EXPECT_NEAR(r.height(0.0), 0.94, 1e-15);
  EXPECT_NEAR(r.height(0.7), 0.94, 1e-14);  // periodic
  EXPECT_NEAR(r.speed(0.35), 1.2, 1e-14);
  const double h = 1e-5, x = 0.21;
  EXPECT_NEAR(r.height_slope(x), (r.height(x + h) - r.height(x - h)) / (2 * h), 1e-8);
  EXPECT_NEAR(r.height_curvature(x), (r.height_slope(x + h) - r.height_slope(x - h)) / (2 * h), 1e-7);
  EXPECT_NEAR(r.speed_slope(x), (r.speed(x + h) - r.speed(x - h)) / (2 * h), 1e-8);
  HipReference bad = r;
  bad.speed = nullptr;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
  // The adapter of the V-SLIP reference gait reproduces its functions and T_swing.
  const ReferenceGait gait = make_reference_gait(SlipParams{});
  const HipReference g = hip_reference(gait);
  EXPECT_EQ(g.step_length, gait.step_length());
  EXPECT_EQ(g.single_support_time, gait.single_support_time());
  EXPECT_EQ(g.height(0.123), gait.height(0.123));
  EXPECT_EQ(g.speed_slope(0.123), gait.speed_slope(0.123));
}

}  // namespace
}  // namespace stride::models::slip
