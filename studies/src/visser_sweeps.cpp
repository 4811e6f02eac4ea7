// Sweeps of the swing-leg section of the Visser study (see visser_sweeps.hpp): T_swing, the swing
// leg's velocity after lift-off, and the literal touchdown rule of footnote 3.
#include "visser_sweeps.hpp"

#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "stride/hybrid/autodiff.hpp"
#include "stride/models/slip/names.hpp"

namespace stride::studies {
namespace {

namespace slip = models::slip;
using hybrid::Vector;
using hybrid::VectorT;

/// What the momentum ↔ velocity maps of the single-support phase need of a swing-leg model.
struct Leg {
  bool feet = true;
  int dim = 0;  // single-support dimension without the audit states
  double hip_mass = 0.0, foot_mass = 0.0;
  // Feet only (Sec. IV-A, eqs. (11)-(12)): L0, m = m_h + m_f, d_com, J_com.
  double rest_length = 0.0, body_mass = 0.0, com_offset = 0.0, com_inertia = 0.0;
};

Leg leg_of(const SwingModel& m) {
  Leg g;
  g.hip_mass = m.hip_mass;
  g.foot_mass = m.foot_mass;
  g.dim = m.single_dim;
  if (m.single_dim == slip::kFeetSingleSupportDim) {
    g.feet = true;
    // SwingModel carries no L0. Just after the reference's lift-off the rear (now swing) foot
    // stands on the flat floor with the leg at rest length: q2 = L0 sin q3.
    const Vector& x = m.reference_start;
    if (x.size() < 3 || !(std::sin(x[2]) > 0.0))
      throw std::invalid_argument("swing sweeps: the model's reference_start is not a lift-off state");
    g.rest_length = x[1] / std::sin(x[2]);
    g.body_mass = g.hip_mass + g.foot_mass;
    g.com_offset = g.foot_mass * g.rest_length / g.body_mass;  // d_com
    const double d = g.com_offset;
    g.com_inertia = g.hip_mass * d * d + g.foot_mass * (g.rest_length - d) * (g.rest_length - d);  // J_com
  } else if (m.single_dim == slip::kKneesSingleSupportDim) {
    g.feet = false;
  } else {
    throw std::invalid_argument("swing sweeps: expected a single-support dimension of " +
                                std::to_string(slip::kFeetSingleSupportDim) + " or " +
                                std::to_string(slip::kKneesSingleSupportDim) + ", got " +
                                std::to_string(m.single_dim));
  }
  return g;
}

void check_single(const Leg& g, Eigen::Index n, const char* what) {
  if (n != g.dim && n != g.dim + slip::kAuditStates)
    throw std::invalid_argument(std::string(what) + ": expected " + std::to_string(g.dim) + " or " +
                                std::to_string(g.dim + slip::kAuditStates) + " entries, got " +
                                std::to_string(n));
}

/// The joint velocities (q̇1, q̇2, q̇3, q̇4) of a single-support state (q̇4 = 0 for feet), and the
/// swing foot's velocity (ṡ1, ṡ2), for any scalar (double or AutoDiff).
template <class T>
struct Velocities {
  T qd1, qd2, qd3, qd4, foot1, foot2;
};

template <class T>
Velocities<T> velocities_t(const Leg& g, const VectorT<T>& y) {
  using std::cos;
  using std::sin;
  Velocities<T> v;
  const T s3 = sin(y[2]), c3 = cos(y[2]);
  if (g.feet) {
    // p = M_ss S q̇ (eqs. (11)-(12)): v_body = M_ss⁻¹ p, q̇ = S⁻¹ v_body.
    const T v1 = y[3] / g.body_mass, v2 = y[4] / g.body_mass, v3 = y[5] / g.com_inertia;
    v.qd1 = v1 - g.com_offset * s3 * v3;
    v.qd2 = v2 + g.com_offset * c3 * v3;
    v.qd3 = v3;
    v.qd4 = T(0.0) * v3;
    v.foot1 = v.qd1 + g.rest_length * s3 * v.qd3;
    v.foot2 = v.qd2 - g.rest_length * c3 * v.qd3;
  } else {
    // p = M q̇, M = m_h diag(1, 1, 0, 0) + m_f Jfᵀ Jf (eq. (17)), foot velocity ṡ = Jf q̇ =
    // u + q4 q̇3 e_t − q̇4 e_r with u = (q̇1, q̇2), e_t = (sin q3, −cos q3), e_r = (cos q3, sin q3).
    // Then p3 = m_f q4 e_t·ṡ, p4 = −m_f e_r·ṡ and (p1, p2) = m_h u + m_f ṡ, which inverts in closed form.
    const T q4 = y[3];
    const T st = y[6] / (g.foot_mass * q4);  // e_t·ṡ
    const T sr = -y[7] / g.foot_mass;        // e_r·ṡ
    v.foot1 = st * s3 + sr * c3;
    v.foot2 = -st * c3 + sr * s3;
    v.qd1 = (y[4] - g.foot_mass * v.foot1) / g.hip_mass;
    v.qd2 = (y[5] - g.foot_mass * v.foot2) / g.hip_mass;
    v.qd3 = (st - (s3 * v.qd1 - c3 * v.qd2)) / q4;
    v.qd4 = c3 * v.qd1 + s3 * v.qd2 - sr;
  }
  return v;
}

/// Φ_f: the single-support state y (just after the printed lift-off map) with q̇3 replaced by
/// f q̇3, positions and the other joint velocities kept, the model's momenta updated
/// consistently, and (audited states) E_lo increased by the kinetic energy change.
template <class T>
VectorT<T> replace_swing_rate_t(const Leg& g, double f, const VectorT<T>& y) {
  using std::cos;
  using std::sin;
  VectorT<T> z = y;
  const T s3 = sin(y[2]), c3 = cos(y[2]);
  const T qd3 = velocities_t(g, y).qd3;
  const T delta = (f - 1.0) * qd3;  // exactly 0 for f = 1
  T conjugate, inertia;             // π3 (momentum conjugate to q3) and M_gen,33
  if (g.feet) {
    // Δp = M_ss S e3 Δ = (m d sin q3, −m d cos q3, J_com) Δ; π3 = (Sᵀp)_3, M_gen,33 = m d² + J_com.
    const double md = g.body_mass * g.com_offset;
    conjugate = g.com_offset * s3 * y[3] - g.com_offset * c3 * y[4] + y[5];
    inertia = T(md * g.com_offset + g.com_inertia) + T(0.0) * s3;
    z[3] += md * s3 * delta;
    z[4] -= md * c3 * delta;
    z[5] += g.com_inertia * delta;
  } else {
    // Δp = M e3 Δ = m_f (q4 sin q3, −q4 cos q3, q4², 0) Δ; π3 = p3, M_33 = m_f q4².
    const T q4 = y[3];
    conjugate = y[6];
    inertia = g.foot_mass * q4 * q4;
    z[4] += g.foot_mass * q4 * s3 * delta;
    z[5] -= g.foot_mass * q4 * c3 * delta;
    z[6] += g.foot_mass * q4 * q4 * delta;
  }
  if (y.size() == g.dim + slip::kAuditStates) {
    // K(q̇ + Δ e3) − K(q̇) = Δ π3 + ½ Δ² M_gen,33: booked as lift-off energy E_lo.
    z[g.dim + 3] += delta * conjugate + 0.5 * delta * delta * inertia;
  }
  return z;
}

Vector replace_swing_rate(const Leg& g, double f, const Vector& y) {
  check_single(g, y.size(), "replace_swing_rate");
  return replace_swing_rate_t<double>(g, f, y);
}

/// DΦ_f at y by forward AD (n × n).
hybrid::Matrix replace_swing_rate_jacobian(const Leg& g, double f, const Vector& y) {
  const auto n = y.size();
  const VectorT<hybrid::AutoDiff> z = replace_swing_rate_t(g, f, hybrid::detail::seed(y));
  hybrid::Matrix j = hybrid::Matrix::Zero(n, n);
  for (Eigen::Index i = 0; i < n; ++i)
    if (z[i].derivatives().size() == n) j.row(i) = z[i].derivatives().transpose();
  return j;
}

/// `system` with the reset of guard "lift_off" of "double_support_band" replaced by Φ_f ∘ R and
/// its Jacobian by DΦ_f(R(x)) ∂R/∂x (dropped, so the analysis falls back to differences, only if
/// the printed guard has none); the guard made terminal when `terminal_lift_off`.
hybrid::HybridSystem with_lift_off_velocity(const hybrid::HybridSystem& system, const Leg& g, double f,
                                            bool terminal_lift_off) {
  std::vector<hybrid::Mode> modes = system.modes();
  const int band = system.mode_index(slip::kSwingDoubleBand);
  const int gi = system.guard_index(band, slip::kSwingLiftOffGuard);
  if (gi < 0) throw std::invalid_argument("swing sweeps: no guard 'lift_off' in mode 'double_support_band'");
  hybrid::Guard& lo = modes[static_cast<std::size_t>(band)].guards[static_cast<std::size_t>(gi)];
  const hybrid::ResetFunction printed = lo.reset;
  const hybrid::MatrixFunction printed_jacobian = lo.reset_jacobian;
  if (!printed) throw std::invalid_argument("swing sweeps: the lift_off guard has no reset");
  const auto n_target = static_cast<Eigen::Index>(system.mode(system.target_of(band, gi)).dimension);
  lo.reset = [printed, g, f](double t, hybrid::VecRef x) { return replace_swing_rate(g, f, printed(t, x)); };
  if (printed_jacobian) {
    lo.reset_jacobian = [printed, printed_jacobian, g, f, n_target](double t, hybrid::VecRef x,
                                                                    hybrid::MatOut jac) {
      hybrid::Matrix jr = hybrid::Matrix::Zero(n_target, x.size());
      printed_jacobian(t, x, jr);
      jac = replace_swing_rate_jacobian(g, f, printed(t, x)) * jr;
    };
  } else {
    lo.reset_jacobian = nullptr;
  }
  lo.terminal = terminal_lift_off || lo.terminal;
  return hybrid::HybridSystem(std::move(modes));
}

/// Orbit on the lift-off section and the walk on it (from the reference's lift-off without one).
SweepRow sweep_row(const SwingModel& m, double setting, const VisserOptions& o,
                   const hybrid::SimulatorOptions& orbit_solver,
                   const hybrid::SimulatorOptions& walk_solver) {
  SweepRow row;
  row.setting = setting;
  const analysis::PeriodicOrbit orbit = swing_orbit(m, orbit_solver);
  row.on_orbit = orbit.converged;
  const Vector start = orbit.converged ? m.lift_off(orbit.state) : m.reference_start;
  row.swing_velocity = swing_leg_velocity(m, start);
  row.walk = m.walk(start, o.cot_steps, walk_solver);
  if (orbit.converged && orbit.floquet.multipliers.size() > 0)
    row.max_multiplier = orbit.floquet.multipliers.cwiseAbs().maxCoeff();
  return row;
}

bool is_failure_guard(const std::string& name) {
  return name == slip::kFallGuard || name == slip::kFlightGuard || name == slip::kFrontLiftOffGuard;
}

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

}  // namespace

SwingModel with_liftoff_swing_velocity(const SwingModel& m, double f) {
  if (!std::isfinite(f))
    throw std::invalid_argument("with_liftoff_swing_velocity: the factor must be finite");
  const Leg g = leg_of(m);
  SwingModel r = m;
  r.plain = std::make_shared<const hybrid::HybridSystem>(with_lift_off_velocity(*m.plain, g, f, false));
  r.audited = std::make_shared<const hybrid::HybridSystem>(with_lift_off_velocity(*m.audited, g, f, false));
  r.lift_off = [printed = m.lift_off, g, f](const Vector& x) { return replace_swing_rate(g, f, printed(x)); };
  r.reference_start = replace_swing_rate(g, f, m.reference_start);
  // The walk of walk_vslip_feet / walk_vslip_knees (the audited system with a terminal lift-off)
  // on the modified system.
  const auto walker =
      std::make_shared<const hybrid::HybridSystem>(with_lift_off_velocity(*m.audited, g, f, true));
  r.walk = [walker, energy = m.energy, total = m.total_mass, gravity = m.gravity](
               const Vector& x0, int steps, const hybrid::SimulatorOptions& so) {
    return slip::walk_steps(
        *walker, x0, steps, so, [energy](const Eigen::VectorXd& x) { return energy(slip::kSwingSingle, x); },
        total, gravity);
  };
  // The terrain response builds its own (printed) systems from the parameters: not available here.
  r.step_response = nullptr;
  return r;
}

double swing_leg_velocity(const SwingModel& m, const Vector& x) {
  const Leg g = leg_of(m);
  check_single(g, x.size(), "swing_leg_velocity");
  return velocities_t<double>(g, x).qd3;
}

std::vector<SweepRow> sweep_swing_time(const SwingStudyInput& in, const VisserOptions& o,
                                       SolverLog& solvers) {
  std::vector<SweepRow> rows;
  for (const double t_swing : o.swing_time_sweep) {
    slip::HipReference ref = in.reference;  // same gait and step length
    ref.single_support_time = t_swing;
    const SwingModel m = make_swing_model(in.kind, in.params, ref);
    rows.push_back(
        sweep_row(m, t_swing, o, solvers.options("sweep T_swing"), solvers.options("sweep walks")));
  }
  return rows;
}

std::vector<SweepRow> sweep_liftoff_velocity(const SwingModel& m, const VisserOptions& o,
                                             SolverLog& solvers) {
  std::vector<SweepRow> rows;
  for (const double f : o.swing_velocity_sweep) {
    rows.push_back(sweep_row(with_liftoff_swing_velocity(m, f), f, o,
                             solvers.options("sweep lift-off velocity"), solvers.options("sweep walks")));
  }
  return rows;
}

LiteralTouchdown literal_touchdown_walk(const SwingStudyInput& in, const VisserOptions& o,
                                        SolverLog& solvers) {
  const SwingModel m = make_swing_model(in.kind, in.params, in.reference);
  const Leg leg = leg_of(m);
  std::vector<hybrid::Mode> modes = m.audited->modes();
  for (hybrid::Mode& mode : modes)
    for (hybrid::Guard& g : mode.guards) {
      if (g.name == slip::kTouchdownGuard) g.direction = hybrid::Crossing::kEither;  // the literal rule
      if (mode.name == slip::kSwingDoubleBand && g.name == slip::kSwingLiftOffGuard) g.terminal = true;
    }
  const hybrid::HybridSystem system(std::move(modes));
  hybrid::SimulatorOptions so = solvers.options("literal touchdown walk");
  so.record_dense_output = false;
  hybrid::Simulator sim(system, so);
  const int ss = system.mode_index(slip::kSwingSingle);
  Vector x = Vector::Zero(system.mode(ss).dimension);
  x.head(m.reference_start.size()) = m.reference_start;
  double t = 0.0;
  LiteralTouchdown out;
  std::string stop_reason;
  for (int k = 0; k < o.cot_steps; ++k) {
    const hybrid::SimulationResult r = sim.run(ss, t, x, t + 20.0);
    const auto& ev = r.trajectory.events;
    if (std::isnan(out.first_touchdown_time)) {
      for (const auto& e : ev) {
        if (e.guard_name != slip::kTouchdownGuard) continue;
        const Velocities<double> v = velocities_t<double>(leg, e.state_before);
        out.first_touchdown_time = e.time - t;
        out.first_touchdown_angle = e.state_before[2];
        out.first_touchdown_foot_velocity = v.foot2;
        break;
      }
    }
    if (r.status.reason == hybrid::StopReason::kTerminalEvent && !ev.empty() &&
        ev.back().guard_name == slip::kSwingLiftOffGuard) {
      t = r.final_time;
      x = r.final_state;
      out.steps = k + 1;
      continue;
    }
    out.step = k;
    out.time = r.final_time;
    stop_reason = std::string(hybrid::to_string(r.status.reason));
    if (r.status.reason == hybrid::StopReason::kTerminalEvent && !ev.empty())
      out.guard = ev.back().guard_name;
    out.falls = is_failure_guard(out.guard);
    break;
  }
  std::ostringstream s;
  if (out.step < 0) {
    s << "walks all " << out.steps << " steps";
  } else if (out.falls) {
    s << "falls at step " << out.step << ": guard '" << out.guard << "' at t = " << fixed(out.time, 3)
      << " s";
  } else {
    s << "stops at step " << out.step << " at t = " << fixed(out.time, 3) << " s (" << stop_reason
      << (out.guard.empty() ? std::string() : ", guard '" + out.guard + "'") << "; not a failure guard)";
  }
  if (!std::isnan(out.first_touchdown_time))
    s << "; first touchdown " << fixed(out.first_touchdown_time, 3)
      << " s after the lift-off at q3 = " << fixed(out.first_touchdown_angle * 180.0 / std::numbers::pi, 1)
      << " deg, foot " << (out.first_touchdown_foot_velocity > 0.0 ? "rising" : "falling") << " at "
      << fixed(std::abs(out.first_touchdown_foot_velocity), 3) << " m/s";
  out.outcome = s.str();
  return out;
}

}  // namespace stride::studies
