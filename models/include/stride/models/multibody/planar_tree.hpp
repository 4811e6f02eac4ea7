#pragma once
/// \file planar_tree.hpp
/// A planar open kinematic tree of rigid bodies joined by revolute joints, with a pinned or a
/// floating base: mass matrix, Coriolis/centrifugal terms (Christoffel symbols, exact),
/// gravity, point kinematics, centre of mass, energies and angular momentum.
///
/// This is the generic engine behind the 5-link bipeds (Bauer2016 eq. (3), whose M(q) and
/// Q(q, q̇) it evaluates; the augmented floating model of Bauer2016 eqs. (13)-(16) is the same
/// tree with `PlanarBase::kFloating`).
///
/// Conventions
/// - The plane is (x, y); gravity is a constant vector, by default (0, −9.81) m/s².
/// - Body i has an absolute angle φ_i measured counter-clockwise from the +x axis to the
///   body's axis. The body axis e_i = (cos φ_i, sin φ_i) points from its proximal joint to its
///   distal joint (at distance `length`); the normal n_i = (−sin φ_i, cos φ_i).
/// - Generalized coordinates are RELATIVE joint angles: q_i = φ_i − φ_parent(i), and
///   q_i = φ_i for a body attached to the base. So φ = T q with T the constant 0/1
///   "ancestor-or-self" matrix. A floating base prepends the base point (x, y) to q:
///   q = [x, y, q_0, ..., q_{n−1}]. A pinned base fixes that point at `pin`.
/// - A body's proximal joint is at its parent's distal joint (or at the base point).
///
/// Constant model, per-run workspace (DESIGN.md): the tree is immutable after construction;
/// every evaluation takes a `PlanarTreeWorkspace` that holds all scratch, so evaluation
/// functions do not allocate. Use one workspace per thread.
///
/// Exactness: in absolute angles the mass-matrix entries are
///   M_φ[k,l] = A_kl cos(φ_l − φ_k) − B_kl sin(φ_l − φ_k) + I_kl
/// with constants A, B and I = diag(I_i) precomputed from the bodies, so ∂M/∂φ is analytic and the
/// Christoffel symbols collapse to C_φ[k,j] = g_kj(φ) φ̇_j, g_kj = ∂M_φ[k,j]/∂φ_j. Since φ is
/// linear in q, C(q, q̇) = Tᵀ C_φ T and c = Tᵀ c_φ exactly (no finite differences).

#include <Eigen/Core>
#include <string>
#include <vector>

#include "stride/hybrid/types.hpp"

namespace stride::models::multibody {

using hybrid::MatOut;
using hybrid::Matrix;
using hybrid::VecOut;
using hybrid::VecRef;
using hybrid::Vector;

/// A 2 × nq Jacobian (of a planar point's position), pre-sized by the caller.
using PointJacobianOut = Eigen::Ref<Eigen::MatrixXd>;

/// One rigid body of the tree (SI units).
struct PlanarBody {
  std::string name;         ///< for messages only
  int parent = -1;          ///< index of the parent body (< this body's index), −1: the base
  double mass = 0.0;        ///< [kg], > 0
  double com_axial = 0.0;   ///< centre of mass along the body axis from the proximal joint [m]
  double com_normal = 0.0;  ///< centre of mass along the body normal [m]
  double inertia = 0.0;     ///< moment of inertia about the centre of mass [kg m²], ≥ 0
  double length = 0.0;      ///< proximal to distal joint along the body axis [m], ≥ 0
};

/// How the tree is attached to the world.
enum class PlanarBase {
  kPinned,    ///< base point fixed at `pin` (stance foot as a pin; coordinates eliminated)
  kFloating,  ///< base point (x, y) free: two extra leading coordinates
};

/// Scratch for one thread of evaluation; sized by `PlanarTree::make_workspace()`.
struct PlanarTreeWorkspace {
  Vector phi;                  ///< absolute angles (n)
  Vector phid;                 ///< absolute angular velocities (n)
  Matrix m_abs;                ///< mass matrix in [base, φ] coordinates (nq × nq)
  Matrix c_abs;                ///< Coriolis matrix in [base, φ] coordinates (nq × nq)
  Matrix tmp;                  ///< nq × nq
  Vector v_abs;                ///< nq
  Matrix jac_abs;              ///< 2 × nq
  Eigen::RowVectorXd row_abs;  ///< 1 × nq
  Eigen::RowVectorXd row_q;    ///< 1 × nq
  Matrix mass_matrix;          ///< nq × nq (kinetic energy)
};

/// A planar open kinematic tree (see the file comment for conventions).
class PlanarTree {
 public:
  /// \throws std::invalid_argument on an empty body list, a parent index that is not −1 or
  ///   an earlier body, non-positive or non-finite mass, negative inertia or length.
  explicit PlanarTree(std::vector<PlanarBody> bodies, PlanarBase base = PlanarBase::kPinned,
                      Eigen::Vector2d gravity = Eigen::Vector2d(0.0, -9.81),
                      Eigen::Vector2d pin = Eigen::Vector2d::Zero());

