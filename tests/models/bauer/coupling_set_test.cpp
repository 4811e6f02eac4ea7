// CouplingSet (Bauer2016 Sec. 2.1.3, the clutch spring lt_ls♯ of Sec. 4.2, joint damping of
// Sec. 4.3) in Bauer coordinates and as a GeneralizedForce on the 5-link biped's tree
// coordinates: sums, the clutch's rest angle, the damping's power, virtual work
// (τ_tree = −∇_tree V), an independent tree-coordinate formula for lt_lt, AD vs differences.
#include "stride/models/bauer/coupling_set.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "stride/hybrid/autodiff.hpp"
#include "stride/models/multibody/five_link_biped.hpp"

namespace stride::models::bauer {
namespace {

using AD = hybrid::AutoDiff;
using Vec5 = Eigen::Matrix<double, 5, 1>;
using multibody::FiveLinkBiped;

Vec5 sample_q() {
  Vec5 q;
  q << -0.21, 0.34, -0.18, -0.52, 0.07;
  return q;
}
Vec5 sample_qd() {
  Vec5 qd;
  qd << 1.3, -2.1, 0.8, 3.4, -0.4;
  return qd;
}

// ls_ls (Table 3, lin.) + nonlinear lt1_ls2 + t_lt + the clutch + d_J = 8 (Table 1).
CouplingSet mixed_set() {
  CouplingSet s;
  s.couplings = {{Coupling::kShankShank, 2250, 1, 0, 0.364},
                 {Coupling::kThighShankCross, 2400, 1.36, -0.198, 0.818},
                 {Coupling::kTrunkThigh, 1090, 1, 3.49, 1}};
  s.clutch = ClutchCoupling{374, 1.2};
  s.joint_damping = 8.0;
  return s;
}

TEST(BauerCouplingSet, EmptyValidateAndDescribe) {
  CouplingSet s;
  EXPECT_TRUE(s.empty());
  EXPECT_EQ(s.describe(), "none");
  EXPECT_EQ(s.torque(sample_q(), sample_qd(), 0.0).norm(), 0.0);
  s.couplings.push_back({Coupling::kShankShank, 2250, 1, 0, 0.364});
  EXPECT_FALSE(s.empty());
  EXPECT_EQ(s.describe(), "ls_ls k=2250 ν=1 i=0.364");
  EXPECT_EQ(mixed_set().describe(),
            "ls_ls k=2250 ν=1 i=0.364; lt1_ls2 φ0=-0.198 k=2400 ν=1.36 i=0.818; t_lt φ0=3.49 k=1090 ν=1; "
            "lt_ls♯ k=374 ν=1.2; d_J=8");
  EXPECT_FALSE((CouplingSet{{}, std::nullopt, 8.0}.empty()));
  EXPECT_FALSE((CouplingSet{{}, ClutchCoupling{374, 1}, 0.0}.empty()));

  auto expect_message = [](const CouplingSet& bad, const std::string& part) {
    try {
      bad.validate();
      FAIL() << "no throw for " << part;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
  };
  auto bad = mixed_set();
  bad.couplings[1].exponent = -1;
  expect_message(bad, "couplings[1]: CouplingParameters: exponent: expected nu > 0, got -1");
  bad = mixed_set();
  bad.clutch->stiffness = -3;
  expect_message(bad, "clutch: ClutchCoupling: stiffness");
  bad = mixed_set();
  bad.joint_damping = -8;
  expect_message(bad, "joint_damping");
  EXPECT_THROW((void)tree_coupling_force(bad), std::invalid_argument);
  EXPECT_THROW((void)tree_coupling_force(mixed_set(), NAN), std::invalid_argument);
}

// The sum of the parts; the clutch acts on the stance knee only, relaxed at clutch_rest; damping
// is −d_J q̇_J on the joints and dissipates d_J |q̇_J|².
TEST(BauerCouplingSet, TorqueIsTheSumOfItsParts) {
  const CouplingSet s = mixed_set();
  const Vec5 q = sample_q(), qd = sample_qd();
  const double rest = -0.05;
  Vec5 expected = Vec5::Zero();
  for (const auto& p : s.couplings) expected += coupling_torque(p, q);
  expected(2) += power_law_torque(q(2), rest, 374.0, 1.2);
  const Vec5 springs = s.spring_torque(q, rest);
  EXPECT_LT((springs - expected).norm(), 1e-11);
  const Vec5 tau = s.torque(q, qd, rest);
  Vec5 damping = -8.0 * qd;
  damping(4) = 0.0;
  EXPECT_LT((tau - springs - damping).norm(), 1e-11);
  EXPECT_NEAR((tau - springs).dot(qd), -8.0 * qd.head<4>().squaredNorm(), 1e-10);
  EXPECT_EQ(tau(4), 0.0);

  // Clutch alone: relaxed at q3 = rest, T = −k|q3 − rest|^ν sign on q3, nothing on the swing knee.
  CouplingSet clutch_only;
  clutch_only.clutch = ClutchCoupling{374, 1};
  Vec5 qr = q;
  qr(2) = rest;
  EXPECT_EQ(clutch_only.spring_torque(qr, rest).norm(), 0.0);
  const Vec5 t = clutch_only.spring_torque(q, rest);
  EXPECT_NEAR(t(2), -374.0 * (q(2) - rest), 1e-12);
  EXPECT_EQ(t(3), 0.0);
  EXPECT_NEAR(clutch_only.stored_energy(q, rest), 0.5 * 374.0 * std::pow(q(2) - rest, 2), 1e-12);

  // Stored energy: spring_torque = −∇V (AD gradient of the templated energies).
  BauerVector<AD> qa;
  for (int i = 0; i < 5; ++i) qa(i) = AD(q(i), 5, i);
  AD e = AD(0.0);
  for (const auto& p : s.couplings) e += coupling_energy(p, qa);
  e += power_law_energy(qa(2), rest, 374.0, 1.2);
  EXPECT_NEAR(e.value(), s.stored_energy(q, rest), 1e-11);
  for (int j = 0; j < 5; ++j) EXPECT_NEAR(springs(j), -e.derivatives()(j), 1e-9);
}

// τ_tree = H⁻ᵀ τ_B: the springs' tree torque is −∇_tree of stored_energy(q_tree) (central
// differences in tree coordinates), and the damping's power is the same in both coordinates.
TEST(BauerCouplingSet, TreeForceIsVirtualWorkConsistent) {
  const CouplingSet s = mixed_set();
  const double rest = -0.05;
  const auto force = tree_coupling_force(s, rest);
  ASSERT_EQ(force->num_q(), 5);
  const Vec5 qt = FiveLinkBiped::tree_from_bauer(sample_q());
  const Vec5 qdt = FiveLinkBiped::bauer_to_tree_matrix() * sample_qd();
  EXPECT_NEAR(force->stored_energy(qt), s.stored_energy(sample_q(), rest), 1e-11);

  CouplingSet springs_only = s;
  springs_only.joint_damping = 0.0;
  const auto spring_force = tree_coupling_force(springs_only, rest);
  Eigen::VectorXd tau(5), zero = Eigen::VectorXd::Zero(5);
  spring_force->evaluate(Eigen::VectorXd(qt), zero, tau);
  const double h = 1e-6;
  for (int j = 0; j < 5; ++j) {
    Eigen::VectorXd qp = qt, qm = qt;
    qp[j] += h;
    qm[j] -= h;
    const double grad = (spring_force->stored_energy(qp) - spring_force->stored_energy(qm)) / (2 * h);
    EXPECT_NEAR(tau[j], -grad, 1e-6 * (1.0 + std::abs(grad))) << j;
  }
  // Power: τ_tree·q̇_tree = τ_B·q̇_B.
  Eigen::VectorXd tau_full(5);
  force->evaluate(Eigen::VectorXd(qt), Eigen::VectorXd(qdt), tau_full);
  EXPECT_NEAR(tau_full.dot(qdt), s.torque(sample_q(), sample_qd(), rest).dot(sample_qd()), 1e-9);
}

// Independent check in tree coordinates: φ_lt_lt = q2 − q1 = t3 + π (t3 the inter-leg tree angle),
// so the linear lt_lt spring is τ_tree = −k (t3 + π) e3.
TEST(BauerCouplingSet, ThighCouplingInTreeCoordinates) {
  CouplingSet s;
  s.couplings = {{Coupling::kThighThigh, 785, 1, 0, 1}};
  const auto force = tree_coupling_force(s);
  const Eigen::VectorXd qt = FiveLinkBiped::tree_from_bauer(sample_q());
  Eigen::VectorXd tau(5);
  force->evaluate(qt, Eigen::VectorXd::Zero(5), tau);
  Eigen::VectorXd expected = Eigen::VectorXd::Zero(5);
  expected[3] = -785.0 * (qt[3] + std::numbers::pi);
  EXPECT_LT((tau - expected).norm(), 1e-10);
}

// The AD overload: value equals the double one, Jacobians ∂τ/∂q and ∂τ/∂q̇ match differences.
TEST(BauerCouplingSet, TreeForceAdMatchesCentralDifferences) {
  const auto force = tree_coupling_force(mixed_set(), -0.05);
  const Eigen::VectorXd qt = FiveLinkBiped::tree_from_bauer(sample_q());
  const Eigen::VectorXd qdt = FiveLinkBiped::bauer_to_tree_matrix() * sample_qd();
  control::VectorT<AD> qa(5), qda(5), ta;
  for (int i = 0; i < 5; ++i) {
    qa[i] = AD(qt[i], 10, i);
    qda[i] = AD(qdt[i], 10, 5 + i);
  }
  force->evaluate(qa, qda, ta);
  Eigen::VectorXd tau(5);
  force->evaluate(qt, qdt, tau);
  ASSERT_EQ(ta.size(), 5);
  const double h = 1e-6;
  for (int j = 0; j < 10; ++j) {
    Eigen::VectorXd qp = qt, qm = qt, qdp = qdt, qdm = qdt;
    if (j < 5) {
      qp[j] += h;
      qm[j] -= h;
    } else {
      qdp[j - 5] += h;
      qdm[j - 5] -= h;
    }
    Eigen::VectorXd tp(5), tm(5);
    force->evaluate(qp, qdp, tp);
    force->evaluate(qm, qdm, tm);
    for (int i = 0; i < 5; ++i) {
      if (j == 0) {
        EXPECT_NEAR(ta[i].value(), tau[i], 1e-12);
      }
      const double fd = (tp[i] - tm[i]) / (2 * h);
      const double d = ta[i].derivatives().size() ? ta[i].derivatives()(j) : 0.0;
      EXPECT_NEAR(d, fd, 1e-5 * (1.0 + std::abs(fd))) << "tau " << i << " wrt " << j;
    }
  }
  Eigen::VectorXd wrong(4);
  EXPECT_THROW(force->evaluate(wrong, wrong, tau), std::invalid_argument);
}

}  // namespace
}  // namespace stride::models::bauer
