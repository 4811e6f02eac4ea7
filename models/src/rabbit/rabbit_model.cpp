#include "stride/models/rabbit/rabbit_model.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "stride/models/multibody/coordinate_map.hpp"

namespace stride::models::rabbit {

using multibody::AffineCoordinates;
using multibody::MappedPlanarTree;
using multibody::PlanarTree;
using std::numbers::pi;

namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("RabbitParams: " + what);
}

// The tree's absolute body angles (counter-clockwise from +x, along each body's own axis:
// stance shank foot → knee, stance thigh knee → hip, trunk hip → head, swing thigh hip → knee,
// swing shank knee → foot) as φ = P q + p in Farrell coordinates (clockwise from the upward
// vertical): φ = π/2 − ψ for a direction at Farrell angle ψ, and the stance segments' axes are
// the reversed Farrell directions (ψ + π).
Eigen::MatrixXd farrell_angle_matrix() {
  Eigen::MatrixXd p(5, 5);
  p << -1, -1, 0, 0, -1,  // stance shank: ψ = q1 + q2 + q5 (+ π)
      -1, 0, 0, 0, -1,    // stance thigh: ψ = q1 + q5 (+ π)
      0, 0, 0, 0, -1,     // torso: ψ = q5
      0, 0, -1, 0, -1,    // swing thigh: ψ = q3 + q5
      0, 0, -1, -1, -1;   // swing shank: ψ = q3 + q4 + q5
  return p;
}

Eigen::VectorXd farrell_angle_offset() {
  Eigen::VectorXd o(5);
  o << -pi / 2, -pi / 2, pi / 2, pi / 2, pi / 2;
  return o;
}

void check_finite(const Vec5& v, const char* what) {
  if (!v.allFinite()) throw std::invalid_argument(std::string("RabbitModel: ") + what + " must be finite");
}

}  // namespace

void RabbitParams::validate() const {
  body.validate();
  require(std::isfinite(stiffness) && stiffness >= 0.0,
          "stiffness: expected a finite K >= 0 N m/rad, got " + std::to_string(stiffness));
  require(std::isfinite(offset), "offset: expected a finite q0 [rad], got " + std::to_string(offset));
}

RabbitModel::RabbitModel(const RabbitParams& params) : params_(params) {
  params_.validate();
  biped_ = std::make_shared<multibody::FiveLinkBiped>(params_.body);
  auto stance = std::make_shared<PlanarTree>(biped_->stance());
  tree_ = std::make_shared<MappedPlanarTree>(
      stance,
      multibody::coordinates_from_absolute_angles(*stance, farrell_angle_matrix(), farrell_angle_offset()));
  auto augmented = std::make_shared<PlanarTree>(biped_->augmented());
  augmented_ = std::make_shared<MappedPlanarTree>(
      augmented, multibody::coordinates_from_absolute_angles(*augmented, farrell_angle_matrix(),
                                                             farrell_angle_offset()));
  mass_ = 0.0;
  for (int i = 0; i < 5; ++i) {
    const multibody::PlanarBody& b = stance->body(i);
    body_mass_[i] = b.mass;
    com_local_[i] = Eigen::Vector2d(b.com_axial, b.com_normal);
    mass_ += b.mass;
  }
}

RabbitModel RabbitModel::with_spring(double stiffness, double offset) const {
  RabbitParams p = params_;
  p.stiffness = stiffness;
  p.offset = offset;
  return RabbitModel(p);
}

Mat5 RabbitModel::swap_matrix() {
  Mat5 e = Mat5::Zero();
  e(0, 2) = e(1, 3) = e(2, 0) = e(3, 1) = e(4, 4) = 1.0;
  return e;
}

Vec5 RabbitModel::from_tree(const Vec5& q_tree) const {
  Vec5 q;
  tree_->from_tree_position(q_tree, q);
  return q;
}

Vec5 RabbitModel::to_tree(const Vec5& q) const {
  Vec5 q_tree;
  tree_->to_tree_position(q, q_tree);
  return q_tree;
}

RabbitImpact RabbitModel::impact(const Vec5& q_minus, const Vec5& qd_minus) const {
  check_finite(q_minus, "impact: q⁻");
  check_finite(qd_minus, "impact: q̇⁻");
  Eigen::VectorXd qa(7), qda(7);
  qa << 0.0, 0.0, q_minus;
  qda << 0.0, 0.0, qd_minus;
  auto ws = augmented_->make_workspace();
  Eigen::MatrixXd m(7, 7), j(2, 7);
  augmented_->mass_matrix(qa, ws, m);
  const Eigen::Vector2d foot(shank_length(), 0.0);
  augmented_->point_jacobian(qa, multibody::kSwingShank, foot, ws, j);
  Eigen::MatrixXd kkt = Eigen::MatrixXd::Zero(9, 9);
  kkt.topLeftCorner(7, 7) = m;
  kkt.topRightCorner(7, 2) = -j.transpose();
  kkt.bottomLeftCorner(2, 7) = j;
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(9);
  rhs.head(7) = m * qda;
  const Eigen::VectorXd sol = kkt.partialPivLu().solve(rhs);
  if (!sol.allFinite()) throw std::invalid_argument("RabbitModel::impact: singular impact system");
  RabbitImpact r;
  const Eigen::VectorXd qda_plus = sol.head(7);
  r.impulse = sol.tail(2);
  r.q_plus = swap_matrix() * q_minus;
  r.qd_plus = swap_matrix() * qda_plus.tail(5);
  r.liftoff_velocity = qda_plus[1];
  const Eigen::Vector2d origin = Eigen::Vector2d::Zero();
  // The tree's momenta are counter-clockwise; Farrell's σ is clockwise (file comment).
  r.momentum_minus = -augmented_->angular_momentum(qa, qda, origin, ws);
  const Eigen::Vector2d p = augmented_->point_position(qa, multibody::kSwingShank, foot, ws);
  r.momentum_plus = -augmented_->angular_momentum(qa, qda_plus, p, ws);
  return r;
}

StandingTorques RabbitModel::standing_torques(const Vec5& q) const {
  check_finite(q, "standing_torques: q");
  const Eigen::VectorXd qv = q;
  const Eigen::VectorXd rhs = tree_->gravity(qv) + spring_force(qv);
  Eigen::Matrix<double, 5, 5> a = Eigen::Matrix<double, 5, 5>::Zero();
  a.topLeftCorner<4, 4>().setIdentity();
  a.col(4) = swing_ankle_jacobian(qv).row(1).transpose();
  Eigen::FullPivLU<Eigen::Matrix<double, 5, 5>> lu(a);
  if (!lu.isInvertible())
    throw std::invalid_argument("RabbitModel::standing_torques: singular double-support system at this q");
  const Vec5 x = lu.solve(rhs);
  StandingTorques s;
  s.torques = x.head<4>();
  s.swing_force = x[4];
  return s;
}

}  // namespace stride::models::rabbit
