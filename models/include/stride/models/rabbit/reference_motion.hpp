#pragma once
/// \file reference_motion.hpp
/// Farrell's reference motion q^d(s): five fourth-degree polynomials in the time-scaling
/// parameter s ∈ [0, 1] (eq. (29)), and the 15 optimization parameters that define them
/// (Sec. V-A): the intermediate configuration q_int (s = 0.5), the step length x_P − x_A, the
/// final hip position (x_hf, z_hf), the final torso angle q_5f, the final velocities dq_f/ds and
/// α = ṡ_k(1)/ṡ_{k+1}(0). The initial configuration and velocities follow from periodicity:
/// q_i = E q_f (eq. (30)) and dq_i/ds = α E Δ(q_f) dq_f/ds (eq. (12)).
#include <Eigen/Core>

#include "stride/models/rabbit/rabbit_model.hpp"

namespace stride::models::rabbit {

/// Indices into the parameter vector p (size kNumGaitParameters) of Farrell Sec. V-A.
namespace gait_index {
inline constexpr int kIntermediate = 0;   ///< q_int, 5 entries [rad]
inline constexpr int kStepLength = 5;     ///< x_P − x_A [m] (> 0)
inline constexpr int kHipX = 6;           ///< x_hf, hip abscissa at s = 1 from the stance ankle A [m]
inline constexpr int kHipZ = 7;           ///< z_hf, hip height at s = 1 [m]
inline constexpr int kTorso = 8;          ///< q_5f [rad]
inline constexpr int kFinalVelocity = 9;  ///< dq_f/ds, 5 entries [rad]
inline constexpr int kAlpha = 14;         ///< α (dimensionless, > 0)
}  // namespace gait_index
inline constexpr int kNumGaitParameters = 15;

/// q^d(s) = Σ_k a(j, k) s^k, j = 1…5 (rows), k = 0…4 (columns), eq. (29).
template <class S>
struct PolynomialReference {
  Eigen::Matrix<S, 5, 5> a;  ///< coefficients, row j = joint, column k = power of s

  /// q^d(s).
  [[nodiscard]] VectorS<S> position(const S& s) const { return horner(s, 0); }
  /// dq^d/ds.
  [[nodiscard]] VectorS<S> derivative(const S& s) const { return horner(s, 1); }
  /// d²q^d/ds².
  [[nodiscard]] VectorS<S> second_derivative(const S& s) const { return horner(s, 2); }

  /// The same polynomials over another scalar (coefficients converted with T(c), so a constant
  /// for AD scalars that accept it, e.g. hybrid::Dual).
  template <class T>
  [[nodiscard]] PolynomialReference<T> cast() const {
    PolynomialReference<T> r;
    for (int j = 0; j < 5; ++j)
      for (int k = 0; k < 5; ++k) r.a(j, k) = T(a(j, k));
    return r;
  }

 private:
  // The n-th derivative of each polynomial at s by Horner's rule.
  [[nodiscard]] VectorS<S> horner(const S& s, int n) const {
    VectorS<S> out(5);
    for (int j = 0; j < 5; ++j) {
      S acc = s * 0.0 + a(j, 4) * falling(4, n);
      for (int k = 3; k >= n; --k) acc = acc * s + a(j, k) * falling(k, n);
      out[j] = acc;
    }
    return out;
  }
  // k (k − 1) … (k − n + 1).
  static double falling(int k, int n) {
    double f = 1.0;
    for (int i = 0; i < n; ++i) f *= (k - i);
    return f;
  }
};

using ReferenceMotion = PolynomialReference<double>;

}  // namespace stride::models::rabbit
