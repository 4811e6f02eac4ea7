#pragma once
/// \file rabbit_model.hpp
/// RABBIT with massless feet and linear ankle springs (Farrell Sec. II), in Farrell's
/// coordinates, on the generic planar multibody engine (`FiveLinkBiped` trees seen through a
/// `MappedPlanarTree`).
///
/// Coordinates (Farrell Fig. 1, our reading; fixed by eq. (4)'s signs). Walking is towards +x,
/// z is up, the stance ankle A is the origin. All angles are clockwise-positive:
///   q1 stance hip   = stance femur (hip → knee) relative to the torso axis,
///   q2 stance knee  = stance tibia (knee → ankle) relative to the stance femur,
///   q3 swing hip, q4 swing knee (the same for the swing leg),
///   q5 torso        = absolute angle of the torso (hip → head) from the upward vertical.
/// Upright standing with straight legs is q = (π, 0, π, 0, 0); knee flexion is q2, q4 > 0.
/// q_a = q1 + q2 + q5 is the stance tibia's absolute angle from the upward vertical (π: tibia
/// vertical; > π: ankle behind the knee). With clockwise angles and walking to +x, the angular
/// momentum about A, σ_A = d5(q) q̇ (eq. (3)), is positive when walking forward and
/// σ̇_A = m g (x_g − x_A) − K (q_a − q0) (eq. (4)): d5 is the fifth row of D because changing
/// q5 alone rotates the whole robot about A.
///
/// Feet. The feet are massless, parallel to the ground and of zero height, so the single-support
/// dynamics are those of the point-foot robot plus the stance ankle spring h_k (eq. (2)); the
/// swing foot carries no load and its spring no torque. The foot enters through the foot-
/// rotation indicator l = K (q_a − q0)/R_z (eq. (6)), which must lie on the foot (eq. (7)).
///
/// Dynamics (eq. (1)): D(q) q̈ + h(q, q̇) + h_k(q) = [Γ; 0], h = Coriolis/centrifugal + gravity.
/// Every quantity is templated on the scalar (double or a forward-AD scalar); constants are
/// never built as S(c) (control/ad_scalar.hpp).
#include <Eigen/Core>
#include <Eigen/LU>
#include <memory>

#include "stride/models/multibody/five_link_biped.hpp"
#include "stride/models/multibody/mapped_planar_tree.hpp"

namespace stride::models::rabbit {

using multibody::Matrix2XS;
using multibody::MatrixS;
using multibody::RowVectorS;
using multibody::Vector2S;
using multibody::VectorS;
using Vec5 = Eigen::Matrix<double, 5, 1>;
using Mat5 = Eigen::Matrix<double, 5, 5>;
using Vec4 = Eigen::Matrix<double, 4, 1>;

/// Robot and ankle spring. SI units.
struct RabbitParams {
  /// Links (Farrell Table I; inertias and centres of mass from Chevallereau et al. 2003).
  multibody::FiveLinkBipedParams body = multibody::FiveLinkBipedParams::rabbit();
  double stiffness = 0.0;  ///< K [N m/rad], ≥ 0 (0: no spring), eq. (2)
  double offset = 3.3;     ///< q0 [rad], the spring's rest angle of q_a, eq. (2)

  /// \throws std::invalid_argument on invalid links (FiveLinkBipedParams::validate), K < 0 or
  ///   a non-finite K or q0.
  void validate() const;
};

/// Static standing torques of eq. (32).
struct StandingTorques {
  Vec4 torques = Vec4::Zero();  ///< Γ_s [N m] on q1…q4
  double swing_force = 0.0;     ///< F_sw [N], vertical ground force on the swing foot
};

/// Outcome of the rigid impact (eqs. (9)-(11)) at a double-support configuration q⁻.
struct RabbitImpact {
  Vec5 q_plus = Vec5::Zero();                         ///< E q⁻ (eq. (30))
  Vec5 qd_plus = Vec5::Zero();                        ///< E Δ(q⁻) q̇⁻ (eq. (9))
  Eigen::Vector2d impulse = Eigen::Vector2d::Zero();  ///< ground impulse on the new stance foot [N s]
  double momentum_minus = 0.0;                        ///< σ_A⁻ [kg m²/s], about the old stance ankle
  double momentum_plus = 0.0;                         ///< σ_A⁺ [kg m²/s], about the new stance ankle
  double liftoff_velocity = 0.0;  ///< vertical velocity of the old stance ankle after impact [m/s]
};

/// RABBIT with massless feet and an ankle spring: constant model (DESIGN.md).
class RabbitModel {
 public:
  /// \throws std::invalid_argument on invalid parameters.
  explicit RabbitModel(const RabbitParams& params = {});

  [[nodiscard]] const RabbitParams& params() const { return params_; }
  /// The point-foot biped (trees in its own coordinates, five_link_biped.hpp).
  [[nodiscard]] const multibody::FiveLinkBiped& biped() const { return *biped_; }
  /// The stance tree in Farrell coordinates.
  [[nodiscard]] const multibody::MappedPlanarTree& tree() const { return *tree_; }
  /// The augmented (floating-base) tree in coordinates [x_A, z_A, q1…q5].
  [[nodiscard]] const multibody::MappedPlanarTree& augmented() const { return *augmented_; }
  [[nodiscard]] double total_mass() const { return mass_; }
  [[nodiscard]] double gravity() const { return params_.body.gravity; }
  /// The same robot with another spring.
  [[nodiscard]] RabbitModel with_spring(double stiffness, double offset) const;

