#include "stride/models/control/impact_invariance.hpp"

#include <Eigen/LU>
#include <cmath>
#include <stdexcept>
#include <string>

namespace stride::models::control {
namespace {

void check_square(const Eigen::Ref<const Eigen::MatrixXd>& m, Eigen::Index n, const char* what) {
  if (m.rows() != n || m.cols() != n) {
    throw std::invalid_argument(std::string("impact invariance: expected ") + what + " of size " +
                                std::to_string(n) + "x" + std::to_string(n) + ", got " +
                                std::to_string(m.rows()) + "x" + std::to_string(m.cols()));
  }
}

void check_vector(const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::Index n, const char* what) {
  if (v.size() != n) {
    throw std::invalid_argument(std::string("impact invariance: expected ") + what + " of size " +
                                std::to_string(n) + ", got " + std::to_string(v.size()));
  }
}

Eigen::FullPivLU<Eigen::MatrixXd> factor_h(const Eigen::Ref<const Eigen::MatrixXd>& h_matrix) {
  if (h_matrix.rows() < 2 || h_matrix.rows() != h_matrix.cols()) {
    throw std::invalid_argument("impact invariance: expected a square H of size >= 2, got " +
                                std::to_string(h_matrix.rows()) + "x" + std::to_string(h_matrix.cols()));
  }
  Eigen::FullPivLU<Eigen::MatrixXd> lu(h_matrix);
  if (!lu.isInvertible()) throw std::invalid_argument("impact invariance: H is singular");
  return lu;
}

}  // namespace

Eigen::VectorXd pre_impact_configuration(const Eigen::Ref<const Eigen::MatrixXd>& h_matrix,
                                         const Eigen::Ref<const Eigen::VectorXd>& alpha_end,
                                         double theta_minus) {
  const auto lu = factor_h(h_matrix);
  const Eigen::Index n = h_matrix.rows();
  check_vector(alpha_end, n - 1, "alpha_M");
  Eigen::VectorXd y(n);
  y << alpha_end, theta_minus;
  return lu.solve(y);  // Bauer2016 eq. (40)
}

ImpactInvariantStart impact_invariant_start(const Eigen::Ref<const Eigen::MatrixXd>& h_matrix,
                                            const Eigen::Ref<const Eigen::MatrixXd>& delta_q,
                                            const Eigen::Ref<const Eigen::MatrixXd>& delta_qdot,
                                            const Eigen::Ref<const Eigen::VectorXd>& alpha_end,
                                            const Eigen::Ref<const Eigen::VectorXd>& alpha_before_end,
                                            double theta_minus, int degree) {
  const auto lu = factor_h(h_matrix);
  const Eigen::Index n = h_matrix.rows();
  check_square(delta_q, n, "Delta_q");
  check_square(delta_qdot, n, "Delta_qdot");
  check_vector(alpha_end, n - 1, "alpha_M");
  check_vector(alpha_before_end, n - 1, "alpha_{M-1}");
  if (degree < 3) {
    throw std::invalid_argument("impact invariance: expected Bezier degree >= 3, got " +
                                std::to_string(degree));
  }
  const double m = static_cast<double>(degree);

  // Bauer2016 eq. (41): [α_0; θ⁺] = H Δ_q H⁻¹ [α_M; θ⁻].
  Eigen::VectorXd y_minus(n);
  y_minus << alpha_end, theta_minus;
  const Eigen::VectorXd y_plus = h_matrix * (delta_q * lu.solve(y_minus));
  ImpactInvariantStart out;
  out.alpha0 = y_plus.head(n - 1);
  out.theta_plus = y_plus(n - 1);
  const double span = theta_minus - out.theta_plus;
  if (!(std::abs(span) > 0.0) || !std::isfinite(span)) {
    throw std::invalid_argument("impact invariance: theta_plus from eq. (41) equals theta_minus");
  }

  // Bauer2016 eq. (40) at θ⁻ with eq. (39): q̇⁻ per unit θ̇⁻, then the velocity impact map.
  Eigen::VectorXd dy_minus(n);
  dy_minus << (m / span) * (alpha_end - alpha_before_end), 1.0;
  const Eigen::VectorXd v_plus = delta_qdot * lu.solve(dy_minus);
  const Eigen::VectorXd dy_plus = h_matrix * v_plus;  // [q̇_J⁺; θ̇⁺] per unit θ̇⁻
  out.theta_dot_ratio = dy_plus(n - 1);
  if (!(std::abs(out.theta_dot_ratio) > 0.0)) {
    throw std::invalid_argument("impact invariance: the post-impact phase velocity c_theta * qdot+ is zero");
  }
  // Bauer2016 eq. (42) (corrected form, see the header): ∂h_r/∂θ(θ⁺) = M(α_1 − α_0)/(θ⁻ − θ⁺) must
  // equal q̇_J⁺/θ̇⁺.
  out.alpha1 = out.alpha0 + (span / m) * dy_plus.head(n - 1) / out.theta_dot_ratio;
  return out;
}

Eigen::MatrixXd impact_invariant_coefficients(const Eigen::Ref<const Eigen::MatrixXd>& h_matrix,
                                              const Eigen::Ref<const Eigen::MatrixXd>& delta_q,
                                              const VelocityImpactMap& delta_qdot,
                                              const Eigen::Ref<const Eigen::MatrixXd>& alpha_free,
                                              double theta_minus, ImpactInvariantStart* start) {
  if (!delta_qdot) throw std::invalid_argument("impact invariance: empty velocity impact map");
  if (alpha_free.cols() < 2) {
    throw std::invalid_argument(
        "impact invariance: expected at least 2 free coefficient columns (alpha_2..alpha_M), got " +
        std::to_string(alpha_free.cols()));
  }
  const Eigen::Index m = alpha_free.cols() + 1;
  const Eigen::VectorXd alpha_end = alpha_free.col(alpha_free.cols() - 1);
  const Eigen::VectorXd alpha_before_end = alpha_free.col(alpha_free.cols() - 2);
  const Eigen::VectorXd q_minus = pre_impact_configuration(h_matrix, alpha_end, theta_minus);
  const Eigen::MatrixXd dqdot = delta_qdot(q_minus);
  const ImpactInvariantStart s = impact_invariant_start(h_matrix, delta_q, dqdot, alpha_end, alpha_before_end,
                                                        theta_minus, static_cast<int>(m));
  Eigen::MatrixXd coefficients(alpha_free.rows(), m + 1);
  coefficients.col(0) = s.alpha0;
  coefficients.col(1) = s.alpha1;
  coefficients.rightCols(m - 1) = alpha_free;
  if (start != nullptr) *start = s;
  return coefficients;
}

}  // namespace stride::models::control
