// Renders the Farrell reproduction (studies/farrell_study.hpp) as a report section: Tables II and
// III side by side with the paper, Case 1, the speeds of Sec. VI, the full-model verification, and
// the figure's data (scripts/plot_farrell.py). No physics.
#include <cmath>
#include <complex>
#include <sstream>

#include "stride/studies/text.hpp"
#include "study.hpp"

namespace stride::cli {
namespace {

using studies::FarrellGait;
using studies::format_optional;
using studies::format_rounded;

std::optional<double> ok(const FarrellGait* g, double v) {
  return g && g->feasible ? std::optional<double>(v) : std::nullopt;
}

std::string cell(std::optional<double> v, int digits) { return format_optional(v, digits); }

// Paper value | Stride value of a claim id (empty when the claim is missing).
std::string pair(const std::vector<studies::Claim>& claims, const std::string& id, int digits) {
  for (const auto& c : claims)
    if (c.id == id) return cell(c.paper, digits) + " | " + cell(c.stride, digits);
  return "— | —";
}

std::string status(const FarrellGait& g) {
  std::string s = g.optimized
                      ? analysis::to_string(g.nlp.status) + " (" + std::to_string(g.nlp.evaluations) + ")"
                      : "kept";
  if (!g.feasible) s += "; invalid: " + g.failure;
  return s;
}

std::string multiplier(const FarrellGait& g) {
  if (!g.verification) return "—";
  const auto& v = *g.verification;
  if (!v.converged) return "no orbit: " + v.reason;
  if (!v.fd.zero_dynamics) return "not identified";
  const std::complex<double> z = *v.fd.zero_dynamics;
  return format_rounded(z.real(), 7) + (z.imag() != 0 ? " + " + format_rounded(z.imag(), 3) + "i" : "");
}

// The zero-dynamics multiplier of the PD-law cross-check (variational) and max |λ_FD − λ_var|.
std::string smooth(const FarrellGait& g) {
  if (!g.smooth_verification) return "—";
  const auto& v = *g.smooth_verification;
  if (!v.converged) return "no orbit";
  if (!v.variational || !v.variational->zero_dynamics)
    return v.variational_reason.empty() ? "—" : v.variational_reason;
  return format_rounded(v.variational->zero_dynamics->real(), 9) + " / " +
         format_optional(v.max_multiplier_difference, 2);
}

nlohmann::json profile_json(const FarrellGait& g) {
  const auto& p = g.profile;
  nlohmann::json j{{"id", g.id}, {"label", g.label}, {"foot_limit", json_number(g.foot_limit)}};
  std::vector<double> t(static_cast<std::size_t>(p.s.size()), 0.0);
  for (Eigen::Index i = 1; i < p.s.size(); ++i)
    t[i] = t[i - 1] + 0.5 * (p.s[i] - p.s[i - 1]) * (1.0 / p.s_dot[i - 1] + 1.0 / p.s_dot[i]);
  j["t"] = t;
  j["s"] = std::vector<double>(p.s.data(), p.s.data() + p.s.size());
  j["qa"] = std::vector<double>(p.tibia_angle.data(), p.tibia_angle.data() + p.tibia_angle.size());
  j["fri"] = std::vector<double>(p.fri.data(), p.fri.data() + p.fri.size());
  nlohmann::json tau = nlohmann::json::array();
  for (int k = 0; k < 4; ++k) {
    std::vector<double> row(static_cast<std::size_t>(p.torque.cols()));
    for (Eigen::Index i = 0; i < p.torque.cols(); ++i) row[i] = p.torque(k, i);
    tau.push_back(row);
  }
  j["torque"] = tau;
  if (g.verification && g.verification->converged) {
    nlohmann::json full{
        {"t", nlohmann::json::array()}, {"qa", nlohmann::json::array()}, {"fri", nlohmann::json::array()}};
    for (const auto& smp : g.verification->step.samples) {
      full["t"].push_back(smp.t);
      full["qa"].push_back(smp.q[0] + smp.q[1] + smp.q[4]);
      full["fri"].push_back(smp.fri);
    }
    j["full_model"] = full;
  }
  return j;
}

nlohmann::json figure_data(const studies::FarrellStudyResult& r) {
  nlohmann::json j;
  j["title"] = "Farrell: RABBIT with ankle springs at 1.25 m/s";
  j["gaits"] = nlohmann::json::array();
  for (const std::string id : {"nominal", "case2.k50_q3p3", "case3.l15"})
    if (const FarrellGait* g = r.find(id); g && g->feasible) j["gaits"].push_back(profile_json(*g));
  j["zeta0"] = r.zeta0;
  j["zeta_closed"] = r.zeta_closed;
  nlohmann::json full = nlohmann::json::array();
  for (double z : r.zeta_full) full.push_back(std::isfinite(z) ? nlohmann::json(z) : nlohmann::json());
  j["zeta_full"] = full;
  return j;
}

void table2(std::ostringstream& md, const studies::FarrellStudyResult& r) {
  md << "**Table II (Case 2: motion re-optimized for each spring), paper | Stride**\n\n"
     << "| K [N m/rad] | q0 [rad] | C_w paper [J/m] | C_w Stride | C_s paper [J/s] | C_s Stride | δC walk 2 "
        "m "
        "paper [J] | Stride | δC stand 2 s paper [J] | Stride | δC both paper [J] | Stride | SLSQP (evals) | "
        "δ² | "
        "full-model zero-dynamics multiplier | foot size [cm] |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  const FarrellGait& n = r.nominal;
  md << "| 0 | — | " << pair(r.claims, "farrell.case2.k0.cw", 4) << " | 563 | " << cell(ok(&n, n.cs), 4)
     << " (calibration) | — | — | — | — | — | — | " << status(n) << " | " << cell(ok(&n, n.delta_sq), 6)
     << " | " << multiplier(n) << " | " << cell(ok(&n, 100 * n.foot_size), 3) << " |\n";
  for (const FarrellGait& g : r.case2) {
    const std::string id = "farrell." + g.id;
    md << "| " << format_rounded(g.spring.stiffness, 3) << " | " << format_rounded(g.spring.offset, 3)
       << " | " << pair(r.claims, id + ".cw", 4) << " | " << pair(r.claims, id + ".cs", 4) << " | "
       << pair(r.claims, id + ".dc_walk", 3) << " | " << pair(r.claims, id + ".dc_stand", 3) << " | "
       << pair(r.claims, id + ".dc_total", 3) << " | " << status(g) << " | " << cell(ok(&g, g.delta_sq), 6)
       << " | " << multiplier(g) << " | " << cell(ok(&g, 100 * g.foot_size), 3) << " |\n";
  }
  md << "\n";
}

void table3(std::ostringstream& md, const studies::FarrellStudyResult& r) {
  md << "**Table III (Case 3: spring and motion optimized together), paper | Stride**\n\n"
     << "| l_max [cm] | K paper [N m/rad] | K Stride | q0 paper [rad] | q0 Stride | C_w paper [J/m] | C_w "
        "Stride | "
        "C_s paper [J/s] | C_s Stride | δC walk paper [J] | Stride | δC stand paper [J] | Stride | δC both "
        "paper [J] "
        "| Stride | SLSQP (evals) | δ² | full-model multiplier |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const FarrellGait& g : r.case3) {
    const std::string id = "farrell." + g.id;
    md << "| " << format_optional(g.foot_limit ? std::optional<double>(*g.foot_limit * 100) : std::nullopt, 3)
       << " | " << pair(r.claims, id + ".k", 4) << " | " << pair(r.claims, id + ".q0", 4) << " | "
       << pair(r.claims, id + ".cw", 4) << " | " << pair(r.claims, id + ".cs", 4) << " | "
       << pair(r.claims, id + ".dc_walk", 3) << " | " << pair(r.claims, id + ".dc_stand", 3) << " | "
       << pair(r.claims, id + ".dc_total", 3) << " | " << status(g) << " | " << cell(ok(&g, g.delta_sq), 6)
       << " | " << multiplier(g) << " |\n";
  }
  md << "\n";
}

void case1_table(std::ostringstream& md, const studies::FarrellStudyResult& r) {
  md << "**Case 1: the no-spring optimum with a spring added (motion kept)**\n\n"
     << "| K [N m/rad] | q0 [rad] | gait | speed [m/s] | C_w [J/m] | foot size [cm] | mean FRI [cm] | δ² | "
        "C_s [J/s] "
        "|\n|---|---|---|---|---|---|---|---|---|\n";
  for (const FarrellGait& g : r.case1)
    md << "| " << format_rounded(g.spring.stiffness, 3) << " | " << format_rounded(g.spring.offset, 3)
       << " | " << (g.feasible ? "exists" : g.failure) << " | " << cell(ok(&g, g.profile.speed), 4) << " | "
       << cell(ok(&g, g.cw), 4) << " | " << cell(ok(&g, 100 * g.foot_size), 3) << " | "
       << cell(ok(&g, 100 * g.fri_mean), 3) << " | " << cell(ok(&g, g.delta_sq), 5) << " | "
       << cell(ok(&g, g.cs), 4) << " |\n";
  md << "\n";
}

void speeds_table(std::ostringstream& md, const studies::FarrellStudyResult& r) {
  md << "**No-spring optima over speed (q_a ranges of Sec. VI), paper | Stride**\n\n"
     << "| v [m/s] | min q_a paper [rad] | Stride | max q_a paper [rad] | Stride | C_w [J/m] | step [m] | T "
        "[s] | "
        "SLSQP (evals) |\n"
     << "|---|---|---|---|---|---|---|---|---|\n";
  for (const FarrellGait& g : r.speeds) {
    const std::string id = "farrell.qa." + g.id.substr(std::string("speed.").size());
    md << "| " << g.label.substr(g.label.find(", ") + 2) << " | " << pair(r.claims, id + ".min", 4) << " | "
       << pair(r.claims, id + ".max", 4) << " | " << cell(ok(&g, g.cw), 4) << " | "
       << cell(ok(&g, g.profile.step_length), 4) << " | " << cell(ok(&g, g.profile.step_time), 4) << " | "
       << status(g) << " |\n";
  }
  md << "\n";
}

void verification_table(std::ostringstream& md, const studies::FarrellStudyResult& r) {
  md << "**Full-model verification (12-state closed loop, finite-time law)**\n\n"
     << "| gait | ζ*(0) eq. (26) [J] | ζ(0) full model [J] | δ² | zero-dynamics multiplier (FD) | PD law: "
        "variational / "
        "FD − variational | largest "
        "transverse |λ| | "
        "y → 0 after [s] | speed closed/full [m/s] | eq. (31) printed, closed/full [J/m] | min R_z [N] | max "
        "|R_x/R_z| | l "
        "range "
        "[cm] | violations |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  std::vector<const FarrellGait*> all{&r.nominal};
  for (const auto* v : {&r.case2, &r.case3, &r.speeds, &r.case1})
    for (const FarrellGait& g : *v) all.push_back(&g);
  for (const FarrellGait* g : all) {
    if (!g->verification) continue;
    const auto& v = *g->verification;
    md << "| " << g->label << " | " << format_rounded(g->zeta_star, 8) << " | ";
    if (!v.converged) {
      md << "no orbit: " << v.reason << " | | | | | | | | | | | |\n";
      continue;
    }
    const double transverse = v.fd.transverse.empty() ? 0.0 : std::abs(v.fd.transverse.front());
    md << format_rounded(v.zeta0, 8) << " | " << format_rounded(g->delta_sq, 7) << " | " << multiplier(*g)
       << " | " << smooth(*g) << " | " << format_rounded(transverse, 3) << " | "
       << format_optional(v.convergence_time, 3) << " | " << format_rounded(g->profile.speed, 5) << " / "
       << format_rounded(v.speed, 5) << " | " << format_rounded(g->profile.cost_of_walking, 5) << " / "
       << format_rounded(v.cost_of_walking, 5) << " | " << format_rounded(v.min_normal_force, 4) << " | "
       << format_rounded(v.max_friction_ratio, 3) << " | " << format_rounded(100 * v.fri_min, 3) << " … "
       << format_rounded(100 * v.fri_max, 3) << " | "
       << (v.violations.empty()
               ? std::string("none")
               : std::to_string(v.violations.size()) + " (" + v.violations.front().name + ")")
       << " |\n";
  }
  md << "\n";
}

}  // namespace