  [[nodiscard]] int num_bodies() const { return n_; }
  /// Number of generalized coordinates: bodies, plus 2 for a floating base.
  [[nodiscard]] int num_q() const { return nq_; }
  /// 0 for a pinned base, 2 for a floating one (index of the first joint angle in q).
  [[nodiscard]] int angle_offset() const { return nb_; }
  [[nodiscard]] PlanarBase base() const { return base_; }
  [[nodiscard]] const std::vector<PlanarBody>& bodies() const { return bodies_; }
  [[nodiscard]] const PlanarBody& body(int i) const;
  [[nodiscard]] double total_mass() const { return total_mass_; }
  [[nodiscard]] const Eigen::Vector2d& gravity_vector() const { return gravity_; }
  /// φ = T q_angles: the constant ancestor-or-self matrix (n × n).
  [[nodiscard]] const Matrix& angle_map() const { return t_; }

  /// A workspace sized for this tree.
  [[nodiscard]] PlanarTreeWorkspace make_workspace() const;

  /// Absolute body angles φ = T q (n). \throws std::invalid_argument on a wrong size of q.
  void absolute_angles(VecRef q, VecOut phi) const;

  /// Mass matrix M(q) (nq × nq, symmetric positive definite); Bauer2016 eq. (3).
  void mass_matrix(VecRef q, PlanarTreeWorkspace& ws, MatOut m) const;
  /// Coriolis/centrifugal vector c(q, q̇) = C(q, q̇) q̇ (the velocity-product part of
  /// Bauer2016's Q(q, q̇) in eq. (3)).
  void coriolis(VecRef q, VecRef qd, PlanarTreeWorkspace& ws, VecOut c) const;
  /// Coriolis matrix from the Christoffel symbols of the first kind,
  /// C_kj = Σ_i ½(∂M_kj/∂q_i + ∂M_ki/∂q_j − ∂M_ij/∂q_k) q̇_i, so that Ṁ − 2C is skew.
  void coriolis_matrix(VecRef q, VecRef qd, PlanarTreeWorkspace& ws, MatOut c) const;
  /// Exact partial derivative ∂M/∂q_j (nq × nq), from ∂M_φ[k,l]/∂φ_l = g_kl (header comment).
  void mass_matrix_derivative(VecRef q, int j, PlanarTreeWorkspace& ws, MatOut dm) const;
  /// Gravity vector G(q) = ∂V/∂q [N m or N].
  void gravity(VecRef q, PlanarTreeWorkspace& ws, VecOut g) const;

