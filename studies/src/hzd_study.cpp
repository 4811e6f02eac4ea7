// The HZD cross-check study (see hzd_study.hpp).
#include "stride/studies/hzd_study.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "stride/analysis/parallel.hpp"
#include "stride/analysis/poincare.hpp"
#include "stride/studies/hzd_verification.hpp"
#include "stride/studies/text.hpp"

namespace stride::studies {
namespace {

namespace control = models::control;
namespace multibody = models::multibody;
using models::hzd::FiveLinkWalker;

constexpr double kDelta0Tolerance = 1e-6;
constexpr double kL1Tolerance = 1e-8;

std::vector<HzdBasinSample> basin_line(const FiveLinkWalker& walker, double l1_star, const HzdStudyOptions& o,
                                       const hybrid::SimulatorOptions& simulator) {
  const int points = o.basin_points;
  const double lo = o.basin_lower * l1_star, hi = o.basin_upper * l1_star;
  std::vector<HzdBasinSample> samples(static_cast<std::size_t>(points));
  // One Poincaré map (its simulator workspace) per worker.
  const int workers = std::min(analysis::resolve_threads(o.threads), points);
  std::vector<std::unique_ptr<analysis::PoincareMap>> maps;
  for (int w = 0; w < workers; ++w)
    maps.push_back(std::make_unique<analysis::PoincareMap>(walker.system(), hzd_impact_section(),
                                                           hzd_map_options(simulator)));
  analysis::parallel_for(points, workers, [&](long i, int worker) {
    const double l1 = lo + (hi - lo) * static_cast<double>(i) / (points - 1);
    samples[static_cast<std::size_t>(i)] = classify_hzd_sample(
        walker, *maps[static_cast<std::size_t>(worker)], l1, l1_star, o.basin_steps, o.basin_tolerance);
  });
  return samples;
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
  // Each bisected edge is a bracket midpoint, within edge_tolerance/2 · |L1*| of the edge, so
  // (hi − lo)/|L1*| is within edge_tolerance of the full model's s_B; the tolerance allows twice that.
  const double basin_tolerance =
      2.0 * o.edge_tolerance / std::max(1e-300, r.adaptive.basin_rel.value_or(1.0));
  r.claims.push_back(make_claim(
      id + ".basin_rel", o.scenario,
      "relative basin size s_B (Bauer2016 eqs. (62)-(65)) vs the full-model extent along L1⁻ on the manifold",
      r.adaptive.basin_rel, r.edge_rel, "", basin_tolerance,
      "edges by scan (" + std::to_string(o.basin_scan_points) + " samples per side) and bisection to " +
          format_rounded(o.edge_tolerance, 3) + " |L1*| (" + std::to_string(r.edge_evaluations) +
          " samples): L1⁻ in [" + format_optional(r.edge_lo, 6) + ", " + format_optional(r.edge_hi, 6) +
          "] (ended by " + r.lo_cause + " / " + r.hi_cause + ") vs closed form [" +
          format_optional(r.adaptive.l1_min, 6) + ", " + format_rounded(r.adaptive.closed_form.l1_max, 6) +
          "]; grid of " + std::to_string(r.basin.size()) + " gives " + format_optional(r.basin_rel, 4) +
          "; tolerance = 2 · edge tolerance relative to s_B" +
          (r.edge_note.empty() ? std::string() : "; " + r.edge_note)));
}

}  // namespace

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
  if (basin_scan_points < 1 || basin_scan_points > 10000)
    fail("basin_scan_points must be an integer in [1, 10000]");
  if (!(edge_tolerance > 0.0 && edge_tolerance < 1.0)) fail("edge_tolerance must lie in (0, 1)");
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
  HzdStudyResult r;

  // Closed form, full-model fixed point with both monodromy methods, contact check along the
  // orbit and the bisected basin edges (hzd_verification.hpp).
  HzdVerificationOptions vo;
  vo.solver = o.solver;
  vo.orbit_tolerances = o.orbit_tolerances;
  vo.basin_tolerances = o.basin_tolerances;
  vo.orbit_newton_tolerance = o.orbit_newton_tolerance;
  vo.basin_tolerance = o.basin_tolerance;
  vo.basin_steps = o.basin_steps;
  vo.basin_lower = o.basin_lower;
  vo.basin_upper = o.basin_upper;
  vo.basin_scan_points = o.basin_scan_points;
  vo.edge_tolerance = o.edge_tolerance;
  vo.threads = o.threads;
  HzdVerification v = verify_hzd_gait(walker, vo);
  if (!v.l1_star || !v.trapezoidal.closed_form.l1_star)
    throw std::runtime_error("the closed form has no stable orbit for this gait");
  r.trapezoidal = v.trapezoidal;
  r.adaptive = v.adaptive;
  r.l1_star = *v.l1_star;
  r.orbit = std::move(v.orbit);
  r.full_l1 = v.full_l1;
  r.full_multiplier = v.full_multiplier;
  r.fd_multiplier = v.fd_multiplier;
  r.fd_eigenvalues = std::move(v.fd_eigenvalues);
  r.orbit_violations = std::move(v.orbit_violations);
  r.edge_lo = v.basin_lo;
  r.edge_hi = v.basin_hi;
  r.edge_rel = v.basin_rel;
  r.lo_bracket = v.lo_bracket;
  r.hi_bracket = v.hi_bracket;
  r.lo_cause = v.lo_cause;
  r.hi_cause = v.hi_cause;
  r.edge_evaluations = v.basin_evaluations;
  r.edge_note = v.basin_note;
  // The verification's settings first ("orbit", "contact check along the orbit", "basin edges"), then
  // the study's own.
  SolverLog solvers(o.solver);

  // Transverse multipliers against the PD gains: the same gait (so the same HZD orbit) under
  // each ω; the orbit is started on the closed-form fixed point.
  const hybrid::SimulatorOptions gain_solver = solvers.options("gain sweep", o.orbit_tolerances);
  for (const double omega : o.gain_omegas) {
    models::hzd::WalkerOptions wo = walker.options();
    wo.gains = control::PdGains::second_order(4, omega, o.zeta);
    const FiveLinkWalker w(walker.biped_shared(), walker.gait(), wo);
    analysis::PoincareMap gmap(w.system(), hzd_impact_section(), hzd_map_options(gain_solver));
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

  // Contact checks along the given run.
  if (o.run) r.run_violations = hzd_contact_violations(walker, *o.run, o.run_sample_dt);

  // The basin line along L1⁻ on the manifold by full-model simulation (the figure).
  r.basin = basin_line(walker, r.l1_star, o, solvers.options("basin line", o.basin_tolerances));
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
  r.solver_uses = std::move(v.solver_uses);
  r.solver_uses.insert(r.solver_uses.end(), solvers.uses().begin(), solvers.uses().end());
  return r;
}

}  // namespace stride::studies
