#pragma once
/// \file time_scaling.hpp
/// Farrell's time-scaling control law (Sec. III, eqs. (13)-(17); Dahl & Nielsen 1990, Farrell
/// ref. [6]) on the RABBIT model with ankle springs.
///
/// Closed-loop state x = [q (5), q̇ (5), s, ṡ] (12): the robot's configuration and velocity and
/// the time-scaling parameter s with its rate, a virtual state of the controller. Output
/// y = q − q^d(s), ẏ = q̇ − q^d'(s) ṡ (Sec. III-B). The desired closed loop (14) is
/// q̈ = q^d'(s) s̈ + v with v = q^d''(s) ṡ² + ψ(y, ẏ), so ÿ = ψ(y, ẏ) exactly: the output error
/// is a decoupled double integrator per joint under the feedback law ψ. The unactuated fifth
/// row of eq. (1), d5 q̈ + L = 0 (eq. (15) with the spring, `RabbitModel::unactuated_bias`),
/// fixes s̈ (16):  s̈ = (−d5 v − L)/(d5 q^d'),  and the torques follow from the first four rows
/// (17): Γ = [I₄ 0](D q̈ + h + h_k). By construction these q̈ satisfy all five rows of eq. (1)
/// with this Γ; row 5 is the identity that defines s̈ (checked by the tests).
///
/// The law ψ. Any `control::FeedbackLaw` of dimension 5. Farrell uses the finite-time law of
/// Bhat & Bernstein (ref. [2]); `default_time_scaling_law()` is that law with ε = 0.015 s and
/// α = 0.9 per joint: an error of 0.02 rad on every joint settles to |y|∞ < 1e-10 in ≈ 0.1 s
/// (measured on the test gait: 0.10 s of a 0.68 s step), well within a step. The choice of α is
/// a cost trade-off: the law is non-Lipschitz at y = 0 and the integrator resolves the
/// residual chattering at its tolerance level; at rtol 1e-10 one step takes ≈ 1300 CVODE steps
/// with α = 0.9 but ≈ 40000 with α = 0.7 (ε = 0.05), while α = 0.95 no longer holds |y| below
/// 1e-10 against the integration error. Smaller ε settles faster with larger initial torques
/// (the gain is ∝ 1/ε²). `control::PdLaw` is the smooth alternative for variational
/// cross-checks (the finite-time law is not Lipschitz at y = ẏ = 0, see
/// `FeedbackLaw::differentiable_at`).
///
/// Singularity. The law needs d5(q) q^d'(s) ≠ 0 (Sec. III-B; on the reference this is I(s) of
/// eq. (18a)). Where |d5 q^d'| ≤ tolerance · ‖d5‖ ‖q^d'‖ the evaluation returns
/// `TimeScalingStatus::kSingular` (a runtime outcome, never an inf); the templated flow then
/// writes NaN accelerations, which the simulator reports as a non-finite state, and the walker's
/// "singular" guard (rabbit_walker.hpp) ends a run before the denominator reaches zero.
#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>

#include "stride/models/control/feedback_law.hpp"
#include "stride/models/rabbit/rabbit_model.hpp"
#include "stride/models/rabbit/reference_motion.hpp"

namespace stride::models::rabbit {

/// Number of closed-loop states [q, q̇, s, ṡ].
inline constexpr int kTimeScalingStates = 12;
/// Indices of s and ṡ in the closed-loop state.
inline constexpr int kPhaseIndex = 10;
inline constexpr int kPhaseRateIndex = 11;

/// Outcome of an evaluation of the law.
enum class TimeScalingStatus {
  kOk,        ///< accelerations and torques computed
  kSingular,  ///< |d5(q) q^d'(s)| below the tolerance: s̈ (16) undefined
};

/// Settings of the controller.
struct TimeScalingOptions {
  /// Relative tolerance of the singularity test |d5 q^d'| ≤ tol ‖d5‖ ‖q^d'‖ (dimensionless).
  double singular_tolerance = 1e-10;
  /// \throws std::invalid_argument unless 0 ≤ tol < 1.
  void validate() const;
};

/// The law evaluated at one state (SI units; torques in N m, forces in N).
struct TimeScalingEvaluation {
  TimeScalingStatus status = TimeScalingStatus::kOk;
  std::string message;                                 ///< why, when not kOk
  Vec5 qdd = Vec5::Zero();                             ///< q̈ (14) [rad/s²]
  double sdd = 0.0;                                    ///< s̈ (16) [1/s²]
  Vec4 torques = Vec4::Zero();                         ///< Γ (17) [N m]
  Vec5 y = Vec5::Zero();                               ///< q − q^d(s) [rad]
  Vec5 ydot = Vec5::Zero();                            ///< q̇ − q^d'(s) ṡ [rad/s]
  Vec5 v = Vec5::Zero();                               ///< v = q^d'' ṡ² + ψ [rad/s²]
  double denominator = 0.0;                            ///< d5(q) q^d'(s) [kg m²]
  double unactuated_residual = 0.0;                    ///< (D q̈ + h + h_k)_5, zero by construction [N m]
  Eigen::Vector2d reaction = Eigen::Vector2d::Zero();  ///< R = (R_x, R_z), eq. (8) [N]
  double fri = 0.0;  ///< l = K (q_a − q0)/R_z, eq. (6) [m] (NaN if R_z = 0)
  [[nodiscard]] bool ok() const { return status == TimeScalingStatus::kOk; }
};

/// Finite-time law of Bhat & Bernstein (Farrell ref. [2]) with ε = 0.015 s, α = 0.9 on all five
/// joints (file comment).
std::shared_ptr<const control::FeedbackLaw> default_time_scaling_law();

/// The time-scaling controller: constant (model, reference, law); evaluation is thread-safe.
class TimeScalingController {
 public:
  /// \throws std::invalid_argument if model or law is null, the law's dimension is not 5, the
  ///   reference has non-finite coefficients, or the options are invalid.
  TimeScalingController(std::shared_ptr<const RabbitModel> model, ReferenceMotion reference,
                        std::shared_ptr<const control::FeedbackLaw> law, TimeScalingOptions options = {});

