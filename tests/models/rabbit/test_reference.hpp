#pragma once
/// \file test_reference.hpp
/// Test-only: a hand-built periodic reference motion for RABBIT (Farrell eqs. (12), (29), (30))
/// and an independent implementation of the closed form of Farrell Sec. IV (eqs. (18)-(27)) by
/// plain trapezoid quadrature, to test the closed loop against before the optimizer exists.
///
/// The final configuration q_f is built from leg geometry: both legs are two equal links (0.4 m,
/// Farrell Table I), so the hip-ankle line bisects the knee angle and the leg length is
/// 2 ℓ cos(k/2) for knee flexion k. The stance leg leans back by β_st (its hip-ankle line at the
/// absolute angle π + β_st), the swing leg forward by β_sw, solved so that both ankles are on the
/// ground (a Newton refinement on the model's own swing_ankle makes that exact to 1e-13 m).
/// q_i = E q_f (eq. (30)), dq_i/ds = α E Δ(q_f) dq_f/ds (eq. (12)); the five quartics are fitted
/// to q_i, q_int (s = 0.5), q_f, dq_i/ds, dq_f/ds (five linear conditions per joint, eq. (29)).
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "stride/models/rabbit/rabbit_model.hpp"
#include "stride/models/rabbit/reference_motion.hpp"

