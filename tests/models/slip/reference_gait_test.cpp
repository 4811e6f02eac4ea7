// ReferenceGait (issue #4): the parameterized reference (q2*(q1), q̇1*(q1)) of Visser et al.
// Sec. III-B, fitted as finite Fourier series to the natural passive gait (footnote 1).

#include "stride/models/slip/reference_gait.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace slip = stride::models::slip;
using slip::Vector;

namespace {

const slip::ReferenceGait& paper_reference() {
  static const slip::ReferenceGait ref = slip::make_reference_gait(slip::SlipParams{});
  return ref;
}

}  // namespace

// A trigonometric polynomial of degree 3 is reproduced exactly by a fit with 3 or more harmonics
// (least squares with a consistent system): coefficients to round-off.
TEST(SlipFourierSeries, FitRecoversATrigonometricPolynomial) {
  const double period = 0.7;
  const double w = 2 * std::numbers::pi / period;
  Vector x(200), s(200);
  for (int i = 0; i < 200; ++i) {
    x[i] = 0.013 * i * i / 200.0 + 0.0031 * i;  // non-uniform, beyond one period
    s[i] = 0.9 + 0.02 * std::cos(w * x[i]) - 0.01 * std::sin(2 * w * x[i]) + 0.003 * std::cos(3 * w * x[i]);
  }
  const slip::FourierSeries f = slip::FourierSeries::fit(period, 5, x, s);
  EXPECT_NEAR(f.mean, 0.9, 1e-12);
  EXPECT_NEAR(f.cos_coeffs[0], 0.02, 1e-12);
  EXPECT_NEAR(f.sin_coeffs[1], -0.01, 1e-12);
  EXPECT_NEAR(f.cos_coeffs[2], 0.003, 1e-12);
  EXPECT_NEAR(f.cos_coeffs[4], 0.0, 1e-12);
  // derivatives against the analytic ones of the polynomial
  const double x0 = 0.123;
  EXPECT_NEAR(
      f.derivative(x0),
      -0.02 * w * std::sin(w * x0) - 0.02 * w * std::cos(2 * w * x0) - 0.009 * w * std::sin(3 * w * x0),
      1e-10);
  EXPECT_NEAR(f.second_derivative(x0),
              -0.02 * w * w * std::cos(w * x0) + 0.04 * w * w * std::sin(2 * w * x0) -
                  0.027 * w * w * std::cos(3 * w * x0),
              1e-8);
}

