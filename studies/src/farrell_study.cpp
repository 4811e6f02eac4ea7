// The Farrell reproduction (studies/farrell_study.hpp): optimizations on the closed-form zero
// dynamics, verification on the full closed loop, the ζ map, and the claims.
#include "stride/studies/farrell_study.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

#include "stride/models/control/feedback_law.hpp"
#include "stride/models/rabbit/gait_design.hpp"
#include "stride/models/rabbit/rabbit_walker.hpp"
#include "stride/models/rabbit/time_scaling.hpp"
#include "stride/studies/farrell_gait_solve.hpp"
#include "stride/studies/text.hpp"

namespace stride::studies {

namespace rabbit = models::rabbit;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string spring_key(const FarrellSpring& s) {
  return "k" + farrell_token(s.stiffness, 0) + "_q" + farrell_token(s.offset, 1);
}

std::string spring_label(const FarrellSpring& s) {
  if (s.stiffness == 0) return "no spring";
  return "K = " + format_rounded(s.stiffness, 4) + " N m/rad, q0 = " + format_rounded(s.offset, 3) + " rad";
}

// Derived numbers of a profile: δ², ζ*, foot size, time-averaged FRI, feasibility of the orbit.
void derive(FarrellGait& g, double standing_factor, int objective) {
  const auto& p = g.profile;
  g.cw_printed = p.cost_of_walking;
  g.cw = objective == 2   ? standing_factor * p.cost_torque_squared
         : objective == 1 ? p.cost_joint_powers
                          : p.cost_of_walking;
  g.delta_sq = p.delta * p.delta;
  g.zeta_star = p.zeta_star;
  g.foot_size = std::max(std::abs(p.min_fri), std::abs(p.max_fri));
  g.cs = standing_factor * p.standing_squared;
  // ∫ l dt / T with dt = ds/ṡ (trapezoid on the samples).
  double num = 0, den = 0;
  for (Eigen::Index i = 1; i < p.s.size(); ++i) {
    const double h = p.s[i] - p.s[i - 1];
    const double w0 = 1.0 / p.s_dot[i - 1], w1 = 1.0 / p.s_dot[i];
    num += 0.5 * h * (p.fri[i - 1] * w0 + p.fri[i] * w1);
    den += 0.5 * h * (w0 + w1);
  }
  g.fri_mean = den > 0 ? num / den : 0.0;
}

rabbit::FarrellGaitOptions gait_options(const FarrellStudyOptions& o, double speed) {
  rabbit::FarrellGaitOptions go;
  go.target_speed = speed;
  go.n_samples = o.n_samples;
  go.cost = static_cast<rabbit::WalkingCost>(o.objective);
  return go;
}

// An optimized gait: feasible when SLSQP's point meets every constraint to 10× its tolerance
// and the orbit exists and is stable (eq. (28)).
// SLSQP is local and the problem is not convex: every gait is solved from a few starts (a warm
// start and neutral alternatives, never the paper's optimum) and the cheapest feasible run is kept
// (optimize_farrell_gait_multistart).
struct Start {
  Eigen::VectorXd p;
  std::string label;
};

FarrellGait optimized(std::string id, std::string label, const rabbit::RabbitModel& model,
                      const rabbit::FarrellGaitOptions& go, const analysis::NlpOptions& nlp,
                      const std::vector<Start>& starts) {
  const auto t0 = std::chrono::steady_clock::now();
  FarrellGait g;
  g.id = std::move(id);
  g.label = std::move(label);
  g.optimized = true;
  g.spring = {model.params().stiffness, model.params().offset};
  if (go.foot_size > 0) g.foot_limit = go.foot_size;
  std::vector<Eigen::VectorXd> points;
  for (const Start& st : starts) points.push_back(st.p);
  const FarrellMultistartResult m =
      optimize_farrell_gait_multistart(model, go, nlp, points, nlp.constraint_tolerance * 10);
  const FarrellGaitSolve& r = m.best;
  g.start = starts[static_cast<std::size_t>(m.best_index)].label;
  if (starts.size() > 1)
    g.start += ", best of " + std::to_string(starts.size()) + " starts (" + std::to_string(m.evaluations) +
               " evaluations in all)";
  g.nlp = r.nlp;
  g.parameters = r.parameters;
  g.profile = r.values.profile;
  if (go.free_spring)
    g.spring = {r.parameters[rabbit::gait_index::kStiffness], r.parameters[rabbit::gait_index::kOffset]};
  const rabbit::RabbitModel gait_model = model.with_spring(g.spring.stiffness, g.spring.offset);
  g.reference = rabbit::reference_from_parameters(gait_model, Eigen::VectorXd(r.parameters.head(15)));
  const double tol = 10.0 * nlp.constraint_tolerance;
  const bool solved = r.nlp.status == analysis::NlpStatus::kConverged ||
                      r.nlp.status == analysis::NlpStatus::kMaxEvaluations ||
                      r.nlp.status == analysis::NlpStatus::kRoundoffLimited;
  g.feasible = solved && r.values.max_violation <= tol && g.profile.exists() && g.profile.stable;
  if (!g.feasible) {
    if (!solved)
      g.failure = "SLSQP " + analysis::to_string(r.nlp.status) + ": " + r.nlp.message;
    else if (!g.profile.exists() || !g.profile.stable)
      g.failure = rabbit::to_string(g.profile.status) + " " + g.profile.message;
    else
      g.failure = "a constraint is violated by " + format_rounded(r.values.max_violation, 3) +
                  " (scaled units, row " + std::to_string(r.values.worst_row) + ")";
  }
  g.seconds = seconds_since(t0);
  return g;
}

// Case 1: the nominal motion with a spring added (not re-optimized). The gait may stop existing.
FarrellGait with_spring_added(const FarrellGait& nominal, const FarrellSpring& spring,
                              const FarrellStudyOptions& o, double standing_factor) {
  FarrellGait g;
  g.id = "case1." + spring_key(spring);
  g.label = "nominal motion + " + spring_label(spring);
  g.spring = spring;
  g.start = "nominal";
  g.parameters = nominal.parameters;
  g.reference = nominal.reference;
  const rabbit::RabbitModel model = rabbit::RabbitModel().with_spring(spring.stiffness, spring.offset);
  rabbit::GaitOptions opt;
  opt.n_samples = o.n_samples;
  g.profile = rabbit::evaluate_parameters(model, Eigen::VectorXd(nominal.parameters.head(15)), opt);
  g.feasible = g.profile.exists() && g.profile.stable;
  if (!g.feasible) g.failure = rabbit::to_string(g.profile.status) + " " + g.profile.message;
  derive(g, standing_factor, o.objective);
  return g;
}

// The friction bound 2/3 is active at most optima (SLSQP meets it to its tolerance); the full-model
// check allows 1e-3 above it so that only real violations count.
rabbit::RabbitWalkerOptions walker_options() {
  rabbit::RabbitWalkerOptions w;
  w.friction_coefficient = 2.0 / 3.0 + 1e-3;
  return w;
}

// Full-model verification with the finite-time law of time_scaling.hpp, and the smooth PD-law
// cross-check (both monodromy methods).
void verify(FarrellGait& g, const FarrellStudyOptions& o) {
  if (!o.verify || !g.feasible) return;
  const auto t0 = std::chrono::steady_clock::now();
  auto model = std::make_shared<const rabbit::RabbitModel>(
      rabbit::RabbitModel().with_spring(g.spring.stiffness, g.spring.offset));
  FarrellVerificationOptions v = o.verification;
  v.sdot_guess = g.profile.s_dot_star;
  {
    const rabbit::RabbitWalker walker(model, g.reference, rabbit::default_time_scaling_law(),
                                      walker_options());
    g.verification = verify_farrell_gait(walker, v);
  }
  if (o.smooth_omega > 0) {
    auto pd = std::make_shared<const models::control::PdLaw>(
        models::control::PdLaw::second_order(5, o.smooth_omega, 1.0));
    const rabbit::RabbitWalker walker(model, g.reference, pd, walker_options());
    g.smooth_verification = verify_farrell_gait(walker, v);
  }
  g.seconds += seconds_since(t0);
}

}  // namespace

