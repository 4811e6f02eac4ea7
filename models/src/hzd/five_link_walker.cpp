#include "stride/models/hzd/five_link_walker.hpp"

#include <Eigen/LU>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace stride::models::hzd {

using multibody::FiveLinkBiped;

namespace {

using Mat5 = Eigen::Matrix<double, 5, 5>;
using Vec5 = Eigen::Matrix<double, 5, 1>;

// H = [I 0; c_θ] in Bauer2016 coordinates (eq. (40)).
Mat5 bauer_h_matrix() {
  Mat5 h = Mat5::Zero();
  h.topLeftCorner<4, 4>().setIdentity();
  h.row(4) = FiveLinkBiped::bauer_theta_row();
  return h;
}

// The controller's output map in tree coordinates (file comment of the header).
control::OutputMap tree_output_map() {
  const Mat5 t_inv = FiveLinkBiped::bauer_to_tree_matrix().inverse();
  const Vec5 o = FiveLinkBiped::bauer_to_tree_offset();
  control::OutputMap map;
  map.selection = t_inv.topRows<4>();
  map.offset = -(t_inv.topRows<4>() * o);
  map.phase_row = FiveLinkBiped::bauer_theta_row() * t_inv;
  map.phase_offset = -(FiveLinkBiped::bauer_theta_row() * t_inv * o)(0);
  return map;
}

void check_state(const Eigen::Ref<const Eigen::VectorXd>& x, const char* who) {
  if (x.size() != 10)
    throw std::invalid_argument(std::string(who) + ": expected a state of size 10, got " +
                                std::to_string(x.size()));
}

}  // namespace

Eigen::Matrix<double, 5, 5> bauer_relabel_matrix() {
  const Mat5 t = FiveLinkBiped::bauer_to_tree_matrix();
  return t.inverse() * FiveLinkBiped::relabel_matrix() * t;
}

Eigen::Matrix<double, 5, 5> bauer_velocity_impact_map(const FiveLinkBiped& biped,
                                                      const Eigen::Ref<const Eigen::VectorXd>& q_bauer) {
  if (q_bauer.size() != 5)
    throw std::invalid_argument("bauer_velocity_impact_map: expected 5 coordinates, got " +
                                std::to_string(q_bauer.size()));
  const Mat5 t = FiveLinkBiped::bauer_to_tree_matrix();
  const Mat5 t_inv = t.inverse();
  const Vec5 q = FiveLinkBiped::tree_from_bauer(q_bauer);
  multibody::ImpactWorkspace ws = biped.make_impact_workspace();
  multibody::ImpactResult r = FiveLinkBiped::make_impact_result();
  Mat5 map;
  for (int j = 0; j < 5; ++j) {
    // q̇_tree = T q̇_B; the impact map is linear in q̇⁻.
    const Vec5 qd = t.col(j);
    biped.impact(q, qd, ws, r);
    map.col(j) = t_inv * r.qd_plus;
  }
  return map;
}

HzdGait make_impact_invariant_gait(const FiveLinkBiped& biped, const Eigen::MatrixXd& alpha_free,
                                   double theta_minus) {
  if (alpha_free.rows() != 4)
    throw std::invalid_argument("make_impact_invariant_gait: expected 4 rows of free coefficients, got " +
                                std::to_string(alpha_free.rows()));
  const Mat5 h = bauer_h_matrix();
  const Mat5 delta_q = bauer_relabel_matrix();
  control::VelocityImpactMap delta_qdot = [&biped](const Eigen::VectorXd& q_minus) -> Eigen::MatrixXd {
    return bauer_velocity_impact_map(biped, q_minus);
  };
  control::ImpactInvariantStart start;
  HzdGait gait;
  gait.alpha =
      control::impact_invariant_coefficients(h, delta_q, delta_qdot, alpha_free, theta_minus, &start);
  gait.theta_plus = start.theta_plus;
  gait.theta_minus = theta_minus;
  return gait;
}

FiveLinkWalker::FiveLinkWalker(std::shared_ptr<const FiveLinkBiped> biped, HzdGait gait,
                               WalkerOptions options)
    : biped_(std::move(biped)), gait_(std::move(gait)), options_(std::move(options)) {
  if (!biped_) throw std::invalid_argument("FiveLinkWalker: biped is null");
  if (gait_.alpha.rows() != 4 || gait_.alpha.cols() < 4)
    throw std::invalid_argument("FiveLinkWalker: expected 4 x (M+1) Bezier coefficients with M >= 3, got " +
                                std::to_string(gait_.alpha.rows()) + " x " +
                                std::to_string(gait_.alpha.cols()));
  // The generic walker in tree coordinates: the stance tree (shared with the biped), its impact,
  // Bézier outputs in Bauer2016 coordinates mapped to the tree (file comment of the header) and
  // the PD law of eq. (47); the torques do work on the Bauer joint angles (B = Sᵀ).
  const control::OutputMap map = tree_output_map();
  PlanarWalkerSpec spec;
  spec.stance = std::shared_ptr<const multibody::PlanarTree>(biped_, &biped_->stance());
  spec.impact = biped_->plastic_impact_ptr();
  spec.input_map = map.selection.transpose();
  spec.output = std::make_shared<const control::BezierPhaseOutput>(
      map.selection, map.offset, map.phase_row, map.phase_offset, control::BezierCurve(gait_.alpha),
      gait_.theta_plus, gait_.theta_minus);
  spec.law = std::make_shared<const control::PdLaw>(options_.gains.kp, options_.gains.kd);
  spec.passive = options_.passive;  // tree coordinates: the spec's θ are the tree's q here
  spec.hip = {multibody::kStanceThigh, Eigen::Vector2d(biped_->params().thigh_length, 0.0)};
  spec.hip_min_height =
      options_.hip_min_fraction * (biped_->params().thigh_length + biped_->params().shank_length);
  spec.phase_guard = options_.phase_guard;
  spec.contact_guards = options_.contact_guards;
  spec.reverse_guard = options_.reverse_guard;
  spec.friction_coefficient = options_.limits.friction_coefficient;
  walker_ = std::make_unique<PlanarWalker>(std::move(spec));
}

void FiveLinkWalker::flow(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> dx,
                          Eigen::Ref<Eigen::VectorXd> u) const {
  check_state(x, "FiveLinkWalker::flow");
  walker_->flow(x, dx, u);
}

void FiveLinkWalker::outputs(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> y,
                             Eigen::Ref<Eigen::VectorXd> ydot) const {
  check_state(x, "FiveLinkWalker::outputs");
  walker_->outputs(x, y, ydot);
}

double FiveLinkWalker::theta(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  check_state(x, "FiveLinkWalker::theta");
  return walker_->theta(x);
}

double FiveLinkWalker::angular_momentum(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  check_state(x, "FiveLinkWalker::angular_momentum");
  return walker_->angular_momentum(x);
}

Eigen::Vector2d FiveLinkWalker::stance_force(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  check_state(x, "FiveLinkWalker::stance_force");
  return walker_->stance_force(x);
}

HzdSummary summarize_hzd(const FiveLinkWalker& walker, const control::PotentialOptions& options) {
  return summarize_hzd(walker.generic(), options);
}

std::vector<std::string> walker_failure_guards() {
  return {kHipLowGuard, kScuffGuard, kStanceUnilateralGuard, kStanceFrictionGuard, kReverseGuard};
}

}  // namespace stride::models::hzd
