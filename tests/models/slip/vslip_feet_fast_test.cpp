// The fast paths of the V-SLIP with feet (issue #4, "Benchmarks"): the one-pass Fourier series of
// the reference gait (Visser et al. Sec. III-B, footnote 1) against a direct sum of sines and
// cosines, ReferenceGait::sample against the five separate evaluators, and the fused closed-loop
// right-hand sides (eqs. (5), (13) with Propositions 1 and 2) against the port-Hamiltonian
// matrices J, B, ∇H and against the HipReference function path / vslip_control().

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "stride/models/slip/vslip.hpp"
#include "stride/models/slip/vslip_feet.hpp"

namespace stride::models::slip {
namespace {

const ReferenceGait& gait() {
  static const ReferenceGait g = make_reference_gait(SlipParams{});
  return g;
}

/// Σ a_k cos(kωx) + b_k sin(kωx) and derivatives, each harmonic by its own std::cos/std::sin.
FourierSample direct_sum(const FourierSeries& f, double x) {
  const double w = 2.0 * std::numbers::pi / f.period;
  FourierSample s{f.mean, 0.0, 0.0};
  for (int k = 1; k <= f.harmonics(); ++k) {
    const double kw = k * w, c = std::cos(kw * x), sn = std::sin(kw * x);
    const double a = f.cos_coeffs[k - 1], b = f.sin_coeffs[k - 1];
    s.value += a * c + b * sn;
    s.derivative += kw * (b * c - a * sn);
    s.second_derivative -= kw * kw * (a * c + b * sn);
  }
  return s;
}

/// What rounding the phase k·ω·x (by ~2ε|kωx|) can do to s'' = −Σ (kω)² (a_k cos + b_k sin).
double direct_sum_rounding(const FourierSeries& f, double x) {
  const double w = 2.0 * std::numbers::pi / f.period;
  double sum = 0.0;
  for (int k = 1; k <= f.harmonics(); ++k)
    sum += std::pow(k * w, 3) * (std::abs(f.cos_coeffs[k - 1]) + std::abs(f.sin_coeffs[k - 1]));
  return 2.0 * std::numeric_limits<double>::epsilon() * std::abs(x) * sum;
}

// The angle-addition recurrence (one sin/cos) reproduces the direct sum to rounding, also several
// periods away from the origin (the recurrence error grows like k·ε, not with x).
TEST(SlipFeetFast, OnePassFourierSeriesEqualsTheDirectSum) {
  for (const FourierSeries* f : {&gait().height_series(), &gait().speed_series()}) {
    ASSERT_EQ(f->harmonics(), 16);
    for (double x : {-2.3, -0.31, 0.0, 0.07, 0.2, 0.5, 3.9, 41.0}) {
      const FourierSample d = direct_sum(*f, x);
      const FourierSample e = f->evaluate(x);
      // Scales: |s| ~ 1, |s'| ~ Σ kω|c_k| ~ 5, |s''| ~ Σ (kω)²|c_k| ~ 50 for these gaits.
      EXPECT_NEAR(e.value, d.value, 1e-14) << "x = " << x;
      EXPECT_NEAR(e.derivative, d.derivative, 1e-13) << "x = " << x;
      // Far from the origin the two round the phase k·ω·x differently (by up to ~2ε|kωx|), which
      // allows |Δs''| ≤ 2ε|x| Σ (kω)³ (|a_k| + |b_k|): 4.6e-11 for the speed series at x = 41.
      EXPECT_NEAR(e.second_derivative, d.second_derivative, 1e-12 + direct_sum_rounding(*f, x))
          << "x = " << x;
      EXPECT_EQ(f->value(x), e.value);
      EXPECT_EQ(f->derivative(x), e.derivative);
      EXPECT_EQ(f->second_derivative(x), e.second_derivative);
    }
  }
}

// ReferenceGait::sample (one recurrence for both series) equals the five separate evaluators.
TEST(SlipFeetFast, ReferenceSampleEqualsTheSeparateEvaluators) {
  const ReferenceGait& g = gait();
  for (double q1 : {-0.4, -0.1, 0.0, 0.12, 0.3, 0.45, 1.7}) {
    const ReferenceGaitSample s = g.sample(q1);
    EXPECT_NEAR(s.height, g.height(q1), 1e-15) << q1;
    EXPECT_NEAR(s.height_slope, g.height_slope(q1), 1e-14) << q1;
    EXPECT_NEAR(s.height_curvature, g.height_curvature(q1), 1e-13) << q1;
    EXPECT_NEAR(s.speed, g.speed(q1), 1e-15) << q1;
    EXPECT_NEAR(s.speed_slope, g.speed_slope(q1), 1e-14) << q1;
  }
}

/// The reference of the model without the ReferenceGait pointer: the controllers then call the
/// HipReference's std::functions (the general path) instead of the one-pass sample.
HipReference function_path(const HipReference& r) {
  HipReference f = r;
  f.gait.reset();
  return f;
}

// The fused single-support RHS is eq. (13), ẋ = J(x)∇H + [0; B] u with the matrices of
// feet_interconnection / feet_energy_gradient / feet_input_matrix and u of
// feet_single_support_control, with σ̇ = 1 and the audit rates ⟨u|y⟩; and the one-pass reference
// gives the same flow as the HipReference functions.
TEST(SlipFeetFast, FusedSingleSupportRhsIsTheMatrixForm) {
  const VslipFeetParams p;
  const HipReference ref = hip_reference(gait());
  const HipReference slow = function_path(ref);
  Eigen::VectorXd x(kFeetSingleSupportDim + kAuditStates);
  for (double q3 : {1.2, 1.6, 2.1}) {
    x << 0.05, 0.9, q3, 17.0, 2.0, -2.5, 0.01, 0.12, 1.1, 0.0, 0.0, 0.0, 0.0, 0.0;
    Eigen::VectorXd dx(x.size()), ds(x.size());
    feet_single_support_rhs(p, ref, x, dx);
    feet_single_support_rhs(p, slow, x, ds);
    const Eigen::Vector2d u = feet_single_support_control(p, ref, x);
    const Eigen::Matrix<double, 6, 1> grad = feet_energy_gradient(p, x);
    const Eigen::Matrix<double, 6, 2> b = feet_input_matrix(p, x);
    const Eigen::Matrix<double, 6, 1> f = feet_interconnection(p, x) * grad + b * u;
    const double scale = 1.0 + dx.cwiseAbs().maxCoeff();
    EXPECT_LT((dx.head<6>() - f).cwiseAbs().maxCoeff(), 1e-12 * scale) << "q3 = " << q3;
    EXPECT_EQ(dx[6], 0.0);
    EXPECT_EQ(dx[7], 1.0);
    EXPECT_EQ(dx[8], 0.0);
    const double power = u.dot(b.transpose() * grad);
    EXPECT_NEAR(dx[kFeetSingleSupportDim + 1], power, 1e-10 * (1.0 + std::abs(power)));
    EXPECT_NEAR(dx[kFeetSingleSupportDim], std::abs(power), 1e-10 * (1.0 + std::abs(power)));
    EXPECT_LT((dx - ds).cwiseAbs().maxCoeff(), 1e-11 * scale) << "q3 = " << q3;
  }
}

// The fused double-support RHS is eq. (5) with the V-SLIP's own Proposition 1 input
// (double_support_control, i.e. vslip_control()), in the band (eq. (9)) and deep (eq. (10)).
TEST(SlipFeetFast, FusedDoubleSupportRhsUsesTheVslipController) {
  const VslipFeetParams p;
  const HipReference ref = hip_reference(gait());
  const HipReference slow = function_path(ref);
  for (double q1 : {0.25, 0.33, 0.42}) {
    Eigen::VectorXd x(kDoubleSupportDim + kAuditStates);
    x << q1, 0.88, 16.8, -0.9, 0.0, ref.step_length, 0.0, 0.0, 0.0, 0.0, 0.0;
    for (bool band : {true, false}) {
      Eigen::VectorXd dx(x.size()), ds(x.size());
      double_support_rhs(p, ref, band, x, dx);
      double_support_rhs(p, slow, band, x, ds);
      const Eigen::Vector2d u = double_support_control(p, ref, x, band);  // vslip_control()
      Eigen::Vector2d force(0.0, -p.hip_mass * p.gravity);
      for (int i = 0; i < 2; ++i) {
        const Eigen::Vector2d r(x[0] - x[4 + i], x[1]);
        const double l = r.norm();
        force += (p.stiffness + u[i]) * (p.rest_length - l) / l * r;  // −∂V/∂q + B u
      }
      const double scale = 1.0 + dx.cwiseAbs().maxCoeff();
      EXPECT_NEAR(dx[0], x[2] / p.hip_mass, 1e-14);
      EXPECT_NEAR(dx[1], x[3] / p.hip_mass, 1e-14);
      EXPECT_NEAR(dx[2], force[0], 1e-9 * scale) << "q1 = " << q1 << (band ? " band" : " deep");
      EXPECT_NEAR(dx[3], force[1], 1e-9 * scale) << "q1 = " << q1 << (band ? " band" : " deep");
      EXPECT_LT((dx - ds).cwiseAbs().maxCoeff(), 1e-11 * scale);
    }
  }
}

}  // namespace
}  // namespace stride::models::slip
