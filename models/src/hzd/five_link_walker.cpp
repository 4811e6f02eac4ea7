#include "stride/models/hzd/five_link_walker.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <atomic>
#include <boost/math/tools/roots.hpp>
#include <cmath>
#include <cstdint>
#include <limits>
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

// Per-thread scratch shared by the flow and the guards (all walkers have the same sizes).
struct Scratch {
  control::IoWorkspace io;
  multibody::PlanarTreeWorkspace augmented;
  Eigen::VectorXd u = Eigen::VectorXd::Zero(4);
  Eigen::VectorXd qdd = Eigen::VectorXd::Zero(5);
  // The last stance force, by walker and state: both contact guards ask for it at the same x.
  std::uint64_t force_owner = 0;  // FiveLinkWalker::id_ (unique per walker, never reused)
  Eigen::VectorXd force_x = Eigen::VectorXd::Zero(10);
  Eigen::Vector2d force = Eigen::Vector2d::Zero();
};

// Tree scratch for guards that need only the biped's kinematics.
struct TreeScratch {
  multibody::PlanarTreeWorkspace tree;
};
TreeScratch& scratch_for(const FiveLinkBiped& biped) {
  thread_local TreeScratch s{biped.stance().make_workspace()};
  return s;
}

Scratch& scratch(const control::IoLinearizingController& c, const FiveLinkBiped& biped) {
  thread_local Scratch s{c.make_workspace(), biped.augmented().make_workspace()};
  return s;
}

