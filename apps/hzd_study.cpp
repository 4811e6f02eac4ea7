// The "HZD cross-check" study of `stride report` (issue: planar multibody and HZD machinery):
// for a walker's test gait, the hybrid zero dynamics in closed form (Bauer2016 eqs. (53)-(65))
// against the full 10-state closed loop simulated by Stride (Poincaré map at the impact, both
// monodromy methods, the basin along L1 by simulation), plus the contact checks along the runs.
//
// Claims (tolerances fixed here, before any comparison; "paper" is the closed form):
//   hzd.<robot>.delta0_sq  δ0² (eq. (61)) vs the full model's dominant Floquet multiplier, 1e-6
//   hzd.<robot>.l1_star    L1* (eq. (60), adaptive quadrature) vs L1 of the full fixed point, 1e-8
//   hzd.<robot>.basin_rel  s_B (eqs. (62)-(65)) vs the full-model extent along L1⁻ on the manifold,
//                          tolerance two grid steps relative to |L1*| (one per end)
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "error.hpp"
#include "json.hpp"
#include "python_script.hpp"
#include "stride/analysis/periodic_orbit.hpp"
#include "stride/analysis/poincare.hpp"
#include "stride/hybrid/simulator.hpp"
#include "stride/models/hzd/walker_model.hpp"
#include "study.hpp"

