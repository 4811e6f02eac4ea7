// The swing-leg section of the Visser study (see visser_study.hpp): V-SLIP with feet (Sec. IV)
// and with knees (Sec. V).
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "stride/analysis/monodromy.hpp"
#include "stride/models/slip/names.hpp"
#include "stride/studies/text.hpp"
#include "visser_common.hpp"
#include "visser_sweeps.hpp"
#include "visser_swing_model.hpp"

namespace stride::studies {
namespace {

namespace slip = models::slip;
using hybrid::Vector;

bool is_single(std::string_view mode) { return mode.rfind(slip::kSwingSingle, 0) == 0; }

SwingModel feet_model(const slip::VslipFeetParams& p, const slip::HipReference& ref) {
  SwingModel m;
  m.key = "feet";
  m.title = "V-SLIP with feet";
  m.proposition = "Proposition 2";
  m.reference = ref;
  m.audited = std::make_shared<const hybrid::HybridSystem>(slip::make_vslip_feet(p, ref, {.audit = true}));
  m.plain = std::make_shared<const hybrid::HybridSystem>(slip::make_vslip_feet(p, ref));
  m.lift_off = [p, ref](const Vector& x) { return Vector(slip::feet_lift_off_map(p, ref.step_length, x)); };
  m.reference_start = m.lift_off(slip::reference_lift_off_state(p, ref));
  m.single_dim = slip::kFeetSingleSupportDim;
  m.total_mass = p.total_mass();
  m.gravity = p.gravity;
  m.stiffness = p.stiffness;
  m.hip_mass = p.hip_mass;
  m.foot_mass = p.foot_mass;
  m.walk = [p, ref](const Vector& x0, int steps, const hybrid::SimulatorOptions& so) {
    return slip::walk_vslip_feet(p, ref, x0, steps, so);
  };
  m.step_response = [p, ref, x0 = m.reference_start](double dz, int steps, double tolerance,
                                                     const hybrid::SimulatorOptions& so) {
    return slip::vslip_feet_step_response(p, ref, x0, dz, steps, 3.5, tolerance, so);
  };
  m.errors = [p, ref](std::string_view mode, const Vector& x) {
    return Vector(slip::feet_errors(p, ref, mode, x));
  };
  m.stiffness_of = [p, ref](std::string_view mode, const Vector& x) -> Eigen::Vector2d {
    if (is_single(mode)) return {p.stiffness + slip::feet_single_support_control(p, ref, x)[0], std::nan("")};
    const Eigen::Vector2d u =
        slip::double_support_control(p, ref, x.head(slip::kDoubleSupportDim), mode == slip::kSwingDoubleBand);
    return {p.stiffness + u[0], p.stiffness + u[1]};
  };
  m.energy = [p](std::string_view mode, const Vector& x) {
    return is_single(mode) ? slip::feet_single_support_energy(p, x) : slip::double_support_energy(p, x);
  };
  return m;
}

SwingModel knees_model(const slip::VslipKneesParams& p, const slip::HipReference& ref) {
  SwingModel m;
  m.key = "knees";
  m.title = "V-SLIP with knees";
  m.proposition = "Proposition 3";
  m.reference = ref;
  m.audited = std::make_shared<const hybrid::HybridSystem>(slip::make_vslip_knees(p, ref, {.audit = true}));
  m.plain = std::make_shared<const hybrid::HybridSystem>(slip::make_vslip_knees(p, ref));
  m.lift_off = [p, ref](const Vector& x) { return Vector(slip::knees_lift_off_map(p, ref.step_length, x)); };
  m.reference_start = m.lift_off(slip::reference_lift_off_state(p.base, ref));
  m.single_dim = slip::kKneesSingleSupportDim;
  m.total_mass = p.base.total_mass();
  m.gravity = p.base.gravity;
  m.stiffness = p.base.stiffness;
  m.hip_mass = p.base.hip_mass;
  m.foot_mass = p.base.foot_mass;
  m.walk = [p, ref](const Vector& x0, int steps, const hybrid::SimulatorOptions& so) {
    return slip::walk_vslip_knees(p, ref, x0, steps, so);
  };
  m.step_response = [p, ref, x0 = m.reference_start](double dz, int steps, double tolerance,
                                                     const hybrid::SimulatorOptions& so) {
    return slip::vslip_knees_step_response(p, ref, x0, dz, steps, 3.5, tolerance, so);
  };
  m.errors = [p, ref](std::string_view mode, const Vector& x) {
    return Vector(slip::knees_errors(p, ref, mode, x));
  };
  m.stiffness_of = [p, ref](std::string_view mode, const Vector& x) -> Eigen::Vector2d {
    if (is_single(mode)) {
      const auto phase = mode == slip::kSwingSingleHold ? slip::SwingPhase::kHold : slip::SwingPhase::kSwing;
      return {p.base.stiffness + slip::knees_single_support_control(p, ref, x, phase)[0], std::nan("")};
    }
    const Eigen::Vector2d u = slip::double_support_control(p.base, ref, x.head(slip::kDoubleSupportDim),
                                                           mode == slip::kSwingDoubleBand);
    return {p.base.stiffness + u[0], p.base.stiffness + u[1]};
  };
  m.energy = [p](std::string_view mode, const Vector& x) {
    return is_single(mode) ? slip::knees_single_support_energy(p, x) : slip::double_support_energy(p.base, x);
  };
  return m;
}

// The scenario's start sampled uniformly (figures), and max |h2| over its second half.
SwingFigure sample_figure(const SwingModel& m, const hybrid::SimulationResult& fr, const SwingStudyInput& in,
                          int samples_per_step, double& max_h2_late) {
  SwingFigure f;
  const int samples =
      samples_per_step * std::max(1, static_cast<int>(std::ceil(in.t_end / m.reference.single_support_time)));
  const double t0 = fr.trajectory.t_begin(), t1 = fr.trajectory.t_end();
  const auto n = static_cast<Eigen::Index>(samples + 1);
  f.t = f.q1 = f.q2 = f.q2_ref = f.k1 = f.k2 = f.energy_change = f.port_work = Vector(n);
  f.h.assign(4, Vector(n));
  const double h0 = m.energy(slip::kSwingSingle, in.initial_state);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double ts = std::min(t1, t0 + (t1 - t0) * static_cast<double>(i) / static_cast<double>(samples));
    const hybrid::Segment& sg =
        fr.trajectory.segments[static_cast<std::size_t>(fr.trajectory.segment_at(ts))];
    const Vector x = sg.sample(ts);
    const std::string mode = m.audited->mode(sg.mode).name;
    const Eigen::Index a = x.size() - slip::kAuditStates;
    f.t[i] = ts;
    f.q1[i] = x[0] + x[a + 4];  // undo the −D shifts (X accumulates them)
    f.q2[i] = x[1];
    f.q2_ref[i] = m.reference.height(x[0]);
    const Vector e = m.errors(mode, x);
    for (int k = 0; k < 4; ++k) f.h[static_cast<std::size_t>(k)][i] = k < e.size() ? e[k] : std::nan("");
    const Eigen::Vector2d kk = m.stiffness_of(mode, x);
    f.k1[i] = kk[0];
    f.k2[i] = kk[1];
    f.energy_change[i] = m.energy(mode, x) - h0;
    f.port_work[i] = x[a + 1] - x[a + 2] + x[a + 3];
  }
  max_h2_late = 0.0;
  for (Eigen::Index i = n / 2; i < n; ++i)
    if (std::isfinite(f.h[1][i])) max_h2_late = std::max(max_h2_late, std::abs(f.h[1][i]));
  return f;
}

void add_claims(const SwingStudyInput& in, const VisserOptions& o, const SwingModel& m, SwingStudyResult& r) {
  const double paper_speed = m.key == "feet" ? 1.01 : 0.64;
  const double paper_cot = m.key == "feet" ? 0.32 : 0.34;
  const std::string orbit_speed =
      r.orbit.converged ? format_rounded(m.reference.step_length / r.orbit.period, 6) : std::string("—");
  const auto& w = r.on_orbit;
  r.claims.push_back(make_claim(
      "visser." + m.key + ".speed", in.scenario,
      "average forward speed of the " + m.title + " (Visser et al. Sec. VI)", paper_speed,
      w.ok ? std::optional<double>(w.average_speed) : std::nullopt, "m/s", kSpeedTolerance,
      "Δx/Δt over " + std::to_string(o.cot_steps) +
          " steps on the closed-loop orbit (D / period = " + orbit_speed +
          " m/s); from the reference's lift-off " + format_rounded(r.from_reference.average_speed, 6) +
          " m/s; period " + (r.orbit.converged ? format_rounded(r.orbit.period, 5) : std::string("—")) +
          " s against the reference's " + format_rounded(r.reference_step_time, 5) +
          " s. The swing leg makes the hip lag the reference (Sec. VI). Most likely reason for the "
          "difference: the "
          "swing leg's angular velocity just after lift-off, which the printed lift-off map fixes (q̇3 = " +
          format_rounded(r.liftoff_swing_velocity, 3) +
          " rad/s on the orbit); the sweeps over it and over T_swing in the report show the speed's "
          "dependence "
          "(ours: T_swing = " +
          format_rounded(m.reference.single_support_time, 5) + " s, the passive gait's single-support time)" +
          (w.ok ? "" : "; the walk failed: " + one_line(w.message))));
  r.claims.push_back(make_claim(
      "visser." + m.key + ".cot", in.scenario, "cost of transport of the " + m.title + ", eq. (20)",
      paper_cot, w.ok ? std::optional<double>(w.cost_of_transport) : std::nullopt, "1", kCotTolerance,
      "∫|⟨u|y⟩|dt / (m g0 Δx) over the same walk, m = m_h + 2 m_f = " + format_rounded(m.total_mass, 4) +
          " kg (our reading of eq. (20)); with m = m_h + m_f = " +
          format_rounded(m.hip_mass + m.foot_mass, 4) + " kg (the paper's wording) C = " +
          format_rounded(r.cot_one_foot, 4) + "; ∫|⟨u|y⟩|dt = " + format_rounded(w.abs_port_work, 5) +
          " J over " + format_rounded(w.distance, 5) +
          " m. Unlike the V-SLIP, here the inputs do real work on the swing leg every step, so C is not a "
          "fit "
          "artefact; it depends on T_swing and on the swing reference (minimum-jerk" +
          std::string(m.key == "knees" ? ", parabolic retraction" : "") + "), which the paper leaves open"));
  r.claims.push_back(multiplier_claim(
      "visser." + m.key + ".max_multiplier", in.scenario, m.title + " (" + m.proposition + ")",
      r.radius_variational,
      r.orbit.converged
          ? "Lift-off section (double_support_band → single_support), chart (q2, p1, p2, c_r, c_f); "
            "finite differences give max |λ| " +
                format_optional(r.radius_fd, 6)
          : "no orbit: " + one_line(r.orbit.reason)));
}

}  // namespace

