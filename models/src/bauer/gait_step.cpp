#include "gait_step.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <unsupported/Eigen/AutoDiff>

#include "gait_sample.hpp"

namespace stride::models::bauer::detail {

using hybrid::Dual;
using multibody::FiveLinkBiped;

namespace {

// The sample physics runs in forward AD on its 13 inputs with a FIXED-size gradient (no heap per
// operation; 2.5× faster than hybrid::Dual here). Eigen's AutoDiffScalar is safe with a fixed size:
// every scalar, constants included, carries a zeroed 13-vector (the size-0 defect that made
// Stride write hybrid::Dual concerns dynamic sizes only, dual.hpp). The gait tests check these
// derivatives against central differences, and this scalar against hybrid::Dual
// (BauerGaitSample.FixedSizeAdMatchesDual).
using SampleAd = Eigen::AutoDiffScalar<Eigen::Matrix<double, kSampleInputs, 1>>;

double binomial(int n, int k) {
  double c = 1.0;
  for (int i = 1; i <= k; ++i) c = c * (n - k + i) / i;
  return c;
}

double bernstein(int m, int j, double s) {
  if (j < 0 || j > m || m < 0) return 0.0;
  return binomial(m, j) * std::pow(s, j) * std::pow(1.0 - s, m - j);
}

using hybrid::value_of;

template <class S>
S lift(double value, const Eigen::VectorXd& derivatives) {
  if constexpr (std::is_same_v<S, Dual>) {
    return Dual(value, derivatives);
  } else {
    return S(value, derivatives);
  }
}

// Derivative vector of size p (an empty Dual gradient is zero).
template <class S>
Eigen::VectorXd gradient_of(const S& x, int p) {
  if constexpr (std::is_same_v<S, Dual>) {
    return x.derivatives().size() == 0 ? Eigen::VectorXd::Zero(p) : x.derivatives();
  } else {
    return x.derivatives();
  }
}

// Constants of the sums over samples.
struct Constants {
  int n = 0;
  double mass = 0, weight = 0, friction = 0, margin2 = 0, max_delta2 = 0, min_span = 0;
  double v_scale = 0, f_scale = 0, target_speed = 0, clutch_rest = 0, normal_margin = 0, liftoff_margin = 0,
         clearance_margin = 0, knee_margin = 0;
  const CouplingSet* couplings = nullptr;
  const ActuatorModel* actuator = nullptr;
};

template <class S>
struct StepInputs {
  std::vector<SampleArray<S>> phys;
  std::vector<Eigen::Matrix<S, 5, 1>> q, lambda;  // q_B and dq_B/dθ per sample
  S theta_plus, theta_minus;
};

template <class S>
struct StepResult {
  std::vector<S> ineq, eq, time, l1, theta_dot;
  Eigen::Matrix<S, 4, Eigen::Dynamic> u, qd;
  std::vector<S> f1x, f1y;
  S delta0, v0_minus, l1_star, step_length, step_time, speed, liftoff, kin_plus, kin_minus, imp_x, imp_y;
  double v0_min = 0;
  bool cycle_exists = false;
  SpecificEnergies<S> energies;
};

// The sums over samples of gait_problem.hpp ("Method"), in any scalar.
template <class S>
void assemble(const StepInputs<S>& in, const Constants& c, const GaitConstraintLayout& l, StepResult<S>& r) {
  using std::sqrt;
  const int n = c.n;
  const S dth = (in.theta_minus - in.theta_plus) / static_cast<double>(n - 1);
  // V0 by the composite trapezoid, Bauer2016 eq. (56).
  std::vector<S> v0(n);
  v0[0] = S(0.0);
  S g_prev = in.phys[0][kFL1] / in.phys[0][kFTheta];
  r.v0_min = 0.0;
  for (int i = 1; i < n; ++i) {
    const S g = in.phys[i][kFL1] / in.phys[i][kFTheta];
    v0[i] = v0[i - 1] + 0.5 * (g_prev + g) * dth;
    g_prev = g;
    r.v0_min = std::min(r.v0_min, value_of(v0[i]));
  }
  const SampleArray<S>& fin = in.phys[n - 1];
  const SampleArray<S>& start = in.phys[0];
  // δ0 from L2 conserved, eq. (19): L1⁺ = L1⁻ − r2x m ẏ_com⁻ with ẏ_com⁻ = (J_com,y λ) f_θ L1⁻.
  r.delta0 = 1.0 - c.mass * fin[kSwingX] * fin[kComVy] * fin[kFTheta];
  const S d2 = r.delta0 * r.delta0;
  r.v0_minus = v0[n - 1];
  // Floors (infeasible iterates only; the constraints below see the unfloored values).
  const S one_minus = value_of(1.0 - d2) > 1e-6 ? S(1.0 - d2) : S(1e-6);
  const S v0m = value_of(r.v0_minus) > 1e-9 * c.v_scale ? r.v0_minus : S(1e-9 * c.v_scale);
  const S l1s2 = 2.0 * v0m / one_minus;  // eq. (60)
  r.l1_star = -sqrt(l1s2);
  r.cycle_exists = value_of(d2) < 1.0 && value_of(r.v0_minus) > 0.0;
  std::vector<S> ratio(n);
  r.l1.resize(n);
  r.theta_dot.resize(n);
  for (int i = 0; i < n; ++i) {
    ratio[i] = d2 + 2.0 * v0[i] / l1s2;  // L1(θ_i)²/L1⁻*², eq. (55)
    if (!(value_of(ratio[i]) > 0.0)) r.cycle_exists = false;
    const S rr = value_of(ratio[i]) > 1e-4 ? ratio[i] : S(1e-4);
    r.l1[i] = -sqrt(l1s2 * rr);
    // Floor f_θ at the phase_rate bound (infeasible iterates only): θ̇ keeps its sign, time increases.
    const S& ft = in.phys[i][kFTheta];
    r.theta_dot[i] = (value_of(ft) * c.f_scale > 1e-3 ? ft : S(1e-3 / c.f_scale)) * r.l1[i];
  }
  // Time, eq. (57) by the trapezoid.
  r.time.resize(n);
  r.time[0] = S(0.0);
  for (int i = 1; i < n; ++i)
    r.time[i] = r.time[i - 1] + 0.5 * (1.0 / r.theta_dot[i - 1] + 1.0 / r.theta_dot[i]) * dth;
  // Torques (eq. (5) with the passive forces), joint velocities, forces.
  r.u.resize(4, n);
  r.qd.resize(4, n);
  r.f1x.resize(n);
  r.f1y.resize(n);
  for (int i = 0; i < n; ++i) {
    const S w = r.theta_dot[i] * r.theta_dot[i];
    Eigen::Matrix<S, 5, 1> qdb;
    for (int k = 0; k < 5; ++k) qdb(k) = in.lambda[i](k) * r.theta_dot[i];
    const Eigen::Matrix<S, 5, 1> tau = c.couplings->empty()
                                           ? Eigen::Matrix<S, 5, 1>::Zero().eval()
                                           : c.couplings->torque<S>(in.q[i], qdb, c.clutch_rest);
    for (int k = 0; k < 4; ++k) {
      r.u(k, i) = in.phys[i][kU0 + k] + in.phys[i][kU2 + k] * w - tau(k);
      r.qd(k, i) = qdb(k);
    }
    r.f1x[i] = in.phys[i][kF0] + in.phys[i][kF2] * w;
    r.f1y[i] = in.phys[i][kF0 + 1] + in.phys[i][kF2 + 1] * w;
  }
  const S& td_plus = r.theta_dot[0];
  const S& td_minus = r.theta_dot[n - 1];
  r.kin_plus = start[kKinetic] * td_plus * td_plus;
  r.kin_minus = fin[kKinetic] * td_minus * td_minus;
  // F̂2 = m (v_com⁺ − v_com⁻): only foot 2 takes an impulse (F1 = 0, Sec. 2.1.2).
  r.imp_x = c.mass * (start[kComVx] * td_plus - fin[kComVx] * td_minus);
  r.imp_y = c.mass * (start[kComVy] * td_plus - fin[kComVy] * td_minus);
  r.liftoff = start[kSwingVy] * td_plus;
  r.step_length = fin[kSwingX];
  r.step_time = r.time[n - 1];
  r.speed = r.step_length / r.step_time;
  // A step of at least 1 cm in the energies' denominator (infeasible iterates only: the speed
  // equality puts r2x = v̄ T > 0 at every feasible point).
  const S step_for_energy = value_of(r.step_length) > 0.01 ? r.step_length : S(0.01);
  r.energies = specific_energies<S>(r.time, r.u, r.qd, r.kin_plus, r.kin_minus, step_for_energy, c.weight,
                                    *c.actuator);

  // Constraints (layout in gait_problem.hpp).
  r.ineq.assign(static_cast<std::size_t>(l.num_inequality), S(0.0));
  const double mg = c.weight;
  for (int i = 0; i < n; ++i) {
    r.ineq[l.unilateral + i] = c.normal_margin - r.f1y[i] / mg;
    r.ineq[l.friction + 2 * i] = (r.f1x[i] - c.friction * r.f1y[i]) / mg;
    r.ineq[l.friction + 2 * i + 1] = (-r.f1x[i] - c.friction * r.f1y[i]) / mg;
    r.ineq[l.knees + 2 * i] = in.q[i](2) + c.knee_margin;
    r.ineq[l.knees + 2 * i + 1] = in.q[i](3) + c.knee_margin;
    r.ineq[l.momentum + i] = c.margin2 - ratio[i];
    r.ineq[l.phase_rate + i] = 1e-3 - in.phys[i][kFTheta] * c.f_scale;
  }
  for (int i = 1; i + 1 < n; ++i) {
    const double s = static_cast<double>(i) / (n - 1);
    r.ineq[l.clearance + i - 1] = c.clearance_margin * 4.0 * s * (1.0 - s) - in.phys[i][kSwingY];
  }
  const double imp_scale = mg;  // N s per (m g · 1 s)
  r.ineq[l.impulse] = -r.imp_y / imp_scale;
  r.ineq[l.impulse + 1] = (r.imp_x - c.friction * r.imp_y) / imp_scale;
  r.ineq[l.impulse + 2] = (-r.imp_x - c.friction * r.imp_y) / imp_scale;
  r.ineq[l.liftoff] = c.liftoff_margin - r.liftoff;
  r.ineq[l.impact_factor] = d2 - c.max_delta2;
  r.ineq[l.impact_factor + 1] = -r.delta0;
  r.ineq[l.potential] = 1e-6 - r.v0_minus / c.v_scale;
  r.ineq[l.phase_span] = c.min_span - (in.theta_plus - in.theta_minus);
  r.eq = {c.target_speed - r.speed, fin[kSwingY]};
}

}  // namespace

StepEvaluator::StepEvaluator(GaitProblemSpec spec, GaitConstraintLayout layout)
    : spec_(std::move(spec)), layout_(std::move(layout)) {
  m_ = spec_.degree;
  n_ = spec_.n_theta;
  np_ = 4 * (m_ - 1) + 1;
  s_.resize(n_);
  w0_.resize(m_ + 1, n_);
  w1_.resize(m_ + 1, n_);
  w2_.resize(m_ + 1, n_);
  for (int i = 0; i < n_; ++i) {
    const double s = static_cast<double>(i) / (n_ - 1);
    s_(i) = s;
    for (int j = 0; j <= m_; ++j) {
      w0_(j, i) = bernstein(m_, j, s);
      w1_(j, i) = m_ * (bernstein(m_ - 1, j - 1, s) - bernstein(m_ - 1, j, s));
      w2_(j, i) = m_ * (m_ - 1) *
                  (bernstein(m_ - 2, j - 2, s) - 2.0 * bernstein(m_ - 2, j - 1, s) + bernstein(m_ - 2, j, s));
    }
  }
  t_ = FiveLinkBiped::bauer_to_tree_matrix();
  t_inv_ = t_.inverse();
  o_ = FiveLinkBiped::bauer_to_tree_offset();
  h_.setZero();
  h_.topLeftCorner<4, 4>().setIdentity();
  h_.row(4) = FiveLinkBiped::bauer_theta_row();
  h_inv_ = h_.inverse();
  g_ = h_ * hzd::bauer_relabel_matrix() * h_inv_;
}

void StepEvaluator::check(const Eigen::VectorXd& p) const {
  if (p.size() != np_)
    throw std::invalid_argument("gait problem: expected " + std::to_string(np_) + " parameters, got " +
                                std::to_string(p.size()));
  if (!p.allFinite()) throw std::invalid_argument("gait problem: non-finite parameters");
}

Coefficients StepEvaluator::coefficients(const Eigen::VectorXd& p) const {
  check(p);
  const int last = np_ - 1;
  Coefficients c;
  c.theta_minus_d = Dual(p(last), np_, last);
  Eigen::Matrix<Dual, 5, 1> y, ym1;
  for (int r = 0; r < 4; ++r) {
    y(r) = Dual(p(4 * (m_ - 2) + r), np_, 4 * (m_ - 2) + r);
    ym1(r) = Dual(p(4 * (m_ - 3) + r), np_, 4 * (m_ - 3) + r);
  }
  y(4) = c.theta_minus_d;
  // Eq. (41): [α_0; θ⁺] = H Δ_q H⁻¹ [α_M; θ⁻]; q⁻ = H⁻¹ [α_M; θ⁻] (eq. (40)).
  Eigen::Matrix<Dual, 5, 1> yplus, qminus, lminus, dh;
  for (int r = 0; r < 5; ++r) {
    yplus(r) = Dual(0.0);
    qminus(r) = Dual(0.0);
    for (int k = 0; k < 5; ++k) {
      yplus(r) += g_(r, k) * y(k);
      qminus(r) += h_inv_(r, k) * y(k);
    }
  }
  c.theta_plus_d = yplus(4);
  const Dual span = c.theta_minus_d - c.theta_plus_d;
  if (!(std::abs(span.value()) > 0.0)) throw std::invalid_argument("gait problem: θ⁺ = θ⁻");
  for (int r = 0; r < 4; ++r) dh(r) = static_cast<double>(m_) * (y(r) - ym1(r)) / span;
  dh(4) = Dual(1.0);
  for (int r = 0; r < 5; ++r) {
    lminus(r) = Dual(0.0);
    for (int k = 0; k < 5; ++k) lminus(r) += h_inv_(r, k) * dh(k);
  }
  // v⁺ = Δ_q̇(q⁻) λ⁻ through the plastic impact and its exact Jacobian (tree coordinates).
  const FiveLinkBiped& biped = *spec_.biped;
  Eigen::Matrix<double, 5, 1> qv, lv;
  for (int r = 0; r < 5; ++r) {
    qv(r) = qminus(r).value();
    lv(r) = lminus(r).value();
  }
  auto ws = biped.plastic_impact().make_workspace();
  auto res = FiveLinkBiped::make_impact_result();
  Eigen::MatrixXd jac(10, 10);
  const Eigen::Matrix<double, 5, 1> q_tree = t_ * qv + o_;
  const Eigen::Matrix<double, 5, 1> qd_tree = t_ * lv;
  biped.impact_jacobian(q_tree, qd_tree, ws, res, jac);
  const Eigen::Matrix<double, 5, 1> v_val = t_inv_ * res.qd_plus;
  Eigen::Matrix<double, 5, 10> jv;
  jv.leftCols<5>() = t_inv_ * jac.block(5, 0, 5, 5) * t_;
  jv.rightCols<5>() = t_inv_ * jac.block(5, 5, 5, 5) * t_;
  Eigen::MatrixXd x(np_, 10);
  for (int k = 0; k < 5; ++k) {
    x.col(k) = gradient_of(qminus(k), np_);
    x.col(5 + k) = gradient_of(lminus(k), np_);
  }
  Eigen::Matrix<Dual, 5, 1> vplus, dy;
  for (int k = 0; k < 5; ++k) vplus(k) = Dual(v_val(k), x * jv.row(k).transpose());
  for (int r = 0; r < 5; ++r) {
    dy(r) = Dual(0.0);
    for (int k = 0; k < 5; ++k) dy(r) += h_(r, k) * vplus(k);
  }
  if (!(std::abs(dy(4).value()) > 0.0))
    throw std::invalid_argument("gait problem: the post-impact phase velocity is zero");
  // Eq. (42) (corrected form, impact_invariance.hpp).
  c.alpha0.resize(4);
  c.alpha1.resize(4);
  for (int r = 0; r < 4; ++r) {
    c.alpha0[r] = yplus(r);
    c.alpha1[r] = yplus(r) + (span / static_cast<double>(m_)) * dy(r) / dy(4);
  }
  c.alpha.resize(4, m_ + 1);
  for (int r = 0; r < 4; ++r) {
    c.alpha(r, 0) = c.alpha0[r].value();
    c.alpha(r, 1) = c.alpha1[r].value();
  }
  for (int j = 2; j <= m_; ++j) c.alpha.col(j) = p.segment(4 * (j - 2), 4);
  c.theta_plus = c.theta_plus_d.value();
  c.theta_minus = p(last);
  return c;
}

namespace {

Constants constants(const GaitProblemSpec& s, double clutch_rest) {
  const auto& bp = s.biped->params();
  Constants c;
  c.n = s.n_theta;
  c.mass = bp.trunk_mass + 2.0 * (bp.thigh_mass + bp.shank_mass);
  c.weight = c.mass * bp.gravity;
  c.friction = s.friction - s.friction_margin;  // μ' of the constraints
  c.normal_margin = s.normal_force_margin;
  c.liftoff_margin = s.liftoff_margin;
  c.clearance_margin = s.clearance_margin;
  c.knee_margin = s.knee_margin;
  c.margin2 = s.momentum_margin * s.momentum_margin;
  c.max_delta2 = s.max_impact_factor;
  c.min_span = s.min_phase_span;
  const double leg = bp.thigh_length + bp.shank_length;
  c.v_scale = c.mass * c.mass * bp.gravity * leg;
  c.f_scale = c.mass * leg * leg;
  c.target_speed = s.target_speed;
  c.clutch_rest = clutch_rest;
  c.couplings = &s.couplings;
  c.actuator = &s.actuator;
  return c;
}

// z values of sample i and q_B, λ from them.
void sample_values(const Eigen::MatrixXd& alpha, const Eigen::MatrixXd& w0, const Eigen::MatrixXd& w1,
                   const Eigen::MatrixXd& w2, double theta_plus, double span, double s, int i,
                   std::array<double, kSampleInputs>& z) {
  const Eigen::Vector4d h = alpha * w0.col(i), hs = alpha * w1.col(i), hss = alpha * w2.col(i);
  for (int r = 0; r < 4; ++r) {
    z[r] = h(r);
    z[5 + r] = hs(r) / span;
    z[9 + r] = hss(r) / (span * span);
  }
  z[4] = theta_plus + span * s;
}

template <class S>
void q_and_lambda(const std::array<S, kSampleInputs>& z, Eigen::Matrix<S, 5, 1>& q,
                  Eigen::Matrix<S, 5, 1>& l) {
  for (int r = 0; r < 4; ++r) {
    q(r) = z[r];
    l(r) = z[5 + r];
  }
  q(4) = z[4] - z[0] - 0.5 * z[2];
  l(4) = 1.0 - z[5] - 0.5 * z[7];
}

}  // namespace

void StepEvaluator::values(const Eigen::VectorXd& p, GaitValues& v) const {
  const Coefficients co = coefficients(p);
  const double span = co.theta_minus - co.theta_plus;
  StepInputs<double> in;
  in.phys.resize(n_);
  in.q.resize(n_);
  in.lambda.resize(n_);
  in.theta_plus = co.theta_plus;
  in.theta_minus = co.theta_minus;
  const auto& bp = spec_.biped->params();
  const multibody::PlanarTree& aug = spec_.biped->augmented();
  v.theta.resize(n_);
  v.q.resize(5, n_);
  for (int i = 0; i < n_; ++i) {
    std::array<double, kSampleInputs> z;
    sample_values(co.alpha, w0_, w1_, w2_, co.theta_plus, span, s_(i), i, z);
    in.phys[i] = sample_physics<double>(aug, t_, o_, bp.shank_length, z);
    q_and_lambda(z, in.q[i], in.lambda[i]);
    v.theta(i) = z[4];
    v.q.col(i) = in.q[i];
  }
  StepResult<double> r;
  assemble(in, constants(spec_, co.alpha(2, 0)), layout_, r);
  v.gait.alpha = co.alpha;
  v.gait.theta_plus = co.theta_plus;
  v.gait.theta_minus = co.theta_minus;
  v.delta0 = r.delta0;
  v.v0_minus = r.v0_minus;
  v.v0_min = r.v0_min;
  v.l1_star = r.l1_star;
  v.cycle_exists = r.cycle_exists;
  v.step_length = r.step_length;
  v.step_time = r.step_time;
  v.speed = r.speed;
  v.time = Eigen::Map<const Eigen::VectorXd>(r.time.data(), n_);
  v.l1 = Eigen::Map<const Eigen::VectorXd>(r.l1.data(), n_);
  v.theta_dot = Eigen::Map<const Eigen::VectorXd>(r.theta_dot.data(), n_);
  v.qd = r.qd;
  v.u = r.u;
  v.stance_force.resize(2, n_);
  v.swing_foot.resize(2, n_);
  for (int i = 0; i < n_; ++i) {
    v.stance_force.col(i) << r.f1x[i], r.f1y[i];
    v.swing_foot.col(i) << in.phys[i][kSwingX], in.phys[i][kSwingY];
  }
  v.impulse << r.imp_x, r.imp_y;
  v.liftoff_velocity = r.liftoff;
  v.kinetic_plus = r.kin_plus;
  v.kinetic_minus = r.kin_minus;
  v.energies = r.energies;
  v.inequality = Eigen::Map<const Eigen::VectorXd>(r.ineq.data(), static_cast<Eigen::Index>(r.ineq.size()));
  v.equality = Eigen::Map<const Eigen::VectorXd>(r.eq.data(), static_cast<Eigen::Index>(r.eq.size()));
}

void StepEvaluator::objective_and_constraints(const Eigen::VectorXd& p, GaitProblemOutput& out) const {
  GaitValues v;
  values(p, v);
  out.objective = v.energies.c_t;
  out.inequality = v.inequality;
  out.equality = v.equality;
}

template <class S2>
void StepEvaluator::derivatives_in(const Eigen::VectorXd& p, GaitProblemOutput& out) const {
  const Coefficients co = coefficients(p);
  const int np = np_;
  const int last = np - 1;
  const double span = co.theta_minus - co.theta_plus;
  const Eigen::VectorXd d_tp = gradient_of(co.theta_plus_d, np);
  Eigen::VectorXd d_span = -d_tp;
  d_span(last) += 1.0;
  // ∂α_j[r]/∂p as columns: j ≥ 2 unit vectors, j = 0, 1 from the impact invariance.
  Eigen::MatrixXd d_a0(np, 4), d_a1(np, 4);
  for (int r = 0; r < 4; ++r) {
    d_a0.col(r) = gradient_of(co.alpha0[r], np);
    d_a1.col(r) = gradient_of(co.alpha1[r], np);
  }
  StepInputs<S2> in;
  in.phys.resize(n_);
  in.q.resize(n_);
  in.lambda.resize(n_);
  in.theta_plus = lift<S2>(co.theta_plus, d_tp);
  in.theta_minus = lift<S2>(co.theta_minus, gradient_of(co.theta_minus_d, np));
  const auto& bp = spec_.biped->params();
  const multibody::PlanarTree& aug = spec_.biped->augmented();
  Eigen::MatrixXd zjac(np, kSampleInputs), ojac(kSampleInputs, kSampleOutputs);
  for (int i = 0; i < n_; ++i) {
    std::array<double, kSampleInputs> z;
    sample_values(co.alpha, w0_, w1_, w2_, co.theta_plus, span, s_(i), i, z);
    // ∂z/∂p in closed form (Bernstein basis, file comment of gait_problem.hpp).
    zjac.setZero();
    for (int r = 0; r < 4; ++r) {
      const double hs = z[5 + r] * span, hss = z[9 + r] * span * span;
      Eigen::VectorXd dh = w0_(0, i) * d_a0.col(r) + w0_(1, i) * d_a1.col(r);
      Eigen::VectorXd dhs = w1_(0, i) * d_a0.col(r) + w1_(1, i) * d_a1.col(r);
      Eigen::VectorXd dhss = w2_(0, i) * d_a0.col(r) + w2_(1, i) * d_a1.col(r);
      for (int j = 2; j <= m_; ++j) {
        const int k = 4 * (j - 2) + r;
        dh(k) += w0_(j, i);
        dhs(k) += w1_(j, i);
        dhss(k) += w2_(j, i);
      }
      zjac.col(r) = dh;
      zjac.col(5 + r) = dhs / span - (hs / (span * span)) * d_span;
      zjac.col(9 + r) = dhss / (span * span) - (2.0 * hss / (span * span * span)) * d_span;
    }
    zjac.col(4) = d_tp + s_(i) * d_span;
    // The sample physics in AD on its 13 inputs, then the chain rule to p.
    std::array<SampleAd, kSampleInputs> zl;
    std::array<S2, kSampleInputs> zp;
    for (int k = 0; k < kSampleInputs; ++k) {
      zl[k] = SampleAd(z[k], kSampleInputs, k);
      zp[k] = lift<S2>(z[k], zjac.col(k));
    }
    const SampleArray<SampleAd> local = sample_physics<SampleAd>(aug, t_, o_, bp.shank_length, zl);
    for (int k = 0; k < kSampleOutputs; ++k) ojac.col(k) = local[k].derivatives();
    const Eigen::MatrixXd chained = zjac * ojac;
    for (int k = 0; k < kSampleOutputs; ++k) in.phys[i][k] = lift<S2>(local[k].value(), chained.col(k));
    q_and_lambda(zp, in.q[i], in.lambda[i]);
  }
  StepResult<S2> r;
  assemble(in, constants(spec_, co.alpha(2, 0)), layout_, r);
  out.objective = r.energies.c_t.value();
  out.gradient = gradient_of(r.energies.c_t, np);
  const int mi = static_cast<int>(r.ineq.size()), me = static_cast<int>(r.eq.size());
  out.inequality.resize(mi);
  out.inequality_jacobian.resize(mi, np);
  for (int k = 0; k < mi; ++k) {
    out.inequality(k) = r.ineq[k].value();
    out.inequality_jacobian.row(k) = gradient_of(r.ineq[k], np).transpose();
  }
  out.equality.resize(me);
  out.equality_jacobian.resize(me, np);
  for (int k = 0; k < me; ++k) {
    out.equality(k) = r.eq[k].value();
    out.equality_jacobian.row(k) = gradient_of(r.eq[k], np).transpose();
  }
}

void StepEvaluator::with_derivatives(const Eigen::VectorXd& p, GaitProblemOutput& out) const {
  derivatives_in<Dual>(p, out);
}

}  // namespace stride::models::bauer::detail
