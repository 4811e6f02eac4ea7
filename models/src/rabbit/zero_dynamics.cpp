#include "stride/models/rabbit/zero_dynamics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace stride::models::rabbit {

using hybrid::value_of;

void GaitOptions::validate() const {
  if (n_samples < 5)
    throw std::invalid_argument("GaitOptions: n_samples: expected >= 5, got " + std::to_string(n_samples));
  if (!(std::isfinite(zeta_floor) && zeta_floor > 0.0))
    throw std::invalid_argument("GaitOptions: zeta_floor: expected a finite value > 0 kg^2 m^4/s^2, got " +
                                std::to_string(zeta_floor));
  if (!(std::isfinite(inertia_floor) && inertia_floor > 0.0))
    throw std::invalid_argument("GaitOptions: inertia_floor: expected a finite value > 0 kg m^2, got " +
                                std::to_string(inertia_floor));
}

std::string to_string(GaitStatus status) {
  switch (status) {
    case GaitStatus::kExists:
      return "exists";
    case GaitStatus::kUnstable:
      return "unstable";
    case GaitStatus::kNonFinite:
      return "non_finite";
    case GaitStatus::kMomentumSign:
      return "momentum_sign";
    case GaitStatus::kNoFixedPoint:
      return "no_fixed_point";
    case GaitStatus::kStalls:
      return "stalls";
  }
  return "unknown";
}

template <class S>
Eigen::Matrix<S, Eigen::Dynamic, 1> cumulative_integral(const Eigen::Matrix<S, Eigen::Dynamic, 1>& f,
                                                        double h) {
  const Eigen::Index n = f.size();
  if (n < 4)
    throw std::invalid_argument("cumulative_integral: expected at least 4 samples, got " + std::to_string(n));
  Eigen::Matrix<S, Eigen::Dynamic, 1> out(n);
  out[0] = f[0] * 0.0;
  const double w = h / 24.0;
  for (Eigen::Index i = 0; i + 1 < n; ++i) {
    S piece;
    if (i == 0) {
      piece = (f[0] * 9.0 + f[1] * 19.0 - f[2] * 5.0 + f[3]) * w;
    } else if (i == n - 2) {
      piece = (f[n - 4] - f[n - 3] * 5.0 + f[n - 2] * 19.0 + f[n - 1] * 9.0) * w;
    } else {
      piece = ((f[i] + f[i + 1]) * 13.0 - f[i - 1] - f[i + 2]) * w;
    }
    out[i + 1] = out[i] + piece;
  }
  return out;
}

namespace {

// Quantities of one sample that do not depend on ṡ (the orbit is affine in ṡ², see eq. (16)).
template <class S>
struct SampleTerms {
  VectorS<S> q, dq, ddq;
  MatrixS<S> mass;       // D(q)
  VectorS<S> coriolis1;  // c(q, dq/ds): c(q, q̇) = c(q, q') ṡ²
  VectorS<S> gravity;    // gravity part of h(q)
  Matrix2XS<S> com_jac;
  Vector2S<S> com_bias1;  // J̇_g q' per ṡ²
  Vector2S<S> swing;
  S inertia, tau, integrand, com_x;
};

template <class S>
SampleTerms<S> sample_terms(const RabbitModel& model, const PolynomialReference<S>& ref, const S& s,
                            const S& k, const S& q0) {
  SampleTerms<S> t;
  t.q = ref.position(s);
  t.dq = ref.derivative(s);
  t.ddq = ref.second_derivative(s);
  t.mass = model.mass_matrix<S>(t.q);
  t.inertia = t.mass.row(4).dot(t.dq);
  t.coriolis1 = model.tree().coriolis<S>(t.q, t.dq);
  t.gravity = model.tree().gravity<S>(t.q);
  t.com_jac = model.com_jacobian<S>(t.q);
  t.com_bias1 = model.com_bias_acceleration<S>(t.q, t.dq);
  t.swing = model.swing_ankle<S>(t.q);
  t.com_x = model.com<S>(t.q).x();
  t.tau = (RabbitModel::tibia_angle<S>(t.q) - q0) * k;
  t.integrand = t.inertia * (t.tau - t.com_x * (model.total_mass() * model.gravity()));
  return t;
}

template <class S>
S floor_at(const S& x, double lo) {
  return value_of(x) >= lo ? x : x * 0.0 + lo;
}

}  // namespace