  [[nodiscard]] const RabbitModel& model() const { return *model_; }
  [[nodiscard]] const std::shared_ptr<const RabbitModel>& model_ptr() const { return model_; }
  [[nodiscard]] const ReferenceMotion& reference() const { return reference_; }
  [[nodiscard]] const control::FeedbackLaw& law() const { return *law_; }
  [[nodiscard]] const std::shared_ptr<const control::FeedbackLaw>& law_ptr() const { return law_; }
  [[nodiscard]] const TimeScalingOptions& options() const { return options_; }

  /// ẋ = [q̇, q̈, ṡ, s̈] (12) of the closed loop at x (12), for S = double or hybrid::AutoDiff
  /// (forward AD of the flow: seed x, read ∂ẋ/∂x). On kSingular, q̈ and s̈ are NaN.
  /// \throws std::invalid_argument if x does not have 12 entries.
  template <class S>
  TimeScalingStatus accelerations(const VectorS<S>& x, VectorS<S>& xdot) const;

  /// Every quantity of the law at x (12), double. \throws std::invalid_argument on a wrong size.
  [[nodiscard]] TimeScalingEvaluation evaluate(const Eigen::VectorXd& x) const;

  /// d5(q) q^d'(s) [kg m²] (the denominator of eq. (16)).
  template <class S>
  [[nodiscard]] S denominator(const VectorS<S>& x) const {
    check_state(x.size());
    const VectorS<S> q = x.head(5);
    return model_->momentum_row(q).dot(reference_.template cast<S>().derivative(x[kPhaseIndex]));
  }

 private:
  void check_state(Eigen::Index size) const {
    if (size != kTimeScalingStates)
      throw std::invalid_argument("TimeScalingController: state size: expected 12, got " +
                                  std::to_string(size));
  }
  template <class S>
  [[nodiscard]] bool singular(const S& den, const RowVectorS<S>& d5, const VectorS<S>& dqds) const;

  std::shared_ptr<const RabbitModel> model_;
  ReferenceMotion reference_;
  std::shared_ptr<const control::FeedbackLaw> law_;
  TimeScalingOptions options_;
};

template <class S>
bool TimeScalingController::singular(const S& den, const RowVectorS<S>& d5, const VectorS<S>& dqds) const {
  double n5 = 0.0, nd = 0.0;
  for (int i = 0; i < 5; ++i) {
    n5 += control::value_of(d5[i]) * control::value_of(d5[i]);
    nd += control::value_of(dqds[i]) * control::value_of(dqds[i]);
  }
  const double scale = std::sqrt(n5 * nd);
  const double d = control::value_of(den);
  return !(std::abs(d) > options_.singular_tolerance * scale) || scale == 0.0;
}

template <class S>
TimeScalingStatus TimeScalingController::accelerations(const VectorS<S>& x, VectorS<S>& xdot) const {
  check_state(x.size());
  const VectorS<S> q = x.head(5);
  const VectorS<S> qd = x.segment(5, 5);
  const S& s = x[kPhaseIndex];
  const S& sd = x[kPhaseRateIndex];
  const PolynomialReference<S> ref = reference_.template cast<S>();
  const VectorS<S> dqds = ref.derivative(s);
  const VectorS<S> y = q - ref.position(s);
  const VectorS<S> ydot = qd - dqds * sd;
  VectorS<S> psi;
  law_->evaluate(y, ydot, psi);
  const VectorS<S> v = ref.second_derivative(s) * (sd * sd) + psi;  // eq. (14)
  const RowVectorS<S> d5 = model_->momentum_row(q);
  const S den = d5.dot(dqds);
  xdot.resize(kTimeScalingStates);
  xdot.head(5) = qd;
  xdot[kPhaseIndex] = sd;
  if (singular(den, d5, dqds)) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    for (int i = 5; i < 10; ++i) xdot[i] = sd * 0.0 + nan;
    xdot[kPhaseRateIndex] = sd * 0.0 + nan;
    return TimeScalingStatus::kSingular;
  }
  const S sdd = (-d5.dot(v) - model_->unactuated_bias(q, qd)) / den;  // eq. (16)
  xdot.segment(5, 5) = dqds * sdd + v;                                // eq. (14)
  xdot[kPhaseRateIndex] = sdd;
  return TimeScalingStatus::kOk;
}

}  // namespace stride::models::rabbit
