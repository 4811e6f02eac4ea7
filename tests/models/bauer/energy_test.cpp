// Bauer2016 Sec. 2.2 and Sec. 4.1: electric power (eq. (35)), the positive/negative-part panel
// rules (exact for linear power), and the specific energies (eqs. (75)-(79)) against analytic
// integrals of u = sin t, q̇ = cos t, their exact relations, and AD against central differences.
#include "stride/models/bauer/energy.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "stride/hybrid/autodiff.hpp"

namespace stride::models::bauer {
namespace {

using AD = hybrid::AutoDiff;
using Mat4X = Eigen::Matrix<double, 4, Eigen::Dynamic>;
constexpr double kPi = std::numbers::pi;
constexpr double kWeight = 80.0 * 9.81;  // m g of Table 1 [N]
constexpr double kStep = 0.5;            // [m]

struct Samples {
  std::vector<double> t;
  Mat4X u, qd;
};

// n uniform samples on [0, 2π] of u_i = sin(t + φ_i), q̇_i = cos(t + φ_i) (+ optional offsets).
Samples sinusoids(int n, double u_offset = 0.0) {
  Samples s;
  s.u.resize(4, n);
  s.qd.resize(4, n);
  for (int j = 0; j < n; ++j) {
    const double t = 2 * kPi * j / (n - 1);
    s.t.push_back(t);
    for (int i = 0; i < 4; ++i) {
      const double phase = 0.5 * kPi * i;  // a quarter period apart: still full periods
      s.u(i, j) = std::sin(t + phase) + u_offset;
      s.qd(i, j) = std::cos(t + phase);
    }
  }
  return s;
}

TEST(BauerEnergy, ElectricPowerAndDefaults) {
  EXPECT_DOUBLE_EQ(electric_power(10.0, 2.0, 1.81e-3), 1.81e-3 * 100.0 + 20.0);
  EXPECT_DOUBLE_EQ(ActuatorModel{}.c_stat, 1.81e-3);  // Table 1
  EXPECT_NO_THROW(ActuatorModel{}.validate());
  EXPECT_THROW(ActuatorModel{-1.0}.validate(), std::invalid_argument);
}

// A linear p over one panel: the exact areas (triangles cut at the zero crossing).
TEST(BauerEnergy, PanelRulesAreExactForLinearPower) {
  // p = 1 − 2t on [0, 2]: zero at t = 0.5; ∫max = ½·0.5·1, ∫min = ½·1.5·(−3).
  EXPECT_DOUBLE_EQ(positive_part_panel(0.0, 2.0, 1.0, -3.0), 0.25);
  EXPECT_DOUBLE_EQ(negative_part_panel(0.0, 2.0, 1.0, -3.0), -2.25);
  // p = −1 + 4t on [0, 1]: zero at 0.25; ∫max = ½·0.75·3.
  EXPECT_DOUBLE_EQ(positive_part_panel(0.0, 1.0, -1.0, 3.0), 1.125);
  EXPECT_DOUBLE_EQ(negative_part_panel(0.0, 1.0, -1.0, 3.0), -0.125);
  EXPECT_DOUBLE_EQ(positive_part_panel(1.0, 3.0, 1.0, 3.0), 4.0);
  EXPECT_DOUBLE_EQ(negative_part_panel(1.0, 3.0, 1.0, 3.0), 0.0);
  EXPECT_DOUBLE_EQ(positive_part_panel(1.0, 3.0, -1.0, -3.0), 0.0);
  EXPECT_DOUBLE_EQ(positive_part_panel(1.0, 3.0, 0.0, 0.0), 0.0);
  // The parts always add up to the trapezoid.
  for (double p0 : {-2.0, -0.3, 0.0, 0.7})
    for (double p1 : {-1.1, 0.0, 0.4, 5.0})
      EXPECT_NEAR(positive_part_panel(0.2, 0.9, p0, p1) + negative_part_panel(0.2, 0.9, p0, p1),
                  0.5 * 0.7 * (p0 + p1), 1e-15);
  EXPECT_THROW((void)positive_part_panel(1.0, 0.5, 1.0, 1.0), std::invalid_argument);

  // A piecewise-linear power (kinks at the samples) is integrated exactly by specific_energies:
  // joint 0 only, u = 1, q̇ = p(t) with p = (2, −1, −1, 3) at t = (0, 1, 2, 4).
  std::vector<double> t = {0, 1, 2, 4};
  Mat4X u = Mat4X::Zero(4, 4), qd = Mat4X::Zero(4, 4);
  u.row(0).setOnes();
  qd.row(0) << 2, -1, -1, 3;
  const auto e = specific_energies(t, u, qd, 0.0, 0.0, 1.0, 1.0, ActuatorModel{0.0});
  // Zeros at t = 2/3 and 2.5: ∫max = ½·(2/3)·2 + ½·1.5·3, ∫min = −½·(1/3)·1 − 1 − ½·0.5·1.
  EXPECT_NEAR(e.e_mech_plus, 2.0 / 3.0 + 0.5 * 1.5 * 3.0, 1e-14);
  EXPECT_NEAR(e.e_mech_minus, 0.5 / 3.0 + 1.0 + 0.25, 1e-14);
  EXPECT_NEAR(e.c_t, e.e_mech_plus, 1e-15);
  EXPECT_EQ(e.e_stat, 0.0);
}

// u = sin t, q̇ = cos t: u q̇ = ½ sin 2t, ∫_0^{2π} max(·, 0) = 1 = −∫min(·, 0) per joint; with
// c > 0 the electric power sin t (c sin t + cos t) is positive on (0, π − α) ∪ (π, 2π − α),
// α = atan2(1, c), with antiderivative F = c(t/2 − sin 2t/4) − cos 2t/4.
TEST(BauerEnergy, SinusoidsMatchAnalyticIntegrals) {
  const Samples s = sinusoids(2001);
  const double d = kWeight * kStep;
  const auto mech = specific_energies(s.t, s.u, s.qd, 0.0, 0.0, kStep, kWeight, ActuatorModel{0.0});
  EXPECT_NEAR(mech.e_mech_plus * d, 4.0, 4e-5);
  EXPECT_NEAR(mech.e_mech_minus * d, 4.0, 4e-5);
  EXPECT_NEAR(mech.e_mech_plus, mech.e_mech_minus, 1e-12);  // symmetry of the lobes on this grid
  EXPECT_NEAR(mech.c_t, mech.e_mech_plus, 1e-15);
  EXPECT_EQ(mech.e_stat, 0.0);

  const double c = 0.3;
  const auto el = specific_energies(s.t, s.u, s.qd, 0.0, 0.0, kStep, kWeight, ActuatorModel{c});
  const double alpha = std::atan2(1.0, c);
  auto f = [c](double t) { return c * (t / 2 - std::sin(2 * t) / 4) - std::cos(2 * t) / 4; };
  const double per_joint = f(kPi - alpha) - f(0) + f(2 * kPi - alpha) - f(kPi);
  EXPECT_NEAR(el.c_t * d, 4.0 * per_joint, 4e-5 * per_joint * 4.0);
  EXPECT_NEAR(el.e_stat * d, 4.0 * c * kPi, 1e-9);  // ∫c sin² t over a period (exact on the grid)
  EXPECT_GT(el.c_t, el.e_stat);
}

// The exact relations of the panel rules (energy.hpp), on a signal with braking and an offset,
// the net work from an independent trapezoid, and the impact loss.
TEST(BauerEnergy, RelationsBetweenTheSpecificEnergies) {
  const Samples s = sinusoids(157, 0.35);
  const ActuatorModel act{0.05};
  const auto e = specific_energies(s.t, s.u, s.qd, 310.0, 402.5, kStep, kWeight, act);
  const double d = kWeight * kStep;
  double net = 0.0;
  for (std::size_t j = 0; j + 1 < s.t.size(); ++j)
    for (int i = 0; i < 4; ++i)
      net += 0.5 * (s.t[j + 1] - s.t[j]) * (s.u(i, j) * s.qd(i, j) + s.u(i, j + 1) * s.qd(i, j + 1));
  EXPECT_NEAR((e.e_mech_plus - e.e_mech_minus) * d, net, 1e-12);
  EXPECT_GT(e.e_mech_minus, 0.0);
  EXPECT_GE(e.c_t, e.e_stat + e.e_mech_plus - e.e_mech_minus - 1e-15);
  EXPECT_LE(e.c_t, e.e_stat + e.e_mech_plus + 1e-15);
  EXPECT_NEAR(e.e_imp, (402.5 - 310.0) / d, 1e-15);

  // No braking (u q̇ ≥ 0 everywhere): c_T ≥ e_stat.
  Samples motor = s;
  motor.qd = motor.u;
  const auto m = specific_energies(motor.t, motor.u, motor.qd, 0.0, 0.0, kStep, kWeight, act);
  EXPECT_GE(m.c_t, m.e_stat);
  // Pure braking with |u q̇| > c u²: no electric energy, yet armature heat (e_stat > c_T = 0).
  std::vector<double> t = {0.0, 1.0};
  Mat4X u = Mat4X::Ones(4, 2), qd = -Mat4X::Ones(4, 2);
  const auto b = specific_energies(t, u, qd, 0.0, 0.0, kStep, kWeight, ActuatorModel{});
  EXPECT_EQ(b.c_t, 0.0);
  EXPECT_NEAR(b.e_stat * d, 4.0 * 1.81e-3, 1e-15);
  EXPECT_NEAR(b.e_mech_minus * d, 4.0, 1e-15);
}

// AD: derivatives of every specific energy with respect to a torque amplitude a, a time scale
// s (t_j → s t_j), the step length and the pre-impact kinetic energy, against differences.
TEST(BauerEnergy, AdDerivativesMatchCentralDifferences) {
  const Samples base = sinusoids(61, 0.2);
  const ActuatorModel act{0.04};
  auto evaluate = [&](auto a, auto scale, auto step, auto kin_minus) {
    using S = decltype(a);
    std::vector<S> t;
    Eigen::Matrix<S, 4, Eigen::Dynamic> u(4, base.u.cols()), qd(4, base.u.cols());
    for (std::size_t j = 0; j < base.t.size(); ++j) {
      t.push_back(scale * base.t[j]);
      for (int i = 0; i < 4; ++i) {
        u(i, static_cast<Eigen::Index>(j)) = a * base.u(i, static_cast<Eigen::Index>(j));
        qd(i, static_cast<Eigen::Index>(j)) = S(base.qd(i, static_cast<Eigen::Index>(j)));
      }
    }
    const auto e = specific_energies(t, u, qd, S(200.0), kin_minus, step, kWeight, act);
    return std::vector<S>{e.c_t, e.e_mech_plus, e.e_mech_minus, e.e_imp, e.e_stat};
  };
  const double x[4] = {1.7, 0.9, 0.45, 260.0};
  const auto ad = evaluate(AD(x[0], 4, 0), AD(x[1], 4, 1), AD(x[2], 4, 2), AD(x[3], 4, 3));
  const auto val = evaluate(x[0], x[1], x[2], x[3]);
  for (int k = 0; k < 4; ++k) {
    double xp[4] = {x[0], x[1], x[2], x[3]}, xm[4] = {x[0], x[1], x[2], x[3]};
    const double h = 1e-6 * std::max(1.0, std::abs(x[k]));
    xp[k] += h;
    xm[k] -= h;
    const auto p = evaluate(xp[0], xp[1], xp[2], xp[3]);
    const auto m = evaluate(xm[0], xm[1], xm[2], xm[3]);
    for (std::size_t r = 0; r < 5; ++r) {
      if (k == 0) {
        EXPECT_NEAR(ad[r].value(), val[r], 1e-14);
      }
      const double fd = (p[r] - m[r]) / (2 * h);
      const double d = ad[r].derivatives().size() ? ad[r].derivatives()(k) : 0.0;
      EXPECT_NEAR(d, fd, 1e-6 * (std::abs(fd) + 1e-6)) << "energy " << r << " wrt " << k;
    }
  }
  // Panels: C¹ across a sample on the zero crossing (p1 = 0): both sides give the same slope.
  const AD left = positive_part_panel(AD(0.0), AD(1.0), AD(2.0, 2, 0), AD(-1e-12, 2, 1));
  const AD right = positive_part_panel(AD(0.0), AD(1.0), AD(2.0, 2, 0), AD(1e-12, 2, 1));
  EXPECT_NEAR(left.derivatives()(1), right.derivatives()(1), 1e-11);
  EXPECT_NEAR(left.derivatives()(1), 0.5, 1e-11);
}

TEST(BauerEnergy, MisuseThrows) {
  const Samples s = sinusoids(5);
  const ActuatorModel act;
  EXPECT_THROW((void)specific_energies(std::vector<double>{0.0}, Mat4X(Mat4X::Zero(4, 1)),
                                       Mat4X(Mat4X::Zero(4, 1)), 0.0, 0.0, kStep, kWeight, act),
               std::invalid_argument);
  EXPECT_THROW((void)specific_energies(s.t, Mat4X(s.u.leftCols(4)), s.qd, 0.0, 0.0, kStep, kWeight, act),
               std::invalid_argument);
  auto t = s.t;
  t[2] = t[1];
  EXPECT_THROW((void)specific_energies(t, s.u, s.qd, 0.0, 0.0, kStep, kWeight, act), std::invalid_argument);
  EXPECT_THROW((void)specific_energies(s.t, s.u, s.qd, 0.0, 0.0, 0.0, kWeight, act), std::invalid_argument);
  EXPECT_THROW((void)specific_energies(s.t, s.u, s.qd, 0.0, 0.0, kStep, -1.0, act), std::invalid_argument);
  EXPECT_THROW((void)specific_energies(s.t, s.u, s.qd, 0.0, 0.0, kStep, kWeight, ActuatorModel{NAN}),
               std::invalid_argument);
}

}  // namespace
}  // namespace stride::models::bauer