template <class S>
GaitProfile<S> evaluate_gait(const RabbitModel& model, const PolynomialReference<S>& ref, const S& alpha,
                             const S& stiffness, const S& offset, const GaitOptions& options) {
  options.validate();
  using std::abs;
  using std::sqrt;
  const int n = options.n_samples;
  const double h = 1.0 / (n - 1);
  const double m = model.total_mass(), mg = m * model.gravity();
  GaitProfile<S> g;
  g.s = Eigen::VectorXd::LinSpaced(n, 0.0, 1.0);
  g.q.resize(5, n);
  g.dq.resize(5, n);
  g.inertia.resize(n);
  std::vector<SampleTerms<S>> terms;
  terms.reserve(n);
  typename GaitProfile<S>::Vector integrand(n);
  const S zero = alpha * 0.0;
  for (int i = 0; i < n; ++i) {
    terms.push_back(sample_terms<S>(model, ref, zero + g.s[i], stiffness, offset));
    const auto& t = terms.back();
    g.q.col(i) = t.q;
    g.dq.col(i) = t.dq;
    g.inertia[i] = t.inertia;
    integrand[i] = t.integrand;
  }
  g.potential = cumulative_integral<S>(integrand, h);
  g.potential_end = g.potential[n - 1];
  g.potential_max = g.potential[0];
  for (int i = 1; i < n; ++i)
    if (value_of(g.potential[i]) > value_of(g.potential_max)) g.potential_max = g.potential[i];

  // Impact (eq. (23)): δ = 1 + m (x_P − x_A) (dz_g/dq)(dq^d(1)/ds)/I(1).
  const auto& end = terms.back();
  const S i0 = terms.front().inertia, i1 = end.inertia;
  g.step_length = end.swing.x();
  g.delta = 1.0 + g.step_length * end.com_jac.row(1).dot(end.dq) * m / i1;
  g.delta_alpha = i0 / (alpha * i1);
  const S d2 = g.delta * g.delta;
  g.zeta_star = -d2 * g.potential_end / (1.0 - d2);                           // eq. (26)
  g.radicand = -2.0 * g.potential_end / (alpha * alpha * i1 * i1 - i0 * i0);  // eq. (27)
  g.s_dot_star = value_of(g.radicand) > 0.0 ? sqrt(g.radicand) : zero;

  // Orbit quantities per sample.
  g.zeta.resize(n);
  for (int i = 0; i < n; ++i) g.zeta[i] = g.zeta_star - g.potential[i];
  g.s_dot.resize(n);
  g.s_ddot.resize(n);
  g.torque.resize(4, n);
  g.reaction.resize(2, n);
  g.fri.resize(n);
  g.swing_height.resize(n);
  g.swing_x.resize(n);
  g.tibia_angle.resize(n);
  g.power.resize(n);
  typename GaitProfile<S>::Vector inv_rate(n), abs_power(n), joint_powers(n), torque_squared(n);
  for (int i = 0; i < n; ++i) {
    const auto& t = terms[i];
    const S zeta = floor_at(g.zeta[i], options.zeta_floor);
    const S in = floor_at(t.inertia, options.inertia_floor);
    const S sd2 = zeta * 2.0 / (in * in);  // ṡ² = 2ζ/I²
    g.s_dot[i] = sqrt(zeta * 2.0) / in;
    inv_rate[i] = in / sqrt(zeta * 2.0);  // 1/ṡ
    // eq. (16), ψ = 0: I s̈ + d5 q'' ṡ² + c_5(q, q') ṡ² + G_5 + K (q_a − q0) = 0.
    const S sdd = -((t.mass.row(4).dot(t.ddq) + t.coriolis1[4]) * sd2 + t.gravity[4] + t.tau) / in;
    g.s_ddot[i] = sdd;
    const VectorS<S> qdd = t.dq * sdd + t.ddq * sd2;
    VectorS<S> gen = t.mass * qdd + t.coriolis1 * sd2 + t.gravity;  // eq. (17) without h_k
    gen[0] += t.tau;
    gen[1] += t.tau;
    g.torque.col(i) = gen.head(4);
    Vector2S<S> r = (t.com_jac * qdd + t.com_bias1 * sd2) * m;  // eq. (8)
    r[1] += mg;
    g.reaction.col(i) = r;
    g.fri[i] = t.tau / r[1];
    g.swing_height[i] = t.swing.y();
    g.swing_x[i] = t.swing.x();
    g.tibia_angle[i] = RabbitModel::tibia_angle<S>(t.q);
    g.power[i] = gen.head(4).dot(t.dq.head(4));
    abs_power[i] = abs(g.power[i]);
    joint_powers[i] = abs(gen[0] * t.dq[0]);
    for (int j = 1; j < 4; ++j) joint_powers[i] += abs(gen[j] * t.dq[j]);
    torque_squared[i] = gen.head(4).squaredNorm() * inv_rate[i];
  }
  g.step_time = cumulative_integral<S>(inv_rate, h)[n - 1];
  g.speed = g.step_length / g.step_time;
  g.cost_of_walking = cumulative_integral<S>(abs_power, h)[n - 1] / g.step_length;
  g.cost_joint_powers = cumulative_integral<S>(joint_powers, h)[n - 1] / g.step_length;
  g.cost_torque_squared = cumulative_integral<S>(torque_squared, h)[n - 1] / g.step_length;

  // Energy bookkeeping over the step (see the field comments).
  {
    const auto& t0 = terms.front();
    const S ke0 = t0.dq.dot(t0.mass * t0.dq) * 0.5 * g.s_dot[0] * g.s_dot[0];
    const S ke1 = end.dq.dot(end.mass * end.dq) * 0.5 * g.s_dot[n - 1] * g.s_dot[n - 1];
    g.impact_loss = ke1 - ke0;
    const S e0 = RabbitModel::tibia_angle<S>(t0.q) - offset, e1 = RabbitModel::tibia_angle<S>(end.q) - offset;
    g.spring_energy_jump = (e0 * e0 - e1 * e1) * stiffness * 0.5;
  }

  // Double summaries.
  g.min_normal_force = std::numeric_limits<double>::infinity();
  g.max_friction_ratio = 0.0;
  g.min_fri = g.min_tibia_angle = std::numeric_limits<double>::infinity();
  g.max_fri = g.max_tibia_angle = -std::numeric_limits<double>::infinity();
  double min_inertia = std::numeric_limits<double>::infinity(), min_zeta = min_inertia;
  bool finite = true;
  for (int i = 0; i < n; ++i) {
    const double rz = value_of(g.reaction(1, i)), rx = value_of(g.reaction(0, i));
    g.min_normal_force = std::min(g.min_normal_force, rz);
    g.max_friction_ratio = std::max(g.max_friction_ratio, std::abs(rx / rz));
    g.min_fri = std::min(g.min_fri, value_of(g.fri[i]));
    g.max_fri = std::max(g.max_fri, value_of(g.fri[i]));
    g.min_tibia_angle = std::min(g.min_tibia_angle, value_of(g.tibia_angle[i]));
    g.max_tibia_angle = std::max(g.max_tibia_angle, value_of(g.tibia_angle[i]));
    min_inertia = std::min(min_inertia, value_of(g.inertia[i]));
    min_zeta = std::min(min_zeta, value_of(g.zeta[i]));
    finite = finite && std::isfinite(value_of(g.zeta[i])) && std::isfinite(value_of(g.power[i])) &&
             std::isfinite(rz) && std::isfinite(rx);
  }
  const double d2v = value_of(d2);
  finite = finite && std::isfinite(value_of(g.zeta_star)) && std::isfinite(value_of(g.step_time)) &&
           std::isfinite(d2v);
  g.momentum_one_sign = min_inertia > 0.0;
  g.radicand_positive = value_of(g.radicand) > 0.0;
  g.above_max_potential = value_of(g.zeta_star) > value_of(g.potential_max) && min_zeta > 0.0;
  g.stable = d2v < 1.0;
  if (!finite) {
    g.status = GaitStatus::kNonFinite;
    g.message = "a non-finite value on the orbit (delta^2 = " + std::to_string(d2v) + ")";
  } else if (!g.momentum_one_sign) {
    g.status = GaitStatus::kMomentumSign;
    g.message =
        "I(s) = d5 dq/ds expected > 0 at every sample, got min " + std::to_string(min_inertia) + " kg m^2";
  } else if (!g.radicand_positive) {
    g.status = GaitStatus::kNoFixedPoint;
    g.message = "eq. (27) radicand expected > 0, got " + std::to_string(value_of(g.radicand));
  } else if (!g.above_max_potential) {
    g.status = GaitStatus::kStalls;
    g.message = "zeta*(0) = " + std::to_string(value_of(g.zeta_star)) +
                " kg^2 m^4/s^2 expected > max V = " + std::to_string(value_of(g.potential_max)) +
                " kg^2 m^4/s^2";
  } else if (!g.stable) {
    g.status = GaitStatus::kUnstable;
    g.message = "delta^2 = " + std::to_string(d2v) + " expected < 1 (eq. (28))";
  } else {
    g.status = GaitStatus::kExists;
  }
  if (options.standing) {
    const Vec5 qend = g.q.col(n - 1).unaryExpr([](const S& x) { return value_of(x); });
    const RabbitModel sprung = model.with_spring(value_of(stiffness), value_of(offset));
    g.standing_squared = sprung.standing_torques(qend).torques.squaredNorm();
  }
  return g;
}