namespace stride::cli {

namespace {

namespace control = models::control;
namespace multibody = models::multibody;
using models::hzd::FiveLinkWalker;

constexpr double kDelta0Tolerance = 1e-6;
constexpr double kL1Tolerance = 1e-8;

double option(const models::ParameterSet& o, const char* key) { return o.at(key); }

std::string robot_of(std::string_view model) { return std::string(model.substr(model.find('.') + 1)); }

analysis::PoincareOptions map_options(double rtol) {
  analysis::PoincareOptions o;
  o.simulator.rtol = rtol;
  o.simulator.atol = rtol * 0.1;
  o.max_time = 3.0;
  o.failure_guards = {"hip_low", "scuff", "stance_unilateral", "stance_friction", "reverse"};
  return o;
}

// One sample of the basin line: L1⁻ on the manifold at θ⁻ and what the full model made of it.
struct BasinSample {
  double l1 = 0.0;
  std::string outcome;  // "converged", "fell: <guard>", "not converged", "error"
  int steps = 0;
};

// Iterates the full model's Poincaré map from the manifold state with L1⁻ = l1.
BasinSample classify(const FiveLinkWalker& walker, analysis::PoincareMap& map, double l1, double l1_star,
                     int max_steps, double tolerance) {
  BasinSample s;
  s.l1 = l1;
  Eigen::VectorXd x = walker.surface_state(walker.gait().theta_minus, l1);
  for (s.steps = 1; s.steps <= max_steps; ++s.steps) {
    const analysis::PoincareReturn r = map.evaluate(x);
    if (!r.ok()) {
      const auto q = r.message.find('\'');
      const auto e = q == std::string::npos ? q : r.message.find('\'', q + 1);
      s.outcome = r.failure == analysis::ReturnFailure::kFell && e != std::string::npos
                      ? "fell: " + r.message.substr(q + 1, e - q - 1)
                      : "failed: " + one_line(r.message);
      return s;
    }
    x = r.state;
    if (std::abs(walker.angular_momentum(x) - l1_star) <= tolerance * std::abs(l1_star)) {
      s.outcome = "converged";
      return s;
    }
  }
  s.steps = max_steps;
  s.outcome = "not converged";
  return s;
}

std::vector<BasinSample> basin_line(const FiveLinkWalker& walker, double l1_star,
                                    const models::ParameterSet& o) {
  const int points = static_cast<int>(option(o, "basin_points"));
  const double lo = option(o, "basin_lower") * l1_star, hi = option(o, "basin_upper") * l1_star;
  std::vector<BasinSample> samples(static_cast<std::size_t>(points));
  const int steps = static_cast<int>(option(o, "basin_steps"));
  const double tol = option(o, "basin_tolerance");
  const double rtol = option(o, "basin_rtol");
  auto work = [&](int first, int stride) {
    analysis::PoincareMap map(walker.system(), analysis::Section::event("stance", models::hzd::kImpactGuard),
                              map_options(rtol));
    for (int i = first; i < points; i += stride) {
      const double l1 = lo + (hi - lo) * i / (points - 1);
      samples[static_cast<std::size_t>(i)] = classify(walker, map, l1, l1_star, steps, tol);
    }
  };
  const int threads = std::max(1, std::min(2, static_cast<int>(std::thread::hardware_concurrency())));
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work, t, threads);
  work(0, threads);
  for (auto& t : pool) t.join();
  return samples;
}

// Contact and posture violations along a simulated run (Bauer2016 eqs. (21)-(24)), sampled every
// dt between events plus every impact.
std::vector<multibody::ContactViolation> run_violations(const FiveLinkWalker& walker,
                                                        const hybrid::SimulationResult& result, double dt) {
  const auto& biped = walker.biped();
  multibody::PlanarTreeWorkspace ws = biped.stance().make_workspace();
  multibody::PlanarTreeWorkspace wa = biped.augmented().make_workspace();
  control::IoWorkspace io = walker.controller().make_workspace();
  multibody::ImpactWorkspace iw = biped.make_impact_workspace();
  multibody::ImpactResult ir = multibody::FiveLinkBiped::make_impact_result();
  multibody::ContactLimits limits = walker.options().limits;
  limits.ground_tolerance = 1e-6;
  std::vector<multibody::ContactViolation> out;
  Eigen::VectorXd u(4), qdd(5);
  const auto& traj = result.trajectory;
  for (double t = traj.t_begin(); t <= traj.t_end(); t += dt) {
    const Eigen::VectorXd x = traj.sample(t);
    walker.controller().evaluate(x.head(5), x.tail(5), io, u, qdd);
    biped.check_stance(t, x.head(5), x.tail(5), qdd, limits, wa, out);
  }
  for (const auto& e : traj.events) {
    biped.impact(e.state_before.head(5), e.state_before.tail(5), iw, ir);
    biped.check_impact(e.time, e.state_before.head(5), ir, limits, ws, out);
  }
  return out;
}

std::string violations_text(const std::vector<multibody::ContactViolation>& v) {
  if (v.empty()) return "none";
  std::map<std::string, std::pair<int, double>> first;  // name → (count, first time)
  for (const auto& x : v) {
    auto [it, inserted] = first.try_emplace(x.name, 0, x.time);
    ++it->second.first;
  }
  std::string text;
  for (const auto& [name, cf] : first)
    text += (text.empty() ? "" : ", ") + name + " (" + std::to_string(cf.first) +
            " samples, first at t = " + format_rounded(cf.second, 4) + " s)";
  return text;
}

std::string complex_list(const Eigen::VectorXcd& v, int first) {
  std::string out;
  for (Eigen::Index i = first; i < v.size(); ++i) {
    out += (out.empty() ? "" : ", ") + format_rounded(v(i).real(), 4);
    if (std::abs(v(i).imag()) > 0.0)
      out += (v(i).imag() > 0 ? "+" : "−") + format_rounded(std::abs(v(i).imag()), 4) + "i";
  }
  return out;
}

StudyOutput run_hzd_study(const StudyContext& ctx, const models::ParameterSet& options) {
  const auto start = std::chrono::steady_clock::now();
  const Scenario& sc = ctx.run.scenario;
  const std::string robot = robot_of(sc.model);
  const models::hzd::WalkerModel wm = models::hzd::make_walker_model(robot, sc.parameters);
  const FiveLinkWalker& walker = *wm.walker;
  StudyOutput out;

  // Closed form: Bauer2016 Table 2's trapezoidal rule on 401 points, and the adaptive rule.
  const models::hzd::HzdSummary trap = models::hzd::summarize_hzd(walker);
  control::PotentialOptions adaptive;
  adaptive.rule = control::QuadratureRule::kAdaptive;
  const models::hzd::HzdSummary cf = models::hzd::summarize_hzd(walker, adaptive);
  if (!cf.closed_form.feasible) throw RuntimeFailure("the closed form has no stable orbit for this gait");
  const double l1_star = *cf.closed_form.l1_star;

  // Full model: fixed point and monodromy by both methods.
  const double orbit_rtol = option(options, "orbit_rtol");
  analysis::PoincareMap map(walker.system(), analysis::Section::event("stance", models::hzd::kImpactGuard),
                            map_options(orbit_rtol));
  analysis::OrbitOptions oo;
  oo.both_methods = true;
  oo.tolerance = 1e-10;
  const analysis::PeriodicOrbit orbit =
      analysis::find_periodic_orbit(map, walker.surface_state(walker.gait().theta_minus, 1.05 * l1_star), oo);
  std::optional<double> full_l1, full_mult, fd_mult;
  Eigen::VectorXcd fd_eigs;
  if (orbit.converged) {
    full_l1 = walker.angular_momentum(orbit.state);
    full_mult = orbit.floquet.multipliers(0).real();
    Eigen::EigenSolver<Eigen::MatrixXd> es(orbit.monodromy_other);
    fd_eigs = es.eigenvalues();
    std::sort(fd_eigs.data(), fd_eigs.data() + fd_eigs.size(),
              [](const auto& a, const auto& b) { return std::abs(a) > std::abs(b); });
    fd_mult = fd_eigs(0).real();
  }

  // Transverse multipliers against the PD gains: the same gait (so the same HZD orbit) under
  // ω = 10, 20, 40 rad/s; the orbit is started on the closed-form fixed point.
  struct GainRow {
    double omega = 0;
    std::optional<double> dominant;
    double transverse = 0;
  };
  std::vector<GainRow> gain_rows;
  for (double omega : {10.0, 20.0, 40.0}) {
    models::hzd::WalkerOptions wo = walker.options();
    wo.gains = control::PdGains::second_order(4, omega, option(sc.parameters, "zeta"));
    const FiveLinkWalker w(walker.biped_shared(), walker.gait(), wo);
    analysis::PoincareMap gmap(w.system(), analysis::Section::event("stance", models::hzd::kImpactGuard),
                               map_options(orbit_rtol));
    analysis::OrbitOptions go;
    go.tolerance = 1e-10;
    const auto o = analysis::find_periodic_orbit(gmap, w.surface_state(w.gait().theta_minus, l1_star), go);
    GainRow row;
    row.omega = omega;
    if (o.converged) {
      row.dominant = o.floquet.multipliers(0).real();
      row.transverse = std::abs(o.floquet.multipliers(1));
    }
    gain_rows.push_back(row);
  }

  // Contact checks: one period from the fixed point, and the scenario's own run.
  std::string orbit_violations = "not computed (no orbit)";
  if (orbit.converged) {
    hybrid::SimulatorOptions so;
    so.rtol = orbit_rtol;
    so.atol = orbit_rtol * 0.1;
    hybrid::Simulator sim(walker.system(), so);
    const auto& impact = walker.system()->mode(0).guards.front();
    const auto one = sim.run("stance", 0.0, impact.reset(0.0, orbit.state), 0.999 * orbit.period);
    orbit_violations = violations_text(run_violations(walker, one, orbit.period / 400));
  }
  const std::string run_violation_text =
      ctx.run.completed ? violations_text(run_violations(walker, ctx.run.result, sc.sample_dt)) : "not run";

  // Basin along L1⁻ on the manifold by full-model simulation.
  const std::vector<BasinSample> basin = basin_line(walker, l1_star, options);
  std::optional<double> full_lo, full_hi;
  {
    // The contiguous converged run around the grid point nearest L1*.
    std::size_t centre = 0;
    for (std::size_t i = 0; i < basin.size(); ++i)
      if (std::abs(basin[i].l1 - l1_star) < std::abs(basin[centre].l1 - l1_star)) centre = i;
    if (basin[centre].outcome == "converged") {
      std::size_t a = centre, b = centre;
      while (a > 0 && basin[a - 1].outcome == "converged") --a;
      while (b + 1 < basin.size() && basin[b + 1].outcome == "converged") ++b;
      full_lo = std::min(basin[a].l1, basin[b].l1);
      full_hi = std::max(basin[a].l1, basin[b].l1);
    }
  }
  const double grid_step = std::abs(basin[1].l1 - basin[0].l1);
  const double basin_tolerance =
      2.0 * grid_step / std::abs(l1_star) / std::max(1e-300, cf.basin_rel.value_or(1.0));
  std::optional<double> full_sb;
  if (full_lo && full_hi) full_sb = (*full_hi - *full_lo) / std::abs(l1_star);

  // Figure data and figure.
  const std::string base = sc.name + "_hzd";
  {
    std::ofstream f(ctx.out_dir / (base + ".json"));
    JsonWriter j(f);
    j.begin_object();
    j.field("robot", robot);
    const control::ZeroDynamicsPotential v0 = walker.potential();
    j.field("theta", hybrid::Vector(v0.theta));
    j.field("v0", hybrid::Vector(v0.v0));
    hybrid::Vector l1_path(v0.theta.size());
    for (Eigen::Index i = 0; i < v0.theta.size(); ++i)
      l1_path(i) = walker.l1_along_step(l1_star, v0.v0(i)).value_or(std::nan(""));
    j.field("l1_at_star", l1_path);
    j.field("l1_star", l1_star);
    j.field("l1_max", cf.closed_form.l1_max);
    j.field("l1_min", cf.l1_min);
    j.key("basin").begin_array();
    for (const auto& s : basin) {
      j.begin_object().field("l1", s.l1).field("outcome", s.outcome).field("steps", s.steps).end_object();
    }
    j.end_array();
    j.end_object();
    f << "\n";
  }
  const std::string figure = base + ".png";
  const std::string figure_note = render_study_figure(ctx, "plot_hzd.py", base);

  // Claims.
  const std::string gains =
      "PD gains K_P = " + format_rounded(option(sc.parameters, "omega") * option(sc.parameters, "omega"), 4) +
      " I, K_D = " + format_rounded(2 * option(sc.parameters, "zeta") * option(sc.parameters, "omega"), 4) +
      " I";
  const std::string transverse = orbit.converged ? complex_list(orbit.floquet.multipliers, 1) : "";
  out.claims.push_back(make_claim(
      "hzd." + robot + ".delta0_sq", sc.name,
      "Floquet multiplier of the HZD orbit: δ0² (Bauer2016 eq. (61)) vs the full model's dominant multiplier",
      cf.closed_form.multiplier, full_mult, "", kDelta0Tolerance,
      "variational monodromy with saltation; finite differences give " +
          (fd_mult ? format_rounded(*fd_mult, 10) : std::string("n/a")) +
          "; transverse multipliers: " + transverse + " (" + gains + ")"));
  out.claims.push_back(make_claim(
      "hzd." + robot + ".l1_star", sc.name,
      "fixed point L1* (Bauer2016 eq. (60), adaptive quadrature) vs L1 at the full model's fixed point",
      l1_star, full_l1, "kg m^2/s", kL1Tolerance,
      "trapezoidal n_θ = 401 (Bauer2016 Table 2) gives " + format_rounded(*trap.closed_form.l1_star, 10) +
          " (relative " + format_rounded((*trap.closed_form.l1_star - l1_star) / std::abs(l1_star), 3) +
          ")"));
  out.claims.push_back(make_claim(
      "hzd." + robot + ".basin_rel", sc.name,
      "relative basin size s_B (Bauer2016 eqs. (62)-(65)) vs the full-model extent along L1⁻ on the manifold",
      cf.basin_rel, full_sb, "", basin_tolerance,
      "grid of " + std::to_string(basin.size()) + " L1⁻ values, step " + format_rounded(grid_step, 4) +
          " kg m^2/s; tolerance = two grid steps relative to |L1*| s_B"));

  // Section.
  std::ostringstream md;
  md << "#### HZD cross-check: " << robot << " test gait\n\n";
  md << "Gait: degree-" << wm.design.spec.degree << " impact-invariant Bézier (`models/hzd/test_gait.hpp`), "
     << "β = " << format_rounded(wm.design.spec.half_step_angle, 4)
     << " rad, κ = " << format_rounded(wm.design.spec.knee_flexion, 4) << " rad, swing-knee bump "
     << format_rounded(wm.design.spec.swing_knee_bump, 4) << " rad, trunk lean solved to "
     << format_rounded(wm.design.spec.trunk_lean, 8) << " rad for "
     << format_rounded(wm.robot.target_speed, 4) << " m/s (" << wm.design.iterations << " secant steps). "
     << gains << ". θ⁺ = " << format_rounded(walker.gait().theta_plus, 8)
     << " rad, θ⁻ = " << format_rounded(walker.gait().theta_minus, 8) << " rad, step length "
     << format_rounded(cf.step_length, 6) << " m, step time " << format_rounded(cf.step_time, 6) << " s.\n\n";
  md << "| quantity | closed form, trapezoidal n_θ = 401 | closed form, adaptive | full model (Stride) "
        "|\n|---|---|---|---|\n";
  auto opt = [](std::optional<double> v, int d) { return v ? format_rounded(*v, d) : std::string("—"); };
  md << "| δ0 (eq. 58) | " << format_rounded(trap.closed_form.delta0, 10) << " | "
     << format_rounded(cf.closed_form.delta0, 10) << " | — |\n";
  md << "| Floquet multiplier δ0² (eq. 61) | " << format_rounded(trap.closed_form.multiplier, 10) << " | "
     << format_rounded(cf.closed_form.multiplier, 10) << " | " << opt(full_mult, 10) << " (variational), "
     << opt(fd_mult, 10) << " (finite differences) |\n";
  md << "| V0(θ⁻) [(kg m²/s)²] (eq. 56) | " << format_rounded(trap.closed_form.v0_minus, 10) << " | "
     << format_rounded(cf.closed_form.v0_minus, 10) << " | — |\n";
  md << "| L1* [kg m²/s] (eq. 60) | " << opt(trap.closed_form.l1_star, 10) << " | "
     << format_rounded(l1_star, 12) << " | " << opt(full_l1, 12) << " |\n";
  md << "| L1^max (eq. 63) | " << format_rounded(trap.closed_form.l1_max, 8) << " | "
     << format_rounded(cf.closed_form.l1_max, 8) << " | " << opt(full_hi, 6)
     << " (last converged grid point) |\n";
  md << "| L1^min (eqs. 64-65) | " << opt(trap.l1_min, 8) << " | " << opt(cf.l1_min, 8) << " | "
     << opt(full_lo, 6) << " (first converged grid point) |\n";
  md << "| s_B (eq. 62) | " << opt(trap.basin_rel, 6) << " | " << opt(cf.basin_rel, 6) << " | "
     << opt(full_sb, 6) << " |\n";
  md << "| speed [m/s] | " << format_rounded(trap.speed, 8) << " | " << format_rounded(cf.speed, 8) << " | "
     << (orbit.converged ? format_rounded(cf.step_length / orbit.period, 8) : std::string("—")) << " |\n\n";
  md << "- full-model orbit: " << (orbit.converged ? "converged" : "not converged") << " — " << orbit.reason
     << "; period " << format_rounded(orbit.period, 10) << " s; " << orbit.map_evaluations
     << " map evaluations\n";
  md << "- transverse multipliers (variational): " << transverse << "\n";
  md << "- against the PD gains (same gait, K_P = ω² I, K_D = 2ζω I, ζ = "
     << format_rounded(option(sc.parameters, "zeta"), 3) << "): ";
  for (const GainRow& g : gain_rows)
    md << "ω = " << format_rounded(g.omega, 3) << " rad/s: dominant " << opt(g.dominant, 10)
       << ", largest transverse |λ| " << format_rounded(g.transverse, 4) << "; ";
  md << "the dominant multiplier is δ0² whatever the gains (the zero dynamics do not depend on them), the "
        "transverse "
        "ones shrink as the gains grow\n";
  if (fd_eigs.size() > 1)
    md << "- transverse multipliers (finite differences): " << complex_list(fd_eigs, 1) << "\n";
  md << "- contact and posture checks (Bauer2016 eqs. (21)-(24)) along one period of the orbit: "
     << orbit_violations << "\n";
  md << "- the same along this scenario's run: " << run_violation_text << "\n";
  std::map<std::string, int> outcomes;
  for (const auto& s : basin) ++outcomes[s.outcome];
  md << "- basin line outcomes:";
  for (const auto& [name, n] : outcomes) md << " " << name << " × " << n << ";";
  md << " data `" << base << ".json`\n\n";
  if (figure_note.empty())
    md << "![HZD of the " << robot << " test gait: V0 and L1 along the step, basin along L1⁻](" << figure
       << ")\n\n";
  else
    md << "Figure skipped: " << figure_note << "\n\n";
  out.markdown = md.str();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  out.summary = "δ0² " + format_rounded(cf.closed_form.multiplier, 8) + " vs " + opt(full_mult, 8) +
                ", s_B " + opt(cf.basin_rel, 4) + " vs " + opt(full_sb, 4) + ", " +
                format_rounded(seconds, 3) + " s";
  return out;
}

}  // namespace

