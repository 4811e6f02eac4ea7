// The claims of the Bauer2016 study. Tolerances are fixed here, before any comparison, from what
// kind of number each one is:
//   - optimized means and per-speed optimum features (c̄_T, ē_stat, step length, trunk angles,
//     knee range): optima of an 81-parameter non-convex problem that the paper solved with
//     finite-difference gradients and TolFun = 1e-2 (Table 2, footnote 7), on a model whose Fig.
//     1/Fig. 4 conventions the text copy lacks; 10-25 % relative depending on how sensitive the
//     quantity is to the optimum (small angles most);
//   - ratios of energies and frequencies: 5-10 %;
//   - f_SM0: mechanics of the averaged swing leg (eq. (81)), 5 %;
//   - stability: one-sided bounds (max multiplier < 1) from the full model.
#include "bauer_claims.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

#include "stride/studies/text.hpp"

namespace stride::studies {

namespace {

std::optional<double> value_at(const BauerConfigurationResult* c, double speed,
                               double BauerSpeedResult::*field) {
  if (!c) return std::nullopt;
  const BauerSpeedResult* s = c->at(speed);
  if (!s || !s->feasible) return std::nullopt;
  return s->*field;
}

std::optional<double> energy_at(const BauerConfigurationResult* c, double speed, int which) {
  if (!c) return std::nullopt;
  const BauerSpeedResult* s = c->at(speed);
  if (!s || !s->feasible) return std::nullopt;
  const auto& e = s->gait.energies;
  switch (which) {
    case 0:
      return s->gait.step_length;
    case 1:
      return e.e_mech_plus / e.c_t;
    case 2:
      return e.e_mech_minus / e.e_mech_plus;
    default:
      return std::nullopt;
  }
}

// Where a per-speed number comes from: the solve at that speed.
std::string at_note(const BauerConfigurationResult* c, double speed) {
  const BauerSpeedResult* s = c ? c->at(speed) : nullptr;
  if (!s) return "no gait at " + format_rounded(speed, 3) + " m/s";
  return "SLSQP " + analysis::to_string(s->nlp.status) + " after " + std::to_string(s->nlp.evaluations) +
         " evaluations at " + format_rounded(speed, 3) + " m/s (" + s->start + ")" +
         (s->feasible ? "" : "; no feasible gait");
}

std::optional<double> saving(std::optional<double> without, std::optional<double> with) {
  if (!without || !with || *without == 0) return std::nullopt;
  return 1.0 - *with / *without;
}

// Max over speeds of the full model's zero-dynamics multiplier (empty if a gait was not verified).
std::optional<double> max_multiplier(const BauerConfigurationResult* c, std::string& note) {
  if (!c) return std::nullopt;
  double worst = 0, worst_closed = 0, worst_all = 0, worst_all_speed = 0;
  int n = 0, unstable = 0;
  for (const auto& s : c->speeds) {
    if (!s.zd_multiplier || !s.max_abs_multiplier) return std::nullopt;
    worst = std::max(worst, std::abs(*s.zd_multiplier));
    worst_closed = std::max(worst_closed, s.delta0_sq);
    if (*s.max_abs_multiplier > worst_all) {
      worst_all = *s.max_abs_multiplier;
      worst_all_speed = s.speed;
    }
    if (*s.max_abs_multiplier >= 1.0) ++unstable;
    ++n;
  }
  note = "max over " + std::to_string(n) +
         " speeds of the full model's zero-dynamics multiplier (the one nearest "
         "δ0², variational monodromy); closed-form max δ0² = " +
         format_rounded(worst_closed, 6) + "; largest |λ| of all multipliers " +
         format_rounded(worst_all, 4) + " at " + format_rounded(worst_all_speed, 3) + " m/s" +
         (unstable > 0 ? ": the full closed loop (PD gains ω = max(20, 5/T) rad/s, ζ = 1) is UNSTABLE at " +
                             std::to_string(unstable) + " speeds through its transverse dynamics"
                       : ": the full closed loop is stable at every speed");
  return n > 0 ? std::optional<double>(worst) : std::nullopt;
}

// Bauer2016 Sec. 4.4 (Figs. 25-26) over the speeds where both robots were verified: the
// zero-dynamics multiplier grows with the coupling at every speed; the relative basin size s_B
// (closed form, eqs. (62)-(65), as in Fig. 26) is larger with coupling at 0.3-0.7 m/s, smaller at
// 0.7-1.9 m/s and about equal (within 10 %) at 1.9-2.3 m/s. Each claim is the fraction of the
// band's speeds where the statement holds (paper: 1); the full-model basins are in the notes.
void add_sensitivity_claims(const std::string& sc, const BauerConfigurationResult& noec,
                            const BauerConfigurationResult& lsls, std::vector<Claim>& claims) {
  struct Band {
    const char* id;
    double lo, hi;
    const char* what;
    int relation;  // +1 larger, -1 smaller, 0 within 10 %
  };
  const Band bands[] = {
      {"basin_low", 0.3, 0.7, "s_B larger with ls_ls at 0.3-0.7 m/s (Fig. 26)", 1},
      {"basin_mid", 0.7, 1.9, "s_B smaller with ls_ls at 0.7-1.9 m/s (Fig. 26)", -1},
      {"basin_high", 1.9, 2.3, "s_B about equal (within 10 %) at 1.9-2.3 m/s (Fig. 26)", 0}};
  for (const Band& b : bands) {
    int n = 0, holds = 0, full_n = 0, full_holds = 0;
    for (const auto& s : lsls.speeds) {
      const BauerSpeedResult* t = noec.at(s.speed);
      if (s.speed < b.lo - 1e-9 || s.speed > b.hi + 1e-9 || !t || !s.verification || !t->verification)
        continue;
      auto test = [&](std::optional<double> with, std::optional<double> without, int& count, int& ok) {
        if (!with || !without) return;
        ++count;
        const double ratio = *with / *without;
        if ((b.relation > 0 && ratio > 1) || (b.relation < 0 && ratio < 1) ||
            (b.relation == 0 && std::abs(ratio - 1) <= 0.1))
          ++ok;
      };
      test(s.verification->adaptive.basin_rel, t->verification->adaptive.basin_rel, n, holds);
      test(s.verification->basin_rel, t->verification->basin_rel, full_n, full_holds);
    }
    claims.push_back(make_claim(std::string("bauer.sec44.") + b.id, sc, b.what, 1.0,
                                n > 0 ? std::optional<double>(static_cast<double>(holds) / n) : std::nullopt,
                                "", 0.1,
                                "fraction of the " + std::to_string(n) +
                                    " speeds of the band where it holds, closed-form s_B on Stride's "
                                    "optima; the full model's basin edges: " +
                                    std::to_string(full_holds) + " of " + std::to_string(full_n)));
  }
  int n = 0, grows = 0;
  for (const auto& s : lsls.speeds) {
    const BauerSpeedResult* t = noec.at(s.speed);
    if (!t || !s.zd_multiplier || !t->zd_multiplier) continue;
    ++n;
    if (std::abs(*s.zd_multiplier) > std::abs(*t->zd_multiplier)) ++grows;
  }
  claims.push_back(make_claim(
      "bauer.sec44.multiplier_grows", sc,
      "the zero-dynamics multiplier is larger with ls_ls than without at every speed (slower decay, Fig. 25)",
      1.0, n > 0 ? std::optional<double>(static_cast<double>(grows) / n) : std::nullopt, "", 0.1,
      "fraction of the " + std::to_string(n) +
          " speeds where |λ_zd| (full model, variational monodromy) is larger "
          "with the coupling"));
}

}  // namespace

void add_bauer_claims(const BauerStudyOptions& o, BauerStudyResult& r) {
  const BauerConfigurationResult* noec = r.find("noec");
  const BauerConfigurationResult* lsls = r.find("lsls");
  const std::string& sc = o.scenario;
  auto mean_note = [&o](const BauerConfigurationResult* c) {
    return std::string(
               "mean over the 10 midpoints 0.4 … 2.2 m/s (eq. (74)) of SLSQP optima with exact gradients, ") +
           "n_α = " + std::to_string(o.degree) + ", n_θ = " + std::to_string(o.n_theta) +
           (c && !c->ct_mean ? "; a speed has no feasible optimum" : "");
  };
  auto push = [&](const std::string& id, const std::string& what, double paper, std::optional<double> ours,
                  const std::string& unit, double tol, std::string note) {
    r.claims.push_back(make_claim(id, sc, what, paper, ours, unit, tol, std::move(note)));
  };
  push("bauer.noec.ct_mean", "mean cost of transport c̄_T without coupling (Sec. 4.1)", 0.0654,
       noec ? noec->ct_mean : std::nullopt, "", 0.15, mean_note(noec));
  push("bauer.lsls.ct_mean", "mean cost of transport c̄_T with ls_ls (k = 2250, i = 0.364)", 0.0130,
       lsls ? lsls->ct_mean : std::nullopt, "", 0.15, mean_note(lsls));
  push("bauer.lsls.ct_saving", "saving of c̄_T by the ls_ls coupling", 0.801,
       saving(noec ? noec->ct_mean : std::nullopt, lsls ? lsls->ct_mean : std::nullopt), "", 0.05,
       "1 − c̄_T(ls_ls)/c̄_T(without)");
  const auto es_saving =
      saving(noec ? noec->estat_mean : std::nullopt, lsls ? lsls->estat_mean : std::nullopt);
  push("bauer.noec.estat_mean", "mean specific static energy ē_stat without coupling (eq. (79))", 0.0395,
       noec ? noec->estat_mean : std::nullopt, "", 0.2, mean_note(noec));
  push("bauer.lsls.estat_mean", "mean specific static energy ē_stat with ls_ls", 0.00458,
       lsls ? lsls->estat_mean : std::nullopt, "", 0.2,
       mean_note(lsls) + "; saving " + format_optional(es_saving, 4) + " (paper 0.884)");
  push("bauer.noec.step_2p3", "step length r2x(θ⁻) at 2.3 m/s without coupling", 0.661,
       energy_at(noec, 2.3, 0), "m", 0.1, at_note(noec, 2.3));
  push("bauer.lsls.step_2p3", "step length r2x(θ⁻) at 2.3 m/s with ls_ls", 0.249, energy_at(lsls, 2.3, 0),
       "m", 0.1, at_note(lsls, 2.3));
  const std::string trunk = "max forward trunk inclination −q5 over the step";
  push("bauer.noec.trunk_0p3", trunk + " at 0.3 m/s without coupling", 1.09,
       value_at(noec, 0.3, &BauerSpeedResult::trunk_max_deg), "deg", 0.25, at_note(noec, 0.3));
  push("bauer.noec.trunk_2p3", trunk + " at 2.3 m/s without coupling", 24.5,
       value_at(noec, 2.3, &BauerSpeedResult::trunk_max_deg), "deg", 0.25, at_note(noec, 2.3));
  push("bauer.lsls.trunk_0p3", trunk + " at 0.3 m/s with ls_ls", 0.68,
       value_at(lsls, 0.3, &BauerSpeedResult::trunk_max_deg), "deg", 0.25, at_note(lsls, 0.3));
  push("bauer.lsls.trunk_2p3", trunk + " at 2.3 m/s with ls_ls", 13.8,
       value_at(lsls, 2.3, &BauerSpeedResult::trunk_max_deg), "deg", 0.25, at_note(lsls, 2.3));
  push("bauer.noec.sway_2p3", "trunk sway max q5 − min q5 at 2.3 m/s without coupling", 2.00,
       value_at(noec, 2.3, &BauerSpeedResult::trunk_sway_deg), "deg", 0.25, at_note(noec, 2.3));
  push("bauer.lsls.sway_2p3", "trunk sway at 2.3 m/s with ls_ls", 0.415,
       value_at(lsls, 2.3, &BauerSpeedResult::trunk_sway_deg), "deg", 0.25, at_note(lsls, 2.3));
  push("bauer.noec.knee_brake_2p3", "stance-knee braking range q3(θ⁺) − min q3 at 2.3 m/s without coupling",
       18.2, value_at(noec, 2.3, &BauerSpeedResult::knee_brake_deg), "deg", 0.2, at_note(noec, 2.3));
  push("bauer.lsls.knee_brake_2p3", "stance-knee braking range at 2.3 m/s with ls_ls", 8.88,
       value_at(lsls, 2.3, &BauerSpeedResult::knee_brake_deg), "deg", 0.2, at_note(lsls, 2.3));
  push("bauer.noec.emech_share_2p3", "e_mech⁺ / c_T at 2.3 m/s without coupling", 0.815,
       energy_at(noec, 2.3, 1), "", 0.05, at_note(noec, 2.3));
  push("bauer.noec.emech_recovered_2p3", "e_mech⁻ / e_mech⁺ at 2.3 m/s without coupling", 0.887,
       energy_at(noec, 2.3, 2), "", 0.05, at_note(noec, 2.3));
  std::optional<double> ratio;
  if (auto fds = value_at(noec, 2.3, &BauerSpeedResult::f_ds),
      fsm = value_at(noec, 2.3, &BauerSpeedResult::f_sm0);
      fds && fsm)
    ratio = *fds / *fsm;
  push("bauer.noec.fds_ratio_2p3", "double-step frequency / swing-leg eigenfrequency f_DS/f_SM0 at 2.3 m/s",
       2.56, ratio, "", 0.1,
       "f_DS = 1/(2T); f_SM0 by eq. (81) with the swing leg averaged over the step in time");
  push("bauer.noec.fsm_2p3", "swing-leg eigenfrequency f_SM0 at 2.3 m/s without coupling (eq. (81))", 0.672,
       value_at(noec, 2.3, &BauerSpeedResult::f_sm0), "Hz", 0.05, at_note(noec, 2.3));
  push("bauer.lsls.fsm_2p3", "f_SM0 at 2.3 m/s with ls_ls acting at the hip, k_LJ = 2250 N m/rad", 4.44,
       value_at(lsls, 2.3, &BauerSpeedResult::f_sm0), "Hz", 0.05, at_note(lsls, 2.3));
  for (const BauerConfigurationResult* c : {noec, lsls}) {
    if (!c) continue;
    std::string note;
    const auto m = max_multiplier(c, note);
    if (c == lsls && noec) {
      int larger = 0, both = 0;
      for (const auto& s : c->speeds)
        if (const BauerSpeedResult* t = noec->at(s.speed); t && t->feasible && s.feasible) {
          ++both;
          if (s.delta0_sq > t->delta0_sq) ++larger;
        }
      note += "; δ0² larger with coupling than without at " + std::to_string(larger) + " of " +
              std::to_string(both) + " speeds (paper: all)";
    }
    r.claims.push_back(
        bound_claim("bauer." + c->configuration.id + ".max_multiplier", sc,
                    "δ0² < 1 at every speed: max zero-dynamics Floquet multiplier, full model (Fig. 25)", m,
                    1.0, "", note));
  }
  if (noec && lsls) add_sensitivity_claims(sc, *noec, *lsls, r.claims);
  if (lsls) {
    // Bauer2016 Fig. 26 is the closed form of eqs. (62)-(65) on its optima; ours is the same on our
    // optima, and the full model's basin (edges by bisection) is the independent check.
    std::optional<double> full, closed;
    bool all = true;
    int unstable = 0;
    for (const auto& s : lsls->speeds) {
      if (!s.verification || !s.verification->adaptive.basin_rel) {
        all = false;
        continue;
      }
      closed = std::min(closed.value_or(1e300), *s.verification->adaptive.basin_rel);
      if (s.max_abs_multiplier && *s.max_abs_multiplier >= 1.0)
        ++unstable;
      else if (s.verification->basin_rel)
        full = std::min(full.value_or(1e300), *s.verification->basin_rel);
    }
    push("bauer.lsls.basin_min",
         "minimum relative basin size s_B over the speeds with ls_ls (eqs. (62)-(65), Fig. 26)", 0.846,
         all ? closed : std::nullopt, "", 0.05,
         "closed form on Stride's optima; full-model basin edges by bisection give a minimum of " +
             format_optional(full, 4) + " over the speeds where the full closed loop is stable" +
             (unstable > 0 ? " (" + std::to_string(unstable) + " speeds excluded: transverse |λ| ≥ 1)"
                           : std::string()));
  }
}

}  // namespace stride::studies