SwingModel make_swing_model(SwingKind kind, const slip::VslipKneesParams& params,
                            const slip::HipReference& reference) {
  return kind == SwingKind::kFeet ? feet_model(params.base, reference) : knees_model(params, reference);
}

analysis::PoincareOptions swing_map_options(const hybrid::SimulatorOptions& simulator) {
  analysis::PoincareOptions po;
  po.max_time = 5.0;
  po.simulator = simulator;
  po.simulator.record_dense_output = false;
  po.failure_guards = {slip::kFallGuard, slip::kFlightGuard, slip::kFrontLiftOffGuard};
  return po;
}

analysis::Section swing_section() {
  analysis::Section s = analysis::Section::event(slip::kSwingDoubleBand, slip::kSwingLiftOffGuard);
  s.chart_drop = 0;
  return s;
}

analysis::PeriodicOrbit swing_orbit(const SwingModel& m, const hybrid::SimulatorOptions& simulator,
                                    double tolerance) {
  const analysis::PoincareOptions po = swing_map_options(simulator);
  hybrid::Simulator sim(m.plain, po.simulator);
  const hybrid::SimulationResult r = sim.run(slip::kSwingSingle, 0.0, m.reference_start, 20.0);
  Vector guess;
  int count = 0;
  for (const auto& e : r.trajectory.events)
    if (e.guard_name == slip::kSwingLiftOffGuard && ++count == 6) guess = e.state_before;
  if (guess.size() == 0) {
    analysis::PeriodicOrbit none;
    none.reason = "fewer than 6 steps from the reference start: " + one_line(r.status.message);
    return none;
  }
  analysis::PoincareMap map(m.plain, swing_section(), po);
  analysis::OrbitOptions oo;
  oo.both_methods = true;
  oo.tolerance = tolerance;
  return analysis::find_periodic_orbit(map, guess, oo);
}

