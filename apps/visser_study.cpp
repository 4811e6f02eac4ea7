// The "Visser" study of `stride report` (issue 4): the SLIP walkers of Visser, Stramigioli &
// Carloni simulated by Stride. One study, three sections by the scenario's model:
// - slip.vslip: the passive bipedal SLIP (Sec. II) and the V-SLIP (Sec. III): the passive gait
//   family with its Floquet multipliers and stability boundary, the reference gait, the
//   closed-loop speed and cost of transport (eq. (20)), the closed-loop periodic orbit with its
//   multipliers by both monodromy methods (Proposition 1 claims asymptotic convergence), the
//   energy audit of every run, basin slices (passive vs V-SLIP) and single steps in the ground;
// - slip.feet / slip.knees: the V-SLIP with feet (Sec. IV) and with knees (Sec. V): speed and
//   cost of transport on the closed-loop orbit, the orbit on the lift-off section with both
//   monodromy methods (Propositions 2, 3), the energy audit, a basin slice at lift-off.
//
// Claims (tolerances fixed here, before any comparison; "paper" is Visser et al. Sec. VI):
//   visser.slip.reference_speed    speed D/T of the passive gait used as the reference (1.18 m/s)
//   visser.<model>.speed           average forward speed on the closed loop (1.18/1.01/0.64 m/s)
//   visser.<model>.cot             cost of transport eq. (20) over that walk (3e-3/0.32/0.34)
//   visser.<model>.max_multiplier  max |λ| of the closed-loop orbit (paper: none; the verdict is
//                                  the propositions' claim |λ| < 1)
#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <numbers>
#include <optional>
#include <sstream>
#include <thread>

#include "error.hpp"
#include "json.hpp"
#include "python_script.hpp"
#include "stride/analysis/basin.hpp"
#include "stride/hybrid/simulator.hpp"
#include "stride/models/slip/slip_analysis.hpp"
#include "stride/models/slip/slip_registry.hpp"
#include "study.hpp"