TEST(SlipFourierSeries, MisuseThrows) {
  Vector x(3), s(4);
  x.setZero();
  s.setZero();
  EXPECT_THROW(slip::FourierSeries::fit(1.0, 1, x, s), std::invalid_argument);
  Vector x2 = Vector::LinSpaced(4, 0, 1), s2 = Vector::Zero(4);
  EXPECT_THROW(slip::FourierSeries::fit(1.0, 2, x2, s2), std::invalid_argument);  // 5 unknowns
  slip::FourierSeries bad;
  bad.cos_coeffs = Vector::Zero(3);
  bad.sin_coeffs = Vector::Zero(2);
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

// The paper's V-SLIP walks at 1.18 m/s (Sec. VI-A): the reference is the passive gait of the
// main family with that average speed (TOMS 748 on E to 1e-12 in speed).
TEST(SlipReferenceGait, PaperSpeedAndPeriodicity) {
  const auto& ref = paper_reference();
  EXPECT_NEAR(ref.average_speed(), 1.18, 1e-9);
  const double d = ref.step_length();
  ASSERT_GT(d, 0.0);
  for (double q1 : {-0.3, 0.0, 0.11, 0.5, 1.7}) {
    EXPECT_NEAR(ref.height(q1 + d), ref.height(q1), 1e-12);
    EXPECT_NEAR(ref.speed(q1 + 3 * d), ref.speed(q1), 1e-12);
    EXPECT_NEAR(ref.height_slope(q1 - d), ref.height_slope(q1), 1e-10);
  }
  // the touchdown of the reference is the guard of eq. (1): q2 = L0 sin α0 at q1 = phase_origin,
  // and the touchdown state's c2 = q1 + L0 cos α0 lies one step ahead of c1 = 0 (D = c2 − c1)
  const slip::SlipParams p;
  EXPECT_NEAR(ref.touchdown_state()[1], p.rest_length * std::sin(p.attack_angle), 1e-9);
  EXPECT_NEAR(ref.phase_origin() + p.rest_length * std::cos(p.attack_angle), d, 1e-9);
  EXPECT_GT(ref.single_support_time(), 0.0);
  EXPECT_LT(ref.single_support_time(), ref.step_time());
  // the system energy is the passive gait's H
  EXPECT_NEAR(slip::passive_slip_energy(p, ref.touchdown_state().head(4)), ref.energy(), 1e-7 * ref.energy());
}

// The fit reproduces the orbit it was built from. Tolerances: the orbit is C² in q1 with jumps in
// the third derivative at touchdown and lift-off, so the Fourier coefficients decay like k⁻⁴ and
// the truncation error of 16 harmonics is of order 1e-6 m in height; q̇1 is one derivative less
// smooth (error ~1e-4 m/s). Bounds = 10× the measured maxima (1.6e-6 m, 2.1e-4 m/s).
TEST(SlipReferenceGait, FitResidualAndConvergence) {
  const auto& ref = paper_reference();
  EXPECT_LT(ref.info().height_fit_max, 2e-5);
  EXPECT_LT(ref.info().speed_fit_max, 2e-3);
  // at the fitted samples' landmarks: touchdown height and mid-stance state
  const slip::SlipParams p;
  EXPECT_NEAR(ref.height(ref.phase_origin()), p.rest_length * std::sin(p.attack_angle), 2e-5);
  EXPECT_NEAR(ref.height(0.0), ref.midstance_state()[1], 2e-5);
  EXPECT_NEAR(ref.speed(0.0), ref.midstance_state()[2] / p.hip_mass, 2e-3);
  // symmetric gait: q2*(−q1) = q2*(q1) (reversibility about mid-stance), up to the fit error
  for (double q1 : {0.05, 0.17, 0.3}) EXPECT_NEAR(ref.height(-q1), ref.height(q1), 2e-5);
  // mid-stance is the top of the hip path: zero slope there
  EXPECT_NEAR(ref.height_slope(0.0), 0.0, 1e-3);
  // more harmonics fit better (spectral convergence of the series)
  const slip::PassiveGait g = slip::find_passive_gait(p, ref.energy());
  ASSERT_TRUE(g.found);
  const auto r8 = slip::make_reference_gait(p, g, 8, 2000);
  const auto r24 = slip::make_reference_gait(p, g, 24, 2000);
  EXPECT_LT(r24.info().height_fit_rms, 0.5 * r8.info().height_fit_rms);
  EXPECT_LT(r24.info().speed_fit_rms, 0.5 * r8.info().speed_fit_rms);
}

// Derivatives of the reference against central differences of its values.
TEST(SlipReferenceGait, DerivativesMatchDifferences) {
  const auto& ref = paper_reference();
  const double h = 1e-5;
  for (double q1 : {0.02, 0.2, 0.4, 0.6}) {
    EXPECT_NEAR(ref.height_slope(q1), (ref.height(q1 + h) - ref.height(q1 - h)) / (2 * h), 1e-7);
    EXPECT_NEAR(ref.height_curvature(q1), (ref.height_slope(q1 + h) - ref.height_slope(q1 - h)) / (2 * h),
                1e-5);
    EXPECT_NEAR(ref.speed_slope(q1), (ref.speed(q1 + h) - ref.speed(q1 - h)) / (2 * h), 1e-6);
  }
}

TEST(SlipReferenceGait, MisuseThrows) {
  const auto& ref = paper_reference();
  slip::ReferenceGaitInfo info = ref.info();
  slip::FourierSeries h = ref.height_series();
  h.period *= 1.1;
  EXPECT_THROW(slip::ReferenceGait(h, ref.speed_series(), info), std::invalid_argument);
  slip::PassiveGait none;
  EXPECT_THROW(slip::make_reference_gait(slip::SlipParams{}, none), std::invalid_argument);
  slip::ReferenceGaitOptions o;
  o.harmonics = 0;
  EXPECT_THROW(slip::make_reference_gait(slip::SlipParams{}, o), std::invalid_argument);
}
