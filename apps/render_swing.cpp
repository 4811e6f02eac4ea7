// Renders the swing-leg section of the Visser study (V-SLIP with feet or knees): Markdown, figure
// data and the figure (scripts/plot_visser.py). No physics here.
#include <sstream>

#include "stride/studies/text.hpp"
#include "study.hpp"

namespace stride::cli {
namespace {

namespace slip = models::slip;
using studies::format_optional;
using studies::format_rounded;
using studies::one_line;

nlohmann::json figure_data(const studies::SwingStudyResult& r) {
  const auto& f = r.figure;
  nlohmann::json j;
  j["kind"] = "swing";
  j["title"] = r.title;
  j["t"] = json_vector(f.t);
  j["q1"] = json_vector(f.q1);
  j["q2"] = json_vector(f.q2);
  j["q2_ref"] = json_vector(f.q2_ref);
  for (std::size_t k = 0; k < f.h.size(); ++k) j["h" + std::to_string(k + 1)] = json_vector(f.h[k]);
  j["k1"] = json_vector(f.k1);
  j["k2"] = json_vector(f.k2);
  j["energy_change"] = json_vector(f.energy_change);
  j["port_work"] = json_vector(f.port_work);
  if (r.basin) j["basin"] = slice_json(*r.basin);
  auto sweep = [](const std::vector<studies::SweepRow>& rows) {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& row : rows)
      a.push_back({{"setting", row.setting},
                   {"swing_velocity", json_number(row.swing_velocity)},
                   {"on_orbit", row.on_orbit},
                   {"speed", json_number(row.walk.ok ? row.walk.average_speed : std::nan(""))},
                   {"cot", json_number(row.walk.ok ? row.walk.cost_of_transport : std::nan(""))},
                   {"max_multiplier", json_number(row.max_multiplier)}});
    return a;
  };
  j["sweep_swing_time"] = sweep(r.swing_time_sweep);
  j["sweep_liftoff_velocity"] = sweep(r.swing_velocity_sweep);
  return j;
}

std::string walk_cell(const slip::WalkResult& w, double slip::WalkResult::*field, int digits) {
  return w.ok ? format_rounded(w.*field, digits) : "failed: " + one_line(w.message);
}

void sweep_table(std::ostringstream& md, const std::vector<studies::SweepRow>& rows,
                 const std::string& setting) {
  md << "| " << setting
     << " | q̇3 after lift-off [rad/s] | start | speed [m/s] | CoT eq. (20) | max \\|λ\\| |\n"
     << "|---|---|---|---|---|---|\n";
  for (const auto& row : rows)
    md << "| " << format_rounded(row.setting, 4) << " | " << format_rounded(row.swing_velocity, 4) << " | "
       << (row.on_orbit ? "orbit" : "reference lift-off") << " | "
       << walk_cell(row.walk, &slip::WalkResult::average_speed, 5) << " | "
       << walk_cell(row.walk, &slip::WalkResult::cost_of_transport, 4) << " | "
       << format_optional(row.max_multiplier, 4) << " |\n";
  md << "\n";
}

void terrain_table(std::ostringstream& md, const studies::VisserOptions& o,
                   const studies::SwingStudyResult& r) {
  md << "Rough terrain: a single step in the ground 3.5 step lengths ahead of the stance foot (between two "
        "footholds), "
     << o.terrain_steps
     << " steps from the reference's lift-off (absolute coordinates on the uneven ground: no lift-off "
        "shift), "
        "compared lift-off by lift-off with the same walk on flat ground; the deviation is max(|Δq1|, "
        "|Δ(q2 − z(c_r))|, |Δq̇1|, |Δq̇2|, |Δc_r|, |Δc_f|) of the double-support state at lift-off (horizontal "
        "coordinates modulo the step length), and the gait has recovered when it falls below "
     << format_rounded(o.swing_terrain_tolerance, 3) << " again:\n\n";
  md << "| step height [cm] | survived? | disturbed step | steps to recover | max deviation [m, m/s] | "
        "failure "
        "|\n|---|---|---|---|---|---|\n";
  for (const auto& tr : r.terrain)
    md << "| " << format_rounded(100 * tr.height, 3) << " | " << (tr.survived ? "yes" : "**no**") << " | "
       << tr.disturbed_step << " | "
       << (tr.steps_to_recover >= 0 ? std::to_string(tr.steps_to_recover) : "never") << " | "
       << format_rounded(tr.max_deviation, 4) << " | "
       << (tr.survived ? std::string("—") : one_line(tr.failure)) << " |\n";
  md << "\n";
}

}  // namespace