void FarrellStudyOptions::validate() const {
  auto fail = [](const std::string& what) { throw std::invalid_argument("farrell study: " + what); };
  if (!(speed > 0) || !std::isfinite(speed)) fail("speed: expected > 0 m/s, got " + std::to_string(speed));
  for (double v : range_speeds)
    if (!(v > 0) || !std::isfinite(v))
      fail("range_speeds: expected speeds > 0 m/s, got " + std::to_string(v));
  for (const FarrellSpring& s : springs)
    if (!(s.stiffness > 0) || !std::isfinite(s.offset))
      fail("springs: expected K > 0 and a finite q0, got K = " + std::to_string(s.stiffness));
  for (double l : foot_sizes)
    if (!(l > 0) || !(l < 1)) fail("foot_sizes: expected 0 < l_max < 1 m, got " + std::to_string(l));
  if (n_samples < 11) fail("n_samples: expected >= 11, got " + std::to_string(n_samples));
  if (nlp.max_evaluations < 1) fail("max_evaluations: expected >= 1");
  if (objective < 0 || objective > 2) fail("objective: expected 0, 1 or 2, got " + std::to_string(objective));
  if (!(smooth_omega >= 0) || !std::isfinite(smooth_omega))
    fail("smooth_omega: expected >= 0 rad/s, got " + std::to_string(smooth_omega));
  if (!(standing_calibration > 0)) fail("standing_calibration: expected > 0 J/s");
  FarrellVerificationOptions v = verification;
  v.sdot_guess = 1.0;  // set per gait from eq. (27) by the study
  v.validate();
}