  /// E: q1 ↔ q3, q2 ↔ q4, q5 unchanged (eq. (30)); q⁺ = E q⁻ exactly (no 2π offsets).
  [[nodiscard]] static Mat5 swap_matrix();
  /// Farrell coordinates from the biped's tree coordinates and back (angles).
  [[nodiscard]] Vec5 from_tree(const Vec5& q_tree) const;
  [[nodiscard]] Vec5 to_tree(const Vec5& q) const;

  // ---- kinematics (stance ankle A at the origin) ----
  /// q_a = q1 + q2 + q5 [rad].
  template <class S>
  [[nodiscard]] static S tibia_angle(const VectorS<S>& q) {
    return q[0] + q[1] + q[4];
  }
  template <class S>
  [[nodiscard]] Vector2S<S> hip(const VectorS<S>& q) const {
    return tree_->point_position(q, multibody::kStanceThigh, Eigen::Vector2d(thigh_length(), 0.0));
  }
  template <class S>
  [[nodiscard]] Vector2S<S> stance_knee(const VectorS<S>& q) const {
    return tree_->point_position(q, multibody::kStanceShank, Eigen::Vector2d(shank_length(), 0.0));
  }
  template <class S>
  [[nodiscard]] Vector2S<S> swing_knee(const VectorS<S>& q) const {
    return tree_->point_position(q, multibody::kSwingThigh, Eigen::Vector2d(thigh_length(), 0.0));
  }
  /// Swing ankle P (the swing foot; zero foot height).
  template <class S>
  [[nodiscard]] Vector2S<S> swing_ankle(const VectorS<S>& q) const {
    return tree_->point_position(q, multibody::kSwingShank, Eigen::Vector2d(shank_length(), 0.0));
  }
  template <class S>
  [[nodiscard]] Matrix2XS<S> swing_ankle_jacobian(const VectorS<S>& q) const {
    return tree_->point_jacobian(q, multibody::kSwingShank, Eigen::Vector2d(shank_length(), 0.0));
  }
  /// Head (distal end of the torso), for drawings.
  template <class S>
  [[nodiscard]] Vector2S<S> head(const VectorS<S>& q) const {
    return tree_->point_position(q, multibody::kTrunk, Eigen::Vector2d(params_.body.trunk_length, 0.0));
  }
  /// Centre of mass (x_g, z_g) [m].
  template <class S>
  [[nodiscard]] Vector2S<S> com(const VectorS<S>& q) const {
    return tree_->com_position(q);
  }
  template <class S>
  [[nodiscard]] Matrix2XS<S> com_jacobian(const VectorS<S>& q) const {
    return tree_->com_jacobian(q);
  }
  /// J̇_g q̇: r̈_g = J_g q̈ + J̇_g q̇ [m/s²] (mass-weighted body centre-of-mass biases).
  template <class S>
  [[nodiscard]] Vector2S<S> com_bias_acceleration(const VectorS<S>& q, const VectorS<S>& qd) const {
    Vector2S<S> sum = tree_->point_bias_acceleration(q, qd, 0, com_local_[0]) * body_mass_[0];
    for (int i = 1; i < 5; ++i)
      sum += tree_->point_bias_acceleration(q, qd, i, com_local_[i]) * body_mass_[i];
    return sum / mass_;
  }

