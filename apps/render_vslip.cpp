// Renders the V-SLIP section of the Visser study (studies/visser_study.hpp): Markdown, figure data
// and the figure (scripts/plot_visser.py). No physics here.
#include <algorithm>
#include <numbers>
#include <sstream>

#include "stride/studies/text.hpp"
#include "study.hpp"

namespace stride::cli {
namespace {

namespace slip = models::slip;
using studies::format_optional;
using studies::format_rounded;
using studies::one_line;

nlohmann::json figure_data(const studies::VslipStudyInput& in, const studies::VslipStudyResult& r) {
  nlohmann::json j;
  const auto& samples = r.perturbed.samples;
  const double h0 = samples.empty() ? 0.0 : samples.front().energy;
  std::vector<double> t, q1, q2, q2ref, h1, h2, k1, k2, dh, wport;
  for (const slip::VslipSample& s : samples) {
    t.push_back(s.t);
    q1.push_back(s.x[0]);
    q2.push_back(s.x[1]);
    q2ref.push_back(r.reference->height(s.x[0]));
    h1.push_back(s.control.h1);
    h2.push_back(s.control.h2);
    k1.push_back(s.control.stiffness[0]);
    k2.push_back(slip::vslip_phase(s.mode) == slip::VslipPhase::kSingle ? std::nan("")
                                                                        : s.control.stiffness[1]);
    dh.push_back(s.energy - h0);
    wport.push_back(s.x[s.x.size() - 2]);
  }
  j["t"] = json_vector(t);
  j["q1"] = json_vector(q1);
  j["q2"] = json_vector(q2);
  j["q2_ref"] = json_vector(q2ref);
  j["h1"] = json_vector(h1);
  j["h2"] = json_vector(h2);
  j["k1"] = json_vector(k1);
  j["k2"] = json_vector(k2);
  j["energy_change"] = json_vector(dh);
  j["port_work"] = json_vector(wport);
  std::vector<double> fe, fv, fr;
  for (const auto& row : r.family) {
    fe.push_back(row.energy);
    fv.push_back(row.found ? row.gait.speed : std::nan(""));
    fr.push_back(row.stability.ok ? row.stability.nontrivial_radius_variational : std::nan(""));
  }
  j["family_energy"] = json_vector(fe);
  j["family_speed"] = json_vector(fv);
  j["family_radius"] = json_vector(fr);
  j["reference_energy"] = in.gait.energy;
  j["reference_speed"] = in.gait.speed;
  j["stability_boundary"] = json_number(r.boundary);
  j["basin_passive"] = slice_json(r.passive_basin);
  j["basin_vslip"] = slice_json(r.vslip_basin);
  return j;
}

void family_table(std::ostringstream& md, const studies::VslipStudyInput& in,
                  const studies::VslipStudyResult& r) {
  md << "Passive gait family (Table I, symmetric gaits; multipliers on the touchdown section, one is the "
        "trivial energy multiplier 1):\n\n";
  md << "| E [J] | speed [m/s] | step length [m] | step time [s] | nontrivial multipliers (variational) | "
        "max "
        "\\|λ\\| variational | max \\|λ\\| finite diff. | energy multiplier | stable? |\n"
        "|---|---|---|---|---|---|---|---|---|\n";
  auto line = [&md](const studies::FamilyRow& row, const std::string& tag) {
    md << "| " << format_rounded(row.energy, 8) << tag << " | ";
    if (!row.found) {
      md << "no gait | — | — | — | — | — | — | — |\n";
      return;
    }
    md << format_rounded(row.gait.speed, 6) << " | " << format_rounded(row.gait.step_length, 6) << " | "
       << format_rounded(row.gait.step_time, 6) << " | ";
    if (!row.stability.ok) {
      md << "failed: " << one_line(row.stability.message) << " | — | — | — | — |\n";
      return;
    }
    md << multipliers_list(row.stability.nontrivial_variational) << " | "
       << format_rounded(row.stability.nontrivial_radius_variational, 7) << " | "
       << format_rounded(row.stability.nontrivial_radius_fd, 7) << " | "
       << format_rounded(row.stability.energy_multiplier_variational, 8) << " | "
       << (row.stable() ? "stable" : "unstable") << " |\n";
  };
  std::vector<studies::FamilyRow> rows = r.family;
  studies::FamilyRow reference_row;
  reference_row.energy = in.gait.energy;
  reference_row.found = true;
  reference_row.gait = in.gait;
  reference_row.stability = r.gait_stability;
  rows.push_back(reference_row);
  if (r.boundary_row) rows.push_back(*r.boundary_row);
  std::sort(rows.begin(), rows.end(), [](const auto& a, const auto& b) { return a.energy < b.energy; });
  for (const auto& row : rows) {
    const bool is_ref = row.energy == in.gait.energy;
    const bool is_boundary = r.boundary && row.energy == *r.boundary;
    line(row, is_ref ? " (reference)" : is_boundary ? " (boundary)" : "");
  }
}

void audit_and_terrain(std::ostringstream& md, const studies::VisserOptions& o,
                       const studies::VslipStudyResult& r) {
  md << "Energy audit (port-Hamiltonian balance H(t) − H(0) = ∫⟨u|y⟩dt; the passive SLIP has no port):\n\n";
  md << "| run | steps | residual (relative) | within 1e-6? |\n|---|---|---|---|\n";
  auto audit_line = [&md](const std::string& name, const std::string& steps, std::optional<double> res) {
    md << "| " << name << " | " << steps << " | " << format_optional(res, 3) << " | "
       << (res ? (*res <= 1e-6 ? "yes" : "**no**") : "—") << " |\n";
  };
  auto run_residual = [](const slip::VslipRun& run) {
    return run.steps > 0 ? std::optional<double>(run.audit_error) : std::nullopt;
  };
  audit_line("passive SLIP from its gait (\\|H_end − H_0\\| / H_0)",
             std::to_string(r.passive.liftoffs) + " (" + r.passive.status + ")",
             r.passive.ok ? std::optional<double>(r.passive.relative_error) : std::nullopt);
  audit_line("this scenario's run (to t_end)", "—", r.scenario_audit);
  audit_line("V-SLIP from the reference's touchdown (speed, CoT)", std::to_string(r.nominal.steps),
             run_residual(r.nominal));
  audit_line("V-SLIP, " + std::to_string(o.compare_harmonics) + "-harmonic reference",
             std::to_string(r.compare.steps), run_residual(r.compare));
  audit_line("V-SLIP from this scenario's start (figures)", std::to_string(r.perturbed.steps),
             run_residual(r.perturbed));
  for (const auto& tr : r.terrain)
    audit_line("V-SLIP over a " + format_rounded(100 * tr.height, 3) + " cm step",
               std::to_string(tr.run.steps), run_residual(tr.run));
  md << "\nRough terrain: a single step in the ground 3.5 step lengths ahead (between two footholds), "
     << o.terrain_steps
     << " steps from the reference's touchdown; recovered when max |h1| per step falls below "
     << format_rounded(o.terrain_tolerance, 3) << " m again:\n\n";
  md << "| step height [cm] | survived? | disturbed step | steps to recover | max \\|h1\\| after the step "
        "[m] | "
        "failure |\n|---|---|---|---|---|---|\n";
  for (const auto& tr : r.terrain) {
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
}

void basin_table(std::ostringstream& md, const studies::VisserOptions& o,
                 const studies::VslipStudyResult& r) {
  md << "Basin slices at mid-stance (hip height × forward speed, " << r.passive_basin.result.samples.size()
     << " grid points over height [" << format_rounded(o.basin_height_lo, 4) << ", "
     << format_rounded(o.basin_height_hi, 4) << "] m and speed [" << format_rounded(o.basin_speed_lo, 4)
     << ", " << format_rounded(o.basin_speed_hi, 4) << "] m/s, other coordinates on the orbit):\n\n";
  md << "| model | orbit (height, speed) | converged | survived without converging | fell | other | max "
        "returns |\n|---|---|---|---|---|---|---|\n";
  auto line = [&md](const std::string& name, const studies::Slice& s, int steps) {
    using analysis::SampleClass;
    const double other = 1.0 - s.fraction(SampleClass::kConverged) - s.fraction(SampleClass::kNotConverged) -
                         s.fraction(SampleClass::kFell);
    md << "| " << name << " | (" << format_rounded(s.height_star, 5) << " m, "
       << format_rounded(s.speed_star, 5) << " m/s) | "
       << format_rounded(s.fraction(SampleClass::kConverged), 4) << " | "
       << format_rounded(s.fraction(SampleClass::kNotConverged), 4) << " | "
       << format_rounded(s.fraction(SampleClass::kFell), 4) << " | "
       << format_rounded(std::max(0.0, other), 4) << " | " << steps << " |\n";
  };
  line("passive SLIP (reference gait)", r.passive_basin, o.basin_steps_passive);
  line("V-SLIP (Proposition 1)", r.vslip_basin, o.basin_steps);
}

}  // namespace

StudyOutput render_vslip_study(const StudyContext& ctx, const studies::VslipStudyInput& in,
                               const studies::VisserOptions& o, const studies::VslipStudyResult& r) {
  StudyOutput out = study_output_with_figure(ctx, r.claims, "_visser", "plot_visser.py", figure_data(in, r));
  const slip::SlipParams& p = in.params;
  const auto& gait = in.gait;
  const auto& st = r.gait_stability;
  const auto& info = r.reference->info();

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
     << format_rounded(in.target_speed, 4)
     << " m/s (the paper's speed, so `visser.slip.reference_speed` and, "
        "through the reference, `visser.vslip.speed` are fixed partly by construction): E = "
     << format_rounded(gait.energy, 8) << " J, mid-stance height " << format_rounded(gait.midstance_height, 6)
     << " m, D = " << format_rounded(gait.step_length, 6) << " m, T = " << format_rounded(gait.step_time, 6)
     << " s, T_swing (single support) = " << format_rounded(gait.single_support_time, 6)
     << " s, double support " << format_rounded(gait.double_support_time, 6) << " s\n";
  md << "- reference (footnote 1): finite Fourier series in q1 with " << in.harmonics
     << " harmonics, least-squares fit to 4000 samples of one period; fit residual q2*: RMS "
     << format_rounded(info.height_fit_rms, 3) << " m, max " << format_rounded(info.height_fit_max, 3)
     << " m; q̇1*: RMS " << format_rounded(info.speed_fit_rms, 3) << " m/s, max "
     << format_rounded(info.speed_fit_max, 3) << " m/s\n";
  md << "- the swing leg is held at α0 (massless, eq. (1)); on uneven ground the reference height is taken "
        "above the stance (trailing) foot; stiffness saturated into [k_min, k_max] (eq. (6))\n";
  md << "- cost of transport eq. (20) over " << o.cot_steps
     << " steps from the reference's touchdown state; the figures from this scenario's start\n";
  md << "- integrator settings: " << solver_uses_text(r.solver_uses) << "\n\n";
  family_table(md, in, r);
  md << "\n**Finding:** the passive gait at the paper's speed is **"
     << (st.ok && st.nontrivial_radius_variational < 1.0 ? "stable" : "unstable")
     << "** on its energy level (max nontrivial |λ| = " << format_rounded(st.nontrivial_radius_variational, 4)
     << "); ";
  if (r.boundary)
    md << "along the family the nontrivial multipliers cross the unit circle at E ≈ "
       << format_rounded(*r.boundary, 5) << " J (bisection, " << o.boundary_iterations
       << " halvings), the gaits above it are stable. The V-SLIP controller stabilises a gait that is "
          "unstable "
          "without it.\n\n";
  else
    md << "no stability change was found in the sampled energy range.\n\n";

  md << "V-SLIP closed-loop periodic orbit (touchdown section, chart (q1, p1, p2, c1), q1 and the feet "
        "shifted by −D at lift-off):\n\n";
  if (r.orbit.orbit.converged) {
    md << "| method | multipliers | max \\|λ\\| |\n|---|---|---|\n";
    md << "| variational equations + saltation matrices | "
       << multipliers_list(r.orbit.multipliers_variational) << " | "
       << format_rounded(r.orbit.radius_variational, 6) << " |\n";
    md << "| central finite differences of P | " << multipliers_list(r.orbit.multipliers_fd) << " | "
       << (r.orbit.multipliers_fd.size() > 0 ? format_rounded(r.orbit.radius_fd, 6) : "—") << " |\n\n";
    md << "- period " << format_rounded(r.orbit.step_time, 8) << " s, speed "
       << format_rounded(r.orbit.speed, 8) << " m/s, " << r.orbit.orbit.map_evaluations
       << " map evaluations; verdict: "
       << (r.orbit.radius_variational < 1.0
               ? "**asymptotically stable** (all |λ| < 1, as Proposition 1 claims)"
               : "**not stable** (some |λ| ≥ 1)")
       << "\n\n";
  } else {
    md << "not found: " << one_line(r.orbit.orbit.reason) << "\n\n";
  }
  audit_and_terrain(md, o, r);
  basin_table(md, o, r);
  md << "\nThe passive SLIP conserves energy, so a start off the gait's energy level cannot converge to it; "
        "for it \"survived\" (walked every return without falling) is the measure. Data `"
     << out.figure_base << ".json`.\n\n";
  md << "The V-SLIP with feet (Sec. IV) and with knees (Sec. V) have sections of their own (scenarios "
        "`visser_feet.toml`, `visser_knees.toml`).\n\n";
  md << figure_markdown(
      out,
      "Visser: error functions h1, h2 (Fig. 4), hip path (Fig. 11), stiffness (Fig. 12), energy "
      "balance (Figs. 13-14), passive gait family, basin slices");
  out.markdown = md.str();
  out.summary = "V-SLIP " + format_rounded(r.nominal.speed, 6) + " m/s, CoT " +
                format_rounded(r.nominal.cost_of_transport, 3) + ", max |λ| " +
                (r.orbit.orbit.converged ? format_rounded(r.orbit.radius_variational, 4) : "—") +
                ", passive |λ| " + format_rounded(st.nontrivial_radius_variational, 4);
  return out;
}

}  // namespace stride::cli