const FarrellGait* FarrellStudyResult::find(const std::string& id) const {
  if (nominal.id == id) return &nominal;
  for (const auto* v : {&case1, &case2, &case3, &speeds})
    for (const FarrellGait& g : *v)
      if (g.id == id) return &g;
  return nullptr;
}

FarrellStudyResult run_farrell_study(const FarrellStudyOptions& o) {
  o.validate();
  const auto t0 = std::chrono::steady_clock::now();
  FarrellStudyResult r;
  const rabbit::RabbitModel bare;
  const rabbit::FarrellGaitOptions go = gait_options(o, o.speed);

  // The nominal gait (no spring) and the standing calibration V_m/K_t (file comment of the header).
  r.nominal = optimized("nominal", "no spring, " + format_rounded(o.speed, 3) + " m/s", bare, go, o.nlp,
                        {{rabbit::seed_parameters(bare, o.speed), "hand-built seed"}});
  const double gamma_sq = r.nominal.profile.standing_squared;
  r.standing_factor = r.nominal.feasible && gamma_sq > 0 ? o.standing_calibration / gamma_sq : 0.0;
  derive(r.nominal, r.standing_factor, o.objective);
  verify(r.nominal, o);
  if (!r.nominal.feasible) {
    r.claims = farrell_claims(r, o);
    r.seconds = seconds_since(t0);
    return r;
  }
  const Eigen::VectorXd warm = r.nominal.parameters;

  // No-spring optima at other speeds (the q_a ranges of Sec. VI).
  for (double v : o.range_speeds) {
    FarrellGait g =
        v == o.speed
            ? r.nominal
            : optimized("", "", bare, gait_options(o, v), o.nlp,
                        {{warm, "warm from nominal"}, {rabbit::seed_parameters(bare, v), "hand-built seed"}});
    g.id = "speed.v" + farrell_token(v, 2);
    g.label = "no spring, " + format_rounded(v, 3) + " m/s";
    derive(g, r.standing_factor, o.objective);
    if (v != o.speed) verify(g, o);
    r.speeds.push_back(std::move(g));
  }

  // Case 1: the nominal motion with springs added.
  std::vector<FarrellSpring> grid = o.springs;
  if (o.case1_grid)
    for (double k : {25.0, 50.0, 75.0})
      for (double q0 : {3.2, 3.3, 3.4})
        if (std::none_of(grid.begin(), grid.end(),
                         [&](const FarrellSpring& s) { return s.stiffness == k && s.offset == q0; }))
          grid.push_back({k, q0});
  for (const FarrellSpring& s : grid) {
    FarrellGait g = with_spring_added(r.nominal, s, o, r.standing_factor);
    verify(g, o);
    r.case1.push_back(std::move(g));
  }

  // Case 2: the motion re-optimized for each spring, from the nominal optimum.
  for (const FarrellSpring& s : o.springs) {
    const rabbit::RabbitModel m = bare.with_spring(s.stiffness, s.offset);
    std::vector<Start> starts{{warm, "warm from nominal"},
                              {rabbit::seed_parameters(bare, o.speed), "hand-built seed"}};
    for (const FarrellGait& prev : r.case2)
      if (prev.feasible) starts.push_back({prev.parameters, "warm from " + prev.label});
    FarrellGait g =
        optimized("case2." + spring_key(s), spring_label(s) + ", motion re-optimized", m, go, o.nlp, starts);
    derive(g, r.standing_factor, o.objective);
    verify(g, o);
    r.case2.push_back(std::move(g));
  }

  // Case 3: spring and motion together, foot sizes ascending, each from the previous optimum.
  Eigen::VectorXd start = warm;
  std::string start_label = "nominal, K = 0";
  for (double l : o.foot_sizes) {
    rabbit::FarrellGaitOptions g3 = go;
    g3.free_spring = true;
    g3.foot_size = l;
    std::vector<Start> starts{{start, start_label}};
    for (double k : {5.0, 20.0})
      for (double q0 : {3.6, 4.2, 4.8}) {
        Eigen::VectorXd p(rabbit::kMaxGaitParameters);
        p << warm.head(15), k, q0;
        starts.push_back({p, "nominal with K = " + format_rounded(k, 3) + ", q0 = " + format_rounded(q0, 3)});
      }
    FarrellGait g = optimized("case3.l" + farrell_token(l * 100, 0),
                              "l_max = " + format_rounded(l * 100, 3) + " cm", bare, g3, o.nlp, starts);
    derive(g, r.standing_factor, o.objective);
    verify(g, o);
    if (g.feasible) {
      start = g.parameters;
      start_label = "warm from " + g.label;
    }
    r.case3.push_back(std::move(g));
  }

  // The ζ map (eq. (25)) of the K = 50, q0 = 3.3 gait of Case 2 (or the nominal one).
  const FarrellGait* zg = r.find("case2.k50_q3p3");
  if (!zg || !zg->feasible) zg = &r.nominal;
  if (o.verify && zg->feasible) {
    auto model = std::make_shared<const rabbit::RabbitModel>(
        rabbit::RabbitModel().with_spring(zg->spring.stiffness, zg->spring.offset));
    const rabbit::RabbitWalker walker(model, zg->reference, rabbit::default_time_scaling_law());
    const double zs = zg->zeta_star;
    for (int i = 0; i <= 10; ++i) r.zeta0.push_back(zs * (0.5 + 0.1 * i));
    for (const ZetaReturn& z : zeta_returns(walker, r.zeta0, o.verification.solver)) {
      r.zeta_closed.push_back(zg->delta_sq * (z.zeta0 - zg->profile.potential_end));
      r.zeta_full.push_back(z.zeta1 ? *z.zeta1 : std::nan(""));
    }
  }
  r.claims = farrell_claims(r, o);
  r.solver_uses.push_back({"full-model verification, ζ map", o.verification.solver.rtol,
                           o.verification.solver.atol, o.verification.solver.backend, false});
  r.seconds = seconds_since(t0);
  return r;
}

}  // namespace stride::studies
