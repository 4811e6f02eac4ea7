#include "stride/models/slip/vslip_knees.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "size_check.hpp"
#include "stride/hybrid/autodiff.hpp"

namespace stride::models::slip {

using hybrid::VectorT;
using Vec = Eigen::VectorXd;
using VecIn = Eigen::Ref<const Eigen::VectorXd>;

namespace {

constexpr double kHalfPi = std::numbers::pi / 2.0;
constexpr double kMask = 10.0;  // [m/rad²], touchdown-guard mask of the rear half of the swing
constexpr int kN = kKneesSingleSupportDim;

using detail::check_size;

/// Foot Jacobian ∂(s1, s2)/∂q of eq. (16).
template <class T>
Eigen::Matrix<T, 2, 4> foot_jacobian_t(const T& q3, const T& q4) {
  using std::cos;
  using std::sin;
  Eigen::Matrix<T, 2, 4> j;
  j << T(1.0), T(0.0), q4 * sin(q3), -cos(q3), T(0.0), T(1.0), -q4 * cos(q3), -sin(q3);
  return j;
}

/// M = Zᵀ M0 Z of eq. (17).
template <class T>
Eigen::Matrix<T, 4, 4> mass_t(const VslipFeetParams& p, const T& q3, const T& q4) {
  const Eigen::Matrix<T, 2, 4> jf = foot_jacobian_t(q3, q4);
  Eigen::Matrix<T, 4, 4> m = p.foot_mass * (jf.transpose() * jf);
  m(0, 0) += p.hip_mass;
  m(1, 1) += p.hip_mass;
  return m;
}

template <class T>
T energy_t(const VslipFeetParams& p, const VectorT<T>& x, const GroundProfile& g = {}) {
  using std::sin;
  using std::sqrt;
  const Eigen::Matrix<T, 4, 4> m = mass_t(p, x[2], x[3]);
  const Eigen::Matrix<T, 4, 1> mom = x.segment(4, 4);
  const Eigen::Matrix<T, 4, 1> qd = m.inverse() * mom;
  const T ry = x[1] - detail::ground_height(g, detail::scalar_value(x[8]));
  const T l1 = sqrt((x[0] - x[8]) * (x[0] - x[8]) + ry * ry);
  const T e1 = p.rest_length - l1;
  return 0.5 * mom.dot(qd) + p.hip_mass * p.gravity * x[1] +
         p.foot_mass * p.gravity * (x[1] - x[3] * sin(x[2])) + 0.5 * p.stiffness * e1 * e1;
}

template <class T>
VectorT<T> touchdown_t(const VslipFeetParams& p, const VectorT<T>& x, const GroundProfile& g = {}) {
  using std::cos;
  const Eigen::Matrix<T, 4, 4> m = mass_t(p, x[2], x[3]);
  const Eigen::Matrix<T, 4, 1> qd = m.inverse() * Eigen::Matrix<T, 4, 1>(x.segment(4, 4));
  const bool audit = x.size() == kN + kAuditStates;
  VectorT<T> y(audit ? kDoubleSupportDim + kAuditStates : kDoubleSupportDim);
  y[0] = x[0];
  y[1] = x[1];
  y[2] = p.hip_mass * qd[0];
  y[3] = p.hip_mass * qd[1];
  y[4] = x[8];
  y[5] = x[0] - x[3] * cos(x[2]);
  if (audit) {
    const int b = kDoubleSupportDim;
    const T loss = energy_t(p, VectorT<T>(x.head(kN)), g) -
                   detail::double_support_energy_t(p, VectorT<T>(y.head(kDoubleSupportDim)), g);
    for (int i = 0; i < kAuditStates; ++i) y[b + i] = x[kN + i];
    y[b + 2] += loss;
  }
  return y;
}

template <class T>
VectorT<T> lift_off_t(const VslipFeetParams& p, double step, const VectorT<T>& x,
                      const GroundProfile& g = {}) {
  using std::atan2;
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T qd1 = x[2] / p.hip_mass;
  const T qd2 = x[3] / p.hip_mass;
  const T dx = x[0] - x[4];
  const T q2 = x[1] - detail::ground_height(g, detail::scalar_value(x[4]));  // above the rear foot
  const T q3 = atan2(q2, dx);
  const T q4 = sqrt(dx * dx + q2 * q2);
  const T s3 = sin(q3);
  const T c3 = cos(q3);
  Eigen::Matrix<T, 4, 1> qd;
  qd << qd1, qd2, (c3 * qd2 - s3 * qd1) / q4, s3 * qd2 + c3 * qd1;  // ṡ1 = ṡ2 = 0
  const Eigen::Matrix<T, 4, 1> mom = mass_t(p, q3, q4) * qd;
  const bool audit = x.size() == kDoubleSupportDim + kAuditStates;
  VectorT<T> y(audit ? kN + kAuditStates : kN);
  y[0] = x[0] - step;
  y[1] = x[1];
  y[2] = q3;
  y[3] = q4;
  for (int i = 0; i < 4; ++i) y[4 + i] = mom[i];
  y[8] = x[5] - step;
  y[9] = T(0.0);
  y[10] = q3;
  y[11] = q4;
  if (audit) {
    const int a = kDoubleSupportDim;
    const T gain = energy_t(p, VectorT<T>(y.head(kN)), g) -
                   detail::double_support_energy_t(p, VectorT<T>(x.head(kDoubleSupportDim)), g);
    for (int i = 0; i < kAuditStates; ++i) y[kN + i] = x[a + i];
    y[kN + 3] += gain;
    y[kN + 4] += step;
  }
  return y;
}

double clip(double v, double lo, double hi) { return std::min(std::max(v, lo), hi); }

/// q̇, the drift acceleration a0, G (q̈ = a0 + G u), B and ∇H pieces of eq. (18).
struct KneesTerms {
  Eigen::Vector4d qd;
  Eigen::Vector4d pdot0;  // −∂H/∂q
  Eigen::Vector4d a0;
  Eigen::Matrix<double, 4, 3> b;
  Eigen::Matrix<double, 4, 3> g;
};

KneesTerms knees_terms(const VslipKneesParams& kp, const VecIn& x, const GroundProfile& ground) {
  const VslipFeetParams& p = kp.base;
  KneesTerms t;
  const double q3 = x[2];
  const double q4 = x[3];
  const Eigen::Matrix4d m = mass_t<double>(p, q3, q4);
  const Eigen::Matrix4d minv = m.inverse();
  t.qd = minv * Eigen::Vector4d(x.segment(4, 4));
  // ∂M/∂q3 and ∂M/∂q4 from ∂Jf/∂q_i.
  const double s3 = std::sin(q3), c3 = std::cos(q3);
  const Eigen::Matrix<double, 2, 4> jf = foot_jacobian_t(q3, q4);
  Eigen::Matrix<double, 2, 4> dj3 = Eigen::Matrix<double, 2, 4>::Zero();
  dj3(0, 2) = q4 * c3;
  dj3(0, 3) = s3;
  dj3(1, 2) = q4 * s3;
  dj3(1, 3) = -c3;
  Eigen::Matrix<double, 2, 4> dj4 = Eigen::Matrix<double, 2, 4>::Zero();
  dj4(0, 2) = s3;
  dj4(1, 2) = -c3;
  const Eigen::Matrix4d dm3 = p.foot_mass * (dj3.transpose() * jf + jf.transpose() * dj3);
  const Eigen::Matrix4d dm4 = p.foot_mass * (dj4.transpose() * jf + jf.transpose() * dj4);
  const Eigen::Vector2d r(x[0] - x[8], x[1] - detail::ground_height(ground, x[8]));
  const double l = r.norm();
  Eigen::Vector4d dv;
  dv[0] = p.stiffness * (l - p.rest_length) * r[0] / l;
  dv[1] = (p.hip_mass + p.foot_mass) * p.gravity + p.stiffness * (l - p.rest_length) * r[1] / l;
  dv[2] = -p.foot_mass * p.gravity * q4 * c3;
  dv[3] = -p.foot_mass * p.gravity * s3;
  // ∂K/∂q at fixed p = −½ q̇ᵀ (∂M/∂q_i) q̇.
  Eigen::Vector4d dk = Eigen::Vector4d::Zero();
  dk[2] = -0.5 * t.qd.dot(dm3 * t.qd);
  dk[3] = -0.5 * t.qd.dot(dm4 * t.qd);
  t.pdot0 = -(dk + dv);
  t.b.setZero();
  t.b.block<2, 1>(0, 0) = (p.rest_length - l) * r / l;
  t.b(2, 1) = 1.0;
  t.b(3, 2) = 1.0;
  const Eigen::Matrix4d mdot = dm3 * t.qd[2] + dm4 * t.qd[3];
  t.a0 = minv * (t.pdot0 - mdot * t.qd);
  t.g = minv * t.b;
  return t;
}

template <class F>
hybrid::Guard make_guard(std::string name, hybrid::Crossing dir, std::string target, F g) {
  hybrid::Guard guard;
  guard.name = std::move(name);
  guard.direction = dir;
  guard.target_mode = std::move(target);
  hybrid::set_autodiff_guard(guard, g);  // ∂g/∂x by forward AD
  // The value straight on the solver's view of x (no copy: guards run at every step).
  guard.function = [g](double t, hybrid::VecRef x) { return static_cast<double>(g(t, x)); };
  return guard;
}

}  // namespace

const ParameterSchema<VslipKneesParams>& vslip_knees_schema() {
  using P = VslipKneesParams;
  static const ParameterSchema<P> schema =
      ParameterSchema<P>("VslipKneesParams")
          .include(&P::base, vslip_feet_schema())
          .real("kappa_l", &P::kappa_l, "1/s^2", "swing-length gain kappa_l (Sec. V-C)", kPositive, kInfinity)
          .real("kappa_n", &P::kappa_n, "1/s", "swing-length damping gain kappa_n", kPositive, kInfinity)
          .real("retraction", &P::retraction, "m", "Delta, swing-leg retraction; < rest_length", 0.0,
                kInfinity);
  return schema;
}

void VslipKneesParams::validate() const {
  base.validate();
  vslip_knees_schema().check(*this);
  if (!(retraction < base.rest_length))
    throw std::invalid_argument("VslipKneesParams: retraction must be < rest_length (L0), got " +
                                std::to_string(retraction));
}

Eigen::Matrix4d knees_mass_matrix(const VslipKneesParams& params, double q3, double q4) {
  return mass_t<double>(params.base, q3, q4);
}

double knees_single_support_energy(const VslipKneesParams& params, const VecIn& x,
                                   const GroundProfile& ground) {
  check_size("knees_single_support_energy", x.size(), kN, kN + kAuditStates);
  return energy_t<double>(params.base, Vec(x.head(kN)), ground);
}

Eigen::Vector4d knees_joint_velocity(const VslipKneesParams& params, const VecIn& x) {
  check_size("knees_joint_velocity", x.size(), kN, kN + kAuditStates);
  return knees_mass_matrix(params, x[2], x[3]).inverse() * Eigen::Vector4d(x.segment(4, 4));
}

Eigen::Vector2d knees_foot_velocity(const VslipKneesParams& params, const VecIn& x) {
  const Eigen::Vector4d qd = knees_joint_velocity(params, x);
  return foot_jacobian_t<double>(x[2], x[3]) * qd;
}

Eigen::Vector3d knees_single_support_control(const VslipKneesParams& kp, const HipReference& ref,
                                             const VecIn& x, SwingPhase phase, const GroundProfile& ground) {
  check_size("knees_single_support_control", x.size(), kN, kN + kAuditStates);
  const VslipFeetParams& p = kp.base;
  const KneesTerms t = knees_terms(kp, x, ground);
  const double q1 = x[0];
  const double s = ref.height_slope(q1);
  const double h1 = ref.height(q1) + detail::ground_height(ground, x[8]) - x[1];  // above the stance foot
  const double lf_h1 = s * t.qd[0] - t.qd[1];
  const double lf2_h1 = ref.height_curvature(q1) * t.qd[0] * t.qd[0] + s * t.a0[0] - t.a0[1];
  const double tsw = ref.single_support_time;
  const MinimumJerk q3ref(x[10], std::numbers::pi - p.attack_angle, tsw);
  const QuadraticRetraction q4ref(x[11], p.rest_length, kp.retraction, tsw);
  ReferenceSample r3, r4;
  switch (phase) {
    case SwingPhase::kByClock:
      r3 = q3ref(x[9]);
      r4 = q4ref(x[9]);
      break;
    case SwingPhase::kSwing:  // min-jerk: C² at T_swing, so holding it changes no input
      r3 = q3ref(x[9]);
      r4 = q4ref.polynomial(x[9]);
      break;
    case SwingPhase::kHold:
      r3 = q3ref(tsw);
      r4 = q4ref(tsw);
      break;
  }
  Eigen::Matrix3d a;
  a.row(0) = s * t.g.row(0) - t.g.row(1);
  a.row(1) = -t.g.row(2);
  a.row(2) = -t.g.row(3);
  const Eigen::Vector3d v(
      lf2_h1 + p.kappa_d * lf_h1 + p.kappa_p * h1,
      r3.acceleration - t.a0[2] + p.kappa_w * (r3.rate - t.qd[2]) + p.kappa_a * (r3.value - x[2]),
      r4.acceleration - t.a0[3] + kp.kappa_n * (r4.rate - t.qd[3]) + kp.kappa_l * (r4.value - x[3]));
  Eigen::Vector3d u = -a.partialPivLu().solve(v);  // eq. (19)
  const double u1 = clip(u[0], p.stiffness_min - p.stiffness, p.stiffness_max - p.stiffness);
  if (u1 != u[0]) {
    // Keep the h3, h4 rows exact with the clipped stiffness.
    const Eigen::Vector2d rhs = -v.tail<2>() - a.block<2, 1>(1, 0) * u1;
    u.tail<2>() = a.block<2, 2>(1, 1).partialPivLu().solve(rhs);
    u[0] = u1;
  }
  return u;
}

void knees_single_support_rhs(const VslipKneesParams& kp, const HipReference& ref, const VecIn& x,
                              Eigen::Ref<Eigen::VectorXd> dx, SwingPhase phase, const GroundProfile& ground) {
  check_size("knees_single_support_rhs", x.size(), kN, kN + kAuditStates);
  const KneesTerms t = knees_terms(kp, x, ground);
  const Eigen::Vector3d u = knees_single_support_control(kp, ref, x, phase, ground);
  dx.setZero();
  dx.head<4>() = t.qd;                   // q̇ = ∂H/∂p
  dx.segment<4>(4) = t.pdot0 + t.b * u;  // ṗ = −∂H/∂q + B u (eq. (18))
  dx[9] = 1.0;
  if (dx.size() > kN) {
    const double power = u.dot(t.b.transpose() * t.qd);
    dx[kN + 0] = std::abs(power);
    dx[kN + 1] = power;
  }
}

Eigen::VectorXd knees_touchdown_map(const VslipKneesParams& params, const VecIn& x,
                                    const GroundProfile& ground) {
  check_size("knees_touchdown_map", x.size(), kN, kN + kAuditStates);
  return touchdown_t<double>(params.base, Vec(x), ground);
}

Eigen::VectorXd knees_lift_off_map(const VslipKneesParams& params, double step_length, const VecIn& x,
                                   const GroundProfile& ground) {
  check_size("knees_lift_off_map", x.size(), kDoubleSupportDim, kDoubleSupportDim + kAuditStates);
  return lift_off_t<double>(params.base, step_length, Vec(x), ground);
}

hybrid::HybridSystem make_vslip_knees(const VslipKneesParams& kp, const HipReference& ref,
                                      const SwingModelOptions& options) {
  kp.validate();
  ref.validate();
  const VslipFeetParams p = kp.base;
  const int extra = options.audit ? kAuditStates : 0;
  const double l0 = p.rest_length;
  const GroundProfile ground = options.ground;
  // Absolute coordinates on uneven ground (no lift-off shift), as in make_vslip_feet.
  const double step = ground ? 0.0 : ref.step_length;
  const double tsw = ref.single_support_time;

  auto touchdown = make_guard("touchdown", hybrid::Crossing::kFalling, "double_support_band",
                              [ground](auto, const auto& x) -> std::decay_t<decltype(x[0])> {
                                using std::cos;
                                using std::sin;
                                using T = std::decay_t<decltype(x[0])>;
                                // (x[2] − x[2] keeps the AD derivative vector sized in the front half)
                                const T back = x[2] < kHalfPi ? T(kHalfPi - x[2]) : T(x[2] - x[2]);
                                // The ground under the foot s1 = q1 − q4 cos q3; flat: the old guard.
                                const double z =
                                    ground ? ground(detail::scalar_value(x[0] - x[3] * cos(x[2]))) : 0.0;
                                return x[1] - x[3] * sin(x[2]) - z + kMask * back * back;
                              });
  hybrid::set_autodiff_reset(touchdown,
                             [p, ground](auto, const auto& x) { return touchdown_t(p, x, ground); });
  auto flight = make_guard("flight", hybrid::Crossing::kRising, "",
                           [l0, ground](auto, const auto& x) -> std::decay_t<decltype(x[0])> {
                             using std::sqrt;
                             using T = std::decay_t<decltype(x[0])>;
                             const T y = x[1] - detail::ground_height(ground, detail::scalar_value(x[8]));
                             return sqrt((x[0] - x[8]) * (x[0] - x[8]) + y * y) - l0;
                           });
  flight.terminal = true;
  auto fall =
      make_guard("fall", hybrid::Crossing::kFalling, "",
                 [l0](auto, const auto& x) -> std::decay_t<decltype(x[0])> { return x[1] - 0.5 * l0; });
  fall.terminal = true;
  auto swing_end =
      make_guard("swing_end", hybrid::Crossing::kRising, "single_support_hold",
                 [tsw](auto, const auto& x) -> std::decay_t<decltype(x[0])> { return x[9] - tsw; });

  auto rhs = [kp, ref, ground](double, hybrid::VecRef x, hybrid::VecOut dx) {
    knees_single_support_rhs(kp, ref, x, dx, SwingPhase::kSwing, ground);
  };
  hybrid::Mode ss;
  ss.name = "single_support";
  ss.dimension = kN + extra;
  ss.flow.rhs = rhs;
  ss.guards = {touchdown, swing_end, flight, fall};
  hybrid::Mode hold;
  hold.name = "single_support_hold";
  hold.dimension = kN + extra;
  hold.flow.rhs = [kp, ref, ground](double, hybrid::VecRef x, hybrid::VecOut dx) {
    knees_single_support_rhs(kp, ref, x, dx, SwingPhase::kHold, ground);
  };
  hold.guards = {touchdown, flight, fall};

  auto lift_off = detail::rear_lift_off_guard(l0, ground);
  hybrid::set_autodiff_reset(
      lift_off, [p, step, ground](auto, const auto& x) { return lift_off_t(p, step, x, ground); });
  lift_off.terminal = options.terminal_lift_off;

  std::vector<hybrid::Mode> modes;
  modes.push_back(std::move(ss));
  modes.push_back(std::move(hold));
  detail::add_double_support_modes(modes, p, ref, kDoubleSupportDim + extra, std::move(lift_off), ground);
  return hybrid::HybridSystem(std::move(modes));
}

Eigen::Vector4d knees_errors(const VslipKneesParams& kp, const HipReference& ref, std::string_view mode,
                             const VecIn& x, const GroundProfile& ground) {
  Eigen::Vector4d h = Eigen::Vector4d::Zero();
  if (mode == "single_support" || mode == "single_support_hold") {
    check_size("knees_errors", x.size(), kN, kN + kAuditStates);
    const Eigen::Vector4d qd = knees_joint_velocity(kp, x);
    const double tsw = ref.single_support_time;
    const double r3 = MinimumJerk(x[10], std::numbers::pi - kp.base.attack_angle, tsw)(x[9]).value;
    const double r4 = QuadraticRetraction(x[11], kp.base.rest_length, kp.retraction, tsw)(x[9]).value;
    h << ref.height(x[0]) + detail::ground_height(ground, x[8]) - x[1], ref.speed(x[0]) - qd[0], r3 - x[2],
        r4 - x[3];
  } else if (mode == "double_support" || mode == "double_support_band") {
    check_size("knees_errors", x.size(), kDoubleSupportDim, kDoubleSupportDim + kAuditStates);
    h << ref.height(x[0]) + detail::ground_height(ground, x[4]) - x[1],
        ref.speed(x[0]) - x[2] / kp.base.hip_mass, 0.0, 0.0;
  } else {
    throw std::invalid_argument("knees_errors: unknown mode '" + std::string(mode) + "'");
  }
  return h;
}

WalkResult walk_vslip_knees(const VslipKneesParams& kp, const HipReference& ref, const Eigen::VectorXd& x0,
                            int steps, const hybrid::SimulatorOptions& options) {
  const hybrid::HybridSystem system = make_vslip_knees(kp, ref, {.audit = true, .terminal_lift_off = true});
  return walk_steps(
      system, x0, steps, options,
      [kp](const Eigen::VectorXd& x) { return knees_single_support_energy(kp, x); }, kp.base.total_mass(),
      kp.base.gravity);
}

}  // namespace stride::models::slip

namespace stride::models::slip {

SwingStepResponse vslip_knees_step_response(const VslipKneesParams& kp, const HipReference& ref,
                                            const Vec& x0, double height, int steps, double edge_steps,
                                            double tolerance, const hybrid::SimulatorOptions& simulator) {
  check_size("vslip_knees_step_response: x0", x0.size(), kN, kN);
  SwingModelOptions o{.audit = false, .terminal_lift_off = true};
  const hybrid::HybridSystem flat = make_vslip_knees(kp, ref, o);
  const double edge = x0[8] + edge_steps * ref.step_length;
  o.ground = ground_step(edge, height);
  const hybrid::HybridSystem rough = make_vslip_knees(kp, ref, o);
  return swing_step_response(flat, rough, o.ground, edge, height, ref.step_length, kp.base.hip_mass, x0,
                             steps, tolerance, simulator);
}

}  // namespace stride::models::slip
