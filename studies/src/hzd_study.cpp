// The HZD cross-check study (see hzd_study.hpp).
#include "stride/studies/hzd_study.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "stride/analysis/parallel.hpp"
#include "stride/analysis/poincare.hpp"
#include "stride/studies/text.hpp"

namespace stride::studies {
namespace {

namespace control = models::control;
namespace multibody = models::multibody;
using models::hzd::FiveLinkWalker;

constexpr double kDelta0Tolerance = 1e-6;
constexpr double kL1Tolerance = 1e-8;

analysis::PoincareOptions map_options(const hybrid::SimulatorOptions& simulator) {
  analysis::PoincareOptions o;
  o.simulator = simulator;
  o.max_time = 3.0;
  o.failure_guards = models::hzd::walker_failure_guards();
  return o;
}

analysis::Section impact_section() {
  return analysis::Section::event(models::hzd::kStanceMode, models::hzd::kImpactGuard);
}

// Iterates the full model's Poincaré map from the manifold state with L1⁻ = l1.
HzdBasinSample classify(const FiveLinkWalker& walker, analysis::PoincareMap& map, double l1, double l1_star,
                        int max_steps, double tolerance) {
  HzdBasinSample s;
  s.l1 = l1;
  Eigen::VectorXd x = walker.surface_state(walker.gait().theta_minus, l1);
  for (s.steps = 1; s.steps <= max_steps; ++s.steps) {
    const analysis::PoincareReturn r = map.evaluate(x);
    if (!r.ok()) {
      if (r.failure == analysis::ReturnFailure::kFell && !r.guard_name.empty()) {
        s.outcome = HzdBasinOutcome::kFell;
        s.detail = r.guard_name;
      } else {
        s.outcome = HzdBasinOutcome::kFailed;
        s.detail = one_line(r.message);
      }
      return s;
    }
    x = r.state;
    if (std::abs(walker.angular_momentum(x) - l1_star) <= tolerance * std::abs(l1_star)) {
      s.outcome = HzdBasinOutcome::kConverged;
      return s;
    }
  }
  s.steps = max_steps;
  s.outcome = HzdBasinOutcome::kNotConverged;
  return s;
}

std::vector<HzdBasinSample> basin_line(const FiveLinkWalker& walker, double l1_star, const HzdStudyOptions& o,
                                       const hybrid::SimulatorOptions& simulator) {
  const int points = o.basin_points;
  const double lo = o.basin_lower * l1_star, hi = o.basin_upper * l1_star;
  std::vector<HzdBasinSample> samples(static_cast<std::size_t>(points));
  // One Poincaré map (its simulator workspace) per worker.
  const int workers = std::min(analysis::resolve_threads(o.threads), points);
  std::vector<std::unique_ptr<analysis::PoincareMap>> maps;
  for (int w = 0; w < workers; ++w)
    maps.push_back(
        std::make_unique<analysis::PoincareMap>(walker.system(), impact_section(), map_options(simulator)));
  analysis::parallel_for(points, workers, [&](long i, int worker) {
    const double l1 = lo + (hi - lo) * static_cast<double>(i) / (points - 1);
    samples[static_cast<std::size_t>(i)] = classify(walker, *maps[static_cast<std::size_t>(worker)], l1,
                                                    l1_star, o.basin_steps, o.basin_tolerance);
  });
  return samples;
}

// Contact and posture violations along a simulated run (Bauer2016 eqs. (21)-(24)), sampled every
// dt between events plus every impact.
std::vector<multibody::ContactViolation> run_violations(const FiveLinkWalker& walker,
                                                        const hybrid::SimulationResult& result, double dt) {
  const auto& biped = walker.biped();
  multibody::PlanarTreeWorkspace ws = biped.stance().make_workspace();
  multibody::PlanarTreeWorkspace wa = biped.augmented().make_workspace();
  control::IoWorkspace io = walker.controller().make_workspace();
  multibody::ImpactWorkspace iw = biped.make_impact_workspace();
  multibody::ImpactResult ir = multibody::FiveLinkBiped::make_impact_result();
  multibody::ContactLimits limits = walker.options().limits;
  limits.ground_tolerance = 1e-6;
  std::vector<multibody::ContactViolation> out;
  Eigen::VectorXd u(4), qdd(5);
  const auto& traj = result.trajectory;
  for (double t = traj.t_begin(); t <= traj.t_end(); t += dt) {
    const Eigen::VectorXd x = traj.sample(t);
    walker.controller().evaluate(x.head(5), x.tail(5), io, u, qdd);
    biped.check_stance(t, x.head(5), x.tail(5), qdd, limits, wa, out);
  }
  for (const auto& e : traj.events) {
    biped.impact(e.state_before.head(5), e.state_before.tail(5), iw, ir);
    biped.check_impact(e.time, e.state_before.head(5), ir, limits, ws, out);
  }
  return out;
}

// The contiguous converged run of grid points around the one nearest L1*.
void basin_extent(HzdStudyResult& r) {
  const auto& basin = r.basin;
  std::size_t centre = 0;
  for (std::size_t i = 0; i < basin.size(); ++i)
    if (std::abs(basin[i].l1 - r.l1_star) < std::abs(basin[centre].l1 - r.l1_star)) centre = i;
  if (basin[centre].outcome != HzdBasinOutcome::kConverged) return;
  std::size_t a = centre, b = centre;
  while (a > 0 && basin[a - 1].outcome == HzdBasinOutcome::kConverged) --a;
  while (b + 1 < basin.size() && basin[b + 1].outcome == HzdBasinOutcome::kConverged) ++b;
  r.basin_lo = std::min(basin[a].l1, basin[b].l1);
  r.basin_hi = std::max(basin[a].l1, basin[b].l1);
  r.basin_rel = (*r.basin_hi - *r.basin_lo) / std::abs(r.l1_star);
}

void add_claims(const HzdStudyOptions& o, HzdStudyResult& r) {
  const std::string gains = "PD gains K_P = " + format_rounded(o.omega * o.omega, 4) +
                            " I, K_D = " + format_rounded(2 * o.zeta * o.omega, 4) + " I";
  const std::string transverse = r.orbit.converged ? complex_list(r.orbit.floquet.multipliers, 1) : "";
  const std::string id = "hzd." + o.robot;
  r.claims.push_back(make_claim(
      id + ".delta0_sq", o.scenario,
      "Floquet multiplier of the HZD orbit: δ0² (Bauer2016 eq. (61)) vs the full model's dominant multiplier",
      r.adaptive.closed_form.multiplier, r.full_multiplier, "", kDelta0Tolerance,
      "variational monodromy with saltation; finite differences give " +
          (r.fd_multiplier ? format_rounded(*r.fd_multiplier, 10) : std::string("n/a")) +
          "; transverse multipliers: " + transverse + " (" + gains + ")"));
  const double trap_l1 = *r.trapezoidal.closed_form.l1_star;
  r.claims.push_back(make_claim(
      id + ".l1_star", o.scenario,
      "fixed point L1* (Bauer2016 eq. (60), adaptive quadrature) vs L1 at the full model's fixed point",
      r.l1_star, r.full_l1, "kg m^2/s", kL1Tolerance,
      "trapezoidal n_θ = 401 (Bauer2016 Table 2) gives " + format_rounded(trap_l1, 10) + " (relative " +
          format_rounded((trap_l1 - r.l1_star) / std::abs(r.l1_star), 3) + ")"));
  const double basin_tolerance =
      2.0 * r.grid_step / std::abs(r.l1_star) / std::max(1e-300, r.adaptive.basin_rel.value_or(1.0));
  r.claims.push_back(make_claim(
      id + ".basin_rel", o.scenario,
      "relative basin size s_B (Bauer2016 eqs. (62)-(65)) vs the full-model extent along L1⁻ on the manifold",
      r.adaptive.basin_rel, r.basin_rel, "", basin_tolerance,
      "grid of " + std::to_string(r.basin.size()) + " L1⁻ values, step " + format_rounded(r.grid_step, 4) +
          " kg m^2/s; tolerance = two grid steps relative to |L1*| s_B"));
}

}  // namespace

std::string HzdBasinSample::label() const {
  switch (outcome) {
    case HzdBasinOutcome::kConverged:
      return "converged";
    case HzdBasinOutcome::kFell:
      return "fell: " + detail;
    case HzdBasinOutcome::kFailed:
      return "failed: " + detail;
    case HzdBasinOutcome::kNotConverged:
      return "not converged";
  }
  return "?";
}

void HzdStudyOptions::validate() const {
  if (robot.empty()) throw std::invalid_argument("hzd study: no robot");
  if (!model.walker) throw std::invalid_argument("hzd study: no walker");
  validate_settings();
}

void HzdStudyOptions::validate_settings() const {
  auto fail = [](const std::string& what) { throw std::invalid_argument("hzd study: " + what); };
  solver.validate();
  orbit_tolerances.validate("hzd study: orbit tolerances");
  basin_tolerances.validate("hzd study: basin tolerances");
  if (basin_points < 3 || basin_points > 100001) fail("basin_points must be an integer in [3, 100001]");
  if (basin_steps < 1 || basin_steps > 100000) fail("basin_steps must be an integer in [1, 100000]");
  if (!(basin_lower > basin_upper && basin_upper > 0.0))
    fail("basin_lower > basin_upper > 0 required (factors of L1* < 0)");
  if (!(basin_tolerance > 0.0 && basin_tolerance < 1.0)) fail("basin_tolerance must lie in (0, 1)");
  if (!(orbit_newton_tolerance > 0.0)) fail("orbit_newton_tolerance must be > 0");
  if (threads < 0) fail("threads must be >= 0 (0: all cores)");
  if (run && !(run_sample_dt > 0.0)) fail("run_sample_dt must be > 0");
}

HzdStudyResult run_hzd_study(const HzdStudyOptions& o) {
  o.validate();
  const FiveLinkWalker& walker = *o.model.walker;
  SolverLog solvers(o.solver);
  HzdStudyResult r;

  // Closed form: Bauer2016 Table 2's trapezoidal rule on 401 points, and the adaptive rule.
  r.trapezoidal = models::hzd::summarize_hzd(walker);
  control::PotentialOptions adaptive;
  adaptive.rule = control::QuadratureRule::kAdaptive;
  r.adaptive = models::hzd::summarize_hzd(walker, adaptive);
  if (!r.adaptive.closed_form.feasible || !r.trapezoidal.closed_form.l1_star)
    throw std::runtime_error("the closed form has no stable orbit for this gait");
  r.l1_star = *r.adaptive.closed_form.l1_star;

  // Full model: fixed point and monodromy by both methods.
  const hybrid::SimulatorOptions orbit_solver = solvers.options("orbit", o.orbit_tolerances);
  analysis::PoincareMap map(walker.system(), impact_section(), map_options(orbit_solver));
  analysis::OrbitOptions oo;
  oo.both_methods = true;
  oo.tolerance = o.orbit_newton_tolerance;
  r.orbit = analysis::find_periodic_orbit(
      map, walker.surface_state(walker.gait().theta_minus, 1.05 * r.l1_star), oo);
  if (r.orbit.converged) {
    r.full_l1 = walker.angular_momentum(r.orbit.state);
    r.full_multiplier = r.orbit.floquet.multipliers(0).real();
    Eigen::EigenSolver<Eigen::MatrixXd> es(r.orbit.monodromy_other);
    r.fd_eigenvalues = es.eigenvalues();
    std::sort(r.fd_eigenvalues.data(), r.fd_eigenvalues.data() + r.fd_eigenvalues.size(),
              [](const auto& a, const auto& b) { return std::abs(a) > std::abs(b); });
    r.fd_multiplier = r.fd_eigenvalues(0).real();
  }

  // Transverse multipliers against the PD gains: the same gait (so the same HZD orbit) under
  // each ω; the orbit is started on the closed-form fixed point.
  const hybrid::SimulatorOptions gain_solver = solvers.options("gain sweep", o.orbit_tolerances);
  for (const double omega : o.gain_omegas) {
    models::hzd::WalkerOptions wo = walker.options();
    wo.gains = control::PdGains::second_order(4, omega, o.zeta);
    const FiveLinkWalker w(walker.biped_shared(), walker.gait(), wo);
    analysis::PoincareMap gmap(w.system(), impact_section(), map_options(gain_solver));
    analysis::OrbitOptions go;
    go.tolerance = o.orbit_newton_tolerance;
    const auto orbit =
        analysis::find_periodic_orbit(gmap, w.surface_state(w.gait().theta_minus, r.l1_star), go);
    HzdGainRow row;
    row.omega = omega;
    if (orbit.converged) {
      row.dominant = orbit.floquet.multipliers(0).real();
      row.transverse = std::abs(orbit.floquet.multipliers(1));
    }
    r.gains.push_back(row);
  }

  // Contact checks: one period from the fixed point, and the given run.
  if (r.orbit.converged) {
    hybrid::SimulatorOptions so = solvers.options("contact check along the orbit", o.orbit_tolerances);
    so.record_dense_output = true;
    hybrid::Simulator sim(walker.system(), so);
    const auto& impact = walker.system()->mode(0).guards.front();
    const auto one =
        sim.run(models::hzd::kStanceMode, 0.0, impact.reset(0.0, r.orbit.state), 0.999 * r.orbit.period);
    r.orbit_violations = run_violations(walker, one, r.orbit.period / 400);
  }
  if (o.run) r.run_violations = run_violations(walker, *o.run, o.run_sample_dt);

  // Basin along L1⁻ on the manifold by full-model simulation.
  r.basin = basin_line(walker, r.l1_star, o, solvers.options("basin", o.basin_tolerances));
  r.grid_step = std::abs(r.basin[1].l1 - r.basin[0].l1);
  basin_extent(r);

  // Figure data: V0 and L1 along the step at L1*.
  const control::ZeroDynamicsPotential v0 = walker.potential();
  r.theta = v0.theta;
  r.v0 = v0.v0;
  r.l1_path.resize(v0.theta.size());
  for (Eigen::Index i = 0; i < v0.theta.size(); ++i)
    r.l1_path(i) = walker.l1_along_step(r.l1_star, v0.v0(i)).value_or(std::nan(""));

  add_claims(o, r);
  r.solver_uses = solvers.uses();
  return r;
}

}  // namespace stride::studies