SwingStudyResult run_swing_study(const SwingStudyInput& in, const VisserOptions& o) {
  o.validate();
  SolverLog solvers(o.solver);
  const SwingModel m = make_swing_model(in.kind, in.params, in.reference);
  SwingStudyResult r;
  r.key = m.key;
  r.title = m.title;
  r.proposition = m.proposition;
  r.single_support_time = m.reference.single_support_time;
  r.step_length = m.reference.step_length;
  r.reference_step_time = m.reference.gait ? m.reference.gait->step_time() : std::nan("");
  r.hip_mass = m.hip_mass;
  r.total_mass = m.total_mass;
  r.foot_mass = m.foot_mass;

  // Closed-loop periodic orbit on the lift-off section, Newton from the state after 6 steps.
  const hybrid::SimulatorOptions orbit_solver = solvers.options("swing orbit");
  r.orbit = swing_orbit(m, orbit_solver);
  if (r.orbit.reason.rfind("fewer than 6 steps", 0) == 0)
    throw std::runtime_error(m.title + ": " + r.orbit.reason);
  if (r.orbit.converged) {
    if (r.orbit.monodromy_other.size() > 0)
      r.fd_multipliers = analysis::floquet_analysis(r.orbit.monodromy_other).multipliers;
    r.radius_variational = r.orbit.floquet.multipliers.cwiseAbs().maxCoeff();
    if (r.fd_multipliers.size() > 0) r.radius_fd = r.fd_multipliers.cwiseAbs().maxCoeff();
  }

  // Walks: on the orbit (the claims) and from the reference's lift-off (the transient).
  const hybrid::SimulatorOptions walk = solvers.options("swing walks");
  const Vector orbit_start = r.orbit.converged ? m.lift_off(r.orbit.state) : m.reference_start;
  r.liftoff_swing_velocity = swing_leg_velocity(m, orbit_start);
  r.on_orbit = m.walk(orbit_start, o.cot_steps, walk);
  r.from_reference = m.walk(m.reference_start, o.cot_steps, walk);
  if (r.on_orbit.ok && r.on_orbit.distance > 0.0)
    r.cot_one_foot =
        r.on_orbit.abs_port_work / ((m.hip_mass + m.foot_mass) * m.gravity * r.on_orbit.distance);

  // The scenario's start, simulated with dense output for the figures and the audit.
  {
    hybrid::SimulatorOptions fo = solvers.options("swing figure run");
    fo.record_dense_output = true;
    hybrid::Simulator fsim(m.audited, fo);
    r.figure_run = fsim.run(in.initial_mode, 0.0, in.initial_state, in.t_end);
    const Vector& x0 = in.initial_state;
    const Vector& xe = r.figure_run.final_state;
    const std::string mode_end = m.audited->mode(r.figure_run.final_mode).name;
    const Eigen::Index a = xe.size() - slip::kAuditStates;  // W_abs, W_port, E_td, E_lo, X
    const double dh = m.energy(mode_end, xe) - m.energy(slip::kSwingSingle, x0);
    const double exchanged = xe[a] + xe[a + 2] + xe[a + 3];
    if (exchanged > 0.0) r.scenario_audit = std::abs(dh - (xe[a + 1] - xe[a + 2] + xe[a + 3])) / exchanged;
    r.figure = sample_figure(m, r.figure_run, in, o.figure_samples, r.max_h2_late);
  }

  // Basin slice on the lift-off section: hip height × forward speed.
  if (r.orbit.converged) {
    Slice sl;
    const double h = r.orbit.state[1], v = r.orbit.state[2] / m.hip_mass;
    SliceGrid g;
    g.height_lo = h - o.swing_basin_height;
    g.height_hi = std::min(h + o.swing_basin_height, 0.999);
    g.momentum_lo = m.hip_mass * v * o.swing_basin_speed_lo;
    g.momentum_hi = m.hip_mass * v * o.swing_basin_speed_hi;
    g.resolution = o.swing_basin_resolution;
    g.max_steps = o.swing_basin_steps;
    g.tolerance = o.basin_tolerance;
    g.threads = o.threads;
    sl.height_star = h;
    sl.speed_star = v;
    sl.hip_mass = m.hip_mass;
    const analysis::PoincareOptions po =
        swing_map_options(solvers.options("swing basin", o.swing_basin_tolerances));
    sl.result = analysis::basin_of_attraction(analysis::make_map_factory(m.plain, swing_section(), po),
                                              r.orbit, g.basin_options());
    r.basin = std::move(sl);
  }

  // Rough terrain: single steps of ±1, ±2, ±5 cm between two footholds.
  const hybrid::SimulatorOptions terrain = solvers.options("swing terrain");
  for (const double dz : kTerrainSteps)
    r.terrain.push_back(m.step_response(dz, o.terrain_steps, o.swing_terrain_tolerance, terrain));

  // Sweeps over T_swing and the swing leg's velocity after lift-off; the literal touchdown rule.
  r.swing_time_sweep = sweep_swing_time(in, o, solvers);
  r.swing_velocity_sweep = sweep_liftoff_velocity(m, o, solvers);
  const LiteralTouchdown literal = literal_touchdown_walk(in, o, solvers);
  r.literal_touchdown_outcome = literal.outcome;
  r.literal_touchdown_falls = literal.falls;

  add_claims(in, o, m, r);
  r.solver_uses = solvers.uses();
  return r;
}

}  // namespace stride::studies
