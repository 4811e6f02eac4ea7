// Renders the HZD cross-check study (studies/hzd_study.hpp) as a report section: Markdown, the
// figure's data and its figure (scripts/plot_hzd.py). No physics here.
#include <map>
#include <sstream>

#include "stride/studies/text.hpp"
#include "study.hpp"

namespace stride::cli {
namespace {

using studies::format_optional;
using studies::format_rounded;

std::string violations_text(const std::optional<std::vector<models::multibody::ContactViolation>>& v,
                            const char* absent) {
  if (!v) return absent;
  if (v->empty()) return "none";
  std::map<std::string, std::pair<int, double>> first;  // name → (count, first time)
  for (const auto& x : *v) {
    auto [it, inserted] = first.try_emplace(x.name, 0, x.time);
    ++it->second.first;
  }
  std::string text;
  for (const auto& [name, cf] : first)
    text += (text.empty() ? "" : ", ") + name + " (" + std::to_string(cf.first) +
            " samples, first at t = " + format_rounded(cf.second, 4) + " s)";
  return text;
}

nlohmann::json figure_data(const studies::HzdStudyOptions& o, const studies::HzdStudyResult& r) {
  nlohmann::json j;
  j["robot"] = o.robot;
  j["theta"] = json_vector(r.theta);
  j["v0"] = json_vector(r.v0);
  j["l1_at_star"] = json_vector(r.l1_path);
  j["l1_star"] = r.l1_star;
  j["l1_max"] = json_number(r.adaptive.closed_form.l1_max);
  j["l1_min"] = json_number(r.adaptive.l1_min);
  j["basin"] = nlohmann::json::array();
  for (const auto& s : r.basin)
    j["basin"].push_back({{"l1", s.l1}, {"outcome", s.label()}, {"steps", s.steps}});
  return j;
}

}  // namespace

StudyOutput render_hzd_study(const StudyContext& ctx, const studies::HzdStudyOptions& o,
                             const studies::HzdStudyResult& r) {
  StudyOutput out = study_output_with_figure(ctx, r.claims, "_hzd", "plot_hzd.py", figure_data(o, r));
  const auto& cf = r.adaptive;
  const auto& trap = r.trapezoidal;
  const auto& wm = o.model;
  const auto& walker = *wm.walker;
  const std::string gains = "PD gains K_P = " + format_rounded(o.omega * o.omega, 4) +
                            " I, K_D = " + format_rounded(2 * o.zeta * o.omega, 4) + " I";
  const std::string transverse =
      r.orbit.converged ? studies::complex_list(r.orbit.floquet.multipliers, 1) : "";

  std::ostringstream md;
  md << "#### HZD cross-check: " << o.robot << " test gait\n\n";
  md << "Gait: degree-" << wm.design.spec.degree << " impact-invariant Bézier (`models/hzd/test_gait.hpp`), "
     << "β = " << format_rounded(wm.design.spec.half_step_angle, 4)
     << " rad, κ = " << format_rounded(wm.design.spec.knee_flexion, 4) << " rad, swing-knee bump "
     << format_rounded(wm.design.spec.swing_knee_bump, 4) << " rad, trunk lean solved to "
     << format_rounded(wm.design.spec.trunk_lean, 8) << " rad for "
     << format_rounded(wm.robot.target_speed, 4) << " m/s (" << wm.design.iterations
     << " TOMS 748 evaluations). " << gains << ". θ⁺ = " << format_rounded(walker.gait().theta_plus, 8)
     << " rad, θ⁻ = " << format_rounded(walker.gait().theta_minus, 8) << " rad, step length "
     << format_rounded(cf.step_length, 6) << " m, step time " << format_rounded(cf.step_time, 6) << " s.\n\n";
  md << "| quantity | closed form, trapezoidal n_θ = 401 | closed form, adaptive | full model (Stride) "
        "|\n|---|---|---|---|\n";
  md << "| δ0 (eq. 58) | " << format_rounded(trap.closed_form.delta0, 10) << " | "
     << format_rounded(cf.closed_form.delta0, 10) << " | — |\n";
  md << "| Floquet multiplier δ0² (eq. 61) | " << format_rounded(trap.closed_form.multiplier, 10) << " | "
     << format_rounded(cf.closed_form.multiplier, 10) << " | " << format_optional(r.full_multiplier, 10)
     << " (variational), " << format_optional(r.fd_multiplier, 10) << " (finite differences) |\n";
  md << "| V0(θ⁻) [(kg m²/s)²] (eq. 56) | " << format_rounded(trap.closed_form.v0_minus, 10) << " | "
     << format_rounded(cf.closed_form.v0_minus, 10) << " | — |\n";
  md << "| L1* [kg m²/s] (eq. 60) | " << format_optional(trap.closed_form.l1_star, 10) << " | "
     << format_rounded(r.l1_star, 12) << " | " << format_optional(r.full_l1, 12) << " |\n";
  md << "| L1^max (eq. 63) | " << format_rounded(trap.closed_form.l1_max, 8) << " | "
     << format_rounded(cf.closed_form.l1_max, 8) << " | " << format_optional(r.edge_hi, 6)
     << " (bisected; last converged grid point " << format_optional(r.basin_hi, 6) << ") |\n";
  md << "| L1^min (eqs. 64-65) | " << format_optional(trap.l1_min, 8) << " | "
     << format_optional(cf.l1_min, 8) << " | " << format_optional(r.edge_lo, 6)
     << " (bisected; first converged grid point " << format_optional(r.basin_lo, 6) << ") |\n";
  md << "| s_B (eq. 62) | " << format_optional(trap.basin_rel, 6) << " | " << format_optional(cf.basin_rel, 6)
     << " | " << format_optional(r.edge_rel, 6) << " (bisected; grid " << format_optional(r.basin_rel, 6)
     << ") |\n";
  md << "| speed [m/s] | " << format_rounded(trap.speed, 8) << " | " << format_rounded(cf.speed, 8) << " | "
     << (r.orbit.converged ? format_rounded(cf.step_length / r.orbit.period, 8) : std::string("—"))
     << " |\n\n";
  md << "- full-model orbit: " << (r.orbit.converged ? "converged" : "not converged") << " — "
     << r.orbit.reason << "; period " << format_rounded(r.orbit.period, 10) << " s; "
     << r.orbit.map_evaluations << " map evaluations\n";
  md << "- transverse multipliers (variational): " << transverse << "\n";
  md << "- against the PD gains (same gait, K_P = ω² I, K_D = 2ζω I, ζ = " << format_rounded(o.zeta, 3)
     << "): ";
  for (const auto& g : r.gains)
    md << "ω = " << format_rounded(g.omega, 3) << " rad/s: dominant " << format_optional(g.dominant, 10)
       << ", largest transverse |λ| " << format_rounded(g.transverse, 4) << "; ";
  md << "the dominant multiplier is δ0² whatever the gains (the zero dynamics do not depend on them), the "
        "transverse ones shrink as the gains grow\n";
  if (r.fd_eigenvalues.size() > 1)
    md << "- transverse multipliers (finite differences): " << studies::complex_list(r.fd_eigenvalues, 1)
       << "\n";
  md << "- contact and posture checks (Bauer2016 eqs. (21)-(24)) along one period of the orbit: "
     << violations_text(r.orbit_violations, "not computed (no orbit)") << "\n";
  md << "- the same along this scenario's run: " << violations_text(r.run_violations, "not run") << "\n";
  std::map<std::string, int> outcomes;
  for (const auto& s : r.basin) ++outcomes[s.label()];
  md << "- basin line outcomes:";
  for (const auto& [name, n] : outcomes) md << " " << name << " × " << n << ";";
  md << " data `" << out.figure_base << ".json`\n";
  md << "- basin edges by scan and bisection: " << r.edge_evaluations << " full-model samples; ended by "
     << r.lo_cause << " (lower) and " << r.hi_cause << " (upper)"
     << (r.edge_note.empty() ? std::string() : "; " + r.edge_note) << "\n";
  md << "- integrator settings: " << solver_uses_text(r.solver_uses) << "\n\n";
  md << figure_markdown(out,
                        "HZD of the " + o.robot + " test gait: V0 and L1 along the step, basin along L1⁻");
  out.markdown = md.str();
  out.summary = "δ0² " + format_rounded(cf.closed_form.multiplier, 8) + " vs " +
                format_optional(r.full_multiplier, 8) + ", s_B " + format_optional(cf.basin_rel, 4) + " vs " +
                format_optional(r.edge_rel, 4);
  return out;
}

}  // namespace stride::cli