  /// World position of the point with body-frame coordinates `local` = (axial, normal) [m]
  /// measured from the proximal joint of body `body`.
  [[nodiscard]] Eigen::Vector2d point_position(VecRef q, int body, const Eigen::Vector2d& local,
                                               PlanarTreeWorkspace& ws) const;
  /// Jacobian ∂r/∂q of that point (2 × nq).
  void point_jacobian(VecRef q, int body, const Eigen::Vector2d& local, PlanarTreeWorkspace& ws,
                      PointJacobianOut jac) const;
  /// Exact partial derivative ∂J/∂q_j of that point's Jacobian (2 × nq).
  void point_jacobian_derivative(VecRef q, int body, const Eigen::Vector2d& local, int j,
                                 PlanarTreeWorkspace& ws, PointJacobianOut djac) const;
  /// Velocity ṙ = J(q) q̇ of that point [m/s].
  [[nodiscard]] Eigen::Vector2d point_velocity(VecRef q, VecRef qd, int body, const Eigen::Vector2d& local,
                                               PlanarTreeWorkspace& ws) const;
  /// Position of the distal joint of `body` (the point (length, 0)).
  [[nodiscard]] Eigen::Vector2d distal_position(VecRef q, int body, PlanarTreeWorkspace& ws) const;

  /// Centre of mass of the whole tree [m].
  [[nodiscard]] Eigen::Vector2d com_position(VecRef q, PlanarTreeWorkspace& ws) const;
  /// Jacobian of the centre of mass (2 × nq).
  void com_jacobian(VecRef q, PlanarTreeWorkspace& ws, PointJacobianOut jac) const;

  /// Kinetic energy ½ q̇ᵀ M(q) q̇ [J].
  [[nodiscard]] double kinetic_energy(VecRef q, VecRef qd, PlanarTreeWorkspace& ws) const;
  /// Potential energy V = −Σ m_i g·r_ci [J] (zero at the world origin).
  [[nodiscard]] double potential_energy(VecRef q, PlanarTreeWorkspace& ws) const;

  /// Row A_P(q) (1 × nq) with H_P = A_P(q) q̇ the angular momentum (z component) about the
  /// world point `point`: H_P = Σ_i m_i (r_ci − P) × ṙ_ci + I_i φ̇_i. For the stance foot as
  /// P this is Bauer2016's L1 (eq. (11)); for the swing foot L2 (eq. (18)).
  void angular_momentum_row(VecRef q, const Eigen::Vector2d& point, PlanarTreeWorkspace& ws,
                            Eigen::Ref<Eigen::RowVectorXd> row) const;
  /// Angular momentum H_P about `point` [kg m²/s].
  [[nodiscard]] double angular_momentum(VecRef q, VecRef qd, const Eigen::Vector2d& point,
                                        PlanarTreeWorkspace& ws) const;

 private:
  void check_q(VecRef q) const;
  void check_body(int body) const;
  void check_workspace(const PlanarTreeWorkspace& ws) const;
  // Fills ws.phi from q and returns the base point.
  Eigen::Vector2d prepare(VecRef q, PlanarTreeWorkspace& ws) const;
  // Jacobian of a point w.r.t. [base, φ] into ws.jac_abs; returns the position.
  Eigen::Vector2d point_abs(int body, const Eigen::Vector2d& local, const Eigen::Vector2d& base,
                            PlanarTreeWorkspace& ws) const;
  // M_φ and its derivative factor g_kl = ∂M_φ[k,l]/∂φ_l.
  double g_entry(int k, int l, const PlanarTreeWorkspace& ws) const;
  // q̇ → φ̇ and the full transform helpers.
  void to_abs_velocity(VecRef qd, PlanarTreeWorkspace& ws) const;
  void from_abs_matrix(PlanarTreeWorkspace& ws, MatOut out, const Matrix& abs) const;

  std::vector<PlanarBody> bodies_;
  PlanarBase base_;
  Eigen::Vector2d gravity_;
  Eigen::Vector2d pin_;
  int n_ = 0;
  int nb_ = 0;
  int nq_ = 0;
  double total_mass_ = 0.0;
  std::vector<std::vector<int>> path_;          // root ... self, for each body
  Matrix t_;                                    // n × n, φ = T q_angles
  Matrix t_full_;                               // nq × nq, blockdiag(I_nb, T)
  Matrix a_;                                    // n × n, Σ m_i d_ik · d_il
  Matrix b_;                                    // n × n, Σ m_i d_ik × d_il
  Matrix i_;                                    // n × n, diag(I_i)
  Eigen::Matrix<double, 2, Eigen::Dynamic> s_;  // first moments Σ_i m_i d_ik (body frame of k)
};

}  // namespace stride::models::multibody