StudyOutput render_farrell_study(const StudyContext& ctx, const studies::FarrellStudyOptions& o,
                                 const studies::FarrellStudyResult& r) {
  StudyOutput out = study_output_with_figure(ctx, r.claims, "_farrell", "plot_farrell.py", figure_data(r));
  std::ostringstream md;
  md << "#### Farrell: RABBIT with ankle springs under time-scaling control, " << format_rounded(o.speed, 3)
     << " m/s\n\n";
  const char* readings[] = {"eq. (31) as printed, (1/d)∫|Γᵀq̇|dt",
                            "the sum of the absolute joint powers, (1/d)∫Σ|Γ_i q̇_i|dt",
                            "the Joule reading (V_m/K_t)(1/d)∫ΓᵀΓdt"};
  md << "Every motion minimizes the cost of walking C_w, read as " << readings[o.objective]
     << " (Sec. V-B calls the cost proportional to the motors' Joule loss, and Sec. V-C prices standing as "
        "(V_m/K_t)Γ_sᵀΓ_s; eq. (31) as printed lets the joints trade energy for free, and its value at our "
        "optimum is claim `farrell.case2.k0.cw_printed`), over the 15 parameters of Sec. V-A (17 with the "
        "spring in Case 3), subject to the constraints of Sec. V-B (R_z ≥ 100 N, friction ≤ 2/3, torso "
        "0-15°, "
        "0.6 < z_hf < 0.78 m, 0.1 < step < 0.8 m, existence and stability of the gait, the average speed) "
        "plus "
        "swing-foot clearance and no knee hyperextension (our additions), on the closed-form zero dynamics "
        "with "
     << o.n_samples
     << " samples of s (`models/rabbit/gait_problem.hpp`), by NLopt's SLSQP with exact gradients (forward "
        "AD). "
        "The paper's reference motions are not published: these are our own optima. The cost of standing is "
        "C_s = (V_m/K_t) Γ_sᵀΓ_s (eq. (32) in the end-of-step posture); V_m and K_t are not in the paper, so "
        "V_m/K_t = "
     << format_rounded(r.standing_factor, 5)
     << " J/s per (N m)² is calibrated once on Table II's no-spring row (563 J/s) with our no-spring "
        "optimum; every other C_s is a prediction. Every valid gait is verified on the full 12-state closed "
        "loop (`studies/farrell_verification.hpp`): the Poincaré map at impact, finite-difference "
        "multipliers "
        "(the finite-time law is not Lipschitz on the orbit, so the variational method does not apply), "
        "contact and FRI conditions along one period.\n\n";
  table2(md, r);
  table3(md, r);
  case1_table(md, r);
  speeds_table(md, r);
  verification_table(md, r);
  md << "- integrator settings: " << solver_uses_text(r.solver_uses) << "; data `" << out.figure_base
     << ".json`\n\n";
  md << figure_markdown(
      out,
      "Farrell reproduction: stance-tibia angle q_a, FRI against the foot and joint torques over "
      "one step; the ζ return map, closed form against the full model");
  out.markdown = md.str();
  const FarrellGait* k50 = r.find("case2.k50_q3p3");
  out.summary = "C_w " + format_optional(ok(&r.nominal, r.nominal.cw), 4) + " J/m (paper 184), " +
                "K=50: " + format_optional(ok(k50, k50 ? k50->cw : 0.0), 4) + " J/m (paper 223)";
  return out;
}

}  // namespace stride::cli
