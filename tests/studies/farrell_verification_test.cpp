// Full-model verification of a Farrell gait (issue 15) on the hand-built test gait of
// tests/models/rabbit/test_reference.hpp: the fixed point against eq. (26), the zero-dynamics
// multiplier against δ² (eq. (28)), finite differences against the variational monodromy
// (PD law), the finite-time law's transverse multipliers ≈ 0, and the ζ map against eq. (25).
#include "stride/studies/farrell_verification.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>

#include "models/rabbit/test_reference.hpp"

namespace {

using namespace stride::models::rabbit;
using stride::models::control::PdLaw;
using stride::studies::FarrellVerification;
using stride::studies::FarrellVerificationOptions;
using stride::studies::VariationalStatus;

std::shared_ptr<const RabbitModel> spring_model(double k, double q0 = 3.3) {
  RabbitParams p;
  p.stiffness = k;
  p.offset = q0;
  return std::make_shared<const RabbitModel>(p);
}

void print(const char* name, const FarrellVerification& r, const test_support::TestClosedForm& cf) {
  std::printf(
      "%s: zeta0 %.9g (eq. 26: %.9g), ZD %.9g (delta^2 %.9g), rho_transverse %.3e, structural %.2e %.2e, "
      "var %s diff %.2e, T %.4f L %.4f v %.4f Rz_min %.1f mu %.3f l [%.4f %.4f] clr %.4f Cw %.3f t_conv "
      "%.4f\n",
      name, r.zeta0, cf.zeta_star, r.fd.zero_dynamics ? r.fd.zero_dynamics->real() : NAN, cf.delta * cf.delta,
      r.fd.transverse.empty() ? NAN : std::abs(r.fd.transverse.front()),
      r.fd.structural.size() > 0 ? std::abs(r.fd.structural[0]) : NAN,
      r.fd.structural.size() > 1 ? std::abs(r.fd.structural[1]) : NAN,
      r.variational_status == VariationalStatus::kComputed ? "computed" : "n/a",
      r.max_multiplier_difference.value_or(NAN), r.step_time, r.step_length, r.speed, r.min_normal_force,
      r.max_friction_ratio, r.fri_min, r.fri_max, r.min_clearance, r.cost_of_walking,
      r.convergence_time.value_or(NAN));
}

TEST(FarrellVerification, FiniteTimeLawFixedPointAndZeroDynamicsMultiplier) {
  for (double k : {0.0, 50.0}) {
    const auto model = spring_model(k, 3.3);
    const test_support::TestGaitSpec g;
    const ReferenceMotion ref = test_support::make_reference(*model, g);
    const auto cf = test_support::closed_form(*model, ref, g.alpha);
    const RabbitWalker w(model, ref, default_time_scaling_law());
    FarrellVerificationOptions o;
    o.sdot_guess = 1.05 * cf.sdot_star;  // off the fixed point
    const FarrellVerification r = stride::studies::verify_farrell_gait(w, o);
    ASSERT_TRUE(r.converged) << r.reason;
    print(k == 0.0 ? "finite-time K=0" : "finite-time K=50", r, cf);
    std::printf("  ZD transversality %.2e, |y(x-)| %.2e, zeta0 rel. error %.2e, ZD error %.2e\n",
                r.fd.zero_dynamics_transversality, r.max_output_error, std::abs(r.zeta0 / cf.zeta_star - 1),
                r.fd.zero_dynamics ? std::abs(r.fd.zero_dynamics->real() - cf.delta * cf.delta) : NAN);
    // ζ*(0), eq. (26): the closed form's trapezoid (n = 20000) error is far below 1e-6.
    EXPECT_NEAR(r.zeta0, cf.zeta_star, 1e-6 * cf.zeta_star);
    EXPECT_NEAR(r.sdot0, cf.sdot_star, 1e-6 * cf.sdot_star);  // eq. (27)
    EXPECT_LT(r.max_output_error, 1e-9);
    ASSERT_TRUE(r.fd.zero_dynamics.has_value());
    EXPECT_LT(r.fd.zero_dynamics_transversality, 1e-5);  // its eigenvector lies in y = ẏ = 0 (2e-7 here)
    // eq. (28); the central differences at rtol 1e-10 carry ≈ 7e-7 of error here.
    EXPECT_NEAR(r.fd.zero_dynamics->real(), cf.delta * cf.delta, 1e-6);
    EXPECT_NEAR(r.fd.zero_dynamics->imag(), 0.0, 1e-12);
    ASSERT_EQ(r.fd.transverse.size(), 8u);
    ASSERT_EQ(r.fd.structural.size(), 2u);
    for (const auto& l : r.fd.transverse)
      EXPECT_LT(std::abs(l), 1e-4);  // finite-time: exactly 0 up to FD noise
    for (const auto& l : r.fd.structural) EXPECT_LT(std::abs(l), 1e-4);
    EXPECT_EQ(r.reset_kernel_dimension, 2);
    EXPECT_TRUE(r.reset_kernel_is_phase);
    EXPECT_EQ(r.variational_status, VariationalStatus::kNotApplicable);
    EXPECT_FALSE(r.variational_reason.empty());
    EXPECT_FALSE(r.variational.has_value());
    ASSERT_TRUE(r.convergence_time.has_value());
    EXPECT_LT(*r.convergence_time, r.step_time);
    EXPECT_NEAR(r.step_length, cf.step_length, 1e-9);
    EXPECT_NEAR(r.step_time, cf.step_time, 1e-5 * cf.step_time);  // ∫ ds/ṡ, trapezoid
    EXPECT_TRUE(r.violations.empty());
    EXPECT_GT(r.min_normal_force, 0.0);
  }
}

TEST(FarrellVerification, PdLawFiniteDifferencesAgreeWithVariational) {
  const auto model = spring_model(50.0, 3.3);
  const test_support::TestGaitSpec g;
  const ReferenceMotion ref = test_support::make_reference(*model, g);
  const auto cf = test_support::closed_form(*model, ref, g.alpha);
  const RabbitWalker w(model, ref, std::make_shared<const PdLaw>(PdLaw::second_order(5, 20.0)));
  FarrellVerificationOptions o;
  o.sdot_guess = 0.95 * cf.sdot_star;
  // Central differences of the map with the step cbrt(rtol) have an O(rtol^(2/3)) error: at rtol
  // 1e-10 it is 5e-6 on the monodromy, so this comparison runs at rtol 1e-12.
  o.solver.rtol = 1e-12;
  o.solver.atol = 1e-14;
  const FarrellVerification r = stride::studies::verify_farrell_gait(w, o);
  ASSERT_TRUE(r.converged) << r.reason;
  print("PD K=50", r, cf);
  EXPECT_NEAR(r.zeta0, cf.zeta_star, 1e-6 * cf.zeta_star);
  ASSERT_EQ(r.variational_status, VariationalStatus::kComputed) << r.variational_reason;
  // The monodromies agree entrywise to 2e-7 (relative to their largest entry); so do the simple
  // multipliers (the zero-dynamics one). The transverse multipliers, all |λ| < 3e-4, come in
  // near-degenerate clusters (the same ω on every joint, critically damped), whose eigenvalues
  // are ill-conditioned: they agree to 6e-6 absolutely, and are checked at 1e-5.
  ASSERT_TRUE(r.max_monodromy_difference.has_value());
  EXPECT_LT(*r.max_monodromy_difference, 1e-6);
  ASSERT_TRUE(r.max_multiplier_difference.has_value());
  EXPECT_LT(*r.max_multiplier_difference, 1e-5);
  ASSERT_TRUE(r.fd.zero_dynamics && r.variational->zero_dynamics);
  EXPECT_NEAR(r.fd.zero_dynamics->real(), r.variational->zero_dynamics->real(), 1e-6);
  EXPECT_NEAR(r.fd.zero_dynamics->real(), cf.delta * cf.delta, 1e-6);
  EXPECT_NEAR(r.variational->zero_dynamics->real(), cf.delta * cf.delta, 1e-8);
  // Transverse: nonzero (exponential decay only), below 1 (stable).
  ASSERT_EQ(r.variational->transverse.size(), 8u);
  EXPECT_GT(std::abs(r.variational->transverse.front()), 1e-8);
  EXPECT_LT(std::abs(r.variational->transverse.front()), 1.0);
  for (const auto& l : r.variational->structural) EXPECT_LT(std::abs(l), 1e-8);
  EXPECT_FALSE(r.convergence_time.has_value());  // PD never reaches |y| < 1e-10 within a step
}

TEST(FarrellVerification, ZetaReturnsFollowPhi) {
  const auto model = spring_model(50.0, 3.3);
  const test_support::TestGaitSpec g;
  const ReferenceMotion ref = test_support::make_reference(*model, g);
  const auto cf = test_support::closed_form(*model, ref, g.alpha);
  const RabbitWalker w(model, ref, default_time_scaling_law());
  const std::vector<double> zs = {0.8 * cf.zeta_star, cf.zeta_star, 1.3 * cf.zeta_star, 0.5 * cf.v_max};
  const auto out = stride::studies::zeta_returns(w, zs);
  ASSERT_EQ(out.size(), zs.size());
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(out[i].zeta1.has_value()) << out[i].failure;
    EXPECT_NEAR(*out[i].zeta1, cf.phi(zs[i]), 1e-6 * zs[i]);  // eq. (25)
  }
  EXPECT_NEAR(*out[1].zeta1, cf.zeta_star, 1e-6 * cf.zeta_star);  // the fixed point
  // ζ0 < max V (eq. (22) violated): the robot stops and falls back before the touchdown.
  EXPECT_FALSE(out[3].zeta1.has_value());
  EXPECT_EQ(out[3].failure, kRabbitReverseGuard);
}

TEST(FarrellVerification, Misuse) {
  const auto model = spring_model(0.0);
  const RabbitWalker w(model, test_support::make_reference(*model, {}), default_time_scaling_law());
  FarrellVerificationOptions o;  // sdot_guess = 0
  EXPECT_THROW((void)stride::studies::verify_farrell_gait(w, o), std::invalid_argument);
  EXPECT_THROW((void)stride::studies::zeta_returns(w, {-1.0}), std::invalid_argument);
}

}  // namespace
