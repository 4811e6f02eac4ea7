#pragma once
// Internal: the step of gait_problem.hpp ("Method") — impact-invariant coefficients, the sample
// inputs z_i and their Jacobians ∂z_i/∂p, and the sums over samples, in double or in forward AD.

#include <Eigen/Core>
#include <vector>

#include "stride/hybrid/dual.hpp"
#include "stride/models/bauer/gait_problem.hpp"

namespace stride::models::bauer::detail {

/// α_0 … α_M and θ± with their derivatives with respect to p (P = num_parameters()).
struct Coefficients {
  Eigen::MatrixXd alpha;  // 4 × (M+1)
  double theta_plus = 0, theta_minus = 0;
  std::vector<hybrid::Dual> alpha0, alpha1;  // 4 each, derivatives of size P
  hybrid::Dual theta_plus_d, theta_minus_d;
};

class StepEvaluator {
 public:
  StepEvaluator(GaitProblemSpec spec, GaitConstraintLayout layout);
  void values(const Eigen::VectorXd& p, GaitValues& out) const;
  void objective_and_constraints(const Eigen::VectorXd& p, GaitProblemOutput& out) const;
  void with_derivatives(const Eigen::VectorXd& p, GaitProblemOutput& out) const;

  /// The coefficients of p (exposed for tests).
  [[nodiscard]] Coefficients coefficients(const Eigen::VectorXd& p) const;

 private:
  void check(const Eigen::VectorXd& p) const;
  template <class S2>
  void derivatives_in(const Eigen::VectorXd& p, GaitProblemOutput& out) const;
  GaitProblemSpec spec_;
  GaitConstraintLayout layout_;
  int m_ = 0, n_ = 0, np_ = 0;
  Eigen::MatrixXd w0_, w1_, w2_;  // Bernstein weights and their s-derivatives, (M+1) × n
  Eigen::VectorXd s_;
  Eigen::Matrix<double, 5, 5> t_, t_inv_, h_, h_inv_, g_;  // g = H Δ_q H⁻¹
  Eigen::Matrix<double, 5, 1> o_;
};

}  // namespace stride::models::bauer::detail