  // ---- dynamics, eq. (1) ----
  /// D(q) (5 × 5).
  template <class S>
  [[nodiscard]] MatrixS<S> mass_matrix(const VectorS<S>& q) const {
    return tree_->mass_matrix(q);
  }
  /// h(q, q̇) = Coriolis/centrifugal + gravity terms.
  template <class S>
  [[nodiscard]] VectorS<S> bias(const VectorS<S>& q, const VectorS<S>& qd) const {
    return tree_->coriolis(q, qd) + tree_->gravity(q);
  }
  /// K (q_a − q0) [N m]: the stance spring's torque term (eq. (2)).
  template <class S>
  [[nodiscard]] S spring_torque(const VectorS<S>& q) const {
    return (tibia_angle(q) - params_.offset) * params_.stiffness;
  }
  /// h_k(q) = K (q_a − q0) (1, 1, 0, 0, 1) = ∂P_k/∂q (eq. (2)).
  template <class S>
  [[nodiscard]] VectorS<S> spring_force(const VectorS<S>& q) const {
    const S tau = spring_torque(q);
    VectorS<S> h(5);
    h << tau, tau, tau * 0.0, tau * 0.0, tau;
    return h;
  }
  /// P_k = ½ K (q_a − q0)² [J].
  template <class S>
  [[nodiscard]] S spring_energy(const VectorS<S>& q) const {
    const S e = tibia_angle(q) - params_.offset;
    return e * e * (0.5 * params_.stiffness);
  }
  /// d5(q): σ_A = d5 q̇ (eq. (3)), the fifth row of D.
  template <class S>
  [[nodiscard]] RowVectorS<S> momentum_row(const VectorS<S>& q) const {
    return mass_matrix(q).row(4);
  }
  /// L(q, q̇) of eq. (15): d5 q̈ + L = 0 in single support, i.e. L = h_5 + h_k,5
  /// (= ḋ5 q̇ − m g (x_g − x_A) + K (q_a − q0) by eq. (4)).
  template <class S>
  [[nodiscard]] S unactuated_bias(const VectorS<S>& q, const VectorS<S>& qd) const {
    return tree_->coriolis(q, qd)[4] + tree_->gravity(q)[4] + spring_torque(q);
  }
  /// Ground reaction on the stance foot R = m (r̈_g + g e_z) (eq. (8)) [N].
  template <class S>
  [[nodiscard]] Vector2S<S> ground_reaction(const VectorS<S>& q, const VectorS<S>& qd,
                                            const VectorS<S>& qdd) const {
    Vector2S<S> r = (com_jacobian(q) * qdd + com_bias_acceleration(q, qd)) * mass_;
    r[1] += mass_ * gravity();
    return r;
  }
  /// Foot-rotation indicator l = K (q_a − q0)/R_z [m] (eq. (6), h_p = 0), positive ahead of
  /// the ankle. Meaningful only for R_z > 0.
  template <class S>
  [[nodiscard]] S foot_rotation_indicator(const VectorS<S>& q, const S& normal_force) const {
    return spring_torque(q) / normal_force;
  }

  // ---- impact (eqs. (9)-(11)) ----
  /// E Δ(q⁻): q̇⁺ = E Δ(q⁻) q̇⁻ (eq. (9)), for any scalar (the plastic impact of the swing foot
  /// at q⁻ on the augmented tree, KKT solve, then the swap E). Linear in q̇⁻.
  template <class S>
  [[nodiscard]] MatrixS<S> impact_velocity_map(const VectorS<S>& q) const;
  /// The impact at q⁻ (swing foot on the ground) with q̇⁻. \throws std::invalid_argument on
  /// non-finite input.
  [[nodiscard]] RabbitImpact impact(const Vec5& q_minus, const Vec5& qd_minus) const;

  // ---- standing (eq. (32)) ----
  /// Static torques in double support at q (both feet on the ground, q̇ = q̈ = 0, no
  /// horizontal swing-foot force): [I₄ 0]ᵀ Γ_s + J_sw,zᵀ F_sw = h(q, 0) + h_k(q) (eq. (32);
  /// only the stance spring acts, as in the paper's h_k). \throws std::invalid_argument if the
  /// 5 × 5 system is singular.
  [[nodiscard]] StandingTorques standing_torques(const Vec5& q) const;

  [[nodiscard]] double thigh_length() const { return params_.body.thigh_length; }
  [[nodiscard]] double shank_length() const { return params_.body.shank_length; }

 private:
  RabbitParams params_;
  std::shared_ptr<const multibody::FiveLinkBiped> biped_;
  std::shared_ptr<const multibody::MappedPlanarTree> tree_;
  std::shared_ptr<const multibody::MappedPlanarTree> augmented_;
  double mass_ = 0.0;
  double body_mass_[5] = {};
  Eigen::Vector2d com_local_[5];
};

template <class S>
MatrixS<S> RabbitModel::impact_velocity_map(const VectorS<S>& q) const {
  // Augmented coordinates [x, z, q]: the floating tree with the old stance ankle at the origin.
  VectorS<S> qa(7);
  qa[0] = q[0] * 0.0;
  qa[1] = q[0] * 0.0;
  qa.tail(5) = q;
  const MatrixS<S> m = augmented_->mass_matrix(qa);
  const Matrix2XS<S> j =
      augmented_->point_jacobian(qa, multibody::kSwingShank, Eigen::Vector2d(shank_length(), 0.0));
  // KKT: [M −Jᵀ; J 0] [q̇⁺; F̂] = [M q̇⁻; 0], solved for the 5 columns q̇⁻ = e_k (q̇_a⁻ = [0, 0, e_k]).
  MatrixS<S> kkt = MatrixS<S>::Zero(9, 9);
  kkt.topLeftCorner(7, 7) = m;
  kkt.topRightCorner(7, 2) = -j.transpose();
  kkt.bottomLeftCorner(2, 7) = j;
  for (int r = 7; r < 9; ++r)  // the zero block as constants with q's derivative size (ad_scalar.hpp)
    for (int c = 7; c < 9; ++c) kkt(r, c) = q[0] * 0.0;
  MatrixS<S> rhs = MatrixS<S>::Zero(9, 5);
  rhs.topRows(7) = m.rightCols(5);
  for (int r = 7; r < 9; ++r)
    for (int c = 0; c < 5; ++c) rhs(r, c) = q[0] * 0.0;
  const MatrixS<S> sol = kkt.partialPivLu().solve(rhs);
  return swap_matrix().template cast<S>() * sol.block(2, 0, 5, 5);
}

}  // namespace stride::models::rabbit
