// Renders the Bauer2016 reproduction (studies/bauer_study.hpp) as a report section: Markdown
// tables per robot and speed, the figure's data and its figure (scripts/plot_bauer.py). No physics.
#include <cmath>
#include <functional>
#include <sstream>

#include "stride/studies/text.hpp"
#include "study.hpp"

namespace stride::cli {
namespace {

using studies::BauerSpeedResult;
using studies::format_optional;
using studies::format_rounded;

std::optional<double> opt_if(bool ok, double v) { return ok ? std::optional<double>(v) : std::nullopt; }

nlohmann::json series(const studies::BauerConfigurationResult& c,
                      const std::function<std::optional<double>(const BauerSpeedResult&)>& f) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& s : c.speeds) a.push_back(json_number(f(s)));
  return a;
}

const char* outcome_key(studies::HzdBasinOutcome o) {
  switch (o) {
    case studies::HzdBasinOutcome::kConverged:
      return "converged";
    case studies::HzdBasinOutcome::kFell:
      return "fell";
    case studies::HzdBasinOutcome::kFailed:
      return "failed";
    case studies::HzdBasinOutcome::kNotConverged:
      return "not_converged";
  }
  return "failed";
}

// The basin slices of one robot (BauerSpeedResult::slice): axes, the outcome grid (rows: offsets),
// the fixed point and the 1-D full-model edges as factors of L1*.
nlohmann::json slices_json(const studies::BauerConfigurationResult& c) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& s : c.speeds) {
    if (!s.slice) continue;
    const studies::HzdBasinSlice& sl = *s.slice;
    nlohmann::json grid = nlohmann::json::array();
    for (std::size_t row = 0; row < sl.offsets.size(); ++row) {
      nlohmann::json line = nlohmann::json::array();
      for (std::size_t col = 0; col < sl.l1_factors.size(); ++col)
        line.push_back(outcome_key(sl.at(row, col).outcome));
      grid.push_back(line);
    }
    nlohmann::json edges = nullptr;
    if (s.verification && s.verification->basin_lo && s.verification->basin_hi)
      edges = {*s.verification->basin_hi / sl.l1_star, *s.verification->basin_lo / sl.l1_star};
    a.push_back({{"speed", s.speed},
                 {"joint", sl.joint_name},
                 {"l1_star", sl.l1_star},
                 {"l1_per_offset", sl.l1_per_offset},
                 {"l1_factors", sl.l1_factors},
                 {"offsets", sl.offsets},
                 {"outcomes", grid},
                 {"fixed_point", outcome_key(sl.fixed_point.outcome)},
                 {"basin_1d", edges}});
  }
  return a;
}

nlohmann::json figure_data(const studies::BauerStudyResult& r) {
  nlohmann::json j;
  j["title"] = "Bauer2016: optimal HZD gaits of the 80 kg 5-link robot, without and with elastic coupling";
  j["configurations"] = nlohmann::json::array();
  for (const auto& c : r.configurations) {
    nlohmann::json cj;
    cj["id"] = c.configuration.id;
    cj["label"] = c.configuration.label;
    cj["speeds"] = nlohmann::json::array();
    for (const auto& s : c.speeds) cj["speeds"].push_back(s.speed);
    cj["ct"] = series(c, [](const BauerSpeedResult& s) { return opt_if(s.feasible, s.gait.energies.c_t); });
    cj["e_mech_plus"] =
        series(c, [](const BauerSpeedResult& s) { return opt_if(s.feasible, s.gait.energies.e_mech_plus); });
    cj["e_mech_minus"] =
        series(c, [](const BauerSpeedResult& s) { return opt_if(s.feasible, s.gait.energies.e_mech_minus); });
    cj["e_imp"] =
        series(c, [](const BauerSpeedResult& s) { return opt_if(s.feasible, s.gait.energies.e_imp); });
    cj["e_stat"] =
        series(c, [](const BauerSpeedResult& s) { return opt_if(s.feasible, s.gait.energies.e_stat); });
    cj["step_length"] =
        series(c, [](const BauerSpeedResult& s) { return opt_if(s.feasible, s.gait.step_length); });
    cj["trunk_max_deg"] =
        series(c, [](const BauerSpeedResult& s) { return opt_if(s.feasible, s.trunk_max_deg); });
    cj["knee_plus_deg"] = series(
        c, [](const BauerSpeedResult& s) { return opt_if(s.feasible, s.gait.q(2, 0) * 180.0 / M_PI); });
    cj["knee_min_deg"] = series(c, [](const BauerSpeedResult& s) {
      return opt_if(s.feasible, s.gait.q.row(2).minCoeff() * 180.0 / M_PI);
    });
    cj["f_ds"] = series(c, [](const BauerSpeedResult& s) { return opt_if(s.feasible, s.f_ds); });
    cj["f_sm0"] = series(c, [](const BauerSpeedResult& s) { return opt_if(s.feasible, s.f_sm0); });
    cj["delta0_sq"] = series(c, [](const BauerSpeedResult& s) { return opt_if(s.feasible, s.delta0_sq); });
    cj["full_multiplier"] = series(c, [](const BauerSpeedResult& s) { return s.zd_multiplier; });
    cj["basin_closed"] = series(c, [](const BauerSpeedResult& s) {
      return s.verification ? s.verification->adaptive.basin_rel : std::nullopt;
    });
    cj["basin_full"] = series(c, [](const BauerSpeedResult& s) {
      return s.verification ? s.verification->basin_rel : std::nullopt;
    });
    cj["snapshots"] = nlohmann::json::array();
    for (double v : {0.3, 1.3, 2.3}) {
      const BauerSpeedResult* s = c.at(v);
      if (!s || !s->feasible || s->frames.empty()) continue;
      nlohmann::json sj{{"speed", v}, {"frames", nlohmann::json::array()}};
      const char* names[] = {"stance_foot", "stance_knee", "hip", "head", "swing_knee", "swing_foot"};
      for (std::size_t k = 0; k < s->frames.size(); ++k) {
        nlohmann::json pts;
        for (int p = 0; p < 6; ++p) pts[names[p]] = {s->frames[k][p].x(), s->frames[k][p].y()};
        sj["frames"].push_back({{"t", s->gait.step_time * static_cast<double>(k) / 6.0}, {"points", pts}});
      }
      cj["snapshots"].push_back(sj);
    }
    cj["slices"] = slices_json(c);
    j["configurations"].push_back(cj);
  }
  j["paper"] = {{"noec",
                 {{"ct_mean", 0.0654},
                  {"step_2p3", 0.661},
                  {"trunk_0p3", 1.09},
                  {"trunk_2p3", 24.5},
                  {"fsm_2p3", 0.672}}},
                {"lsls",
                 {{"ct_mean", 0.0130},
                  {"step_2p3", 0.249},
                  {"trunk_0p3", 0.68},
                  {"trunk_2p3", 13.8},
                  {"fsm_2p3", 4.44},
                  {"basin_min", 0.846}}}};
  return j;
}