template <class S>
GaitProfile<S> evaluate_parameters(const RabbitModel& model, const VectorS<S>& p, const GaitOptions& options,
                                   bool clamp) {
  if (p.size() != kNumGaitParameters && p.size() != kMaxGaitParameters)
    throw std::invalid_argument("evaluate_parameters: expected 15 or 17 parameters, got " +
                                std::to_string(p.size()));
  const PolynomialReference<S> ref = reference_from_parameters<S>(model, p, clamp);
  const S alpha = p[gait_index::kAlpha];
  if (p.size() == kMaxGaitParameters)
    return evaluate_gait<S>(model, ref, alpha, p[gait_index::kStiffness], p[gait_index::kOffset], options);
  return evaluate_gait<S>(model, ref, alpha, options);
}

double zero_dynamics_integrand(const RabbitModel& model, const ReferenceMotion& reference, double s) {
  return sample_terms<double>(model, reference, s, model.params().stiffness, model.params().offset).integrand;
}

double momentum_factor(const RabbitModel& model, const ReferenceMotion& reference, double s) {
  const Eigen::VectorXd q = reference.position(s);
  return model.momentum_row<double>(q).dot(reference.derivative(s));
}

template Eigen::VectorXd cumulative_integral<double>(const Eigen::VectorXd&, double);
template Eigen::Matrix<GaitAutoDiff, Eigen::Dynamic, 1> cumulative_integral<GaitAutoDiff>(
    const Eigen::Matrix<GaitAutoDiff, Eigen::Dynamic, 1>&, double);
template GaitProfile<double> evaluate_gait<double>(const RabbitModel&, const PolynomialReference<double>&,
                                                   const double&, const double&, const double&,
                                                   const GaitOptions&);
template GaitProfile<GaitAutoDiff> evaluate_gait<GaitAutoDiff>(const RabbitModel&,
                                                               const PolynomialReference<GaitAutoDiff>&,
                                                               const GaitAutoDiff&, const GaitAutoDiff&,
                                                               const GaitAutoDiff&, const GaitOptions&);
template GaitProfile<double> evaluate_parameters<double>(const RabbitModel&, const Eigen::VectorXd&,
                                                         const GaitOptions&, bool);
template GaitProfile<GaitAutoDiff> evaluate_parameters<GaitAutoDiff>(const RabbitModel&,
                                                                     const VectorS<GaitAutoDiff>&,
                                                                     const GaitOptions&, bool);

}  // namespace stride::models::rabbit
