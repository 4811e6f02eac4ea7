#pragma once
/// \file io_linearization.hpp
/// Input-output linearizing control of a pinned planar tree onto Bézier virtual constraints
/// (Bauer2016 eqs. (3)-(7) and (44)-(47)), for any planar walker built on `PlanarTree`.
///
/// The mechanical system M(q) q̈ + c(q, q̇) + G(q) = B u (Bauer2016 eq. (3) in the tree's
/// coordinates q, B the constant input map) is controlled through
///   controlled coordinates  q_J = S q + s0          (Bauer2016 eq. (3): the actuated joints)
///   phase variable          θ   = c_θ q + θ0        (Bauer2016 eq. (8))
///   outputs                 y   = h_r(θ) − q_J      (Bauer2016 eq. (44))
/// with h_r the Bézier curve of eq. (37) in s = (θ − θ⁺)/(θ⁻ − θ⁺). Writing Φ(q) = h_r'(θ) c_θ − S,
///   ẏ = Φ q̇ = L_f h                                                        eq. (45)
///   ÿ = Φ M⁻¹(B u − c − G) + h_r''(θ)(c_θ q̇)² = L_f²h + L_gL_f h u          eq. (46)
/// so L_gL_f h = Φ M⁻¹ B (the decoupling matrix) and L_f²h = h_r''(c_θq̇)² − Φ M⁻¹(c + G). The
/// torque imposing the PD error dynamics ÿ = −K_D ẏ − K_P y (eq. (47)) is
///   u = (L_gL_f h)⁻¹ (−K_P y − K_D ẏ − L_f²h),
/// which is eq. (5) with v = q̈_J written for the outputs instead of the joint accelerations (the
/// two agree on the constraint surface; eq. (5) needs B_J invertible, this form needs only the
/// decoupling matrix invertible).
///
/// Gains: the paper gives none. We use K_P = ω² I and K_D = 2ζω I, i.e. each output behaves as
/// a critically damped (ζ = 1) second-order system with natural frequency ω; ω = 1/ε is the
/// "ε-scaling" of Westervelt et al. (2007). Default ω = 20 rad/s (error time constant 50 ms,
/// about a tenth of a step). Any matrices can be given.

#include <Eigen/Core>
#include <Eigen/LU>

#include "stride/models/control/bezier_curve.hpp"
#include "stride/models/multibody/planar_tree.hpp"

namespace stride::models::control {

/// The affine maps from the tree's coordinates to the controlled coordinates and the phase.
struct OutputMap {
  Eigen::MatrixXd selection;     ///< S (m × n): q_J = S q + s0
  Eigen::VectorXd offset;        ///< s0 (m)
  Eigen::RowVectorXd phase_row;  ///< c_θ (1 × n): θ = c_θ q + θ0
  double phase_offset = 0.0;     ///< θ0 [rad]
  /// \throws std::invalid_argument on inconsistent sizes or non-finite entries.
  void validate() const;
};

/// PD gains of the output error dynamics, Bauer2016 eq. (47).
struct PdGains {
  Eigen::MatrixXd kp;  ///< K_P (m × m) [1/s²]
  Eigen::MatrixXd kd;  ///< K_D (m × m) [1/s]
  /// K_P = ω² I, K_D = 2ζω I (m × m). \throws std::invalid_argument if m < 1, ω ≤ 0 or ζ ≤ 0.
  static PdGains second_order(int m, double omega, double zeta = 1.0);
};

/// Scratch of `IoLinearizingController` (one per thread); sized by `make_workspace()`.
struct IoWorkspace {
  multibody::PlanarTreeWorkspace tree;
  Eigen::MatrixXd mass;        ///< n × n
  Eigen::VectorXd bias;        ///< c + G (n)
  Eigen::VectorXd drift;       ///< −M⁻¹(c + G) (n)
  Eigen::MatrixXd minv_b;      ///< M⁻¹ B (n × m)
  Eigen::MatrixXd phi;         ///< Φ (m × n)
  Eigen::MatrixXd decoupling;  ///< L_gL_f h (m × m)
  Eigen::VectorXd h, dh, ddh;  ///< h_r(θ), h_r'(θ), h_r''(θ) (m)
  Eigen::VectorXd y, ydot;     ///< outputs (m)
  Eigen::VectorXd rhs;         ///< m
  Eigen::VectorXd u;           ///< m
  Eigen::PartialPivLU<Eigen::MatrixXd> mass_lu;
  Eigen::PartialPivLU<Eigen::MatrixXd> decoupling_lu;
};

/// Input-output linearizing controller onto h_r(θ) (see the file comment for the equations).
/// Immutable; every evaluation takes a workspace and does not allocate (Bézier degree ≤ 32).
class IoLinearizingController {
 public:
  /// \param tree pinned stance model (its coordinates are q; kept by reference, must outlive
  ///   the controller); \param map q_J and θ as affine functions of q; \param input_map B
  ///   (n × m): generalized force of the torques u; \param reference Bézier curve h_r (m
  ///   outputs); \param theta_plus θ⁺, \param theta_minus θ⁻ [rad] normalizing the phase;
  ///   \param gains K_P, K_D (m × m).
  /// \throws std::invalid_argument on inconsistent dimensions or θ⁺ = θ⁻.
  IoLinearizingController(const multibody::PlanarTree& tree, OutputMap map, Eigen::MatrixXd input_map,
                          BezierCurve reference, double theta_plus, double theta_minus, PdGains gains);

