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

#include "stride/studies/text.hpp"

namespace stride::studies {

namespace {

std::optional<double> value_at(const BauerConfigurationResult* c, double speed, double BauerSpeedResult::*field) {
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
    case 0: return s->gait.step_length;
    case 1: return e.e_mech_plus / e.c_t;
    case 2: return e.e_mech_minus / e.e_mech_plus;
    default: return std::nullopt;
  }
}

std::optional<double> saving(std::optional<double> without, std::optional<double> with) {
  if (!without || !with || *without == 0) return std::nullopt;
  return 1.0 - *with / *without;
}

// Max over speeds of the full-model dominant multiplier (empty if any gait was not verified).
std::optional<double> max_multiplier(const BauerConfigurationResult* c, std::string& note) {
  if (!c) return std::nullopt;
  double worst = 0, worst_closed = 0;
  int n = 0;
  for (const auto& s : c->speeds) {
    if (!s.verification || !s.verification->full_multiplier) return std::nullopt;
    worst = std::max(worst, std::abs(*s.verification->full_multiplier));
    worst_closed = std::max(worst_closed, s.delta0_sq);
    ++n;
  }
  note = "max over " + std::to_string(n) + " speeds of the full model's dominant multiplier (variational); closed-form "
         "max δ0² = " + format_rounded(worst_closed, 6);
  return n > 0 ? std::optional<double>(worst) : std::nullopt;
}

}  // namespace

void add_bauer_claims(const BauerStudyOptions& o, BauerStudyResult& r) {
  const BauerConfigurationResult* noec = r.find("noec");
  const BauerConfigurationResult* lsls = r.find("lsls");
  const std::string& sc = o.scenario;
  auto mean_note = [](const BauerConfigurationResult* c) {
    return std::string("mean over the 10 midpoints 0.4 … 2.2 m/s (eq. (74)) of SLSQP optima with exact gradients, ") +
           "n_α = 21, n_θ = 401" + (c && !c->ct_mean ? "; a speed has no feasible optimum" : "");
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
  const auto es_saving = saving(noec ? noec->estat_mean : std::nullopt, lsls ? lsls->estat_mean : std::nullopt);
  push("bauer.noec.estat_mean", "mean specific static energy ē_stat without coupling (eq. (79))", 0.0395,
       noec ? noec->estat_mean : std::nullopt, "", 0.2, mean_note(noec));
  push("bauer.lsls.estat_mean", "mean specific static energy ē_stat with ls_ls", 0.00458,
       lsls ? lsls->estat_mean : std::nullopt, "", 0.2,
       mean_note(lsls) + "; saving " + format_optional(es_saving, 4) + " (paper 0.884)");
  push("bauer.noec.step_2p3", "step length r2x(θ⁻) at 2.3 m/s without coupling", 0.661, energy_at(noec, 2.3, 0), "m",
       0.1, "");
  push("bauer.lsls.step_2p3", "step length r2x(θ⁻) at 2.3 m/s with ls_ls", 0.249, energy_at(lsls, 2.3, 0), "m", 0.1,
       "");
  const std::string trunk = "max forward trunk inclination −q5 over the step";
  push("bauer.noec.trunk_0p3", trunk + " at 0.3 m/s without coupling", 1.09,
       value_at(noec, 0.3, &BauerSpeedResult::trunk_max_deg), "deg", 0.25, "");
  push("bauer.noec.trunk_2p3", trunk + " at 2.3 m/s without coupling", 24.5,
       value_at(noec, 2.3, &BauerSpeedResult::trunk_max_deg), "deg", 0.25, "");
  push("bauer.lsls.trunk_0p3", trunk + " at 0.3 m/s with ls_ls", 0.68,
       value_at(lsls, 0.3, &BauerSpeedResult::trunk_max_deg), "deg", 0.25, "");
  push("bauer.lsls.trunk_2p3", trunk + " at 2.3 m/s with ls_ls", 13.8,
       value_at(lsls, 2.3, &BauerSpeedResult::trunk_max_deg), "deg", 0.25, "");
  push("bauer.noec.sway_2p3", "trunk sway max q5 − min q5 at 2.3 m/s without coupling", 2.00,
       value_at(noec, 2.3, &BauerSpeedResult::trunk_sway_deg), "deg", 0.25, "");
  push("bauer.lsls.sway_2p3", "trunk sway at 2.3 m/s with ls_ls", 0.415,
       value_at(lsls, 2.3, &BauerSpeedResult::trunk_sway_deg), "deg", 0.25, "");
  push("bauer.noec.knee_brake_2p3", "stance-knee braking range q3(θ⁺) − min q3 at 2.3 m/s without coupling", 18.2,
       value_at(noec, 2.3, &BauerSpeedResult::knee_brake_deg), "deg", 0.2, "");
  push("bauer.lsls.knee_brake_2p3", "stance-knee braking range at 2.3 m/s with ls_ls", 8.88,
       value_at(lsls, 2.3, &BauerSpeedResult::knee_brake_deg), "deg", 0.2, "");
  push("bauer.noec.emech_share_2p3", "e_mech⁺ / c_T at 2.3 m/s without coupling", 0.815, energy_at(noec, 2.3, 1), "",
       0.05, "");
  push("bauer.noec.emech_recovered_2p3", "e_mech⁻ / e_mech⁺ at 2.3 m/s without coupling", 0.887,
       energy_at(noec, 2.3, 2), "", 0.05, "");
  std::optional<double> ratio;
  if (auto fds = value_at(noec, 2.3, &BauerSpeedResult::f_ds), fsm = value_at(noec, 2.3, &BauerSpeedResult::f_sm0);
      fds && fsm)
    ratio = *fds / *fsm;
  push("bauer.noec.fds_ratio_2p3", "double-step frequency / swing-leg eigenfrequency f_DS/f_SM0 at 2.3 m/s", 2.56,
       ratio, "", 0.1, "f_DS = 1/(2T); f_SM0 by eq. (81) with the swing leg averaged over the step in time");
  push("bauer.noec.fsm_2p3", "swing-leg eigenfrequency f_SM0 at 2.3 m/s without coupling (eq. (81))", 0.672,
       value_at(noec, 2.3, &BauerSpeedResult::f_sm0), "Hz", 0.05, "");
  push("bauer.lsls.fsm_2p3", "f_SM0 at 2.3 m/s with ls_ls acting at the hip, k_LJ = 2250 N m/rad", 4.44,
       value_at(lsls, 2.3, &BauerSpeedResult::f_sm0), "Hz", 0.05, "");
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
    r.claims.push_back(bound_claim("bauer." + c->configuration.id + ".max_multiplier", sc,
                                   "δ0² < 1 at every speed: max dominant Floquet multiplier, full model (Fig. 25)", m,
                                   1.0, "", note));
  }
  if (lsls) {
    std::optional<double> full, closed;
    bool all = true;
    for (const auto& s : lsls->speeds) {
      if (!s.verification || !s.verification->basin_rel || !s.verification->adaptive.basin_rel) {
        all = false;
        continue;
      }
      full = std::min(full.value_or(1e300), *s.verification->basin_rel);
      closed = std::min(closed.value_or(1e300), *s.verification->adaptive.basin_rel);
    }
    push("bauer.lsls.basin_min", "minimum relative basin size s_B over the speeds with ls_ls (Fig. 26)", 0.846,
         all ? full : std::nullopt, "", 0.05,
         "full-model basin edges by bisection; closed form (eqs. (62)-(65)) minimum " + format_optional(closed, 4));
  }
}

}  // namespace stride::studies
