#pragma once
/// \file phase_variable.hpp
/// The phase variable θ = c·q and its normalization s ∈ [0, 1] over a step (Bauer2016 Sec. 2.3.1).

#include <Eigen/Core>

namespace stride::models::control {

/// A phase variable θ(q) = c·q (rad, linear in the generalized coordinates q) normalized over one
/// step: s(q) = (θ − θ⁺)/(θ⁻ − θ⁺), the argument of the Bézier curve in Bauer2016 eq. (37).
/// θ⁺ is θ at the start of the step, θ⁻ at its end; in Bauer2016 θ (the virtual stance-leg
/// orientation) strictly decreases, so θ⁺ > θ⁻, but either order is accepted. s is not clamped.
class PhaseVariable {
 public:
  /// \param c row of weights (θ = c·q); \param theta_plus θ⁺ [rad]; \param theta_minus θ⁻ [rad].
  /// \throws std::invalid_argument if c is empty, zero or non-finite, θ± are non-finite, or θ⁺ = θ⁻.
  PhaseVariable(Eigen::RowVectorXd c, double theta_plus, double theta_minus);

  /// Number of generalized coordinates the phase variable expects.
  int dimension() const { return static_cast<int>(c_.size()); }
  /// The weights c (θ = c·q).
  const Eigen::RowVectorXd& c() const { return c_; }
  /// θ⁺ [rad].
  double theta_plus() const { return theta_plus_; }
  /// θ⁻ [rad].
  double theta_minus() const { return theta_minus_; }

  /// θ = c·q [rad]. \throws std::invalid_argument on a wrong dimension ("expected n, got m").
  double theta(const Eigen::Ref<const Eigen::VectorXd>& q) const;
  /// θ̇ = c·q̇ [rad/s].
  double theta_dot(const Eigen::Ref<const Eigen::VectorXd>& qdot) const;
  /// s = (θ − θ⁺)/(θ⁻ − θ⁺) (dimensionless), the Bézier argument of Bauer2016 eq. (37).
  double s(const Eigen::Ref<const Eigen::VectorXd>& q) const;
  /// s of a given θ (no dimension check).
  double s_of_theta(double theta) const { return (theta - theta_plus_) / (theta_minus_ - theta_plus_); }
  /// θ of a given s: θ⁺ + s (θ⁻ − θ⁺).
  double theta_of_s(double s) const { return theta_plus_ + s * (theta_minus_ - theta_plus_); }
  /// ds/dθ = 1/(θ⁻ − θ⁺) [1/rad]; the chain-rule factor of Bauer2016 eqs. (38)-(39).
  double ds_dtheta() const { return 1.0 / (theta_minus_ - theta_plus_); }
  /// ∂s/∂q = c/(θ⁻ − θ⁺) (row vector) [1/rad].
  Eigen::RowVectorXd ds_dq() const { return c_ * ds_dtheta(); }
  /// ṡ = (c·q̇)/(θ⁻ − θ⁺) [1/s].
  double s_dot(const Eigen::Ref<const Eigen::VectorXd>& qdot) const;

 private:
  void check_size(Eigen::Index n) const;

  Eigen::RowVectorXd c_;
  double theta_plus_;
  double theta_minus_;
};

}  // namespace stride::models::control