  [[nodiscard]] int num_q() const { return n_; }
  [[nodiscard]] int num_outputs() const { return m_; }
  [[nodiscard]] const OutputMap& output_map() const { return map_; }
  [[nodiscard]] const Eigen::MatrixXd& input_map() const { return input_map_; }
  [[nodiscard]] const BezierCurve& reference() const { return reference_; }
  [[nodiscard]] double theta_plus() const { return theta_plus_; }
  [[nodiscard]] double theta_minus() const { return theta_minus_; }
  [[nodiscard]] const PdGains& gains() const { return gains_; }
  [[nodiscard]] const multibody::PlanarTree& tree() const { return tree_; }

  [[nodiscard]] IoWorkspace make_workspace() const;

  /// θ = c_θ q + θ0 [rad].
  [[nodiscard]] double theta(const Eigen::Ref<const Eigen::VectorXd>& q) const;
  /// h_r(θ), ∂h_r/∂θ, ∂²h_r/∂θ² into the workspace (ws.h, ws.dh, ws.ddh).
  void reference_at(double theta, IoWorkspace& ws) const;
  /// y = h_r(θ) − q_J and ẏ = Φ q̇ (Bauer2016 eqs. (44)-(45)) into ws.y, ws.ydot.
  void outputs(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qd,
               IoWorkspace& ws) const;
  /// Torques u (m) and the closed-loop accelerations q̈ (n) at (q, q̇); leaves y, ẏ, the
  /// decoupling matrix and M in the workspace. \throws std::invalid_argument on wrong sizes;
  /// a singular decoupling matrix gives non-finite values (the caller's flow reports them).
  void evaluate(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qd,
                IoWorkspace& ws, Eigen::Ref<Eigen::VectorXd> u, Eigen::Ref<Eigen::VectorXd> qdd) const;

  /// Configuration on the constraint surface at phase θ: q with S q + s0 = h_r(θ) and
  /// c_θ q + θ0 = θ (Bauer2016 eq. (40)); and λ(θ) = ∂q/∂θ, so q̇ = λ θ̇ on the surface.
  void surface_point(double theta, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> lambda) const;

 private:
  void check(const Eigen::Ref<const Eigen::VectorXd>& v, const char* what) const;

  const multibody::PlanarTree& tree_;
  OutputMap map_;
  Eigen::MatrixXd input_map_;
  BezierCurve reference_;
  double theta_plus_;
  double theta_minus_;
  PdGains gains_;
  int n_;
  int m_;
  Eigen::PartialPivLU<Eigen::MatrixXd> h_lu_;  // of H = [S; c_θ] (n × n), for surface_point
};

}  // namespace stride::models::control