namespace stride::cli {

namespace {

namespace slip = models::slip;
using hybrid::Vector;

// Speeds: 2 % relative. The paper gives two decimals (rounding alone is up to 0.8 % at 0.64 m/s)
// and leaves open how its reference was fitted (footnote 1) and, for the swing-leg models, the
// swing timing; 2 % is what we accept from those unstated choices. Fixed before comparing.
constexpr double kSpeedTolerance = 0.02;
// Cost of transport: 50 % relative. The paper's value (one significant digit) comes from the
// mismatch between the fitted reference and the passive orbit alone (Sec. VI-C: C ≡ 0 for an
// exact reference), so it depends on the fit, which the paper does not give; a factor within
// ±50 % is what we would call the same order. Fixed before comparing.
constexpr double kCotTolerance = 0.5;

double option(const models::ParameterSet& o, const char* key) { return o.at(key); }
int count_option(const models::ParameterSet& o, const char* key, int lo, int hi) {
  const double v = option(o, key);
  if (v != std::floor(v) || v < lo || v > hi)
    throw RuntimeFailure(std::string("[study] ") + key + " must be an integer in [" + std::to_string(lo) +
                         ", " + std::to_string(hi) + "], got " + format_number(v));
  return static_cast<int>(v);
}

// A claim without a paper value whose verdict is the propositions' claim max |λ| < 1.
ClaimResult multiplier_claim(const std::string& id, const std::string& scenario, const std::string& model,
                             std::optional<double> radius, std::string note) {
  ClaimResult c;
  c.id = id;
  c.scenario = scenario;
  c.description = "max |λ| of the closed-loop periodic orbit of the " + model +
                  " (Floquet multipliers, variational monodromy with saltation)";
  c.stride = radius;
  c.unit = "1";
  c.tolerance = 0.0;
  c.verdict = !radius ? Verdict::kNotComputed : *radius < 1.0 ? Verdict::kReproduced : Verdict::kDiffers;
  c.note =
      "paper value null: Visser et al. give no multipliers; the verdict is the proposition's claim of "
      "asymptotic convergence, max |λ| < 1 (one-sided). " +
      std::move(note);
  return c;
}

std::string complex_list(const Eigen::VectorXcd& v) {
  std::string out;
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    out += (out.empty() ? "" : ", ") + format_rounded(v(i).real(), 4);
    if (std::abs(v(i).imag()) > 1e-12)
      out += (v(i).imag() > 0 ? "+" : "−") + format_rounded(std::abs(v(i).imag()), 4) + "i";
  }
  return out.empty() ? "—" : out;
}

std::string opt(std::optional<double> v, int digits) { return v ? format_rounded(*v, digits) : "—"; }

// One symmetric gait of the passive family with its stability on the energy level set.
struct FamilyRow {
  double energy = 0.0;
  bool found = false;
  slip::PassiveGait gait;
  slip::PassiveGaitStability stability;
  [[nodiscard]] bool stable() const { return stability.ok && stability.nontrivial_radius_variational < 1.0; }
};

FamilyRow family_row(const slip::SlipParams& p, double energy) {
  FamilyRow r;
  r.energy = energy;
  r.gait = slip::find_passive_gait(p, energy);
  r.found = r.gait.found;
  if (r.found) r.stability = slip::passive_gait_stability(p, r.gait);
  return r;
}

// Energy where the family's nontrivial |λ| crosses 1, by bisection between two rows of
// different stability (`iterations` halvings).
std::optional<double> stability_boundary(const slip::SlipParams& p, const std::vector<FamilyRow>& rows,
                                         int iterations) {
  for (std::size_t i = 0; i + 1 < rows.size(); ++i) {
    const FamilyRow &a = rows[i], &b = rows[i + 1];
    if (!a.stability.ok || !b.stability.ok || a.stable() == b.stable()) continue;
    double lo = a.energy, hi = b.energy;
    const bool lo_stable = a.stable();
    for (int k = 0; k < iterations; ++k) {
      const double mid = 0.5 * (lo + hi);
      const FamilyRow m = family_row(p, mid);
      if (!m.stability.ok) return std::nullopt;
      (m.stable() == lo_stable ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  }
  return std::nullopt;
}

// Energy conservation of the passive SLIP over `steps` steps from its gait's mid-stance state.
struct PassiveRun {
  bool ok = false;
  int liftoffs = 0;
  double relative_error = 0.0;
  std::string status;
};

PassiveRun passive_conservation(const slip::SlipParams& p, const slip::PassiveGait& gait, int steps) {
  hybrid::SimulatorOptions so = slip::GaitSearchOptions::default_simulator();
  so.record_dense_output = false;
  hybrid::Simulator sim(std::make_shared<const hybrid::HybridSystem>(slip::make_passive_slip(p)), so);
  const double t_end = steps * gait.step_time;  // ends at mid-stance after `steps` lift-offs
  const hybrid::SimulationResult r = sim.run(slip::kSingleSupport, 0.0, gait.midstance_state, t_end);
  PassiveRun out;
  out.status = std::string(hybrid::to_string(r.status.reason));
  for (const auto& e : r.trajectory.events) out.liftoffs += e.guard_name == "liftoff";
  const double h0 = slip::passive_slip_energy(p, gait.midstance_state);
  out.relative_error = std::abs(slip::passive_slip_energy(p, r.final_state) - h0) / h0;
  out.ok = r.status.reason == hybrid::StopReason::kEndTime;
  return out;
}

// A basin slice at mid-stance: hip height × horizontal speed (chart axes 0 and 1).
struct Slice {
  analysis::BasinResult result;
  double speed_star = 0.0;  ///< q̇1 of the orbit at mid-stance [m/s]
  double height_star = 0.0;
};

analysis::BasinOptions slice_options(const models::ParameterSet& o, double mass, int steps,
                                     double tolerance) {
  analysis::BasinOptions bo;
  bo.axes = {0, 1};
  bo.lower = {option(o, "basin_height_lo"), mass * option(o, "basin_speed_lo")};
  bo.upper = {option(o, "basin_height_hi"), mass * option(o, "basin_speed_hi")};
  const int n = count_option(o, "basin_resolution", 2, 101);
  bo.resolution = {n, n};
  bo.max_steps = steps;
  bo.tolerance = tolerance;
  bo.threads = std::max(1, std::min(2, static_cast<int>(std::thread::hardware_concurrency())));
  return bo;
}

Slice passive_slice(const slip::SlipParams& p, const slip::PassiveGait& gait, const models::ParameterSet& o) {
  auto sys = std::make_shared<const hybrid::HybridSystem>(slip::make_passive_slip(p));
  auto po = slip::slip_poincare_options(slip::passive_slip_failure_guards());
  po.simulator.rtol = 1e-9;
  po.simulator.atol = 1e-10;
  auto factory = analysis::make_map_factory(sys, slip::passive_midstance_section(), po);
  Slice s;
  s.height_star = gait.midstance_state[1];
  s.speed_star = gait.midstance_state[2] / p.hip_mass;
  s.result = analysis::basin_of_attraction(
      factory, gait.midstance_state,
      slice_options(o, p.hip_mass, count_option(o, "basin_steps_passive", 1, 1000), 1e-6));
  return s;
}

Slice vslip_slice(const slip::SlipParams& p, std::shared_ptr<const slip::ReferenceGait> ref,
                  const models::ParameterSet& o) {
  slip::VslipOptions vo;
  vo.audit = false;
  vo.wrap = true;
  auto sys = std::make_shared<const hybrid::HybridSystem>(slip::make_vslip(p, ref, vo));
  auto po = slip::slip_poincare_options(slip::vslip_failure_guards());
  po.simulator.rtol = 1e-8;
  po.simulator.atol = 1e-9;
  const analysis::Section section = slip::vslip_midstance_section();
  analysis::PoincareMap map(sys, section, po);
  analysis::OrbitOptions oo;
  oo.tolerance = 1e-8;
  const analysis::PeriodicOrbit orbit = analysis::find_periodic_orbit(map, ref->midstance_state(), oo);
  if (!orbit.converged) throw RuntimeFailure("V-SLIP basin: no orbit at mid-stance: " + orbit.reason);
  Slice s;
  s.height_star = orbit.state[1];
  s.speed_star = orbit.state[2] / p.hip_mass;
  s.result = analysis::basin_of_attraction(
      analysis::make_map_factory(sys, section, po), orbit,
      slice_options(o, p.hip_mass, count_option(o, "basin_steps", 1, 1000), option(o, "basin_tolerance")));
  return s;
}

double fraction(const analysis::BasinResult& b, analysis::SampleClass c) {
  return b.samples.empty() ? 0.0 : static_cast<double>(b.count(c)) / static_cast<double>(b.samples.size());
}

void write_slice(JsonWriter& j, const char* name, const Slice& s, double mass) {
  static const char* kClass[] = {"converged",      "fell",          "no_return",  "zeno",
                                 "solver_failure", "not_converged", "off_section"};
  j.key(name).begin_object();
  j.field("height_star", s.height_star).field("speed_star", s.speed_star);
  Vector h(s.result.points.rows()), v(s.result.points.rows());
  std::vector<std::string> cls;
  for (Eigen::Index i = 0; i < s.result.points.rows(); ++i) {
    h[i] = s.result.points(i, 0);
    v[i] = s.result.points(i, 1) / mass;
    cls.emplace_back(kClass[static_cast<int>(s.result.samples[static_cast<std::size_t>(i)].result)]);
  }
  j.field("height", h).field("speed", v).field("outcome", cls);
  j.end_object();
}

StudyOutput run_vslip_section(const StudyContext& ctx, const models::ParameterSet& options) {
  const auto start = std::chrono::steady_clock::now();
  const Scenario& sc = ctx.run.scenario;
  const slip::SlipParams p = slip::slip_params_from(sc.parameters);
  StudyOutput out;

  // The reference: the passive gait of the scenario's target speed (or energy), 16-harmonic fit.
  const slip::PassiveGait gait = slip::slip_gait_from(p, sc.parameters);
  const int harmonics = static_cast<int>(option(sc.parameters, "harmonics"));
  auto ref = std::make_shared<const slip::ReferenceGait>(slip::make_reference_gait(p, gait, harmonics));
  const slip::PassiveGaitStability gait_stab = slip::passive_gait_stability(p, gait);

  // Passive gait family over the energy, and where it turns stable.
  std::vector<FamilyRow> family;
  {
    const int n = count_option(options, "family_points", 2, 200);
    const double lo = option(options, "family_energy_lo"), hi = option(options, "family_energy_hi");
    for (int i = 0; i < n; ++i) family.push_back(family_row(p, lo + (hi - lo) * i / (n - 1)));
  }
  const std::optional<double> boundary =
      stability_boundary(p, family, count_option(options, "boundary_iterations", 0, 40));
  std::optional<FamilyRow> boundary_row;
  if (boundary) boundary_row = family_row(p, *boundary);

  // Closed-loop runs: the paper's numbers from the reference's touchdown, the fit comparison,
  // and the perturbed start of the scenario for the figures.
  const int cot_steps = count_option(options, "cot_steps", 1, 1000);
  const slip::VslipRun nominal = slip::simulate_vslip(p, ref, ref->touchdown_state(), cot_steps);
  const int compare_h = count_option(options, "compare_harmonics", 1, 64);
  auto ref_compare =
      std::make_shared<const slip::ReferenceGait>(slip::make_reference_gait(p, gait, compare_h));
  const slip::VslipRun compare =
      slip::simulate_vslip(p, ref_compare, ref_compare->touchdown_state(), cot_steps);
  const Vector x_start = sc.instance.initial_state.head(5);
  const slip::VslipRun perturbed =
      slip::simulate_vslip(p, ref, x_start, count_option(options, "figure_steps", 1, 1000), {},
                           count_option(options, "figure_samples", 10, 5000), true);

  // The closed-loop periodic orbit (touchdown section) with both monodromy methods.
  const slip::VslipOrbit orbit = slip::vslip_periodic_orbit(p, ref);
  std::optional<double> radius_var, radius_fd;
  if (orbit.orbit.converged) {
    radius_var = orbit.radius_variational;
    if (orbit.multipliers_fd.size() > 0) radius_fd = orbit.radius_fd;
  }

  // Energy audit of the scenario's own run (audited states W_port, W_abs at the end).
  std::optional<double> scenario_audit;
  if (ctx.run.completed && !ctx.run.failed()) {
    const auto& r = ctx.run.result;
    const Vector& x0 = sc.instance.initial_state;
    const Vector& xe = r.final_state;
    const slip::VslipPhase ph = slip::vslip_phase(r.final_mode);
    const double h0 = slip::vslip_energy(p, slip::VslipPhase::kSingle, x0);
    const double he = slip::vslip_energy(p, ph, xe);
    scenario_audit = std::abs(he - h0 - xe[xe.size() - 2]) / std::max(1.0, std::abs(h0));
  }
  const PassiveRun passive = passive_conservation(p, gait, count_option(options, "passive_steps", 1, 1000));

  // Rough terrain: single steps of ±1, ±2, ±5 cm between two footholds.
  const int terrain_steps = count_option(options, "terrain_steps", 4, 1000);
  std::vector<slip::VslipStepResponse> terrain;
  for (const double dz : {0.01, -0.01, 0.02, -0.02, 0.05, -0.05})
    terrain.push_back(
        slip::vslip_step_response(p, ref, dz, terrain_steps, 3.5, option(options, "terrain_tolerance")));

  // Basin slices at mid-stance.
  const Slice passive_basin = passive_slice(p, gait, options);
  const Slice vslip_basin = vslip_slice(p, ref, options);

  // Figure data.
  const std::string base = sc.name + "_visser";
  {
    std::ofstream f(ctx.out_dir / (base + ".json"));
    JsonWriter j(f);
    j.begin_object();
    const std::size_t n = perturbed.samples.size();
    Vector t(n), q1(n), q2(n), q2ref(n), h1(n), h2(n), k1(n), k2(n), dh(n), wport(n);
    const double h0 = perturbed.samples.empty() ? 0.0 : perturbed.samples.front().energy;
    for (std::size_t i = 0; i < n; ++i) {
      const slip::VslipSample& s = perturbed.samples[i];
      const auto k = static_cast<Eigen::Index>(i);
      t[k] = s.t;
      q1[k] = s.x[0];
      q2[k] = s.x[1];
      q2ref[k] = ref->height(s.x[0]);
      h1[k] = s.control.h1;
      h2[k] = s.control.h2;
      k1[k] = s.control.stiffness[0];
      k2[k] = slip::vslip_phase(s.mode) == slip::VslipPhase::kSingle ? std::nan("") : s.control.stiffness[1];
      dh[k] = s.energy - h0;
      wport[k] = s.x[s.x.size() - 2];
    }
    j.field("t", t).field("q1", q1).field("q2", q2).field("q2_ref", q2ref).field("h1", h1).field("h2", h2);
    j.field("k1", k1).field("k2", k2).field("energy_change", dh).field("port_work", wport);
    Vector fe(family.size()), fv(family.size()), fr(family.size());
    for (std::size_t i = 0; i < family.size(); ++i) {
      const auto k = static_cast<Eigen::Index>(i);
      fe[k] = family[i].energy;
      fv[k] = family[i].found ? family[i].gait.speed : std::nan("");
      fr[k] = family[i].stability.ok ? family[i].stability.nontrivial_radius_variational : std::nan("");
    }
    j.field("family_energy", fe).field("family_speed", fv).field("family_radius", fr);
    j.field("reference_energy", gait.energy).field("reference_speed", gait.speed);
    j.field("stability_boundary", boundary);
    write_slice(j, "basin_passive", passive_basin, p.hip_mass);
    write_slice(j, "basin_vslip", vslip_basin, p.hip_mass);
    j.end_object();
    f << "\n";
  }
  const std::string figure = base + ".png";
  const std::string figure_note = render_study_figure(ctx, "plot_visser.py", base);

  // Claims.
  const std::string fit = std::to_string(harmonics) + "-harmonic Fourier reference";
  out.claims.push_back(make_claim(
      "visser.slip.reference_speed", sc.name,
      "average speed D/T of the passive SLIP gait used as the V-SLIP reference (Visser et al. Sec. VI)", 1.18,
      gait.found ? std::optional<double>(gait.speed) : std::nullopt, "m/s", kSpeedTolerance,
      "our choice: the gait's energy is solved (secant on E) so that D/T equals the target speed " +
          format_rounded(option(sc.parameters, "target_speed"), 4) +
          " m/s; the claim checks that the main family reaches it at Table I parameters: E = " +
          format_rounded(gait.energy, 8) + " J, D = " + format_rounded(gait.step_length, 6) +
          " m, T = " + format_rounded(gait.step_time, 6) + " s; on its energy level this gait is " +
          (gait_stab.ok && gait_stab.nontrivial_radius_variational < 1.0 ? "stable" : "UNSTABLE") +
          " (max nontrivial |λ| " + format_rounded(gait_stab.nontrivial_radius_variational, 4) + ")"));
  const bool nominal_ok = nominal.completed;
  out.claims.push_back(make_claim(
      "visser.vslip.speed", sc.name,
      "average forward speed of the closed-loop V-SLIP (Visser et al. Sec. VI)", 1.18,
      nominal_ok ? std::optional<double>(nominal.speed) : std::nullopt, "m/s", kSpeedTolerance,
      "Δx/Δt over " + std::to_string(cot_steps) + " steps from the reference's touchdown (" + fit +
          "); the closed-loop orbit gives " + (orbit.orbit.converged ? format_rounded(orbit.speed, 6) : "—") +
          " m/s; it differs from the passive gait's speed only through the fit mismatch" +
          (nominal_ok ? "" : "; the run failed: " + one_line(nominal.status.message))));
  out.claims.push_back(make_claim(
      "visser.vslip.cot", sc.name, "cost of transport of the V-SLIP, eq. (20): ∫|⟨u|y⟩|dt / (m_h g Δx)", 3e-3,
      nominal_ok ? std::optional<double>(nominal.cost_of_transport) : std::nullopt, "1", kCotTolerance,
      "over the same run. Sec. VI-C: C ≡ 0 for an exact reference, so C measures the fit mismatch and "
      "depends on the fit, which the paper does not give: with " +
          std::to_string(compare_h) + " harmonics C = " +
          (compare.completed ? format_rounded(compare.cost_of_transport, 3) : std::string("—")) + " (" +
          std::to_string(harmonics) + ": " + format_rounded(nominal.cost_of_transport, 3) +
          "); most likely the paper's reference was a coarser fit"));
  out.claims.push_back(
      multiplier_claim("visser.vslip.max_multiplier", sc.name, "V-SLIP (Proposition 1)", radius_var,
                       orbit.orbit.converged
                           ? "Touchdown section, chart (q1, p1, p2, c1) with the D-shift at lift-off; finite "
                             "differences give max |λ| " +
                                 opt(radius_fd, 6)
                           : "no orbit: " + orbit.orbit.reason));
  std::sort(out.claims.begin(), out.claims.end(),
            [](const ClaimResult& a, const ClaimResult& b) { return a.id < b.id; });

  // Section.
  std::ostringstream md;
  md << "#### Visser: SLIP and V-SLIP\n\n";
  md << "Visser, Stramigioli & Carloni: the passive bipedal SLIP (Sec. II) and the V-SLIP with variable leg "
        "stiffness under the Proposition 1 controller (Sec. III), Table I parameters (m_h = "
     << format_rounded(p.hip_mass, 4) << " kg, L0 = " << format_rounded(p.rest_length, 4)
     << " m, α0 = " << format_rounded(p.attack_angle * 180.0 / std::numbers::pi, 4)
     << "°, k0 = " << format_rounded(p.stiffness, 5) << " N/m, k ∈ [" << format_rounded(p.stiffness_min, 5)
     << ", " << format_rounded(p.stiffness_max, 5)
     << "] N/m, L_e = " << format_rounded(p.transition_margin, 3)
     << " m, κp = " << format_rounded(p.kappa_p, 4) << ", κd = " << format_rounded(p.kappa_d, 4)
     << ", κv = " << format_rounded(p.kappa_v, 4) << ").\n\n";
  md << "Modelling choices (the paper leaves them open):\n\n";
  md << "- passive gait: the symmetric gait of the main family (highest mid-stance root of the shooting "
        "function) whose energy is solved for D/T = "
     << format_rounded(option(sc.parameters, "target_speed"), 4)
     << " m/s (the paper's speed): E = " << format_rounded(gait.energy, 8) << " J, mid-stance height "
     << format_rounded(gait.midstance_height, 6) << " m, D = " << format_rounded(gait.step_length, 6)
     << " m, T = " << format_rounded(gait.step_time, 6)
     << " s, T_swing (single support) = " << format_rounded(gait.single_support_time, 6)
     << " s, double support " << format_rounded(gait.double_support_time, 6) << " s\n";
  md << "- reference (footnote 1): finite Fourier series in q1 with " << harmonics
     << " harmonics, least-squares fit to 4000 samples of one period; fit residual q2*: RMS "
     << format_rounded(ref->info().height_fit_rms, 3) << " m, max "
     << format_rounded(ref->info().height_fit_max, 3) << " m; q̇1*: RMS "
     << format_rounded(ref->info().speed_fit_rms, 3) << " m/s, max "
     << format_rounded(ref->info().speed_fit_max, 3) << " m/s\n";
  md << "- the swing leg is held at α0 (massless, eq. (1)); on uneven ground the reference height is taken "
        "above the stance (trailing) foot; stiffness saturated into [k_min, k_max] (eq. (6))\n";
  md << "- cost of transport eq. (20) over " << cot_steps
     << " steps from the reference's touchdown state; the figures from this scenario's start (mid-stance, "
        "start_height "
     << format_rounded(option(sc.parameters, "start_height"), 4) << " m, start_momentum "
     << format_rounded(option(sc.parameters, "start_momentum"), 4) << ")\n\n";

  md << "Passive gait family (Table I, symmetric gaits; multipliers on the touchdown section, one is the "
        "trivial energy multiplier 1):\n\n";
  md << "| E [J] | speed [m/s] | step length [m] | step time [s] | nontrivial multipliers (variational) | "
        "max "
        "\\|λ\\| variational | max \\|λ\\| finite diff. | energy multiplier | stable? "
        "|\n|---|---|---|---|---|---|"
        "---|---|---|\n";
  auto family_line = [&md](const FamilyRow& r, const std::string& tag) {
    md << "| " << format_rounded(r.energy, 8) << tag << " | ";
    if (!r.found) {
      md << "no gait | — | — | — | — | — | — | — |\n";
      return;
    }
    md << format_rounded(r.gait.speed, 6) << " | " << format_rounded(r.gait.step_length, 6) << " | "
       << format_rounded(r.gait.step_time, 6) << " | ";
    if (!r.stability.ok) {
      md << "failed: " << one_line(r.stability.message) << " | — | — | — | — |\n";
      return;
    }
    md << complex_list(r.stability.nontrivial_variational) << " | "
       << format_rounded(r.stability.nontrivial_radius_variational, 7) << " | "
       << format_rounded(r.stability.nontrivial_radius_fd, 7) << " | "
       << format_rounded(r.stability.energy_multiplier_variational, 8) << " | "
       << (r.stable() ? "stable" : "unstable") << " |\n";
  };
  std::vector<FamilyRow> rows = family;
  FamilyRow reference_row;
  reference_row.energy = gait.energy;
  reference_row.found = true;
  reference_row.gait = gait;
  reference_row.stability = gait_stab;
  rows.push_back(reference_row);
  if (boundary_row) rows.push_back(*boundary_row);
  std::sort(rows.begin(), rows.end(),
            [](const FamilyRow& a, const FamilyRow& b) { return a.energy < b.energy; });
  for (const FamilyRow& r : rows) {
    const bool is_ref = r.energy == gait.energy;
    const bool is_boundary = boundary && r.energy == *boundary;
    family_line(r, is_ref ? " (reference)" : is_boundary ? " (boundary)" : "");
  }
  md << "\n**Finding:** the passive gait at the paper's speed is **"
     << (gait_stab.ok && gait_stab.nontrivial_radius_variational < 1.0 ? "stable" : "unstable")
     << "** on its energy level (max nontrivial |λ| = "
     << format_rounded(gait_stab.nontrivial_radius_variational, 4) << "); ";
  if (boundary)
    md << "along the family the nontrivial multipliers cross the unit circle at E ≈ "
       << format_rounded(*boundary, 5) << " J (bisection, " << option(options, "boundary_iterations")
       << " halvings), the gaits above it are stable. The V-SLIP controller stabilises a gait that is "
          "unstable "
          "without it.\n\n";
  else
    md << "no stability change was found in the sampled energy range.\n\n";

  md << "V-SLIP closed-loop periodic orbit (touchdown section, chart (q1, p1, p2, c1), q1 and the feet "
        "shifted by −D at lift-off):\n\n";
  if (orbit.orbit.converged) {
    md << "| method | multipliers | max \\|λ\\| |\n|---|---|---|\n";
    md << "| variational equations + saltation matrices | " << complex_list(orbit.multipliers_variational)
       << " | " << format_rounded(orbit.radius_variational, 6) << " |\n";
    md << "| central finite differences of P | " << complex_list(orbit.multipliers_fd) << " | "
       << opt(radius_fd, 6) << " |\n\n";
    md << "- period " << format_rounded(orbit.step_time, 8) << " s, speed " << format_rounded(orbit.speed, 8)
       << " m/s, " << orbit.orbit.map_evaluations << " map evaluations; verdict: "
       << (orbit.radius_variational < 1.0 ? "**asymptotically stable** (all |λ| < 1, as Proposition 1 claims)"
                                          : "**not stable** (some |λ| ≥ 1)")
       << "\n\n";
  } else {
    md << "not found: " << one_line(orbit.orbit.reason) << "\n\n";
  }

  md << "Energy audit (port-Hamiltonian balance H(t) − H(0) = ∫⟨u|y⟩dt; the passive SLIP has no port):\n\n";
  md << "| run | steps | residual (relative) | within 1e-6? |\n|---|---|---|---|\n";
  auto audit_line = [&md](const std::string& name, const std::string& steps, std::optional<double> res) {
    md << "| " << name << " | " << steps << " | " << (res ? format_rounded(*res, 3) : std::string("—"))
       << " | " << (res ? (*res <= 1e-6 ? "yes" : "**no**") : "—") << " |\n";
  };
  audit_line("passive SLIP from its gait (\\|H_end − H_0\\| / H_0)",
             std::to_string(passive.liftoffs) + " (" + passive.status + ")",
             passive.ok ? std::optional<double>(passive.relative_error) : std::nullopt);
  audit_line("this scenario's run (to t_end)", "—", scenario_audit);
  audit_line("V-SLIP from the reference's touchdown (speed, CoT)", std::to_string(nominal.steps),
             nominal.steps > 0 ? std::optional<double>(nominal.audit_error) : std::nullopt);
  audit_line("V-SLIP, " + std::to_string(compare_h) + "-harmonic reference", std::to_string(compare.steps),
             compare.steps > 0 ? std::optional<double>(compare.audit_error) : std::nullopt);
  audit_line("V-SLIP from this scenario's start (figures)", std::to_string(perturbed.steps),
             perturbed.steps > 0 ? std::optional<double>(perturbed.audit_error) : std::nullopt);
  for (const auto& tr : terrain)
    audit_line("V-SLIP over a " + format_rounded(100 * tr.height, 3) + " cm step",
               std::to_string(tr.run.steps),
               tr.run.steps > 0 ? std::optional<double>(tr.run.audit_error) : std::nullopt);
  md << "\n";

  md << "Rough terrain: a single step in the ground 3.5 step lengths ahead (between two footholds), "
     << terrain_steps
     << " steps from the reference's touchdown; recovered when max |h1| per step falls below "
     << format_rounded(option(options, "terrain_tolerance"), 3) << " m again:\n\n";
  md << "| step height [cm] | survived? | disturbed step | steps to recover | max \\|h1\\| after the step "
        "[m] | "
        "failure |\n|---|---|---|---|---|---|\n";
  for (const auto& tr : terrain) {
    double mh = 0.0;
    for (std::size_t i = static_cast<std::size_t>(std::max(0, tr.disturbed_step)); i < tr.run.max_h1.size();
         ++i)
      mh = std::max(mh, tr.run.max_h1[i]);
    md << "| " << format_rounded(100 * tr.height, 3) << " | " << (tr.survived ? "yes" : "**no**") << " | "
       << tr.disturbed_step << " | "
       << (tr.steps_to_recover >= 0 ? std::to_string(tr.steps_to_recover) : "never") << " | "
       << format_rounded(mh, 4) << " | " << (tr.survived ? std::string("—") : one_line(tr.failure)) << " |\n";
  }
  md << "\n";

  const auto& bp = passive_basin.result;
  md << "Basin slices at mid-stance (hip height × forward speed, " << bp.samples.size()
     << " grid points over height [" << format_rounded(option(options, "basin_height_lo"), 4) << ", "
     << format_rounded(option(options, "basin_height_hi"), 4) << "] m and speed ["
     << format_rounded(option(options, "basin_speed_lo"), 4) << ", "
     << format_rounded(option(options, "basin_speed_hi"), 4) << "] m/s, other coordinates on the orbit):\n\n";
  md << "| model | orbit (height, speed) | converged | survived without converging | fell | other | max "
        "returns |\n|---|---|---|---|---|---|---|\n";
  auto basin_line = [&md](const std::string& name, const Slice& s, int steps) {
    using analysis::SampleClass;
    const long n = static_cast<long>(s.result.samples.size());
    const long rest = n - s.result.count(SampleClass::kConverged) -
                      s.result.count(SampleClass::kNotConverged) - s.result.count(SampleClass::kFell);
    const double other = n > 0 ? static_cast<double>(rest) / static_cast<double>(n) : 0.0;
    md << "| " << name << " | (" << format_rounded(s.height_star, 5) << " m, "
       << format_rounded(s.speed_star, 5) << " m/s) | "
       << format_rounded(fraction(s.result, SampleClass::kConverged), 4) << " | "
       << format_rounded(fraction(s.result, SampleClass::kNotConverged), 4) << " | "
       << format_rounded(fraction(s.result, SampleClass::kFell), 4) << " | " << format_rounded(other, 4)
       << " | " << steps << " |\n";
  };
  basin_line("passive SLIP (reference gait)", passive_basin,
             static_cast<int>(option(options, "basin_steps_passive")));
  basin_line("V-SLIP (Proposition 1)", vslip_basin, static_cast<int>(option(options, "basin_steps")));
  md << "\nThe passive SLIP conserves energy, so a start off the gait's energy level cannot converge to it; "
        "for it \"survived\" (walked every return without falling) is the measure. Data `"
     << base << ".json`.\n\n";
  md << "The V-SLIP with feet (Sec. IV) and with knees (Sec. V) have sections of their own (scenarios "
        "`visser_feet.toml`, `visser_knees.toml`).\n\n";
  if (figure_note.empty())
    md << "![Visser: error functions h1, h2 (Fig. 4), hip path (Fig. 11), stiffness (Fig. 12), energy "
          "balance "
          "(Figs. 13-14), passive gait family, basin slices]("
       << figure << ")\n\n";
  else
    md << "Figure skipped: " << figure_note << "\n\n";
  out.markdown = md.str();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  out.summary = "V-SLIP " + format_rounded(nominal.speed, 6) + " m/s, CoT " +
                format_rounded(nominal.cost_of_transport, 3) + ", max |λ| " + opt(radius_var, 4) +
                ", passive |λ| " + format_rounded(gait_stab.nontrivial_radius_variational, 4) + ", " +
                format_rounded(seconds, 3) + " s";
  return out;
}

// ---------------------------------------------------------------- swing-leg models (Secs. IV, V)

// What the swing-leg section needs of a model, so that feet and knees share one code path.
struct SwingModel {
  std::string key;    // "feet" or "knees": the claim ids
  std::string title;  // for the section heading
  std::string proposition;
  std::shared_ptr<const hybrid::HybridSystem> audited, plain;
  Vector reference_start;  // single-support state just after a lift-off of the reference (no audit)
  int single_dim = 0;
  double total_mass = 0.0, gravity = 0.0, stiffness = 0.0, hip_mass = 0.0;
  slip::HipReference reference;
  std::function<slip::WalkResult(const Vector& x0, int steps)> walk;
  std::function<Vector(std::string_view mode, const Vector& x)> errors;
  std::function<Eigen::Vector2d(std::string_view mode, const Vector& x)> stiffness_of;  // k1, k2 (NaN)
  std::function<double(std::string_view mode, const Vector& x)> energy;
  std::function<Vector(const Vector& double_support)> lift_off;  // the lift-off map (no audit)
  // Walk over a single step of height dz from reference_start (issue 4): steps, tolerance.
  std::function<slip::SwingStepResponse(double dz, int steps, double tolerance)> step_response;
};

bool is_single(std::string_view mode) { return mode.rfind("single_support", 0) == 0; }

SwingModel feet_model(const models::ParameterSet& parameters) {
  SwingModel m;
  const slip::VslipFeetParams p = slip::slip_feet_params_from(parameters);
  m.key = "feet";
  m.title = "V-SLIP with feet";
  m.proposition = "Proposition 2";
  m.reference = slip::hip_reference(*slip::slip_reference_from(p, parameters));
  m.audited =
      std::make_shared<const hybrid::HybridSystem>(slip::make_vslip_feet(p, m.reference, {.audit = true}));
  m.plain = std::make_shared<const hybrid::HybridSystem>(slip::make_vslip_feet(p, m.reference));
  const slip::HipReference ref = m.reference;
  m.lift_off = [p, ref](const Vector& x) { return Vector(slip::feet_lift_off_map(p, ref.step_length, x)); };
  m.reference_start = m.lift_off(slip::reference_lift_off_state(p, ref));
  m.single_dim = slip::kFeetSingleSupportDim;
  m.total_mass = p.total_mass();
  m.gravity = p.gravity;
  m.stiffness = p.stiffness;
  m.hip_mass = p.hip_mass;
  m.walk = [p, ref](const Vector& x0, int steps) { return slip::walk_vslip_feet(p, ref, x0, steps); };
  m.step_response = [p, ref, x0 = m.reference_start](double dz, int steps, double tolerance) {
    return slip::vslip_feet_step_response(p, ref, x0, dz, steps, 3.5, tolerance);
  };
  m.errors = [p, ref](std::string_view mode, const Vector& x) {
    return Vector(slip::feet_errors(p, ref, mode, x));
  };
  m.stiffness_of = [p, ref](std::string_view mode, const Vector& x) -> Eigen::Vector2d {
    if (is_single(mode)) return {p.stiffness + slip::feet_single_support_control(p, ref, x)[0], std::nan("")};
    const Eigen::Vector2d u =
        slip::double_support_control(p, ref, x.head(slip::kDoubleSupportDim), mode == "double_support_band");
    return {p.stiffness + u[0], p.stiffness + u[1]};
  };
  m.energy = [p](std::string_view mode, const Vector& x) {
    return is_single(mode) ? slip::feet_single_support_energy(p, x) : slip::double_support_energy(p, x);
  };
  return m;
}

SwingModel knees_model(const models::ParameterSet& parameters) {
  SwingModel m;
  const slip::VslipKneesParams p = slip::slip_knees_params_from(parameters);
  m.key = "knees";
  m.title = "V-SLIP with knees";
  m.proposition = "Proposition 3";
  m.reference = slip::hip_reference(*slip::slip_reference_from(p.base, parameters));
  m.audited =
      std::make_shared<const hybrid::HybridSystem>(slip::make_vslip_knees(p, m.reference, {.audit = true}));
  m.plain = std::make_shared<const hybrid::HybridSystem>(slip::make_vslip_knees(p, m.reference));
  const slip::HipReference ref = m.reference;
  m.lift_off = [p, ref](const Vector& x) { return Vector(slip::knees_lift_off_map(p, ref.step_length, x)); };
  m.reference_start = m.lift_off(slip::reference_lift_off_state(p.base, ref));
  m.single_dim = slip::kKneesSingleSupportDim;
  m.total_mass = p.base.total_mass();
  m.gravity = p.base.gravity;
  m.stiffness = p.base.stiffness;
  m.hip_mass = p.base.hip_mass;
  m.walk = [p, ref](const Vector& x0, int steps) { return slip::walk_vslip_knees(p, ref, x0, steps); };
  m.step_response = [p, ref, x0 = m.reference_start](double dz, int steps, double tolerance) {
    return slip::vslip_knees_step_response(p, ref, x0, dz, steps, 3.5, tolerance);
  };
  m.errors = [p, ref](std::string_view mode, const Vector& x) {
    return Vector(slip::knees_errors(p, ref, mode, x));
  };
  m.stiffness_of = [p, ref](std::string_view mode, const Vector& x) -> Eigen::Vector2d {
    if (is_single(mode)) {
      const auto phase = mode == "single_support_hold" ? slip::SwingPhase::kHold : slip::SwingPhase::kSwing;
      return {p.base.stiffness + slip::knees_single_support_control(p, ref, x, phase)[0], std::nan("")};
    }
    const Eigen::Vector2d u = slip::double_support_control(p.base, ref, x.head(slip::kDoubleSupportDim),
                                                           mode == "double_support_band");
    return {p.base.stiffness + u[0], p.base.stiffness + u[1]};
  };
  m.energy = [p](std::string_view mode, const Vector& x) {
    return is_single(mode) ? slip::knees_single_support_energy(p, x) : slip::double_support_energy(p.base, x);
  };
  return m;
}

analysis::PoincareOptions swing_map_options() {
  analysis::PoincareOptions po;
  po.max_time = 5.0;
  po.simulator.rtol = 1e-10;  // finite differences need the integration noise well below h²
  po.simulator.atol = 1e-12;
  po.simulator.record_dense_output = false;
  po.failure_guards = {"fall", "flight", "front_lift_off"};
  return po;
}

// The lift-off section (guard "lift_off" of "double_support_band"), chart without q1, so chart axes
// 0 and 1 are the hip height q2 and the momentum p1 = m_h q̇1 at lift-off.
analysis::Section swing_section() {
  analysis::Section s = analysis::Section::event("double_support_band", "lift_off");
  s.chart_drop = 0;
  return s;
}

StudyOutput run_swing_section(const StudyContext& ctx, const models::ParameterSet& options,
                              const SwingModel& m) {
  const auto start = std::chrono::steady_clock::now();
  const Scenario& sc = ctx.run.scenario;
  StudyOutput out;

  // Closed-loop periodic orbit on the lift-off section, Newton from the state after 6 steps.
  analysis::PeriodicOrbit orbit;
  Eigen::VectorXcd fd_multipliers;
  {
    hybrid::SimulatorOptions so = swing_map_options().simulator;
    hybrid::Simulator sim(m.plain, so);
    const hybrid::SimulationResult r = sim.run("single_support", 0.0, m.reference_start, 20.0);
    Vector guess;
    int count = 0;
    for (const auto& e : r.trajectory.events)
      if (e.guard_name == "lift_off" && ++count == 6) guess = e.state_before;
    if (guess.size() == 0)
      throw RuntimeFailure(m.title +
                           ": fewer than 6 steps from the reference start: " + one_line(r.status.message));
    analysis::PoincareMap map(m.plain, swing_section(), swing_map_options());
    analysis::OrbitOptions oo;
    oo.both_methods = true;
    oo.tolerance = 1e-9;
    orbit = analysis::find_periodic_orbit(map, guess, oo);
    if (orbit.converged && orbit.monodromy_other.size() > 0)
      fd_multipliers = analysis::floquet_analysis(orbit.monodromy_other).multipliers;
  }
  std::optional<double> radius_var, radius_fd;
  if (orbit.converged) {
    radius_var = orbit.floquet.multipliers.cwiseAbs().maxCoeff();
    if (fd_multipliers.size() > 0) radius_fd = fd_multipliers.cwiseAbs().maxCoeff();
  }

  // Walks: on the orbit (the claims) and from the reference's lift-off (the transient).
  const int cot_steps = count_option(options, "cot_steps", 1, 1000);
  const Vector orbit_start = orbit.converged ? m.lift_off(orbit.state) : m.reference_start;
  const slip::WalkResult on_orbit = m.walk(orbit_start, cot_steps);
  const slip::WalkResult from_reference = m.walk(m.reference_start, cot_steps);

  // The scenario's start, simulated with dense output for the figures and the audit.
  hybrid::SimulatorOptions fo;
  fo.rtol = 1e-10;
  fo.atol = 1e-12;
  fo.record_dense_output = true;
  hybrid::Simulator fsim(m.audited, fo);
  const hybrid::SimulationResult fr =
      fsim.run(sc.instance.initial_mode, 0.0, sc.instance.initial_state, sc.t_end);
  const bool figure_ok = fr.status.reason == hybrid::StopReason::kEndTime;
  std::optional<double> scenario_audit;
  {
    const Vector& x0 = sc.instance.initial_state;
    const Vector& xe = fr.final_state;
    const std::string mode_end = m.audited->mode(fr.final_mode).name;
    const Eigen::Index a = xe.size() - slip::kAuditStates;  // W_abs, W_port, E_td, E_lo, X
    const double dh = m.energy(mode_end, xe) - m.energy("single_support", x0);
    const double exchanged = xe[a] + xe[a + 2] + xe[a + 3];
    if (exchanged > 0.0) scenario_audit = std::abs(dh - (xe[a + 1] - xe[a + 2] + xe[a + 3])) / exchanged;
  }

  // Basin slice on the lift-off section: hip height × forward speed.
  std::optional<Slice> basin;
  if (orbit.converged) {
    analysis::BasinOptions bo;
    bo.axes = {0, 1};
    const double h = orbit.state[1], v = orbit.state[2] / m.hip_mass;
    const double dh = option(options, "swing_basin_height");
    bo.lower = {h - dh, m.hip_mass * v * option(options, "swing_basin_speed_lo")};
    bo.upper = {std::min(h + dh, 0.999), m.hip_mass * v * option(options, "swing_basin_speed_hi")};
    const int n = count_option(options, "swing_basin_resolution", 2, 101);
    bo.resolution = {n, n};
    bo.max_steps = count_option(options, "swing_basin_steps", 1, 1000);
    bo.tolerance = option(options, "basin_tolerance");
    bo.threads = std::max(1, std::min(2, static_cast<int>(std::thread::hardware_concurrency())));
    Slice sl;
    sl.height_star = h;
    sl.speed_star = v;
    auto po = swing_map_options();
    po.simulator.rtol = 1e-8;
    po.simulator.atol = 1e-10;
    sl.result =
        analysis::basin_of_attraction(analysis::make_map_factory(m.plain, swing_section(), po), orbit, bo);
    basin = std::move(sl);
  }

  // Figure data.
  const std::string base = sc.name + "_visser";
  double max_h2_late = 0.0;  // max |h2| over the second half of the scenario's run [m/s]
  {
    std::ofstream f(ctx.out_dir / (base + ".json"));
    JsonWriter j(f);
    j.begin_object();
    j.field("kind", "swing").field("title", m.title);
    const int samples = count_option(options, "figure_samples", 10, 5000) *
                        std::max(1, static_cast<int>(std::ceil(sc.t_end / m.reference.single_support_time)));
    const double t0 = fr.trajectory.t_begin(), t1 = fr.trajectory.t_end();
    const auto n = static_cast<Eigen::Index>(samples + 1);
    Vector t(n), q1(n), q2(n), q2ref(n), k1(n), k2(n), dh(n), work(n);
    std::vector<Vector> h(4, Vector(n));
    const double h0 = m.energy("single_support", sc.instance.initial_state);
    for (Eigen::Index i = 0; i < n; ++i) {
      const double ts = t0 + (t1 - t0) * static_cast<double>(i) / static_cast<double>(samples);
      const hybrid::Segment& sg =
          fr.trajectory.segments[static_cast<std::size_t>(fr.trajectory.segment_at(ts))];
      const Vector x = sg.sample(ts);
      const std::string mode = m.audited->mode(sg.mode).name;
      const Eigen::Index a = x.size() - slip::kAuditStates;
      t[i] = ts;
      q1[i] = x[0] + x[a + 4];  // undo the −D shifts (X accumulates them)
      q2[i] = x[1];
      q2ref[i] = m.reference.height(x[0]);
      const Vector e = m.errors(mode, x);
      for (int k = 0; k < 4; ++k) h[static_cast<std::size_t>(k)][i] = k < e.size() ? e[k] : std::nan("");
      const Eigen::Vector2d kk = m.stiffness_of(mode, x);
      k1[i] = kk[0];
      k2[i] = kk[1];
      dh[i] = m.energy(mode, x) - h0;
      work[i] = x[a + 1] - x[a + 2] + x[a + 3];
    }
    for (Eigen::Index i = n / 2; i < n; ++i)
      if (std::isfinite(h[1][i])) max_h2_late = std::max(max_h2_late, std::abs(h[1][i]));
    j.field("t", t).field("q1", q1).field("q2", q2).field("q2_ref", q2ref);
    j.field("h1", h[0]).field("h2", h[1]).field("h3", h[2]).field("h4", h[3]);
    j.field("k1", k1).field("k2", k2).field("energy_change", dh).field("port_work", work);
    if (basin) write_slice(j, "basin", *basin, m.hip_mass);
    j.end_object();
    f << "\n";
  }
  const std::string figure = base + ".png";
  const std::string figure_note = render_study_figure(ctx, "plot_visser.py", base);

  // Claims.
  const double paper_speed = m.key == "feet" ? 1.01 : 0.64;
  const double paper_cot = m.key == "feet" ? 0.32 : 0.34;
  const std::string orbit_speed =
      orbit.converged ? format_rounded(m.reference.step_length / orbit.period, 6) : std::string("—");
  out.claims.push_back(make_claim(
      "visser." + m.key + ".speed", sc.name,
      "average forward speed of the " + m.title + " (Visser et al. Sec. VI)", paper_speed,
      on_orbit.ok ? std::optional<double>(on_orbit.average_speed) : std::nullopt, "m/s", kSpeedTolerance,
      "Δx/Δt over " + std::to_string(cot_steps) +
          " steps on the closed-loop orbit (D / period = " + orbit_speed +
          " m/s); from the reference's lift-off " + format_rounded(from_reference.average_speed, 6) +
          " m/s; period " + (orbit.converged ? format_rounded(orbit.period, 5) : std::string("—")) +
          " s against the reference's " +
          format_rounded(m.reference.gait ? m.reference.gait->step_time() : std::nan(""), 5) +
          " s. The swing leg makes the hip lag the reference (Sec. VI). Most likely reason for a difference: "
          "the step period follows from the swing timing, which the paper leaves open (ours: T_swing = the "
          "passive gait's single-support time, " +
          format_rounded(m.reference.single_support_time, 5) + " s, " +
          (m.key == "knees" ? "minimum-jerk angle and parabolic retraction" : "minimum-jerk angle") +
          " from the lift-off state)" +
          (on_orbit.ok ? "" : "; the walk failed: " + one_line(on_orbit.message))));
  out.claims.push_back(make_claim(
      "visser." + m.key + ".cot", sc.name, "cost of transport of the " + m.title + ", eq. (20)", paper_cot,
      on_orbit.ok ? std::optional<double>(on_orbit.cost_of_transport) : std::nullopt, "1", kCotTolerance,
      "∫|⟨u|y⟩|dt / (m g0 Δx) over the same walk, m = m_h + 2 m_f = " + format_rounded(m.total_mass, 4) +
          " kg (our reading of eq. (20)); ∫|⟨u|y⟩|dt = " + format_rounded(on_orbit.abs_port_work, 5) +
          " J over " + format_rounded(on_orbit.distance, 5) +
          " m. Unlike the V-SLIP, here the inputs do real work on the swing leg every step, so C is not a "
          "fit "
          "artefact; it depends on T_swing and on the swing reference (minimum-jerk" +
          std::string(m.key == "knees" ? ", parabolic retraction" : "") + "), which the paper leaves open"));
  out.claims.push_back(multiplier_claim(
      "visser." + m.key + ".max_multiplier", sc.name, m.title + " (" + m.proposition + ")", radius_var,
      orbit.converged
          ? "Lift-off section (double_support_band → single_support), chart (q2, p1, p2, c_r, c_f); "
            "finite differences give max |λ| " +
                opt(radius_fd, 6)
          : "no orbit: " + one_line(orbit.reason)));

  // Section.
  std::ostringstream md;
  md << "#### Visser: " << m.title << "\n\n";
  md << "Visser et al. " << (m.key == "feet" ? "Sec. IV (eqs. (11)–(14))" : "Sec. V (eqs. (15)–(19))")
     << " under " << m.proposition << ", Table I and Sec. " << (m.key == "feet" ? "IV-C" : "V-C")
     << " parameters (models/slip/vslip_" << m.key
     << ".hpp), tracking the same 16-harmonic reference of the 1.18 m/s passive gait as the V-SLIP. "
        "Choices: T_swing = "
     << format_rounded(m.reference.single_support_time, 6)
     << " s (the passive gait's single-support time), the horizontal coordinates shifted by −D = "
     << format_rounded(-m.reference.step_length, 6)
     << " m at every lift-off (exact: the reference is periodic), total mass m_h + 2 m_f in eq. (20).\n\n";
  md << "| quantity | on the closed-loop orbit | from the reference's lift-off | this scenario's start |\n"
        "|---|---|---|---|\n";
  auto walk_cell = [](const slip::WalkResult& w, double slip::WalkResult::*field, int digits) {
    return w.ok ? format_rounded(w.*field, digits) : "failed: " + one_line(w.message);
  };
  md << "| average speed [m/s] (" << cot_steps << " steps) | "
     << walk_cell(on_orbit, &slip::WalkResult::average_speed, 6) << " | "
     << walk_cell(from_reference, &slip::WalkResult::average_speed, 6) << " | — |\n";
  md << "| cost of transport eq. (20) | " << walk_cell(on_orbit, &slip::WalkResult::cost_of_transport, 5)
     << " | " << walk_cell(from_reference, &slip::WalkResult::cost_of_transport, 5) << " | — |\n";
  md << "| foot energy lost at touchdowns [J] | " << walk_cell(on_orbit, &slip::WalkResult::touchdown_loss, 5)
     << " | " << walk_cell(from_reference, &slip::WalkResult::touchdown_loss, 5) << " | — |\n";
  md << "| energy audit residual (relative to the energy exchanged) | "
     << walk_cell(on_orbit, &slip::WalkResult::audit_residual, 3) << " | "
     << walk_cell(from_reference, &slip::WalkResult::audit_residual, 3) << " | " << opt(scenario_audit, 3)
     << (figure_ok ? "" : " (run stopped: " + one_line(fr.status.message) + ")") << " |\n\n";
  md << "Energy audit: stored energy change = port work − foot energy lost at touchdown + energy given at "
        "lift-off (the flows are lossless); required to close to 1e-6: "
     << ((on_orbit.ok && on_orbit.audit_residual <= 1e-6 && from_reference.ok &&
          from_reference.audit_residual <= 1e-6 && scenario_audit && *scenario_audit <= 1e-6)
             ? "**yes**"
             : "**no**")
     << ".\n\n";
  {
    // Rough terrain (issue 4): single steps of ±1, ±2, ±5 cm between two footholds.
    const int terrain_steps = count_option(options, "terrain_steps", 4, 1000);
    const double tol = option(options, "swing_terrain_tolerance");
    md << "Rough terrain: a single step in the ground 3.5 step lengths ahead of the stance foot (between two "
          "footholds), "
       << terrain_steps
       << " steps from the reference's lift-off (absolute coordinates on the uneven ground: no lift-off "
          "shift), compared lift-off by lift-off with the same walk on flat "
          "ground; the deviation is max(|Δq1|, |Δ(q2 − z(c_r))|, |Δq̇1|, |Δq̇2|, |Δc_r|, |Δc_f|) of the "
          "double-support state at lift-off (horizontal coordinates modulo the step length), and the gait "
          "has recovered when it falls below "
       << format_rounded(tol, 3) << " again:\n\n";
    md << "| step height [cm] | survived? | disturbed step | steps to recover | max deviation [m, m/s] | "
          "failure |\n|---|---|---|---|---|---|\n";
    for (const double dz : {0.01, -0.01, 0.02, -0.02, 0.05, -0.05}) {
      const slip::SwingStepResponse tr = m.step_response(dz, terrain_steps, tol);
      md << "| " << format_rounded(100 * dz, 3) << " | " << (tr.survived ? "yes" : "**no**") << " | "
         << tr.disturbed_step << " | "
         << (tr.steps_to_recover >= 0 ? std::to_string(tr.steps_to_recover) : "never") << " | "
         << format_rounded(tr.max_deviation, 4) << " | "
         << (tr.survived ? std::string("—") : one_line(tr.failure)) << " |\n";
    }
    md << "\n";
  }
  md << "The forward-speed error h2 = q̇1*(q1) − q̇1 is not controlled in single support (" << m.proposition
     << " steers h1 and the swing leg only): over the second half of this scenario's run max |h2| = "
     << format_rounded(max_h2_late, 4)
     << " m/s, i.e. the hip slows well below the reference while the swing leg is brought forward — the lag "
        "behind the V-SLIP that Sec. VI describes, and the reason the step takes longer than the "
        "reference's.\n\n";
  md << "Closed-loop periodic orbit (lift-off section, chart (q2, p1, p2, c_r, c_f)):\n\n";
  if (orbit.converged) {
    md << "| method | multipliers | max \\|λ\\| |\n|---|---|---|\n";
    md << "| variational equations + saltation matrices | " << complex_list(orbit.floquet.multipliers)
       << " | " << opt(radius_var, 6) << " |\n";
    md << "| central finite differences of P | " << complex_list(fd_multipliers) << " | " << opt(radius_fd, 6)
       << " |\n\n";
    md << "- period " << format_rounded(orbit.period, 8) << " s, speed " << orbit_speed
       << " m/s, hip at lift-off (" << format_rounded(orbit.state[0], 6) << ", "
       << format_rounded(orbit.state[1], 6) << ") m, " << orbit.map_evaluations
       << " map evaluations; verdict: "
       << (*radius_var < 1.0 ? "**asymptotically stable** (all |λ| < 1, as " + m.proposition + " claims)"
                             : std::string("**not stable** (some |λ| ≥ 1)"))
       << "\n\n";
  } else {
    md << "not found: " << one_line(orbit.reason) << "\n\n";
  }
  if (basin) {
    using analysis::SampleClass;
    md << "Basin slice on the lift-off section (hip height × forward speed, " << basin->result.samples.size()
       << " grid points, height ±" << format_rounded(option(options, "swing_basin_height"), 3)
       << " m and speed × [" << format_rounded(option(options, "swing_basin_speed_lo"), 3) << ", "
       << format_rounded(option(options, "swing_basin_speed_hi"), 3) << "] around the orbit, at most "
       << static_cast<int>(option(options, "swing_basin_steps")) << " returns): converged "
       << format_rounded(fraction(basin->result, SampleClass::kConverged), 4) << ", fell "
       << format_rounded(fraction(basin->result, SampleClass::kFell), 4) << ", not converged "
       << format_rounded(fraction(basin->result, SampleClass::kNotConverged), 4) << ". Data `" << base
       << ".json`.\n\n";
  }
  if (figure_note.empty())
    md << "![Visser, " << m.title << ": error functions (Fig. " << (m.key == "feet" ? "7" : "10")
       << "), hip path (Fig. 11), stiffness (Fig. 12), energy balance (Figs. 13-14), basin slice](" << figure
       << ")\n\n";
  else
    md << "Figure skipped: " << figure_note << "\n\n";
  out.markdown = md.str();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  out.summary = m.title + " " + format_rounded(on_orbit.average_speed, 5) + " m/s, CoT " +
                format_rounded(on_orbit.cost_of_transport, 3) + ", max |λ| " + opt(radius_var, 4) + ", " +
                format_rounded(seconds, 3) + " s";
  return out;
}

StudyOutput run_visser_study(const StudyContext& ctx, const models::ParameterSet& options) {
  const std::string& model = ctx.run.scenario.model;
  if (model == "slip.feet") return run_swing_section(ctx, options, feet_model(ctx.run.scenario.parameters));
  if (model == "slip.knees") return run_swing_section(ctx, options, knees_model(ctx.run.scenario.parameters));
  return run_vslip_section(ctx, options);
}

}  // namespace

StudyInfo visser_study_info() {
  StudyInfo info;
  info.name = "visser";
  info.description =
      "Visser et al. SLIP / V-SLIP: passive gait family, reference, speed, cost of transport, closed-loop "
      "multipliers, energy audit, basin slices, rough terrain";
  info.models = "slip.vslip, slip.feet, slip.knees";
  info.accepts = [](std::string_view model) {
    return model == "slip.vslip" || model == "slip.feet" || model == "slip.knees";
  };
  info.defaults = {{"family_energy_lo", 146.0},
                   {"family_energy_hi", 157.0},
                   {"family_points", 12},
                   {"boundary_iterations", 10},
                   {"cot_steps", 10},
                   {"compare_harmonics", 6},
                   {"figure_steps", 8},
                   {"figure_samples", 200},
                   {"passive_steps", 20},
                   {"terrain_steps", 12},
                   {"terrain_tolerance", 1e-5},
                   {"swing_terrain_tolerance", 1e-4},
                   {"basin_resolution", 11},
                   {"basin_height_lo", 0.888},
                   {"basin_height_hi", 0.999},
                   {"basin_speed_lo", 0.2},
                   {"basin_speed_hi", 2.0},
                   {"basin_steps_passive", 20},
                   {"basin_steps", 30},
                   {"basin_tolerance", 1e-5},
                   {"swing_basin_resolution", 7},
                   {"swing_basin_height", 0.02},
                   {"swing_basin_speed_lo", 0.8},
                   {"swing_basin_speed_hi", 1.2},
                   {"swing_basin_steps", 20}};
  info.run = run_visser_study;
  return info;
}

}  // namespace stride::cli