std::string violations(const BauerSpeedResult& s) {
  if (!s.verification || !s.verification->orbit_violations) return "—";
  if (s.verification->orbit_violations->empty()) return "none";
  return std::to_string(s.verification->orbit_violations->size()) + " (" +
         s.verification->orbit_violations->front().name + ")";
}

std::string extent(const std::optional<std::array<double, 2>>& e, int digits) {
  return e ? "[" + format_rounded((*e)[0], digits) + ", " + format_rounded((*e)[1], digits) + "]" : "—";
}

// Per robot and slice speed: grid, converged fraction, extent of the converged set per axis.
void slice_table(const studies::BauerStudyResult& r, std::ostringstream& md) {
  bool any = false;
  for (const auto& c : r.configurations)
    for (const auto& s : c.speeds) any = any || s.slice.has_value();
  if (!any) return;
  md << "**Basin slices** (Bauer2016 Sec. 4.4: the closed form gives the basin only along L1⁻, eqs. "
        "(62)-(65)): full-model samples on the impact section at θ⁻, L1⁻ = f · L1* on the zero-dynamics "
        "manifold plus an offset of the swing-hip velocity q̇2 (a touchdown with the tracking-rate error "
        "ẏ2 = −offset, positions unchanged), classified by the 1-D basin's rules; the offset-0 row is "
        "the 1-D basin. Extents: smallest and largest f and offset among the converged samples.\n\n";
  md << "| robot | v̄ [m/s] | grid f × offset | converged | fell / failed / not converged | f converged | "
        "offset converged [rad/s] | 1-D edges f | ∂L1/∂q̇ [kg m²/s per rad/s] | time [s] |\n"
        "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& c : r.configurations)
    for (const auto& s : c.speeds) {
      if (!s.slice) continue;
      const studies::HzdBasinSlice& sl = *s.slice;
      std::optional<std::array<double, 2>> edges;
      if (s.verification && s.verification->basin_lo && s.verification->basin_hi)
        edges = std::array<double, 2>{*s.verification->basin_hi / sl.l1_star,
                                      *s.verification->basin_lo / sl.l1_star};
      md << "| " << c.configuration.id << " | " << format_rounded(s.speed, 3) << " | " << sl.l1_factors.size()
         << " × " << sl.offsets.size() << " on [" << format_rounded(sl.l1_factors.front(), 3) << ", "
         << format_rounded(sl.l1_factors.back(), 3) << "] × ±" << format_rounded(sl.offsets.back(), 3)
         << " | " << format_rounded(100 * sl.converged_fraction(), 3) << " % | " << sl.fell << " / "
         << sl.failed << " / " << sl.not_converged << " | " << extent(sl.l1_factor_extent, 3) << " | "
         << extent(sl.offset_extent, 3) << " | " << extent(edges, 3) << " | "
         << format_rounded(sl.l1_per_offset, 3) << " | " << format_rounded(sl.seconds, 3) << " |\n";
    }
  md << "\n";
}

}  // namespace

