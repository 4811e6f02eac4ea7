// Elementary elastic couplings of Bauer2016 Sec. 2.1.3: the power law of eq. (25) and its
// derivatives (AD vs central differences), T = −∇V for every topology, the printed linear joint
// torques of eqs. (82)-(84), the i = 0 reductions stated after eq. (84), and Table 3's resting
// angles read on the 5-link biped's geometry.
#include "stride/models/bauer/elastic_coupling.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "stride/hybrid/autodiff.hpp"
#include "stride/models/multibody/five_link_biped.hpp"

namespace stride::models::bauer {
namespace {

using AD = hybrid::AutoDiff;
using Vec5 = Eigen::Matrix<double, 5, 1>;
constexpr double kPi = std::numbers::pi;

// A generic walking-like configuration q_B (hips apart, knees flexed, trunk leaning forward).
Vec5 sample_q() {
  Vec5 q;
  q << -0.21, 0.34, -0.18, -0.52, 0.07;
  return q;
}

BauerVector<AD> seeded(const Vec5& q) {
  BauerVector<AD> qa;
  for (int i = 0; i < 5; ++i) qa(i) = AD(q(i), 5, i);
  return qa;
}

std::vector<CouplingParameters> all_couplings(double nu) {
  return {
      {Coupling::kTrunkThigh, 1090, nu, 3.49, 1},    {Coupling::kTrunkShank, 2250, nu, 3.06, 0.8},
      {Coupling::kThighShank, 880, nu, -0.475, 1},   {Coupling::kThighThigh, 2490, nu, 0.0, 1},
      {Coupling::kShankShank, 2740, nu, 0.0, 0.345}, {Coupling::kThighShankCross, 2400, nu, -0.198, 0.818}};
}

TEST(BauerElasticCoupling, NamesRoundTripAndUnknownNamesAreListed) {
  const std::vector<std::string> names = {"t_lt", "t_ls", "lt_ls", "lt_lt", "ls_ls", "lt1_ls2"};
  for (const auto& n : names) EXPECT_EQ(coupling_name(parse_coupling(n)), n);
  try {
    (void)parse_coupling("ls-ls");
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    for (const auto& n : names) EXPECT_NE(msg.find(n), std::string::npos) << msg;
    EXPECT_NE(msg.find("ls-ls"), std::string::npos) << msg;
  }
}

TEST(BauerElasticCoupling, ValidateNamesTheField) {
  auto expect_field = [](CouplingParameters p, const std::string& field) {
    try {
      p.validate();
      FAIL() << "no throw for " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  CouplingParameters ok{Coupling::kThighShankCross, 1040, 1, -0.183, 0.678};
  EXPECT_NO_THROW(ok.validate());
  auto p = ok;
  p.stiffness = -1;
  expect_field(p, "stiffness");
  p = ok;
  p.exponent = 0;
  expect_field(p, "exponent");
  p = ok;
  p.exponent = std::nan("");
  expect_field(p, "exponent");
  p = ok;
  p.ratio = -0.1;
  expect_field(p, "ratio");
  p = ok;
  p.resting_angle = INFINITY;
  expect_field(p, "resting_angle");
  // lt_lt and ls_ls have φ0 = 0 by definition (eqs. (30), (31)).
  expect_field({Coupling::kShankShank, 2250, 1, 0.1, 0.364}, "resting_angle");
  expect_field({Coupling::kThighThigh, 785, 1, -0.1, 1}, "resting_angle");
  // The ratio is ignored by topologies without one.
  EXPECT_NO_THROW((CouplingParameters{Coupling::kThighThigh, 785, 1, 0, -5}.validate()));
}

// Eq. (25): −k(φ − φ0)^ν above the rest angle, k(φ0 − φ)^ν below; odd in φ − φ0.
TEST(BauerElasticCoupling, PowerLawValues) {
  EXPECT_DOUBLE_EQ(power_law_torque(0.3, 0.1, 100.0, 1.0), -20.0);
  EXPECT_DOUBLE_EQ(power_law_torque(0.3, 0.1, 100.0, 2.0), -100.0 * 0.2 * 0.2);
  EXPECT_DOUBLE_EQ(power_law_torque(-0.1, 0.1, 100.0, 2.0), 100.0 * 0.2 * 0.2);
  EXPECT_DOUBLE_EQ(power_law_torque(0.1 + 0.25, 0.1, 7.0, 0.5), -7.0 * 0.5);
  for (double nu : {0.5, 1.0, 1.36, 1.93}) {
    EXPECT_EQ(power_law_torque(0.4, 0.4, 100.0, nu), 0.0);
    EXPECT_NEAR(power_law_torque(0.4 + 0.17, 0.4, 100.0, nu), -power_law_torque(0.4 - 0.17, 0.4, 100.0, nu),
                1e-13);
    // Energy: V = k|d|^(ν+1)/(ν+1), T = −dV/dφ (central differences, h = 1e-6).
    const double h = 1e-6, phi = 0.4 - 0.23;
    const double dv =
        (power_law_energy(phi + h, 0.4, 100.0, nu) - power_law_energy(phi - h, 0.4, 100.0, nu)) / (2 * h);
    EXPECT_NEAR(power_law_torque(phi, 0.4, 100.0, nu), -dv, 1e-7);
  }
  EXPECT_THROW((void)power_law_torque(0.0, 0.0, -1.0, 1.0), std::invalid_argument);
  EXPECT_THROW((void)power_law_torque(0.0, 0.0, 1.0, 0.0), std::invalid_argument);
}

// dT/dφ by AD against central differences, away from and at the rest angle.
TEST(BauerElasticCoupling, PowerLawDerivativeAndTheRestAngleConvention) {
  const double k = 240.0, phi0 = -0.2, h = 1e-6;
  for (double nu : {0.6, 1.0, 1.36, 1.93, 2.5}) {
    for (double phi : {-0.9, -0.31, 0.05, 0.7}) {
      const AD t = power_law_torque(AD(phi, 1, 0), phi0, k, nu);
      const double fd =
          (power_law_torque(phi + h, phi0, k, nu) - power_law_torque(phi - h, phi0, k, nu)) / (2 * h);
      EXPECT_NEAR(t.value(), power_law_torque(phi, phi0, k, nu), 1e-14);
      EXPECT_NEAR(t.derivatives()(0), fd, 1e-6 * std::max(1.0, std::abs(fd)))
          << "nu " << nu << " phi " << phi;
      EXPECT_NEAR(t.derivatives()(0), -k * nu * std::pow(std::abs(phi - phi0), nu - 1.0), 1e-9 * k);
    }
    // At φ = φ0: slope −k for ν = 1 (exact), 0 for ν > 1 (exact), and the documented 0 for ν < 1.
    const AD t0 = power_law_torque(AD(phi0, 1, 0), phi0, k, nu);
    EXPECT_EQ(t0.value(), 0.0);
    const double slope = t0.derivatives().size() ? t0.derivatives()(0) : 0.0;
    EXPECT_TRUE(std::isfinite(slope));
    EXPECT_EQ(slope, nu == 1.0 ? -k : 0.0) << "nu " << nu;
  }
}

// T = −∇_q V for every topology (AD gradient of the energy), and the AD Jacobian of T against
// central differences of the double evaluation; the q5 component is always 0.
TEST(BauerElasticCoupling, TorqueIsMinusEnergyGradientAndAdMatchesDifferences) {
  const Vec5 q = sample_q();
  for (double nu : {1.0, 1.36}) {
    for (const CouplingParameters& p : all_couplings(nu)) {
      SCOPED_TRACE(std::string(coupling_name(p.topology)) + " nu " + std::to_string(nu));
      const Vec5 tau = coupling_torque(p, q);
      const AD e = coupling_energy(p, seeded(q));
      EXPECT_NEAR(e.value(), coupling_energy(p, q), 1e-12);
      for (int j = 0; j < 5; ++j) EXPECT_NEAR(tau(j), -e.derivatives()(j), 1e-9 * (1.0 + std::abs(tau(j))));
      EXPECT_EQ(tau(4), 0.0);
      EXPECT_GT(tau.norm(), 1.0);  // the springs are stretched at this q
      const BauerVector<AD> ta = coupling_torque(p, seeded(q));
      const double h = 1e-6;
      for (int j = 0; j < 5; ++j) {
        Vec5 qp = q, qm = q;
        qp(j) += h;
        qm(j) -= h;
        const Vec5 fd = (coupling_torque(p, qp) - coupling_torque(p, qm)) / (2 * h);
        for (int i = 0; i < 5; ++i) {
          const double d = ta(i).derivatives().size() ? ta(i).derivatives()(j) : 0.0;
          EXPECT_NEAR(d, fd(i), 1e-5 * (1.0 + std::abs(fd(i))));
        }
      }
    }
  }
}

// Bauer2016 eqs. (82)-(84), linear couplings between the legs with Table 3's parameters,
// evaluated as printed (both lt1_ls2 springs with the same φ0).
TEST(BauerElasticCoupling, LinearTorquesMatchEquations82To84) {
  const Vec5 q = sample_q();
  const double q1 = q(0), q2 = q(1), q3 = q(2), q4 = q(3);
  {
    const double k = 785;
    Vec5 printed;
    printed << -(q2 - q1), (q2 - q1), 0, 0, 0;
    printed *= -k;
    EXPECT_LT((coupling_torque({Coupling::kThighThigh, k, 1, 0, 1}, q) - printed).norm(), 1e-11);
  }
  {
    const double k = 2250, i = 0.364, s = q2 - q1 + i * (q4 - q3);
    Vec5 printed;
    printed << -s, s, -i * s, i * s, 0;
    printed *= -k;
    EXPECT_LT((coupling_torque({Coupling::kShankShank, k, 1, 0, i}, q) - printed).norm(), 1e-11);
  }
  {
    const double k = 1040, i = 0.678, phi0 = -0.183;
    const double hip = q2 - q1 + 0.5 * i * (q4 - q3);
    Vec5 printed;
    printed << -hip, hip, -0.5 * i * (q2 - q1 + i * (phi0 / i - q3)),
        0.5 * i * (q2 - q1 + i * (q4 - phi0 / i)), 0;
    printed *= -2.0 * k;
    EXPECT_LT((coupling_torque({Coupling::kThighShankCross, k, 1, phi0, i}, q) - printed).norm(), 1e-11);
  }
}

// After eq. (84): with i = 0, ls_ls is lt_lt and lt1_ls2 (φ0 = 0) is lt_lt twice.
TEST(BauerElasticCoupling, ZeroRatioReducesToTheThighCoupling) {
  const Vec5 q = sample_q();
  for (double nu : {1.0, 1.93}) {
    const Vec5 thighs = coupling_torque({Coupling::kThighThigh, 500, nu, 0, 1}, q);
    EXPECT_LT((coupling_torque({Coupling::kShankShank, 500, nu, 0, 0.0}, q) - thighs).norm(), 1e-12);
    EXPECT_LT((coupling_torque({Coupling::kThighShankCross, 500, nu, 0, 0.0}, q) - 2.0 * thighs).norm(),
              1e-12);
  }
}

// Table 3's resting angles in the convention of elastic_coupling.hpp, on the 5-link biped: at the
// relaxed configuration the angle measured ccw from the trunk axis (hip → head) to the thigh axis
// (hip → knee) is 3.49 rad, with the knee 0.35 rad ahead of the trunk line; lt_ls's −0.475 rad is
// a knee flexion of 27.2° (FiveLinkBiped::knee_flexion, independent of our convention).
TEST(BauerElasticCoupling, Table3RestingAnglesArePlausibleOnTheBiped) {
  const multibody::FiveLinkBiped biped;
  const auto& tree = biped.stance();
  auto ws = tree.make_workspace();
  const double lean = 0.1;  // trunk inclination q5: the convention is relative to the trunk
  // t_lt relaxed on both legs: q_k = 3.49 − π.
  Vec5 qb;
  qb << 3.49 - kPi, 3.49 - kPi, 0, 0, lean;
  EXPECT_LT(coupling_torque({Coupling::kTrunkThigh, 1090, 1, 3.49, 1}, qb).norm(), 1e-12);
  const Vec5 qt = multibody::FiveLinkBiped::tree_from_bauer(qb);
  Eigen::VectorXd phi(5);
  tree.absolute_angles(qt, phi);
  const double trunk_axis = phi(multibody::kTrunk);                     // hip → head
  const double stance_thigh_axis = phi(multibody::kStanceThigh) + kPi;  // knee → hip reversed
  const double swing_thigh_axis = phi(multibody::kSwingThigh);          // hip → knee
  auto ccw = [](double from, double to) {
    return std::fmod(std::fmod(to - from, 2 * kPi) + 2 * kPi, 2 * kPi);
  };
  EXPECT_NEAR(ccw(trunk_axis, stance_thigh_axis), 3.49, 1e-12);
  EXPECT_NEAR(ccw(trunk_axis, swing_thigh_axis), 3.49, 1e-12);
  // The knee is ahead (+x, walking direction) of the downward trunk line by 0.35 rad.
  const Eigen::Vector2d hip = biped.hip(qt, ws);
  const Eigen::Vector2d knee = tree.distal_position(qt, multibody::kSwingThigh, ws);
  const Eigen::Vector2d down(std::sin(lean), -std::cos(lean));  // downward trunk line
  const Eigen::Vector2d d = (knee - hip).normalized();
  EXPECT_NEAR(std::atan2(down.x() * d.y() - down.y() * d.x(), down.dot(d)), 3.49 - kPi, 1e-12);
  EXPECT_GT(knee.x(), hip.x());

  // lt_ls relaxed: both knees at −0.475 rad, flexed by 0.475 rad = 27.2°.
  qb << 0.2, -0.3, -0.475, -0.475, 0.0;
  EXPECT_LT(coupling_torque({Coupling::kThighShank, 880, 1, -0.475, 1}, qb).norm(), 1e-12);
  const Eigen::Vector2d flexion =
      multibody::FiveLinkBiped::knee_flexion(multibody::FiveLinkBiped::tree_from_bauer(qb));
  EXPECT_NEAR(flexion(0), 0.475, 1e-12);
  EXPECT_NEAR(flexion(1), 0.475, 1e-12);
  EXPECT_NEAR(flexion(0) * 180.0 / kPi, 27.2, 0.05);

  // t_ls relaxed (3.06 rad, i = 0.800) with straight knees: the thigh 0.082 rad behind the trunk
  // line; with the knee flexed 27° the thigh must be 0.8·0.475 rad further forward.
  const CouplingParameters tls{Coupling::kTrunkShank, 2250, 1, 3.06, 0.8};
  qb << 3.06 - kPi, 3.06 - kPi + 0.8 * 0.475, 0.0, -0.475, 0.0;
  EXPECT_LT(coupling_torque(tls, qb).norm(), 1e-12);
}

}  // namespace
}  // namespace stride::models::bauer