StudyInfo hzd_study_info() {
  StudyInfo info;
  info.name = "hzd";
  info.description = "HZD cross-check: closed-form hybrid zero dynamics against the full closed loop";
  info.models = "hzd.bauer, hzd.rabbit";
  info.accepts = [](std::string_view model) { return model == "hzd.bauer" || model == "hzd.rabbit"; };
  info.defaults = {{"basin_points", 81}, {"basin_lower", 1.5},      {"basin_upper", 0.45},
                   {"basin_steps", 60},  {"basin_tolerance", 1e-4}, {"basin_rtol", 1e-8},
                   {"orbit_rtol", 1e-11}};
  info.validate = [](const models::ParameterSet& o) {
    const double points = o.at("basin_points"), steps = o.at("basin_steps");
    if (points != std::round(points) || points < 3 || points > 100001)
      throw std::invalid_argument("basin_points must be an integer in [3, 100001]");
    if (steps != std::round(steps) || steps < 1 || steps > 100000)
      throw std::invalid_argument("basin_steps must be an integer in [1, 100000]");
    if (!(o.at("basin_lower") > o.at("basin_upper") && o.at("basin_upper") > 0.0))
      throw std::invalid_argument("basin_lower > basin_upper > 0 required (factors of L1* < 0)");
    for (const char* k : {"basin_tolerance", "basin_rtol", "orbit_rtol"})
      if (!(o.at(k) > 0.0 && o.at(k) < 1.0))
        throw std::invalid_argument(std::string(k) + " must lie in (0, 1)");
  };
  info.run = run_hzd_study;
  return info;
}

}  // namespace stride::cli