StudyOutput render_bauer_study(const StudyContext& ctx, const studies::BauerStudyOptions& o,
                               const studies::BauerStudyResult& r) {
  StudyOutput out = study_output_with_figure(ctx, r.claims, "_bauer", "plot_bauer.py", figure_data(r));
  std::ostringstream md;
  md << "#### Bauer2016: optimal gaits from 0.3 to 2.3 m/s, without and with elastic coupling\n\n";
  md << "Each gait minimizes the cost of transport c_T (eq. (66)) over the " << 4 * (o.degree - 1) + 1
     << " Bézier parameters (degree n_α = " << o.degree << ", eq. (43)) subject to eqs. (67)-(73), on the "
     << "closed-form HZD limit cycle with n_θ = " << o.n_theta << " samples (Table 2), by NLopt's SLSQP with "
     << "exact gradients (forward AD through the quadrature; `models/bauer/gait_problem.hpp`). The chain "
        "starts "
     << "from the hand-built test gait at " << format_rounded(o.start_speed, 3)
     << " m/s and warm-starts each speed from its neighbour"
     << (o.cross_starts ? "; every speed is also re-solved from the other robot's optimum and the better "
                          "feasible optimum is kept"
                        : "")
     << ". Every optimized gait is then verified on the full 10-state closed loop (Poincaré map at impact, "
     << "both monodromy methods, contact checks along one period, basin edges along L1⁻ by bisection). "
     << "SLSQP status `max_evaluations`: the " << o.nlp.max_evaluations
     << "-evaluation cap stopped it at a feasible point (every constraint within "
     << format_rounded(10 * o.nlp.constraint_tolerance, 2)
     << " in its scaled unit). The verification's PD gains are "
     << "K_P = ω² I, K_D = 2ω I with ω = max(" << format_rounded(o.gain_omega, 3) << ", "
     << format_rounded(o.gain_periods, 3)
     << "/T) rad/s (the paper gives none; the zero-dynamics multiplier does "
     << "not depend on them, the largest |λ| does).\n\n";
  for (const auto& c : r.configurations) {
    md << "**" << c.configuration.label << "** (`" << c.configuration.id
       << "`): c̄_T = " << format_optional(c.ct_mean, 5) << ", ē_stat = " << format_optional(c.estat_mean, 5)
       << " (means over 0.4 … 2.2 m/s, eq. (74))\n\n";
    md << "| v̄ [m/s] | SLSQP | evals | c_T | e_stat | step [m] | T [s] | trunk max [°] | knee brake [°] | "
          "f_DS [Hz] "
          "| f_SM0 [Hz] | δ0² closed | full model: zero-dynamics multiplier | max abs | s_B closed | s_B "
          "full | contact "
          "violations | start |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const auto& s : c.speeds) {
      const bool ok = s.feasible;
      md << "| " << format_rounded(s.speed, 3) << " | " << analysis::to_string(s.nlp.status)
         << (ok ? "" : " (infeasible)") << " | " << s.nlp.evaluations << " | "
         << format_optional(opt_if(ok, s.gait.energies.c_t), 5) << " | "
         << format_optional(opt_if(ok, s.gait.energies.e_stat), 5) << " | "
         << format_optional(opt_if(ok, s.gait.step_length), 4) << " | "
         << format_optional(opt_if(ok, s.gait.step_time), 4) << " | "
         << format_optional(opt_if(ok, s.trunk_max_deg), 3) << " | "
         << format_optional(opt_if(ok, s.knee_brake_deg), 3) << " | "
         << format_optional(opt_if(ok, s.f_ds), 4) << " | " << format_optional(opt_if(ok, s.f_sm0), 4)
         << " | " << format_optional(opt_if(ok, s.delta0_sq), 6) << " | "
         << format_optional(s.zd_multiplier, 6) << " | " << format_optional(s.max_abs_multiplier, 4) << " | "
         << format_optional(s.verification ? s.verification->adaptive.basin_rel : std::nullopt, 4) << " | "
         << format_optional(s.verification ? s.verification->basin_rel : std::nullopt, 4)
         << (s.verification && s.verification->basin_rel
                 ? " (" + s.verification->lo_cause + " / " + s.verification->hi_cause + ")"
                 : std::string())
         << " | " << violations(s) << " | " << s.start << " |\n";
    }
    md << "\n";
  }
  slice_table(r, md);
  md << "- integrator settings: " << solver_uses_text(r.solver_uses) << "; data `" << out.figure_base
     << ".json`\n\n";
  md << figure_markdown(out,
                        "Bauer2016 reproduction: energies, kinematics, frequencies, stability and basins "
                        "versus speed; stick figures and full-model basin slices (L1⁻ × swing-hip rate) at "
                        "0.3, 1.3 and 2.3 m/s");
  out.markdown = md.str();
  const auto* noec = r.find("noec");
  const auto* lsls = r.find("lsls");
  out.summary = "c̄_T " + format_optional(noec ? noec->ct_mean : std::nullopt, 4) + " → " +
                format_optional(lsls ? lsls->ct_mean : std::nullopt, 4) + " (paper 0.0654 → 0.0130)";
  return out;
}

}  // namespace stride::cli
