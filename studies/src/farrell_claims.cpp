// The claims of the Farrell study (studies/farrell_study.hpp). Tolerances are fixed here, before
// any comparison, from what kind of number each one is:
//   - optimized costs C_w: optima of a 15-parameter non-convex problem on a model whose centre-of-
//     mass data come from another paper (Chevallereau et al. 2003) and whose cost (eq. (31)) and
//     constraints the text states only in words: 10 %;
//   - standing costs C_s: Γ_s of a different optimum's final posture, through a factor V_m/K_t
//     calibrated on one row: 15 %;
//   - the optimal spring of Case 3: q0 5 % (it sits far from q_a), K 25 % (flat optimum);
//   - the cost changes δC: differences of two optima, so 30 % (and the sign must agree);
//   - the q_a ranges of Sec. VI: 1.5 % of ~3.3 rad (±0.05 rad);
//   - trends and theory: one-sided bounds (counts of violations, differences between the closed
//     form and the full model).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <optional>
#include <string>

#include "stride/studies/farrell_study.hpp"
#include "stride/studies/text.hpp"

namespace stride::studies {

namespace {

// Table II (Farrell, Case 2, 1.25 m/s): K, q0, C_w [J/m], C_s [J/s], δC walk 2 m, stand 2 s, total [J].
struct Table2Row {
  double k, q0, cw, cs, dc_walk, dc_stand, dc_total;
};
constexpr Table2Row kTable2[] = {
    {25, 3.3, 187, 460, 6, -205, -199},   {50, 3.3, 223, 359, 78, -407, -329},
    {75, 3.3, 257, 278, 145, -570, -425}, {50, 3.2, 295, 307, 223, -511, -288},
    {50, 3.4, 208, 409, 48, -308, -261},
};
constexpr double kNominalCw = 184, kNominalCs = 563;

// Table III (Case 3): l_max [m], K, q0, C_w, C_s, δC walk, stand, total.
struct Table3Row {
  double l_max, k, q0, cw, cs, dc_walk, dc_stand, dc_total;
};
constexpr Table3Row kTable3[] = {
    {0.05, 4.79, 4.41, 171, 591, -27, 56, 30},    {0.10, 8.64, 4.43, 167, 622, -34, 118, 83},
    {0.15, 11.74, 4.45, 159, 653, -50, 181, 131}, {0.20, 14.35, 4.47, 151, 684, -67, 242, 176},
    {0.25, 17.12, 4.55, 144, 730, -80, 334, 255}, {0.30, 18.92, 4.67, 138, 776, -93, 425, 333},
};

// Sec. VI: q_a ranges of the no-spring optimal motions [rad].
struct RangeRow {
  double speed, min, max;
};
constexpr RangeRow kRanges[] = {{0.75, 3.04, 3.25}, {1.0, 3.12, 3.31}, {1.25, 3.22, 3.39}, {1.5, 3.34, 3.47}};

bool usable(const FarrellGait* g) { return g && g->feasible; }

std::optional<double> field(const FarrellGait* g, const std::function<double(const FarrellGait&)>& f) {
  if (!usable(g)) return std::nullopt;
  return f(*g);
}

std::string gait_note(const FarrellGait* g) {
  if (!g) return "gait not computed";
  std::string n = g->label + ": ";
  if (g->optimized)
    n += "SLSQP " + analysis::to_string(g->nlp.status) + " after " + std::to_string(g->nlp.evaluations) +
         " evaluations (" + g->start + ")";
  else
    n += "the nominal motion with this spring (not re-optimized)";
  if (!g->feasible) n += "; not a valid gait: " + g->failure;
  return n;
}

double cw_of(const FarrellGait& g) { return g.cw; }
double cs_of(const FarrellGait& g) { return g.cs; }

// The cost changes of Tables II-III: walking 2 m, standing 2 s, both; from C_w, C_s.
struct Changes {
  std::optional<double> walk, stand, total;
};
Changes changes(const FarrellGait* g, const FarrellGait* nominal) {
  Changes c;
  if (!usable(g) || !usable(nominal)) return c;
  c.walk = 2.0 * (cw_of(*g) - cw_of(*nominal));
  c.stand = 2.0 * (cs_of(*g) - cs_of(*nominal));
  c.total = *c.walk + *c.stand;
  return c;
}

// Count of adjacent pairs (in the given order) where the series does not move the stated way;
// pairs with a missing end (a gait that does not exist) are skipped; empty when none is left.
std::optional<double> violations(const std::vector<std::optional<double>>& series, bool increasing) {
  double n = 0;
  int compared = 0;
  for (std::size_t i = 1; i < series.size(); ++i) {
    if (!series[i] || !series[i - 1]) continue;
    ++compared;
    const bool up = *series[i] > *series[i - 1];
    if (up != increasing) n += 1;
  }
  if (compared == 0) return std::nullopt;
  return n;
}

class ClaimWriter {
 public:
  ClaimWriter(std::vector<Claim>& out, std::string scenario) : out_(out), scenario_(std::move(scenario)) {}
  void rel(const std::string& id, const std::string& what, std::optional<double> paper,
           std::optional<double> ours, const std::string& unit, double tol, std::string note) {
    out_.push_back(make_claim("farrell." + id, scenario_, what, paper, ours, unit, tol, std::move(note)));
  }
  void bound(const std::string& id, const std::string& what, std::optional<double> ours, double bound,
             const std::string& unit, std::string note) {
    out_.push_back(bound_claim("farrell." + id, scenario_, what, ours, bound, unit, std::move(note)));
  }

