// The V-SLIP section of the Visser study (see visser_study.hpp): passive SLIP and V-SLIP.
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "stride/models/slip/names.hpp"
#include "stride/studies/text.hpp"
#include "stride/studies/visser_study.hpp"
#include "visser_common.hpp"

namespace stride::studies {
namespace {

namespace slip = models::slip;
using hybrid::Vector;

FamilyRow family_row(const slip::SlipParams& p, double energy, const slip::GaitSearchOptions& search) {
  FamilyRow r;
  r.energy = energy;
  r.gait = slip::find_passive_gait(p, energy, search);
  r.found = r.gait.found;
  if (r.found) r.stability = passive_gait_stability(p, r.gait, search.simulator);
  return r;
}

// Energy where the family's nontrivial |λ| crosses 1, by bisection between two rows of
// different stability (`iterations` halvings).
std::optional<double> stability_boundary(const slip::SlipParams& p, const std::vector<FamilyRow>& rows,
                                         int iterations, const slip::GaitSearchOptions& search) {
  for (std::size_t i = 0; i + 1 < rows.size(); ++i) {
    const FamilyRow &a = rows[i], &b = rows[i + 1];
    if (!a.stability.ok || !b.stability.ok || a.stable() == b.stable()) continue;
    double lo = a.energy, hi = b.energy;
    const bool lo_stable = a.stable();
    for (int k = 0; k < iterations; ++k) {
      const double mid = 0.5 * (lo + hi);
      const FamilyRow m = family_row(p, mid, search);
      if (!m.stability.ok) return std::nullopt;
      (m.stable() == lo_stable ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  }
  return std::nullopt;
}

PassiveRun passive_conservation(const slip::SlipParams& p, const slip::PassiveGait& gait, int steps,
                                hybrid::SimulatorOptions so) {
  so.record_dense_output = false;
  hybrid::Simulator sim(std::make_shared<const hybrid::HybridSystem>(slip::make_passive_slip(p)), so);
  const double t_end = steps * gait.step_time;  // ends at mid-stance after `steps` lift-offs
  const hybrid::SimulationResult r = sim.run(slip::kSingleSupport, 0.0, gait.midstance_state, t_end);
  PassiveRun out;
  out.status = std::string(hybrid::to_string(r.status.reason));
  for (const auto& e : r.trajectory.events) out.liftoffs += e.guard_name == slip::kLiftoffGuard;
  const double h0 = slip::passive_slip_energy(p, gait.midstance_state);
  out.relative_error = std::abs(slip::passive_slip_energy(p, r.final_state) - h0) / h0;
  out.ok = r.status.reason == hybrid::StopReason::kEndTime;
  return out;
}

SliceGrid mid_stance_grid(const VisserOptions& o, double mass, int steps, double tolerance) {
  SliceGrid g;
  g.height_lo = o.basin_height_lo;
  g.height_hi = o.basin_height_hi;
  g.momentum_lo = mass * o.basin_speed_lo;
  g.momentum_hi = mass * o.basin_speed_hi;
  g.resolution = o.basin_resolution;
  g.max_steps = steps;
  g.tolerance = tolerance;
  g.threads = o.threads;
  return g;
}

void add_claims(const VslipStudyInput& in, const VisserOptions& o, VslipStudyResult& r) {
  const slip::PassiveGait& gait = in.gait;
  const auto& st = r.gait_stability;
  r.claims.push_back(make_claim(
      "visser.slip.reference_speed", in.scenario,
      "average speed D/T of the passive SLIP gait used as the V-SLIP reference (Visser et al. Sec. VI)", 1.18,
      gait.found ? std::optional<double>(gait.speed) : std::nullopt, "m/s", kSpeedTolerance,
      "fixed by construction: the gait's energy is solved (TOMS 748 on E) so that D/T equals the target "
      "speed " +
          format_rounded(in.target_speed, 4) +
          " m/s; the claim only checks that the main family reaches it at Table I parameters: E = " +
          format_rounded(gait.energy, 8) + " J, D = " + format_rounded(gait.step_length, 6) +
          " m, T = " + format_rounded(gait.step_time, 6) + " s; on its energy level this gait is " +
          (st.ok && st.nontrivial_radius_variational < 1.0 ? "stable" : "UNSTABLE") +
          " (max nontrivial |λ| " + format_rounded(st.nontrivial_radius_variational, 4) + ")"));
  const bool nominal_ok = r.nominal.completed;
  const std::string fit = std::to_string(in.harmonics) + "-harmonic Fourier reference";
  r.claims.push_back(
      make_claim("visser.vslip.speed", in.scenario,
                 "average forward speed of the closed-loop V-SLIP (Visser et al. Sec. VI)", 1.18,
                 nominal_ok ? std::optional<double>(r.nominal.speed) : std::nullopt, "m/s", kSpeedTolerance,
                 "partly fixed by construction: the reference is the passive gait solved for 1.18 m/s, so "
                 "the closed loop "
                 "can differ from it only through the fit mismatch. Δx/Δt over " +
                     std::to_string(o.cot_steps) + " steps from the reference's touchdown (" + fit +
                     "); the closed-loop orbit gives " +
                     (r.orbit.orbit.converged ? format_rounded(r.orbit.speed, 6) : "—") + " m/s" +
                     (nominal_ok ? "" : "; the run failed: " + one_line(r.nominal.status.message))));
  r.claims.push_back(make_claim(
      "visser.vslip.cot", in.scenario, "cost of transport of the V-SLIP, eq. (20): ∫|⟨u|y⟩|dt / (m_h g Δx)",
      3e-3, nominal_ok ? std::optional<double>(r.nominal.cost_of_transport) : std::nullopt, "1",
      kCotTolerance,
      "over the same run. Sec. VI-C: C ≡ 0 for an exact reference, so C measures the fit mismatch and "
      "depends on the fit, which the paper does not give: with " +
          std::to_string(o.compare_harmonics) + " harmonics C = " +
          (r.compare.completed ? format_rounded(r.compare.cost_of_transport, 3) : std::string("—")) + " (" +
          std::to_string(in.harmonics) + ": " + format_rounded(r.nominal.cost_of_transport, 3) +
          "); most likely the paper's reference was a coarser fit"));
  std::optional<double> radius_var, radius_fd;
  if (r.orbit.orbit.converged) {
    radius_var = r.orbit.radius_variational;
    if (r.orbit.multipliers_fd.size() > 0) radius_fd = r.orbit.radius_fd;
  }
  r.claims.push_back(multiplier_claim(
      "visser.vslip.max_multiplier", in.scenario, "V-SLIP (Proposition 1)", radius_var,
      r.orbit.orbit.converged ? "Touchdown section, chart (q1, p1, p2, c1) with the D-shift at lift-off; "
                                "finite differences give max |λ| " +
                                    format_optional(radius_fd, 6)
                              : "no orbit: " + r.orbit.orbit.reason));
  std::sort(r.claims.begin(), r.claims.end(), [](const Claim& a, const Claim& b) { return a.id < b.id; });
}

}  // namespace

VslipStudyResult run_vslip_study(const VslipStudyInput& in, const VisserOptions& o) {
  o.validate();
  if (in.start.size() != 5)
    throw std::invalid_argument("run_vslip_study: start: expected 5 entries, got " +
                                std::to_string(in.start.size()));
  const slip::SlipParams& p = in.params;
  SolverLog solvers(o.solver);
  VslipStudyResult r;

  // The reference: the model's passive gait, fitted with `harmonics` harmonics.
  r.reference =
      std::make_shared<const slip::ReferenceGait>(slip::make_reference_gait(p, in.gait, in.harmonics));
  slip::GaitSearchOptions search;
  search.simulator = solvers.options("passive gaits", o.gait_tolerances);
  search.simulator.record_dense_output = false;
  r.gait_stability = passive_gait_stability(p, in.gait, search.simulator);

  // Passive gait family over the energy, and where it turns stable.
  for (int i = 0; i < o.family_points; ++i)
    r.family.push_back(family_row(
        p, o.family_energy_lo + (o.family_energy_hi - o.family_energy_lo) * i / (o.family_points - 1),
        search));
  r.boundary = stability_boundary(p, r.family, o.boundary_iterations, search);
  if (r.boundary) r.boundary_row = family_row(p, *r.boundary, search);

  // Closed-loop runs: the paper's numbers from the reference's touchdown, the fit comparison,
  // and the scenario's start for the figures.
  const hybrid::SimulatorOptions walk = solvers.options("V-SLIP walks");
  r.nominal =
      slip::simulate_vslip(p, r.reference, r.reference->touchdown_state(), o.cot_steps, {}, 200, false, walk);
  auto ref_compare =
      std::make_shared<const slip::ReferenceGait>(slip::make_reference_gait(p, in.gait, o.compare_harmonics));
  r.compare =
      slip::simulate_vslip(p, ref_compare, ref_compare->touchdown_state(), o.cot_steps, {}, 200, false, walk);
  r.perturbed =
      slip::simulate_vslip(p, r.reference, in.start, o.figure_steps, {}, o.figure_samples, true, walk);

  // The closed-loop periodic orbit (touchdown section) with both monodromy methods.
  r.orbit = vslip_periodic_orbit(p, r.reference, solvers.options("V-SLIP orbit"));

  // Energy audit of the scenario's own run (audited states W_port, W_abs at the end).
  if (in.run && in.run_start.size() >= 5) {
    const Vector& xe = in.run->final_state;
    const double h0 = slip::vslip_energy(p, slip::VslipPhase::kSingle, in.run_start);
    const double he = slip::vslip_energy(p, slip::vslip_phase(in.run->final_mode), xe);
    r.scenario_audit = std::abs(he - h0 - xe[xe.size() - 2]) / std::max(1.0, std::abs(h0));
  }
  r.passive = passive_conservation(p, in.gait, o.passive_steps, search.simulator);

  // Rough terrain: single steps of ±1, ±2, ±5 cm between two footholds.
  for (const double dz : kTerrainSteps)
    r.terrain.push_back(slip::vslip_step_response(p, r.reference, dz, o.terrain_steps, 3.5,
                                                  o.terrain_tolerance, solvers.options("V-SLIP terrain")));

  // Basin slices at mid-stance.
  {
    const hybrid::SimulatorOptions so = solvers.options("passive basin", o.basin_passive_tolerances);
    r.passive_basin.hip_mass = p.hip_mass;
    r.passive_basin.height_star = in.gait.midstance_state[1];
    r.passive_basin.speed_star = in.gait.midstance_state[2] / p.hip_mass;
    r.passive_basin.result =
        passive_basin_slice(p, in.gait, mid_stance_grid(o, p.hip_mass, o.basin_steps_passive, 1e-6), so);
  }
  {
    const hybrid::SimulatorOptions so = solvers.options("V-SLIP basin", o.basin_tolerances);
    const analysis::PeriodicOrbit orbit = vslip_midstance_orbit(p, r.reference, so);
    r.vslip_basin.hip_mass = p.hip_mass;
    r.vslip_basin.height_star = orbit.state[1];
    r.vslip_basin.speed_star = orbit.state[2] / p.hip_mass;
    r.vslip_basin.result = vslip_basin_slice(
        p, r.reference, orbit, mid_stance_grid(o, p.hip_mass, o.basin_steps, o.basin_tolerance), so);
  }

  add_claims(in, o, r);
  r.solver_uses = solvers.uses();
  return r;
}

}  // namespace stride::studies