namespace stride::models::rabbit::test_support {

/// The hand-chosen shape of a test gait (angles in rad).
struct TestGaitSpec {
  double stance_lean = 0.28;  ///< β_st: stance hip-ankle line behind the vertical at s = 1
  double stance_knee = 0.10;  ///< q2f
  double swing_knee = 0.30;   ///< q4f (more flexed: a shorter, steeper front leg)
  double torso = 0.10;        ///< q5f
  Vec5 q_int = (Vec5() << 0.0, 0.15, 0.0, 0.80, 0.10).finished();  ///< q1, q3 set below if 0
  double mid_stance_lean = 0.02;  ///< stance hip-ankle line at s = 0.5 (ahead of A)
  double mid_swing_lean = 0.05;   ///< swing femur lean at s = 0.5
  Vec5 dq_f = Vec5::Zero();       ///< dq_f/ds; zero: 2 (q_f − q_int) with the two overrides below
  double swing_hip_rate = 0.3;    ///< dq3/ds at s = 1 (> 0: the swing leg retracts, the foot descends)
  double swing_knee_rate = 0.0;   ///< dq4/ds at s = 1
  double alpha = 1.0;             ///< α (eq. (12))
};

/// The quartic of each joint through q(0), q(0.5), q(1), q'(0), q'(1) (eq. (29)).
inline ReferenceMotion fit_reference(const Vec5& qi, const Vec5& qint, const Vec5& qf, const Vec5& dqi,
                                     const Vec5& dqf) {
  Eigen::Matrix<double, 5, 5> a;
  a << 1, 0, 0, 0, 0,               // q(0)
      1, 0.5, 0.25, 0.125, 0.0625,  // q(0.5)
      1, 1, 1, 1, 1,                // q(1)
      0, 1, 0, 0, 0,                // q'(0)
      0, 1, 2, 3, 4;                // q'(1)
  const Eigen::FullPivLU<Eigen::Matrix<double, 5, 5>> lu(a);
  ReferenceMotion r;
  for (int j = 0; j < 5; ++j) {
    Eigen::Matrix<double, 5, 1> b;
    b << qi[j], qint[j], qf[j], dqi[j], dqf[j];
    r.a.row(j) = lu.solve(b).transpose();
  }
  return r;
}

/// q_f from the spec with both ankles on the ground.
inline Vec5 final_configuration(const RabbitModel& model, const TestGaitSpec& g) {
  using std::numbers::pi;
  const double lt = model.thigh_length();
  const double ls = model.shank_length();
  auto leg = [&](double k) { return std::sqrt(lt * lt + ls * ls + 2 * lt * ls * std::cos(k)); };
  const double hip_z = leg(g.stance_knee) * std::cos(g.stance_lean);
  double beta_sw = std::acos(std::clamp(hip_z / leg(g.swing_knee), -1.0, 1.0));
  auto config = [&](double b) {
    Vec5 q;
    q << pi + g.stance_lean - g.stance_knee / 2 - g.torso, g.stance_knee, pi - b - g.swing_knee / 2 - g.torso,
        g.swing_knee, g.torso;
    return q;
  };
  for (int it = 0; it < 20; ++it) {  // Newton on the swing ankle height
    const Eigen::VectorXd q = config(beta_sw);
    const double z = model.swing_ankle(q).y();
    if (std::abs(z) < 1e-14) break;
    const double h = 1e-7;
    const double dz = (model.swing_ankle(Eigen::VectorXd(config(beta_sw + h))).y() -
                       model.swing_ankle(Eigen::VectorXd(config(beta_sw - h))).y()) /
                      (2 * h);
    beta_sw -= z / dz;
  }
  return config(beta_sw);
}

/// The periodic reference of the spec (eqs. (12), (29), (30)).
inline ReferenceMotion make_reference(const RabbitModel& model, const TestGaitSpec& g) {
  using std::numbers::pi;
  const Vec5 qf = final_configuration(model, g);
  const Mat5 e = RabbitModel::swap_matrix();
  const Vec5 qi = e * qf;
  Vec5 qint = g.q_int;
  qint[0] = pi + g.mid_stance_lean - qint[1] / 2 - qint[4];
  qint[2] = pi - g.mid_swing_lean - qint[4];
  Vec5 dqf = g.dq_f;
  if (dqf.isZero()) {
    dqf = 2.0 * (qf - qint);
    dqf[2] = g.swing_hip_rate;
    dqf[3] = g.swing_knee_rate;
  }
  const Eigen::VectorXd qfv = qf;
  const Eigen::MatrixXd delta = model.impact_velocity_map<double>(qfv);  // E Δ(q_f)
  const Vec5 dqi = g.alpha * (delta * dqf);
  return fit_reference(qi, qint, qf, dqi, dqf);
}

/// Farrell Sec. IV on a reference, by trapezoid quadrature on n intervals.
struct TestClosedForm {
  std::vector<double> s, inertia, potential;  ///< samples of s, I(s) (18a), V(s) (20)
  double i0 = 0, i1 = 0, i_min = 0, i_max = 0;
  double v1 = 0;             ///< V(1) [J]
  double v_max = 0;          ///< max_s V(s) [J]
  double delta = 0;          ///< eq. (23)
  double delta_ratio = 0;    ///< I(0)/(α I(1)) (equal to eq. (23) when eq. (12) holds)
  double zeta_star = 0;      ///< eq. (26) [J·kg m²]
  double sdot_star = 0;      ///< ṡ*(0), eq. (27) [1/s]
  double step_length = 0;    ///< x_P − x_A [m]
  double step_time = 0;      ///< ∫ ds/ṡ at ζ* [s]
  double min_clearance = 0;  ///< min swing-ankle height on [0.05, 0.95] [m]
  /// φ(ζ0) = δ²(ζ0 − V(1)) (eq. (25)).
  [[nodiscard]] double phi(double zeta0) const { return delta * delta * (zeta0 - v1); }
};

inline TestClosedForm closed_form(const RabbitModel& model, const ReferenceMotion& r, double alpha,
                                  int n = 20000) {
  TestClosedForm c;
  const double m = model.total_mass(), g = model.gravity();
  c.s.resize(n + 1);
  c.inertia.resize(n + 1);
  c.potential.assign(n + 1, 0.0);
  std::vector<double> integrand(n + 1);
  c.min_clearance = 1e9;
  for (int k = 0; k <= n; ++k) {
    const double s = static_cast<double>(k) / n;
    const Eigen::VectorXd q = r.position(s), dq = r.derivative(s);
    c.s[k] = s;
    c.inertia[k] = model.momentum_row(q).dot(dq);
    integrand[k] = c.inertia[k] * (model.spring_torque(q) - m * g * model.com(q).x());
    if (s >= 0.05 && s <= 0.95) c.min_clearance = std::min(c.min_clearance, model.swing_ankle(q).y());
  }
  for (int k = 1; k <= n; ++k)
    c.potential[k] = c.potential[k - 1] + 0.5 * (integrand[k] + integrand[k - 1]) / n;
  c.i0 = c.inertia.front();
  c.i1 = c.inertia.back();
  c.i_min = *std::min_element(c.inertia.begin(), c.inertia.end());
  c.i_max = *std::max_element(c.inertia.begin(), c.inertia.end());
  c.v1 = c.potential.back();
  c.v_max = *std::max_element(c.potential.begin(), c.potential.end());
  const Eigen::VectorXd q1 = r.position(1.0), dq1 = r.derivative(1.0);
  c.step_length = model.swing_ankle(q1).x();
  const double dzg = model.com_jacobian(q1).row(1).dot(dq1);
  c.delta = 1.0 + m * c.step_length * dzg / c.i1;
  c.delta_ratio = c.i0 / (alpha * c.i1);
  const double d2 = c.delta * c.delta;
  c.zeta_star = -d2 * c.v1 / (1.0 - d2);
  const double rad = -2.0 * c.v1 / (alpha * alpha * c.i1 * c.i1 - c.i0 * c.i0);
  c.sdot_star = rad > 0 ? std::sqrt(rad) : std::nan("");
  // T = ∫ ds/ṡ with ṡ = sqrt(2 (ζ* − V(s)))/I(s) (eqs. (18a), (21)).
  double t = 0.0;
  auto inv_sdot = [&](int k) { return c.inertia[k] / std::sqrt(2.0 * (c.zeta_star - c.potential[k])); };
  for (int k = 1; k <= n; ++k) t += 0.5 * (inv_sdot(k) + inv_sdot(k - 1)) / n;
  c.step_time = t;
  return c;
}

}  // namespace stride::models::rabbit::test_support