StudyOutput render_swing_study(const StudyContext& ctx, const studies::VisserOptions& o,
                               const studies::SwingStudyResult& r) {
  StudyOutput out = study_output_with_figure(ctx, r.claims, "_visser", "plot_visser.py", figure_data(r));
  const bool feet = r.key == "feet";
  const bool figure_ok = r.figure_run.status.reason == hybrid::StopReason::kEndTime;
  const std::string orbit_speed =
      r.orbit.converged ? format_rounded(r.step_length / r.orbit.period, 6) : std::string("—");

  std::ostringstream md;
  md << "#### Visser: " << r.title << "\n\n";
  md << "Visser et al. " << (feet ? "Sec. IV (eqs. (11)–(14))" : "Sec. V (eqs. (15)–(19))") << " under "
     << r.proposition << ", Table I and Sec. " << (feet ? "IV-C" : "V-C") << " parameters (models/slip/vslip_"
     << r.key
     << ".hpp), tracking the same 16-harmonic reference of the 1.18 m/s passive gait as the V-SLIP. Choices: "
        "T_swing = "
     << format_rounded(r.single_support_time, 6)
     << " s (the passive gait's single-support time), the horizontal coordinates shifted by −D = "
     << format_rounded(-r.step_length, 6)
     << " m at every lift-off (exact: the reference is periodic), total mass m_h + 2 m_f in eq. (20) (with "
        "m_h + "
        "m_f, the paper's wording: C = "
     << format_rounded(r.cot_one_foot, 4) << "). Integrator settings: " << solver_uses_text(r.solver_uses)
     << ".\n\n";
  md << "| quantity | on the closed-loop orbit | from the reference's lift-off | this scenario's start |\n"
        "|---|---|---|---|\n";
  md << "| average speed [m/s] (" << o.cot_steps << " steps) | "
     << walk_cell(r.on_orbit, &slip::WalkResult::average_speed, 6) << " | "
     << walk_cell(r.from_reference, &slip::WalkResult::average_speed, 6) << " | — |\n";
  md << "| cost of transport eq. (20) | " << walk_cell(r.on_orbit, &slip::WalkResult::cost_of_transport, 5)
     << " | " << walk_cell(r.from_reference, &slip::WalkResult::cost_of_transport, 5) << " | — |\n";
  md << "| foot energy lost at touchdowns [J] | "
     << walk_cell(r.on_orbit, &slip::WalkResult::touchdown_loss, 5) << " | "
     << walk_cell(r.from_reference, &slip::WalkResult::touchdown_loss, 5) << " | — |\n";
  md << "| energy audit residual (relative to the energy exchanged) | "
     << walk_cell(r.on_orbit, &slip::WalkResult::audit_residual, 3) << " | "
     << walk_cell(r.from_reference, &slip::WalkResult::audit_residual, 3) << " | "
     << format_optional(r.scenario_audit, 3)
     << (figure_ok ? "" : " (run stopped: " + one_line(r.figure_run.status.message) + ")") << " |\n\n";
  const bool audit_ok = r.on_orbit.ok && r.on_orbit.audit_residual <= 1e-6 && r.from_reference.ok &&
                        r.from_reference.audit_residual <= 1e-6 && r.scenario_audit &&
                        *r.scenario_audit <= 1e-6;
  md << "Energy audit: stored energy change = port work − foot energy lost at touchdown + energy given at "
        "lift-off (the flows are lossless); required to close to 1e-6: "
     << (audit_ok ? "**yes**" : "**no**") << ".\n\n";
  terrain_table(md, o, r);
  md << "The forward-speed error h2 = q̇1*(q1) − q̇1 is not controlled in single support (" << r.proposition
     << " steers h1 and the swing leg only): over the second half of this scenario's run max |h2| = "
     << format_rounded(r.max_h2_late, 4)
     << " m/s, i.e. the hip slows well below the reference while the swing leg is brought forward — the lag "
        "behind the V-SLIP that Sec. VI describes, and the reason the step takes longer than the "
        "reference's.\n\n";
  md << "What sets the speed (issue 9): the printed lift-off map leaves the swing leg turning at q̇3 = "
     << format_rounded(r.liftoff_swing_velocity, 4)
     << " rad/s on the orbit. Sweeps, each row a new closed-loop orbit and a " << o.cot_steps
     << "-step walk on it — over T_swing:\n\n";
  sweep_table(md, r.swing_time_sweep, "T_swing [s]");
  md << "and over the swing leg's velocity just after lift-off (factor on the printed map's q̇3; 1 is the "
        "printed "
        "map; a factor other than 1 changes the kinetic energy at every lift-off, booked as lift-off energy "
        "E_lo "
        "in the audit but not counted by eq. (20)'s port-work CoT, so part of the speed gain is that "
        "energy):\n\n";
  sweep_table(md, r.swing_velocity_sweep, "factor on q̇3");
  md << "The literal touchdown rule of footnote 3 (touchdown as the swing foot emerges from the floor): "
     << (r.literal_touchdown_outcome.empty() ? std::string("not computed") : r.literal_touchdown_outcome)
     << (r.literal_touchdown_falls ? " — the walker falls, so Stride counts the touchdown only with the foot "
                                     "coming down ahead of the hip."
                                   : ".")
     << "\n\n";
  md << "Closed-loop periodic orbit (lift-off section, chart (q2, p1, p2, c_r, c_f)):\n\n";
  if (r.orbit.converged) {
    md << "| method | multipliers | max \\|λ\\| |\n|---|---|---|\n";
    md << "| variational equations + saltation matrices | " << multipliers_list(r.orbit.floquet.multipliers)
       << " | " << format_optional(r.radius_variational, 6) << " |\n";
    md << "| central finite differences of P | " << multipliers_list(r.fd_multipliers) << " | "
       << format_optional(r.radius_fd, 6) << " |\n\n";
    md << "- period " << format_rounded(r.orbit.period, 8) << " s, speed " << orbit_speed
       << " m/s, hip at lift-off (" << format_rounded(r.orbit.state[0], 6) << ", "
       << format_rounded(r.orbit.state[1], 6) << ") m, " << r.orbit.map_evaluations
       << " map evaluations; verdict: "
       << (*r.radius_variational < 1.0
               ? "**asymptotically stable** (all |λ| < 1, as " + r.proposition + " claims)"
               : std::string("**not stable** (some |λ| ≥ 1)"))
       << "\n\n";
  } else {
    md << "not found: " << one_line(r.orbit.reason) << "\n\n";
  }
  if (r.basin) {
    using analysis::SampleClass;
    md << "Basin slice on the lift-off section (hip height × forward speed, "
       << r.basin->result.samples.size() << " grid points, height ±"
       << format_rounded(o.swing_basin_height, 3) << " m and speed × ["
       << format_rounded(o.swing_basin_speed_lo, 3) << ", " << format_rounded(o.swing_basin_speed_hi, 3)
       << "] around the orbit, at most " << o.swing_basin_steps << " returns): converged "
       << format_rounded(r.basin->fraction(SampleClass::kConverged), 4) << ", fell "
       << format_rounded(r.basin->fraction(SampleClass::kFell), 4) << ", not converged "
       << format_rounded(r.basin->fraction(SampleClass::kNotConverged), 4) << ". Data `" << out.figure_base
       << ".json`.\n\n";
  }
  md << figure_markdown(
      out, "Visser, " + r.title + ": error functions (Fig. " + (feet ? "7" : "10") +
               "), hip path (Fig. 11), stiffness (Fig. 12), energy balance (Figs. 13-14), basin slice");
  out.markdown = md.str();
  out.summary = r.title + " " + format_rounded(r.on_orbit.average_speed, 5) + " m/s, CoT " +
                format_rounded(r.on_orbit.cost_of_transport, 3) + ", max |λ| " +
                format_optional(r.radius_variational, 4);
  return out;
}

}  // namespace stride::cli
