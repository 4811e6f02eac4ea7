// Full-model verification of one HZD gait (see hzd_verification.hpp).
#include "stride/studies/hzd_verification.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "stride/analysis/parallel.hpp"
#include "stride/studies/text.hpp"

namespace stride::studies {
namespace {

namespace control = models::control;
namespace multibody = models::multibody;
using models::hzd::FiveLinkWalker;

[[noreturn]] void fail(const std::string& what, const std::string& expected, double got) {
  throw std::invalid_argument("hzd verification: " + what + ": expected " + expected + ", got " +
                              format_rounded(got, 6));
}

// The classifier of every basin sample (hzd_verification.hpp): iterates the full model's
// Poincaré map from x (a state on the impact section whose L1 is l1_start) at most max_steps
// times. Converged when |L1 − L1*| ≤ tolerance·|L1*| after a return, or (contraction > 0) once
// it has shrunk to contraction·|l1_start − L1*| after ≥ 2 returns; fell at a failure guard;
// failed when the integration failed; otherwise not converged.
HzdBasinSample classify_from(analysis::PoincareMap& map, const FiveLinkWalker& walker, Eigen::VectorXd x,
                             double l1_start, double l1_star, int max_steps, double tolerance,
                             double contraction) {
  HzdBasinSample s;
  s.l1 = l1_start;
  for (s.steps = 1; s.steps <= max_steps; ++s.steps) {
    const analysis::PoincareReturn r = map.evaluate(x);
    if (!r.ok()) {
      if (r.failure == analysis::ReturnFailure::kFell && !r.guard_name.empty()) {
        s.outcome = HzdBasinOutcome::kFell;
        s.detail = r.guard_name;
      } else {
        s.outcome = HzdBasinOutcome::kFailed;
        s.detail = one_line(r.message);
      }
      return s;
    }
    x = r.state;
    const double deviation = std::abs(walker.angular_momentum(x) - l1_star);
    if (deviation <= tolerance * std::abs(l1_star)) {
      s.outcome = HzdBasinOutcome::kConverged;
      return s;
    }
    if (contraction > 0.0 && s.steps >= 2 && deviation <= contraction * std::abs(l1_start - l1_star)) {
      s.outcome = HzdBasinOutcome::kConverged;
      s.detail = "contracted";
      return s;
    }
  }
  s.steps = max_steps;
  s.outcome = HzdBasinOutcome::kNotConverged;
  return s;
}

// Full model: the fixed point from the closed form's, its monodromy by both methods.
void find_orbit(const FiveLinkWalker& walker, const HzdVerificationOptions& o, SolverLog& solvers,
                HzdVerification& r) {
  const hybrid::SimulatorOptions orbit_solver = solvers.options("orbit", o.orbit_tolerances);
  analysis::PoincareMap map(walker.system(), hzd_impact_section(),
                            hzd_map_options(orbit_solver, o.max_return_time));
  analysis::OrbitOptions oo;
  oo.both_methods = true;
  oo.tolerance = o.orbit_newton_tolerance;
  r.orbit = analysis::find_periodic_orbit(
      map, walker.surface_state(walker.gait().theta_minus, o.orbit_guess * *r.l1_star), oo);
  if (!r.orbit.converged) return;
  r.full_l1 = walker.angular_momentum(r.orbit.state);
  if (r.orbit.floquet.multipliers.size() > 0) r.full_multiplier = r.orbit.floquet.multipliers(0).real();
  // The second monodromy may be missing (its run fell or failed): then there is no fd multiplier.
  if (r.orbit.monodromy_other.rows() == 0 || !r.orbit.monodromy_other.allFinite()) return;
  Eigen::EigenSolver<Eigen::MatrixXd> es(r.orbit.monodromy_other);
  r.fd_eigenvalues = es.eigenvalues();
  std::sort(r.fd_eigenvalues.data(), r.fd_eigenvalues.data() + r.fd_eigenvalues.size(),
            [](const auto& a, const auto& b) { return std::abs(a) > std::abs(b); });
  r.fd_multiplier = r.fd_eigenvalues(0).real();
}

// One period from the fixed point (just after its impact, to just before the next) and the
// impact at the fixed point itself.
void check_orbit_contacts(const FiveLinkWalker& walker, const HzdVerificationOptions& o, SolverLog& solvers,
                          HzdVerification& r) {
  hybrid::SimulatorOptions so = solvers.options("contact check along the orbit", o.orbit_tolerances);
  so.record_dense_output = true;
  hybrid::Simulator sim(walker.system(), so);
  const auto& impact = walker.system()->mode(0).guards.front();
  const auto one =
      sim.run(models::hzd::kStanceMode, 0.0, impact.reset(0.0, r.orbit.state), 0.999 * r.orbit.period);
  r.orbit_violations = hzd_contact_violations(walker, one, r.orbit.period / 400);
  const auto& biped = walker.biped();
  multibody::ImpactWorkspace iw = biped.make_impact_workspace();
  multibody::ImpactResult ir = multibody::FiveLinkBiped::make_impact_result();
  multibody::PlanarTreeWorkspace ws = biped.stance().make_workspace();
  multibody::ContactLimits limits = walker.options().limits;
  limits.ground_tolerance = 1e-6;
  biped.impact(r.orbit.state.head(5), r.orbit.state.tail(5), iw, ir);
  biped.check_impact(r.orbit.period, r.orbit.state.head(5), ir, limits, ws, *r.orbit_violations);
}

// One side of the basin (file comment of the header): scan samples outwards from L1*, the
// bracket found in them, and its bisection.
struct BasinSide {
  const char* name;                      // "lower" / "upper"
  double end;                            // the search interval's end on this side
  std::vector<HzdBasinSample> scan;      // k = 1..S, outwards
  std::vector<HzdBasinSample> bisected;  // bisection samples, in the order taken
  std::optional<std::array<double, 2>> bracket;
  HzdBasinSample outside;  // the bracket's non-converged sample
  std::optional<double> edge;
  std::string note;
};

bool converged(const HzdBasinSample& s) { return s.outcome == HzdBasinOutcome::kConverged; }

// Finds the bracket in the scan (or the end of the interval) and notes a non-interval scan.
void bracket_from_scan(BasinSide& side, double l1_star) {
  std::size_t first = side.scan.size();
  for (std::size_t k = 0; k < side.scan.size(); ++k)
    if (!converged(side.scan[k])) {
      first = k;
      break;
    }
  if (first == side.scan.size()) {
    side.edge = side.end;
    side.note = std::string(side.name) +
                " edge at or beyond the search interval's end (L1⁻ = " + format_rounded(side.end, 6) +
                ": every scan sample converged)";
    return;
  }
  const double inner = first == 0 ? l1_star : side.scan[first - 1].l1;
  side.bracket = std::array<double, 2>{inner, side.scan[first].l1};
  side.outside = side.scan[first];
  for (std::size_t k = first + 1; k < side.scan.size(); ++k)
    if (converged(side.scan[k])) {
      side.note = std::string(side.name) + " side not an interval at the scan resolution: L1⁻ = " +
                  format_rounded(side.scan[k].l1, 6) + " converges beyond the edge; the inner edge is kept";
      break;
    }
}

void bisect(BasinSide& side, const FiveLinkWalker& walker, analysis::PoincareMap& map, double l1_star,
            const HzdVerificationOptions& o) {
  if (!side.bracket) return;
  auto& [in, out] = *side.bracket;
  while (std::abs(out - in) > o.edge_tolerance * std::abs(l1_star)) {
    const double mid = 0.5 * (in + out);
    side.bisected.push_back(classify_hzd_sample(walker, map, mid, l1_star, o.basin_steps, o.basin_tolerance,
                                                o.basin_contraction));
    if (converged(side.bisected.back())) {
      in = mid;
    } else {
      out = mid;
      side.outside = side.bisected.back();
    }
  }
  side.edge = 0.5 * (in + out);
  if (side.outside.outcome == HzdBasinOutcome::kNotConverged)
    side.note += std::string(side.note.empty() ? "" : "; ") + side.name + " edge set by basin_steps (" +
                 std::to_string(o.basin_steps) +
                 " returns neither converged nor fell just outside it): raise basin_steps";
}

void find_basin_edges(const FiveLinkWalker& walker, const HzdVerificationOptions& o, SolverLog& solvers,
                      HzdVerification& r) {
  const double l1s = *r.l1_star;
  const int per_side = o.basin_scan_points;
  BasinSide lower{"lower", o.basin_lower * l1s, {}, {}, {}, {}, {}, {}};
  BasinSide upper{"upper", o.basin_upper * l1s, {}, {}, {}, {}, {}, {}};
  // The scan: index 0 is L1* itself, then k = 1..S on the lower side, then on the upper side.
  const long count = 1 + 2L * per_side;
  auto scan_l1 = [&](long i) {
    if (i == 0) return l1s;
    const BasinSide& side = i <= per_side ? lower : upper;
    const long k = i <= per_side ? i : i - per_side;
    return l1s + (side.end - l1s) * static_cast<double>(k) / per_side;
  };
  const hybrid::SimulatorOptions simulator = solvers.options("basin edges", o.basin_tolerances);
  const int workers = static_cast<int>(std::min<long>(analysis::resolve_threads(o.threads), count));
  std::vector<std::unique_ptr<analysis::PoincareMap>> maps;
  for (int w = 0; w < std::max(workers, 2); ++w)
    maps.push_back(std::make_unique<analysis::PoincareMap>(walker.system(), hzd_impact_section(),
                                                           hzd_map_options(simulator, o.max_return_time)));
  std::vector<HzdBasinSample> scan(static_cast<std::size_t>(count));
  analysis::parallel_for(count, workers, [&](long i, int worker) {
    scan[static_cast<std::size_t>(i)] =
        classify_hzd_sample(walker, *maps[static_cast<std::size_t>(worker)], scan_l1(i), l1s, o.basin_steps,
                            o.basin_tolerance, o.basin_contraction);
  });
  r.basin_samples = scan;
  if (!converged(scan[0])) {
    r.basin_note = "the sample at L1* itself did not converge (" + scan[0].label() + "): no basin";
    r.basin_evaluations = static_cast<int>(count);
    std::sort(r.basin_samples.begin(), r.basin_samples.end(),
              [](const auto& a, const auto& b) { return a.l1 < b.l1; });
    return;
  }
  lower.scan.assign(scan.begin() + 1, scan.begin() + 1 + per_side);
  upper.scan.assign(scan.begin() + 1 + per_side, scan.end());
  bracket_from_scan(lower, l1s);
  bracket_from_scan(upper, l1s);
  // The two bisections are sequential each, independent of each other: one worker and one map
  // per side.
  BasinSide* sides[2] = {&lower, &upper};
  analysis::parallel_for(2, std::min(workers, 2), [&](long i, int /*worker*/) {
    bisect(*sides[i], walker, *maps[static_cast<std::size_t>(i)], l1s, o);
  });
  for (const BasinSide* side : sides) {
    r.basin_samples.insert(r.basin_samples.end(), side->bisected.begin(), side->bisected.end());
    if (!side->note.empty()) r.basin_note += (r.basin_note.empty() ? "" : "; ") + side->note;
  }
  std::sort(r.basin_samples.begin(), r.basin_samples.end(),
            [](const auto& a, const auto& b) { return a.l1 < b.l1; });
  r.basin_evaluations = static_cast<int>(r.basin_samples.size());
  r.lo_bracket = lower.bracket;
  r.hi_bracket = upper.bracket;
  if (lower.bracket) r.lo_cause = lower.outside.label();
  if (upper.bracket) r.hi_cause = upper.outside.label();
  r.basin_lo = lower.edge;
  r.basin_hi = upper.edge;
  r.basin_rel = (*r.basin_hi - *r.basin_lo) / std::abs(l1s);
}

}  // namespace

std::string HzdBasinSample::label() const {
  switch (outcome) {
    case HzdBasinOutcome::kConverged:
      return "converged";
    case HzdBasinOutcome::kFell:
      return "fell: " + detail;
    case HzdBasinOutcome::kFailed:
      return "failed: " + detail;
    case HzdBasinOutcome::kNotConverged:
      return "not converged";
  }
  return "?";
}

void HzdVerificationOptions::validate() const {
  solver.validate();
  orbit_tolerances.validate("hzd verification: orbit tolerances");
  basin_tolerances.validate("hzd verification: basin tolerances");
  if (!(orbit_newton_tolerance > 0.0)) fail("orbit_newton_tolerance", "> 0", orbit_newton_tolerance);
  if (!(orbit_guess > 0.5 && orbit_guess < 2.0)) fail("orbit_guess", "a factor in (0.5, 2)", orbit_guess);
  if (!(basin_contraction >= 0.0 && basin_contraction < 1.0))
    fail("basin_contraction", "in [0, 1)", basin_contraction);
  if (!(basin_tolerance > 0.0 && basin_tolerance < 1.0))
    fail("basin_tolerance", "in (0, 1)", basin_tolerance);
  if (basin_steps < 1 || basin_steps > 100000) fail("basin_steps", "an integer in [1, 100000]", basin_steps);
  if (!(basin_lower > 1.0 && std::isfinite(basin_lower)))
    fail("basin_lower", "a finite factor > 1 (of L1* < 0)", basin_lower);
  if (!(basin_upper > 0.0 && basin_upper < 1.0))
    fail("basin_upper", "a factor in (0, 1) (of L1* < 0)", basin_upper);
  if (basin_scan_points < 1 || basin_scan_points > 10000)
    fail("basin_scan_points", "an integer in [1, 10000]", basin_scan_points);
  if (!(edge_tolerance > 0.0 && edge_tolerance < 1.0)) fail("edge_tolerance", "in (0, 1)", edge_tolerance);
  if (!(max_return_time > 0.0 && std::isfinite(max_return_time)))
    fail("max_return_time", "a finite time > 0 [s]", max_return_time);
  if (threads < 0) fail("threads", ">= 0 (0: all cores)", threads);
}

analysis::Section hzd_impact_section() {
  return analysis::Section::event(models::hzd::kStanceMode, models::hzd::kImpactGuard);
}

analysis::PoincareOptions hzd_map_options(const hybrid::SimulatorOptions& simulator, double max_time) {
  analysis::PoincareOptions o;
  o.simulator = simulator;
  o.max_time = max_time;
  o.failure_guards = models::hzd::walker_failure_guards();
  return o;
}

HzdBasinSample classify_hzd_sample(const FiveLinkWalker& walker, analysis::PoincareMap& map, double l1,
                                   double l1_star, int max_steps, double tolerance, double contraction) {
  return classify_from(map, walker, walker.surface_state(walker.gait().theta_minus, l1), l1, l1_star,
                       max_steps, tolerance, contraction);
}

Eigen::VectorXd hzd_joint_velocity_direction(int joint) {
  if (joint < 0 || joint > 3) fail("joint", "an actuated Bauer2016 coordinate 0..3", joint);
  Eigen::VectorXd v = Eigen::VectorXd::Zero(10);
  v.tail(5) = multibody::FiveLinkBiped::bauer_to_tree_matrix().col(joint);
  return v;
}

HzdBasinSample classify_hzd_offset_sample(const FiveLinkWalker& walker, analysis::PoincareMap& map, double l1,
                                          int joint, double offset, double l1_star, int max_steps,
                                          double tolerance, double contraction) {
  const Eigen::VectorXd v = hzd_joint_velocity_direction(joint);
  Eigen::VectorXd x = walker.surface_state(walker.gait().theta_minus, l1);
  // L1 is linear in q̇: the start's momentum is l1 + offset · L1(q, v_q̇) (exactly l1 at offset 0).
  Eigen::VectorXd unit = v;
  unit.head(5) = x.head(5);
  const double start = l1 + offset * walker.angular_momentum(unit);
  x += offset * v;
  HzdBasinSample s = classify_from(map, walker, x, start, l1_star, max_steps, tolerance, contraction);
  s.l1 = l1;
  s.offset = offset;
  return s;
}

void HzdSliceOptions::validate() const {
  simulator.validate();
  if (!(l1_factor_lo > 0.0 && std::isfinite(l1_factor_lo)))
    fail("slice: l1_factor_lo", "a finite factor > 0 (of L1*)", l1_factor_lo);
  if (!(l1_factor_hi > l1_factor_lo && std::isfinite(l1_factor_hi)))
    fail("slice: l1_factor_hi", "a finite factor > l1_factor_lo = " + format_rounded(l1_factor_lo, 6),
         l1_factor_hi);
  if (!(std::isfinite(offset_lo) && std::isfinite(offset_hi)))
    fail("slice: offset_lo, offset_hi", "finite offsets [rad/s]",
         std::isfinite(offset_lo) ? offset_hi : offset_lo);
  if (!(offset_hi > offset_lo))
    fail("slice: offset_hi", "an offset > offset_lo = " + format_rounded(offset_lo, 6) + " [rad/s]",
         offset_hi);
  if (l1_points < 2 || l1_points > 1001) fail("slice: l1_points", "an integer in [2, 1001]", l1_points);
  if (offset_points < 2 || offset_points > 1001)
    fail("slice: offset_points", "an integer in [2, 1001]", offset_points);
  if (joint < 0 || joint > 3) fail("slice: joint", "an actuated Bauer2016 coordinate 0..3", joint);
  if (max_steps < 1 || max_steps > 100000) fail("slice: max_steps", "an integer in [1, 100000]", max_steps);
  if (!(tolerance > 0.0 && tolerance < 1.0)) fail("slice: tolerance", "in (0, 1)", tolerance);
  if (!(contraction >= 0.0 && contraction < 1.0)) fail("slice: contraction", "in [0, 1)", contraction);
  if (!(max_return_time > 0.0 && std::isfinite(max_return_time)))
    fail("slice: max_return_time", "a finite time > 0 [s]", max_return_time);
  if (threads < 0) fail("slice: threads", ">= 0 (0: all cores)", threads);
}

double HzdBasinSlice::converged_fraction() const {
  return samples.empty() ? 0.0 : static_cast<double>(converged) / static_cast<double>(samples.size());
}

HzdBasinSlice classify_hzd_slice(const FiveLinkWalker& walker, double l1_star, const HzdSliceOptions& o) {
  o.validate();
  if (!(l1_star < 0.0 && std::isfinite(l1_star)))
    fail("slice: l1_star", "a finite L1* < 0 [kg m²/s] (the walkers step forward)", l1_star);
  const auto t0 = std::chrono::steady_clock::now();
  static const char* const kJointNames[] = {"stance hip", "swing hip", "stance knee", "swing knee"};
  HzdBasinSlice r;
  r.l1_star = l1_star;
  r.joint = o.joint;
  r.joint_name = kJointNames[o.joint];
  auto axis = [](double lo, double hi, int n) {
    std::vector<double> a(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) a[i] = lo + (hi - lo) * (static_cast<double>(i) / (n - 1));
    a.back() = hi;
    return a;
  };
  r.l1_factors = axis(o.l1_factor_lo, o.l1_factor_hi, o.l1_points);
  r.offsets = axis(o.offset_lo, o.offset_hi, o.offset_points);
  Eigen::VectorXd unit = hzd_joint_velocity_direction(o.joint);
  unit.head(5) = walker.surface_state(walker.gait().theta_minus, l1_star).head(5);
  r.l1_per_offset = walker.angular_momentum(unit);
  // Index 0 is the fixed point, then the grid row by row.
  const std::size_t columns = r.l1_factors.size();
  const long count = 1 + static_cast<long>(columns * r.offsets.size());
  const int workers = static_cast<int>(std::min<long>(analysis::resolve_threads(o.threads), count));
  std::vector<std::unique_ptr<analysis::PoincareMap>> maps;
  for (int w = 0; w < workers; ++w)
    maps.push_back(std::make_unique<analysis::PoincareMap>(walker.system(), hzd_impact_section(),
                                                           hzd_map_options(o.simulator, o.max_return_time)));
  std::vector<HzdBasinSample> all(static_cast<std::size_t>(count));
  analysis::parallel_for(count, workers, [&](long i, int worker) {
    const std::size_t k = static_cast<std::size_t>(i - 1);
    const double l1 = i == 0 ? l1_star : r.l1_factors[k % columns] * l1_star;
    const double offset = i == 0 ? 0.0 : r.offsets[k / columns];
    all[static_cast<std::size_t>(i)] =
        classify_hzd_offset_sample(walker, *maps[static_cast<std::size_t>(worker)], l1, o.joint, offset,
                                   l1_star, o.max_steps, o.tolerance, o.contraction);
  });
  r.fixed_point = all.front();
  r.samples.assign(all.begin() + 1, all.end());
  for (std::size_t k = 0; k < r.samples.size(); ++k) {
    const HzdBasinSample& s = r.samples[k];
    switch (s.outcome) {
      case HzdBasinOutcome::kConverged: {
        ++r.converged;
        const double f = r.l1_factors[k % columns], u = r.offsets[k / columns];
        auto widen = [](std::optional<std::array<double, 2>>& e, double v) {
          e = e ? std::array<double, 2>{std::min((*e)[0], v), std::max((*e)[1], v)}
                : std::array<double, 2>{v, v};
        };
        widen(r.l1_factor_extent, f);
        widen(r.offset_extent, u);
        break;
      }
      case HzdBasinOutcome::kFell:
        ++r.fell;
        break;
      case HzdBasinOutcome::kFailed:
        ++r.failed;
        break;
      case HzdBasinOutcome::kNotConverged:
        ++r.not_converged;
        break;
    }
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

std::vector<multibody::ContactViolation> hzd_contact_violations(const FiveLinkWalker& walker,
                                                                const hybrid::SimulationResult& run,
                                                                double dt) {
  if (!(dt > 0.0)) fail("hzd_contact_violations: dt", "> 0", dt);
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
  const auto& traj = run.trajectory;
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

HzdVerification verify_hzd_gait(const FiveLinkWalker& walker, const HzdVerificationOptions& o) {
  o.validate();
  SolverLog solvers(o.solver);
  HzdVerification r;
  // Closed form: Bauer2016 Table 2's trapezoidal rule on 401 points, and the adaptive rule.
  r.trapezoidal = models::hzd::summarize_hzd(walker);
  control::PotentialOptions adaptive;
  adaptive.rule = control::QuadratureRule::kAdaptive;
  r.adaptive = models::hzd::summarize_hzd(walker, adaptive);
  if (r.adaptive.closed_form.feasible) r.l1_star = r.adaptive.closed_form.l1_star;
  if (!r.l1_star) {
    r.orbit.reason = "not computed: the closed form has no stable orbit for this gait";
    r.basin_note = r.orbit.reason;
    return r;
  }
  find_orbit(walker, o, solvers, r);
  if (o.contact_check && r.orbit.converged) check_orbit_contacts(walker, o, solvers, r);
  if (o.basin)
    find_basin_edges(walker, o, solvers, r);
  else
    r.basin_note = "not computed (basin off)";
  r.solver_uses = solvers.uses();
  return r;
}

}  // namespace stride::studies