std::uint64_t next_walker_id() {
  static std::atomic<std::uint64_t> counter{0};
  return ++counter;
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
    : biped_(std::move(biped)), gait_(std::move(gait)), options_(std::move(options)), id_(next_walker_id()) {
  if (!biped_) throw std::invalid_argument("FiveLinkWalker: biped is null");
  if (gait_.alpha.rows() != 4 || gait_.alpha.cols() < 4)
    throw std::invalid_argument("FiveLinkWalker: expected 4 x (M+1) Bezier coefficients with M >= 3, got " +
                                std::to_string(gait_.alpha.rows()) + " x " +
                                std::to_string(gait_.alpha.cols()));
  const control::OutputMap map = tree_output_map();
  Eigen::MatrixXd input_map = map.selection.transpose();
  controller_ = std::make_unique<control::IoLinearizingController>(
      biped_->stance(), map, input_map, control::BezierCurve(gait_.alpha), gait_.theta_plus,
      gait_.theta_minus, options_.gains);

  const FiveLinkWalker* self = this;  // the system lives no longer than the walker
  auto biped_ptr = biped_;
  hybrid::Mode stance;
  stance.name = kStanceMode;
  stance.dimension = 10;
  stance.flow.rhs = [self](double, hybrid::VecRef x, hybrid::VecOut dx) {
    Scratch& s = scratch(*self->controller_, *self->biped_);
    self->flow(x, dx, s.u);
  };

  hybrid::Guard impact = multibody::make_impact_guard(biped_, kStanceMode);
  // The touchdown counts only with the swing foot ahead of the hip: g = r2y + max(0, x_hip − x2).
  // Behind the hip the term keeps g positive, so a foot scuffing the ground mid-swing does not
  // end the step; that case is the failure guard "scuff" below. Both are continuous; on the gait
  // the foot lands well ahead of the hip, where the term and its gradient vanish.
  auto ahead_margin = [biped_ptr = biped_](hybrid::VecRef x) {
    TreeScratch& s = scratch_for(*biped_ptr);
    return biped_ptr->swing_foot(x.head(5), s.tree).x() - biped_ptr->hip(x.head(5), s.tree).x();
  };
  if (!options_.phase_guard) {
    impact.function = [biped_ptr = biped_, ahead_margin](double, hybrid::VecRef x) {
      check_state(x, "impact guard");
      TreeScratch& s = scratch_for(*biped_ptr);
      return biped_ptr->swing_foot(x.head(5), s.tree).y() + std::max(0.0, -ahead_margin(x));
    };
  }
  if (options_.phase_guard) {
    // Bauer2016 eq. (20): θ − θ⁻ crossing zero downward (θ decreases during the step).
    impact.name = kPhaseGuard;
    const Eigen::RowVectorXd row = controller_->output_map().phase_row;
    const double offset = controller_->output_map().phase_offset;
    const double theta_minus = gait_.theta_minus;
    impact.function = [row, offset, theta_minus](double, hybrid::VecRef x) {
      return row.dot(x.head(5)) + offset - theta_minus;
    };
    impact.gradient = [row](double, hybrid::VecRef, hybrid::VecOut g) {
      g.setZero();
      g.head(5) = row.transpose();
    };
    impact.direction =
        theta_minus < gait_.theta_plus ? hybrid::Crossing::kFalling : hybrid::Crossing::kRising;
  }
  stance.guards.push_back(std::move(impact));

  const double leg = biped_->params().thigh_length + biped_->params().shank_length;
  hybrid::Guard hip_low;
  hip_low.name = kHipLowGuard;
  hip_low.direction = hybrid::Crossing::kFalling;
  hip_low.terminal = true;
  hip_low.constraint = true;
  hip_low.function = [biped_ptr, self, leg](double, hybrid::VecRef x) {
    check_state(x, "hip_low guard");
    Scratch& s = scratch(*self->controller_, *biped_ptr);
    return biped_ptr->hip(x.head(5), s.io.tree).y() - self->options_.hip_min_fraction * leg;
  };
  stance.guards.push_back(std::move(hip_low));

  hybrid::Guard scuff;
  scuff.name = kScuffGuard;
  scuff.direction = hybrid::Crossing::kFalling;
  scuff.terminal = true;
  scuff.function = [biped_ptr = biped_, ahead_margin](double, hybrid::VecRef x) {
    check_state(x, "scuff guard");
    TreeScratch& s = scratch_for(*biped_ptr);
    return biped_ptr->swing_foot(x.head(5), s.tree).y() + std::max(0.0, ahead_margin(x));
  };
  stance.guards.push_back(std::move(scuff));

  if (options_.contact_guards) {
    hybrid::Guard unilateral;
    unilateral.name = kStanceUnilateralGuard;
    unilateral.direction = hybrid::Crossing::kFalling;
    unilateral.terminal = true;
    unilateral.constraint = true;
    unilateral.function = [self](double, hybrid::VecRef x) { return self->stance_force(x).y(); };
    stance.guards.push_back(std::move(unilateral));
    hybrid::Guard friction;
    friction.name = kStanceFrictionGuard;
    friction.direction = hybrid::Crossing::kFalling;
    friction.terminal = true;
    friction.constraint = true;
    friction.function = [self](double, hybrid::VecRef x) {
      const Eigen::Vector2d f = self->stance_force(x);
      return self->options_.limits.friction_coefficient * std::abs(f.y()) - std::abs(f.x());
    };
    stance.guards.push_back(std::move(friction));
  }
  if (options_.reverse_guard) {
    hybrid::Guard reverse;
    reverse.name = kReverseGuard;
    reverse.direction = hybrid::Crossing::kRising;
    reverse.terminal = true;
    reverse.constraint = true;
    reverse.function = [self](double, hybrid::VecRef x) { return self->angular_momentum(x); };
    stance.guards.push_back(std::move(reverse));
  }

  std::vector<hybrid::Mode> modes;
  modes.push_back(std::move(stance));
  system_ = std::make_shared<hybrid::HybridSystem>(std::move(modes));
}

void FiveLinkWalker::flow(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> dx,
                          Eigen::Ref<Eigen::VectorXd> u) const {
  check_state(x, "FiveLinkWalker::flow");
  if (dx.size() != 10) throw std::invalid_argument("FiveLinkWalker::flow: expected dx of size 10");
  Scratch& s = scratch(*controller_, *biped_);
  dx.head(5) = x.tail(5);
  controller_->evaluate(x.head(5), x.tail(5), s.io, u, s.qdd);
  dx.tail(5) = s.qdd;
}

void FiveLinkWalker::outputs(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> y,
                             Eigen::Ref<Eigen::VectorXd> ydot) const {
  check_state(x, "FiveLinkWalker::outputs");
  Scratch& s = scratch(*controller_, *biped_);
  controller_->outputs(x.head(5), x.tail(5), s.io);
  y = s.io.y;
  ydot = s.io.ydot;
}

double FiveLinkWalker::theta(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  check_state(x, "FiveLinkWalker::theta");
  return controller_->theta(x.head(5));
}

double FiveLinkWalker::angular_momentum(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  check_state(x, "FiveLinkWalker::angular_momentum");
  Scratch& s = scratch(*controller_, *biped_);
  return biped_->stance().angular_momentum(x.head(5), x.tail(5), Eigen::Vector2d::Zero(), s.io.tree);
}

Eigen::Vector2d FiveLinkWalker::stance_force(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  check_state(x, "FiveLinkWalker::stance_force");
  Scratch& s = scratch(*controller_, *biped_);
  if (s.force_owner == id_ && s.force_x == x) return s.force;
  controller_->evaluate(x.head(5), x.tail(5), s.io, s.u, s.qdd);
  s.force = biped_->stance_force(x.head(5), x.tail(5), s.qdd, s.augmented);
  s.force_owner = id_;
  s.force_x = x;
  return s.force;
}

Eigen::VectorXd FiveLinkWalker::surface_state(double theta, double l1) const {
  Eigen::VectorXd q(5), lambda(5);
  controller_->surface_point(theta, q, lambda);
  Scratch& s = scratch(*controller_, *biped_);
  Eigen::RowVectorXd row(5);
  biped_->stance().angular_momentum_row(q, Eigen::Vector2d::Zero(), s.io.tree, row);
  const double theta_dot = l1 / row.dot(lambda);
  Eigen::VectorXd x(10);
  x << q, lambda * theta_dot;
  return x;
}

double FiveLinkWalker::f_theta(double theta) const {
  Eigen::VectorXd q(5), lambda(5);
  controller_->surface_point(theta, q, lambda);
  Scratch& s = scratch(*controller_, *biped_);
  Eigen::RowVectorXd row(5);
  biped_->stance().angular_momentum_row(q, Eigen::Vector2d::Zero(), s.io.tree, row);
  return 1.0 / row.dot(lambda);
}

double FiveLinkWalker::f_l1(double theta) const {
  Eigen::VectorXd q(5), lambda(5);
  controller_->surface_point(theta, q, lambda);
  Scratch& s = scratch(*controller_, *biped_);
  const double g = -biped_->stance().gravity_vector().y();
  return -biped_->stance().total_mass() * g * biped_->stance().com_position(q, s.io.tree).x();
}

double FiveLinkWalker::delta0() const {
  const Eigen::VectorXd x = surface_state(gait_.theta_minus, -1.0);
  multibody::ImpactWorkspace ws = biped_->make_impact_workspace();
  multibody::ImpactResult r = FiveLinkBiped::make_impact_result();
  biped_->impact(x.head(5), x.tail(5), ws, r);
  Eigen::VectorXd plus(10);
  plus << r.q_plus, r.qd_plus;
  return angular_momentum(plus) / angular_momentum(x);
}

control::ZeroDynamicsPotential FiveLinkWalker::potential(const control::PotentialOptions& options) const {
  return control::zero_dynamics_potential([this](double th) { return f_l1(th); },
                                          [this](double th) { return f_theta(th); }, gait_.theta_plus,
                                          gait_.theta_minus, options);
}

std::optional<double> FiveLinkWalker::l1_along_step(double l1_minus, double v0) const {
  const double d = delta0() * l1_minus;
  const double radicand = d * d + 2.0 * v0;
  if (!(radicand >= 0.0)) return std::nullopt;
  return -std::sqrt(radicand);
}

std::optional<double> FiveLinkWalker::l1_min(double l1_star, const control::ZeroDynamicsPotential& potential,
                                             double l1_search_min, double tolerance) const {
  if (!(tolerance >= 0.0))
    throw std::invalid_argument("FiveLinkWalker::l1_min: expected tolerance >= 0, got " +
                                std::to_string(tolerance));
  const double d0 = delta0();
  const double mu = options_.limits.friction_coefficient;
  // Contact margin over the next step started from L1⁻ [N], Bauer2016 eqs. (64)-(65) with our
  // force sign: min over the samples of F1y and μ0 F1y − |F1x|, ≥ 0 exactly where contact holds.
  // The samples end where the step is not completed (the upper bound L1^max decides there). As in
  // the former bisection on the yes/no test, a NaN F1y (or −∞) is a violation and a NaN friction
  // term (μ0 = ∞ at F1y = 0, NaN F1x) does not count; the ±1 N of those degenerate cases and of no
  // sample at all keep the sign a bracketing solver needs.
  auto contact_margin = [&](double l1_minus) {
    const double start = d0 * l1_minus;
    double margin = std::numeric_limits<double>::infinity();
    for (Eigen::Index i = 0; i < potential.theta.size(); ++i) {
      const double radicand = start * start + 2.0 * potential.v0(i);
      if (!(radicand > 0.0)) break;
      const Eigen::VectorXd x = surface_state(potential.theta(i), -std::sqrt(radicand));
      const Eigen::Vector2d f = stance_force(x);
      const double friction = mu * f.y() - std::abs(f.x());
      const double m = std::isnan(friction) ? f.y() : std::min(f.y(), friction);
      if (std::isnan(m) || m == -std::numeric_limits<double>::infinity()) return -1.0;
      margin = std::min(margin, m);
    }
    return std::isfinite(margin) ? margin : 1.0;
  };
  const double margin_star = contact_margin(l1_star);
  if (!(margin_star >= 0.0)) return std::nullopt;
  const double margin_min = contact_margin(l1_search_min);
  if (margin_min >= 0.0) return l1_search_min;
  // TOMS 748 (Alefeld, Potra & Shi 1995, ACM TOMS 21:327; Boost.Math toms748_solve) on the margin
  // between the infeasible l1_search_min and the feasible l1_star, to a bracket no wider than
  // `tolerance` or 2⁻⁴⁹ of its smaller end; the answer is the bracket's feasible end. Every
  // iteration (≤ 4 evaluations) at least halves the bracket, so summarize_hzd's [5 L1*, L1*]
  // closes to 50 bits within 4·51 evaluations; at the limit the feasible end is still a bound.
  const bool ordered = l1_search_min < l1_star;
  auto tol = [tolerance, rel = boost::math::tools::eps_tolerance<double>(50)](double a, double b) mutable {
    return b - a <= tolerance || rel(a, b);
  };
  std::uintmax_t max_evaluations = 256;
  const auto [a, b] = boost::math::tools::toms748_solve(
      contact_margin, ordered ? l1_search_min : l1_star, ordered ? l1_star : l1_search_min,
      ordered ? margin_min : margin_star, ordered ? margin_star : margin_min, tol, max_evaluations);
  return ordered ? b : a;
}

double FiveLinkWalker::step_time(double l1_minus, const control::ZeroDynamicsPotential& potential) const {
  // Bauer2016 eq. (57): t = ∫ dθ/(f_θ L1), trapezoidal on the samples.
  double t = 0.0;
  double prev = 0.0;
  for (Eigen::Index i = 0; i < potential.theta.size(); ++i) {
    const auto l1 = l1_along_step(l1_minus, potential.v0(i));
    if (!l1) throw std::invalid_argument("FiveLinkWalker::step_time: the step is not completed");
    const double integrand = 1.0 / (f_theta(potential.theta(i)) * *l1);
    if (i > 0) t += 0.5 * (integrand + prev) * (potential.theta(i) - potential.theta(i - 1));
    prev = integrand;
  }
  return t;
}

double FiveLinkWalker::step_length() const {
  const Eigen::VectorXd x = surface_state(gait_.theta_minus, -1.0);
  Scratch& s = scratch(*controller_, *biped_);
  return biped_->swing_foot(x.head(5), s.io.tree).x();
}

HzdSummary summarize_hzd(const FiveLinkWalker& walker, const control::PotentialOptions& options) {
  HzdSummary out;
  const control::ZeroDynamicsPotential v0 = walker.potential(options);
  out.closed_form = control::analyze_hzd_closed_form(walker.delta0(), v0);
  out.step_length = walker.step_length();
  if (out.closed_form.feasible) {
    const double l1_star = *out.closed_form.l1_star;
    out.step_time = walker.step_time(l1_star, v0);
    out.speed = out.step_length / out.step_time;
    out.l1_min = walker.l1_min(l1_star, v0, 5.0 * l1_star);
    if (out.l1_min)
      out.basin_rel = control::hzd_basin_relative_size(out.closed_form.l1_max, *out.l1_min, l1_star);
  }
  return out;
}

std::vector<std::string> walker_failure_guards() {
  return {kHipLowGuard, kScuffGuard, kStanceUnilateralGuard, kStanceFrictionGuard, kReverseGuard};
}

}  // namespace stride::models::hzd