 private:
  std::vector<Claim>& out_;
  std::string scenario_;
};

void table2_claims(const FarrellStudyResult& r, ClaimWriter& w) {
  const FarrellGait* nominal = &r.nominal;
  w.rel("case2.k0.cw", "no spring: optimal cost of walking C_w (Table II)", kNominalCw, field(nominal, cw_of),
        "J/m", 0.10, gait_note(nominal));
  w.rel("case2.k0.cw_printed",
        "no spring: eq. (31) as printed, (1/d)∫|Γᵀq̇|dt, at the study's optimum (Table II's 184 J/m)",
        kNominalCw, field(nominal, [](const FarrellGait& g) { return g.cw_printed; }), "J/m", 0.10,
        gait_note(nominal) +
            "; |Γᵀq̇| lets the joints exchange energy for free, so this reading is far below any "
            "Joule cost (the study's C_w uses the Joule reading, FarrellStudyOptions::objective)");
  for (const Table2Row& row : kTable2) {
    const std::string key = "k" + farrell_token(row.k, 0) + "_q" + farrell_token(row.q0, 1);
    const FarrellGait* g = r.find("case2." + key);
    const std::string spring = "K = " + format_rounded(row.k, 4) +
                               " N m/rad, q0 = " + format_rounded(row.q0, 4) +
                               " rad, motion re-optimized (Table II)";
    const std::string note = gait_note(g);
    w.rel("case2." + key + ".cw", spring + ": C_w", row.cw, field(g, cw_of), "J/m", 0.10, note);
    w.rel("case2." + key + ".cs", spring + ": C_s (V_m/K_t calibrated on the no-spring row)", row.cs,
          field(g, cs_of), "J/s", 0.15, note);
    const Changes c = changes(g, nominal);
    w.rel("case2." + key + ".dc_walk", spring + ": δC walking 2 m", row.dc_walk, c.walk, "J", 0.30, note);
    w.rel("case2." + key + ".dc_stand", spring + ": δC standing 2 s", row.dc_stand, c.stand, "J", 0.30, note);
    w.rel("case2." + key + ".dc_total", spring + ": δC walking 2 m and standing 2 s", row.dc_total, c.total,
          "J", 0.30, note);
  }
}

void table3_claims(const FarrellStudyResult& r, ClaimWriter& w) {
  for (const Table3Row& row : kTable3) {
    const std::string key = "l" + farrell_token(row.l_max * 100, 0);
    const FarrellGait* g = r.find("case3." + key);
    const std::string what = "l_max = " + format_rounded(row.l_max * 100, 4) +
                             " cm, spring and motion optimized together (Table III)";
    const std::string note = gait_note(g);
    w.rel("case3." + key + ".k", what + ": stiffness K", row.k,
          field(g, [](const FarrellGait& x) { return x.spring.stiffness; }), "N m/rad", 0.25, note);
    w.rel("case3." + key + ".q0", what + ": offset q0", row.q0,
          field(g, [](const FarrellGait& x) { return x.spring.offset; }), "rad", 0.05, note);
    w.rel("case3." + key + ".cw", what + ": C_w", row.cw, field(g, cw_of), "J/m", 0.10, note);
    w.rel("case3." + key + ".cs", what + ": C_s", row.cs, field(g, cs_of), "J/s", 0.15, note);
    const Changes c = changes(g, &r.nominal);
    w.rel("case3." + key + ".dc_walk", what + ": δC walking 2 m", row.dc_walk, c.walk, "J", 0.30, note);
    w.rel("case3." + key + ".dc_stand", what + ": δC standing 2 s", row.dc_stand, c.stand, "J", 0.30, note);
    w.rel("case3." + key + ".dc_total", what + ": δC walking 2 m and standing 2 s", row.dc_total, c.total,
          "J", 0.30, note);
  }
}

void range_claims(const FarrellStudyResult& r, ClaimWriter& w) {
  for (const RangeRow& row : kRanges) {
    const std::string key = "qa.v" + farrell_token(row.speed, 2);
    const FarrellGait* g = r.find("speed.v" + farrell_token(row.speed, 2));
    const std::string what = "no-spring optimum at " + format_rounded(row.speed, 4) + " m/s: ";
    w.rel(key + ".min", what + "min q_a over the step (Sec. VI)", row.min,
          field(g, [](const FarrellGait& x) { return x.profile.min_tibia_angle; }), "rad", 0.015,
          gait_note(g));
    w.rel(key + ".max", what + "max q_a over the step (Sec. VI)", row.max,
          field(g, [](const FarrellGait& x) { return x.profile.max_tibia_angle; }), "rad", 0.015,
          gait_note(g));
  }
}

// Case 1 (Sec. VI-A): trends over q0 ∈ {3.2, 3.3, 3.4} at each K, and over K at q0 = 3.3.
void case1_claims(const FarrellStudyResult& r, ClaimWriter& w) {
  auto g_of = [&r](double k, double q0) {
    return r.find("case1.k" + farrell_token(k, 0) + "_q" + farrell_token(q0, 1));
  };
  auto series = [&](double k, const std::function<double(const FarrellGait&)>& f) {
    std::vector<std::optional<double>> s;
    for (double q0 : {3.2, 3.3, 3.4}) s.push_back(field(g_of(k, q0), f));
    return s;
  };
  auto speed = [](const FarrellGait& g) { return g.profile.speed; };
  auto fri_mean = [](const FarrellGait& g) { return g.fri_mean; };
  auto foot = [](const FarrellGait& g) { return g.foot_size; };
  std::optional<double> v_speed = 0, v_cost = 0, v_fri = 0;
  std::vector<std::optional<double>> speed_slope;
  for (double k : {25.0, 50.0, 75.0}) {
    const auto s = series(k, speed);
    const auto c = series(k, cw_of);
    const auto f = series(k, fri_mean);
    const auto add = [](std::optional<double>& acc, std::optional<double> v) {
      acc = acc && v ? std::optional<double>(*acc + *v) : std::nullopt;
    };
    add(v_speed, violations(s, true).value_or(0.0));
    add(v_cost, violations(c, true).value_or(0.0));
    add(v_fri, violations(f, false).value_or(0.0));
    speed_slope.push_back(s[0] && s[2] ? std::optional<double>(*s[2] - *s[0]) : std::nullopt);
  }
  const std::string note =
      "nominal no-spring motion with K ∈ {25, 50, 75} N m/rad × q0 ∈ {3.2, 3.3, 3.4} rad; "
      "count of adjacent pairs against the trend (pairs with a gait that no longer exists are skipped)";
  w.bound("case1.speed_rises_with_q0", "Case 1: average speed rises with q0 at every K (Sec. VI-A)", v_speed,
          0.5, "pairs", note);
  w.bound("case1.cost_rises_with_q0", "Case 1: C_w rises with q0 at every K (Sec. VI-A)", v_cost, 0.5,
          "pairs", note);
  w.bound("case1.effect_grows_with_k", "Case 1: the speed change over q0 grows with K (Sec. VI-A)",
          violations(speed_slope, true), 0.5, "pairs", note);
  std::vector<std::optional<double>> feet;
  for (double k : {25.0, 50.0, 75.0}) feet.push_back(field(g_of(k, 3.3), foot));
  w.bound("case1.foot_grows_with_k", "Case 1: required foot size grows with K (q0 = 3.3; Sec. VI-A)",
          violations(feet, true), 0.5, "pairs", note);
  std::optional<double> above = 0;
  int compared = 0;
  for (const Table2Row& row : kTable2) {
    const std::string key = "k" + farrell_token(row.k, 0) + "_q" + farrell_token(row.q0, 1);
    const auto c1 = field(r.find("case1." + key), cw_of);
    const auto c2 = field(r.find("case2." + key), cw_of);
    if (!c1 || !c2) continue;  // Case 1's gait no longer exists with this spring
    ++compared;
    if (*c2 > *c1) *above += 1;
  }
  if (compared == 0) above = std::nullopt;
  w.bound("case2.below_case1",
          "Case 2 (re-optimized) costs less than Case 1 (motion kept) for every spring (Sec. VI)", above, 0.5,
          "springs", "Table II springs; count of springs where re-optimizing did not lower C_w");
  w.bound("case1.fri_moves_back_with_q0",
          "Case 1: the mean FRI moves back as q0 grows (Sec. VI-A, 'generally')", v_fri, 0.5, "pairs", note);
}

void case3_trends(const FarrellStudyResult& r, ClaimWriter& w) {
  std::vector<std::optional<double>> k, cw, cs;
  for (const Table3Row& row : kTable3) {
    const FarrellGait* g = r.find("case3.l" + farrell_token(row.l_max * 100, 0));
    k.push_back(field(g, [](const FarrellGait& x) { return x.spring.stiffness; }));
    cw.push_back(field(g, cw_of));
    cs.push_back(field(g, cs_of));
  }
  const std::string note = "Case 3 optima for l_max = 5…30 cm; count of adjacent pairs against the trend";
  w.bound("case3.k_grows_with_foot", "Case 3: optimal K grows with the foot size (Sec. VI-C)",
          violations(k, true), 0.5, "pairs", note);
  w.bound("case3.cw_falls_with_foot", "Case 3: C_w falls as the foot grows (Table III)",
          violations(cw, false), 0.5, "pairs", note);
  w.bound("case3.cs_grows_with_foot", "Case 3: C_s grows with the foot size (Sec. VI-C)",
          violations(cs, true), 0.5, "pairs", note);
}

// The paper's own arithmetic: each δC column is 2 (C − C_nominal) (2 m, 2 s) from the tabulated,
// rounded C values (±0.5 each, so ±2 J is rounding).
void arithmetic_claims(ClaimWriter& w) {
  double worst2 = 0, worst3 = 0;
  for (const Table2Row& row : kTable2) {
    worst2 = std::max({worst2, std::abs(row.dc_walk - 2 * (row.cw - kNominalCw)),
                       std::abs(row.dc_stand - 2 * (row.cs - kNominalCs)),
                       std::abs(row.dc_total - (row.dc_walk + row.dc_stand))});
  }
  for (const Table3Row& row : kTable3) {
    worst3 = std::max({worst3, std::abs(row.dc_walk - 2 * (row.cw - kNominalCw)),
                       std::abs(row.dc_stand - 2 * (row.cs - kNominalCs)),
                       std::abs(row.dc_total - (row.dc_walk + row.dc_stand))});
  }
  const std::string note =
      "computed from the paper's tabulated C_w, C_s (rounded to 1 J/m, 1 J/s, so up to 2 J "
      "is rounding); no Stride physics";
  w.bound("table2.arithmetic", "Table II: max |δC − 2 ΔC| over its rows", worst2, 2.01, "J", note);
  w.bound("table3.arithmetic", "Table III: max |δC − 2 ΔC| over its rows", worst3, 2.01, "J", note);
}

// "…; by kind: impact_friction 11" (the checks of rabbit_walker.hpp). The impact impulse's friction
// cone is not among the paper's constraints (Sec. V-B limits the stance force only).
std::string contact_note(const std::string& base, const std::map<std::string, int>& kinds) {
  std::string n = base;
  if (kinds.empty()) return n;
  n += "; by kind:";
  for (const auto& [name, count] : kinds) n += " " + name + " " + std::to_string(count);
  if (kinds.contains("impact_friction"))
    n +=
        " (impact_friction: the touchdown impulse needs |F_x/F_z| > 2/3 + 1e-3; Sec. V-B constrains only the "
        "stance force, so the optimizer does not see it)";
  return n;
}

// Closed form (Sec. IV) against the full model, over every verified gait.
void theory_claims(const FarrellStudyResult& r, ClaimWriter& w) {
  std::vector<const FarrellGait*> all{&r.nominal};
  for (const auto* v : {&r.case1, &r.case2, &r.case3, &r.speeds})
    for (const auto& g : *v) all.push_back(&g);
  std::optional<double> zeta_dev = 0, delta_dev = 0, max_abs = 0, violations_count = 0;
  std::map<std::string, int> kinds;
  int n = 0;
  for (const FarrellGait* g : all) {
    if (!g->feasible || !g->verification) continue;
    const FarrellVerification& v = *g->verification;
    if (!v.converged) {
      zeta_dev = delta_dev = max_abs = violations_count = std::nullopt;
      break;
    }
    ++n;
    *zeta_dev = std::max(*zeta_dev, std::abs(v.zeta0 - g->zeta_star) / std::abs(g->zeta_star));
    if (!v.fd.zero_dynamics) {
      delta_dev = std::nullopt;
    } else if (delta_dev) {
      *delta_dev = std::max(*delta_dev, std::abs(*v.fd.zero_dynamics - g->delta_sq));
    }
    *max_abs = std::max(*max_abs, v.fd.spectral_radius);
    *violations_count += static_cast<double>(v.violations.size());
    for (const auto& c : v.violations) ++kinds[c.name];
  }
  if (n == 0) zeta_dev = delta_dev = max_abs = violations_count = std::nullopt;
  // The smooth PD-law cross-check: the zero-dynamics multiplier from the variational equations.
  std::optional<double> var_dev = 0, method_dev = 0;
  int nv = 0;
  for (const FarrellGait* g : all) {
    if (!g->feasible || !g->smooth_verification) continue;
    const FarrellVerification& v = *g->smooth_verification;
    if (!v.converged || !v.variational || !v.variational->zero_dynamics || !v.max_multiplier_difference) {
      var_dev = method_dev = std::nullopt;
      break;
    }
    ++nv;
    *var_dev = std::max(*var_dev, std::abs(*v.variational->zero_dynamics - g->delta_sq));
    *method_dev = std::max(*method_dev, *v.max_multiplier_difference);
  }
  if (nv == 0) var_dev = method_dev = std::nullopt;
  const std::string vnote =
      "over the " + std::to_string(nv) +
      " gaits re-verified under a smooth PD law (the zero dynamics do not depend on the "
      "law); δ² of eq. (23) needs no quadrature";
  w.bound("theory.delta_sq_variational",
          "δ² of eq. (28) vs the zero-dynamics multiplier from the variational equations (max |difference|)",
          var_dev, 1e-6, "", vnote);
  w.bound("theory.monodromy_methods",
          "finite differences vs variational equations, all multipliers (max |Δλ|)", method_dev, 1e-4, "",
          vnote + "; the transverse multipliers are tiny and clustered (badly conditioned)");
  const std::string note =
      "over the " + std::to_string(n) + " gaits verified on the full 12-state closed loop";
  w.bound("theory.zeta_star", "ζ*(0) of eq. (26) vs the full model's fixed point (max relative difference)",
          zeta_dev, 1e-4, "",
          note +
              "; the closed form integrates eq. (20) on the study's samples of s, so up to ~1e-5 is "
              "quadrature error");
  w.bound(
      "theory.delta_sq", "δ² of eq. (28) vs the full model's zero-dynamics multiplier (max |difference|)",
      delta_dev, 1e-4, "",
      note +
          "; finite-difference monodromy of the finite-time loop, which is not Lipschitz on the orbit (δ² of "
          "eq. (23) itself needs no quadrature; see theory.delta_sq_variational for the smooth-law check)");
  w.bound("stable", "every valid gait is stable on the full model: max |λ| over all multipliers", max_abs,
          1.0, "", note + " (finite-time law: the transverse multipliers vanish)");
  w.bound("contact",
          "full-model contact and FRI violations along the orbits (R_z ≥ 100 N, friction ≤ 2/3, foot)",
          violations_count, 0.5, "", contact_note(note, kinds));
}

}  // namespace

std::string farrell_token(double value, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, value);
  std::string s(buf);
  // Trailing zeros after the point go (1.25 → "1p25", 1.0 → "1", 0.75 → "0p75").
  if (s.find('.') != std::string::npos) {
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
  }
  std::replace(s.begin(), s.end(), '.', 'p');
  return s;
}

std::vector<Claim> farrell_claims(const FarrellStudyResult& result, const FarrellStudyOptions& options) {
  std::vector<Claim> out;
  ClaimWriter w(out, options.scenario);
  table2_claims(result, w);
  table3_claims(result, w);
  range_claims(result, w);
  case1_claims(result, w);
  case3_trends(result, w);
  arithmetic_claims(w);
  theory_claims(result, w);
  return out;
}

}  // namespace stride::studies
