#include "stride/studies/bauer_study.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <numbers>
#include <stdexcept>

#include "bauer_claims.hpp"
#include "stride/analysis/parallel.hpp"
#include "stride/models/bauer/swing_leg.hpp"
#include "stride/models/hzd/test_gait.hpp"
#include "stride/studies/text.hpp"

namespace stride::studies {

using models::bauer::Coupling;
using models::bauer::CouplingParameters;
using models::bauer::CouplingSet;
using models::bauer::GaitProblem;
using models::bauer::GaitProblemSpec;
using models::bauer::GaitValues;

std::vector<BauerConfiguration> bauer_paper_configurations() {
  BauerConfiguration noec{"noec", "without elastic coupling", {}};
  BauerConfiguration lsls{"lsls", "linear shank-shank coupling ls_ls, k = 2250 N m/rad, i = 0.364", {}};
  CouplingParameters c;
  c.topology = Coupling::kShankShank;
  c.stiffness = 2250.0;  // Bauer2016 Sec. 4.1 / Table 3
  c.exponent = 1.0;
  c.resting_angle = 0.0;
  c.ratio = 0.364;
  lsls.couplings.couplings.push_back(c);
  return {noec, lsls};
}

std::vector<double> bauer_paper_speeds() {
  std::vector<double> v{0.3};
  for (int k = 0; k < 10; ++k) {
    v.push_back(0.4 + 0.2 * k);    // midpoints of [0.3, 2.3], eq. (74)
    if (k == 4) v.push_back(1.3);  // for the stick figures of Figs. 7, 13
  }
  v.push_back(2.3);
  return v;
}

void BauerStudyOptions::validate() const {
  if (configurations.empty()) throw std::invalid_argument("bauer study: no configurations");
  if (speeds.empty()) throw std::invalid_argument("bauer study: no speeds");
  for (std::size_t i = 0; i < speeds.size(); ++i) {
    if (!(speeds[i] > 0) || !std::isfinite(speeds[i]))
      throw std::invalid_argument("bauer study: speeds must be positive, got " + std::to_string(speeds[i]));
    if (i > 0 && !(speeds[i] > speeds[i - 1]))
      throw std::invalid_argument("bauer study: speeds must be strictly increasing");
  }
  for (const auto& c : configurations) {
    if (c.id.empty()) throw std::invalid_argument("bauer study: a configuration has no id");
    c.couplings.validate();
  }
  if (!(start_speed > 0)) throw std::invalid_argument("bauer study: start_speed must be positive");
  if (!(gain_omega > 0) || !(gain_periods >= 0))
    throw std::invalid_argument("bauer study: expected gain_omega > 0 and gain_periods >= 0");
  if (max_speed_halvings < 0 || max_speed_halvings > 6)
    throw std::invalid_argument("bauer study: max_speed_halvings: expected 0..6, got " +
                                std::to_string(max_speed_halvings));
  GaitProblemSpec spec;
  spec.degree = degree;
  spec.n_theta = n_theta;
  spec.validate();
  nlp.validate();
  if (verify) verification.validate();
  if (slice_resolution != 0 && (slice_resolution < 3 || slice_resolution > 101 || slice_resolution % 2 == 0))
    throw std::invalid_argument(
        "bauer study: slice_resolution: expected 0 or an odd integer in [3, 101], got " +
        std::to_string(slice_resolution));
  if (!(slice_offset > 0) || !std::isfinite(slice_offset))
    throw std::invalid_argument("bauer study: slice_offset: expected a finite offset > 0 [rad/s], got " +
                                format_rounded(slice_offset, 6));
  for (double v : slice_speeds)
    if (!(v > 0) || !std::isfinite(v))
      throw std::invalid_argument("bauer study: slice_speeds: expected positive speeds [m/s], got " +
                                  format_rounded(v, 6));
  analysis::resolve_threads(threads);
}

const BauerSpeedResult* BauerConfigurationResult::at(double speed) const {
  for (const auto& s : speeds)
    if (std::abs(s.speed - speed) < 1e-9) return &s;
  return nullptr;
}

const BauerConfigurationResult* BauerStudyResult::find(const std::string& id) const {
  for (const auto& c : configurations)
    if (c.configuration.id == id) return &c;
  return nullptr;
}

BauerGaitSolve optimize_bauer_gait(const GaitProblem& problem, const Eigen::VectorXd& p0,
                                   const analysis::NlpOptions& options) {
  analysis::NonlinearProgram prog;
  prog.num_variables = problem.num_parameters();
  prog.num_inequality = problem.layout().num_inequality;
  prog.num_equality = problem.layout().num_equality;
  // Loose boxes that keep SLSQP's line search among sane postures: |α| ≤ 2.5 rad, θ⁻ ∈ [−1, −0.01].
  prog.lower = Eigen::VectorXd::Constant(prog.num_variables, -2.5);
  prog.upper = Eigen::VectorXd::Constant(prog.num_variables, 2.5);
  prog.lower(prog.num_variables - 1) = -1.0;
  prog.upper(prog.num_variables - 1) = -0.01;
  prog.evaluate = [&problem](const Eigen::VectorXd& x, bool derivatives, analysis::NlpEvaluation& out) {
    models::bauer::GaitProblemOutput o;
    problem.evaluate(x, derivatives, o);
    out.objective = o.objective;
    out.inequality = std::move(o.inequality);
    out.equality = std::move(o.equality);
    if (derivatives) {
      out.gradient = std::move(o.gradient);
      out.inequality_jacobian = std::move(o.inequality_jacobian);
      out.equality_jacobian = std::move(o.equality_jacobian);
    }
  };
  const Eigen::VectorXd start = p0.cwiseMax(prog.lower).cwiseMin(prog.upper);
  BauerGaitSolve s;
  s.nlp = analysis::solve_nlp(prog, start, options);
  try {
    s.gait = problem.evaluate(s.nlp.x);
    // Feasible: a limit cycle that meets every constraint, whether SLSQP converged or stopped at
    // its evaluation cap (BauerSpeedResult::nlp says which; the report shows it).
    s.feasible = s.nlp.status != analysis::NlpStatus::kModelError && s.gait.cycle_exists &&
                 s.gait.max_violation() <= std::max(10.0 * options.constraint_tolerance, 1e-9);
  } catch (const std::invalid_argument& e) {
    s.nlp.message += std::string("; final point not evaluable: ") + e.what();
    s.feasible = false;
  }
  return s;
}

namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

// The hip stiffness of the swing-leg pendulum (eq. (81)): Bauer2016 Sec. 4.1 takes k_LJ = k_ls_ls
// ("the coupling assumed to act directly at the hip"); lt_lt acts at the hip as it is.
double hip_stiffness(const CouplingSet& c) {
  double k = 0;
  for (const auto& p : c.couplings)
    if (p.topology == Coupling::kShankShank || p.topology == Coupling::kThighThigh) k += p.stiffness;
  return k;
}

// Joint positions at 7 equidistant times (q interpolated linearly between samples).
void stick_frames(const models::multibody::FiveLinkBiped& biped, BauerSpeedResult& r) {
  using models::multibody::FiveLinkBiped;
  const GaitValues& g = r.gait;
  const auto& bp = biped.params();
  const int n = static_cast<int>(g.time.size());
  r.frames.clear();
  for (int k = 0; k < 7; ++k) {
    const double t = g.step_time * k / 6.0;
    int i = 0;
    while (i + 2 < n && g.time(i + 1) < t) ++i;
    const double w = std::clamp((t - g.time(i)) / (g.time(i + 1) - g.time(i)), 0.0, 1.0);
    const Eigen::Matrix<double, 5, 1> qb = (1 - w) * g.q.col(i) + w * g.q.col(i + 1);
    const Eigen::VectorXd q = FiveLinkBiped::tree_from_bauer(qb);
    const auto& tree = biped.stance();
    auto at = [&](int body, double length) {
      return tree.point_position<double>(q, body, Eigen::Vector2d(length, 0));
    };
    r.frames.push_back({Eigen::Vector2d::Zero(), at(models::multibody::kStanceShank, bp.shank_length),
                        at(models::multibody::kStanceThigh, bp.thigh_length),
                        at(models::multibody::kTrunk, bp.trunk_length),
                        at(models::multibody::kSwingThigh, bp.thigh_length),
                        at(models::multibody::kSwingShank, bp.shank_length)});
  }
}

void derive(const models::multibody::FiveLinkBiped& biped, const CouplingSet& couplings,
            BauerSpeedResult& r) {
  const auto& params = biped.params();
  stick_frames(biped, r);
  const GaitValues& g = r.gait;
  const Eigen::VectorXd q5 = g.q.row(4).transpose(), q3 = g.q.row(2).transpose();
  r.trunk_max_deg = -q5.minCoeff() * kDeg;
  r.trunk_sway_deg = (q5.maxCoeff() - q5.minCoeff()) * kDeg;
  r.knee_brake_deg = (q3(0) - q3.minCoeff()) * kDeg;
  // Time weights of the samples (trapezoid) for the averaged swing leg of eq. (81).
  const int n = static_cast<int>(g.time.size());
  Eigen::VectorXd w = Eigen::VectorXd::Zero(n);
  for (int i = 0; i + 1 < n; ++i) {
    const double dt = g.time(i + 1) - g.time(i);
    w(i) += 0.5 * dt;
    w(i + 1) += 0.5 * dt;
  }
  const auto leg = models::bauer::average_swing_leg(params, g.q.row(3).transpose(), w);
  r.f_sm0 = models::bauer::swing_leg_eigenfrequency(leg, params.gravity, hip_stiffness(couplings));
  r.f_ds = 1.0 / (2.0 * g.step_time);
  r.delta0_sq = g.delta0 * g.delta0;
}

struct Slot {
  Eigen::VectorXd p;  // optimum (empty: none)
  BauerSpeedResult result;
};

GaitProblem make_problem(const BauerStudyOptions& o, const BauerConfiguration& c, double speed,
                         const std::shared_ptr<const models::multibody::FiveLinkBiped>& biped) {
  GaitProblemSpec spec;
  spec.biped = biped;
  spec.couplings = c.couplings;
  spec.degree = o.degree;
  spec.n_theta = o.n_theta;
  spec.target_speed = speed;
  return GaitProblem(spec);
}

// Solves at one speed from each start and keeps the best feasible (lowest c_T) result.
void solve_speed(const BauerStudyOptions& o, const BauerConfiguration& c,
                 const std::shared_ptr<const models::multibody::FiveLinkBiped>& biped, double speed,
                 const std::vector<std::pair<std::string, Eigen::VectorXd>>& starts, Slot& slot) {
  const auto t0 = std::chrono::steady_clock::now();
  const GaitProblem problem = make_problem(o, c, speed, biped);
  bool have = slot.result.solves > 0;
  for (const auto& [label, p0] : starts) {
    if (p0.size() != problem.num_parameters()) continue;
    BauerGaitSolve s = optimize_bauer_gait(problem, p0, o.nlp);
    ++slot.result.solves;
    const bool better =
        !have ||
        (s.feasible && (!slot.result.feasible || s.gait.energies.c_t < slot.result.gait.energies.c_t));
    if (better) {
      slot.p = s.nlp.x;
      slot.result.nlp = std::move(s.nlp);
      slot.result.gait = std::move(s.gait);
      slot.result.feasible = s.feasible;
      slot.result.start = label;
      have = true;
    }
  }
  slot.result.speed = speed;
  slot.result.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string speed_text(double v) { return format_rounded(v, 4) + " m/s"; }

// Warm start from the optimum p_from at v_from; if that gives no feasible gait, walk there through
// intermediate speeds (halving the step up to max_speed_halvings times).
void solve_chained(const BauerStudyOptions& o, const BauerConfiguration& c,
                   const std::shared_ptr<const models::multibody::FiveLinkBiped>& biped, double v_from,
                   const Eigen::VectorXd& p_from, double v, Slot& slot) {
  solve_speed(o, c, biped, v, {{"warm start from " + speed_text(v_from), p_from}}, slot);
  int solves = slot.result.solves;
  double seconds = slot.result.seconds;
  for (int level = 1; level <= o.max_speed_halvings && !slot.result.feasible; ++level) {
    const int parts = 1 << level;
    Eigen::VectorXd p = p_from;
    bool ok = true;
    std::string via;
    for (int k = 1; k < parts && ok; ++k) {
      const double vk = v_from + (v - v_from) * k / parts;
      Slot step;
      solve_speed(o, c, biped, vk, {{"", p}}, step);
      solves += step.result.solves;
      seconds += step.result.seconds;
      ok = step.result.feasible;
      if (ok) p = step.p;
      via += (via.empty() ? "" : ", ") + speed_text(vk);
    }
    if (!ok) continue;
    Slot last;
    solve_speed(o, c, biped, v, {{"warm start from " + speed_text(v_from) + " via " + via, p}}, last);
    solves += last.result.solves;
    seconds += last.result.seconds;
    if (last.result.feasible) slot = std::move(last);
  }
  slot.result.solves = solves;
  slot.result.seconds = seconds;
}

// The closed loop of the full-model verification: PD gains ω = s.gain_omega, the couplings as
// passive forces (the controller cancels them, five_link_walker.hpp).
std::unique_ptr<const models::hzd::FiveLinkWalker> verification_walker(
    const std::shared_ptr<const models::multibody::FiveLinkBiped>& biped, const CouplingSet& couplings,
    const BauerSpeedResult& s) {
  models::hzd::WalkerOptions wo;
  wo.gains = models::control::PdGains::second_order(4, s.gain_omega, 1.0);
  wo.passive = models::bauer::tree_coupling_force(couplings, s.gait.gait.alpha(2, 0));
  return std::make_unique<const models::hzd::FiveLinkWalker>(biped, s.gait.gait, wo);
}

// The basin slices (BauerStudyOptions::slice_speeds) of every verified gait with an orbit.
void add_slices(const BauerStudyOptions& o,
                const std::shared_ptr<const models::multibody::FiveLinkBiped>& biped, BauerStudyResult& r) {
  SolverLog log(o.verification.solver);
  HzdSliceOptions so;
  so.simulator = log.options("bauer basin slices", o.verification.basin_tolerances);
  so.l1_points = so.offset_points = o.slice_resolution;
  so.offset_lo = -o.slice_offset;
  so.offset_hi = o.slice_offset;
  so.max_steps = o.verification.basin_steps;
  so.tolerance = o.verification.basin_tolerance;
  so.contraction = o.verification.basin_contraction;
  so.max_return_time = o.verification.max_return_time;
  so.threads = o.threads;
  bool any = false;
  for (auto& c : r.configurations)
    for (auto& s : c.speeds) {
      const bool wanted = std::any_of(o.slice_speeds.begin(), o.slice_speeds.end(),
                                      [&](double v) { return std::abs(v - s.speed) < 1e-9; });
      if (!wanted || !s.verification || !s.verification->orbit.converged || !s.verification->l1_star)
        continue;
      const HzdVerification& v = *s.verification;
      const double l1s = *v.l1_star;
      // L1⁻ axis: the 1-D edges widened by a fifth of the basin on each side (factors of L1* < 0:
      // basin_hi is the smaller factor), else the verification's search interval.
      double lo = o.verification.basin_upper, hi = o.verification.basin_lower;
      if (v.basin_lo && v.basin_hi) {
        const double f_hi = *v.basin_hi / l1s, f_lo = *v.basin_lo / l1s, margin = 0.2 * (f_lo - f_hi);
        lo = std::max(f_hi - margin, 0.5 * f_hi);
        hi = f_lo + margin;
      }
      so.l1_factor_lo = lo;
      so.l1_factor_hi = hi;
      const auto walker = verification_walker(biped, c.configuration.couplings, s);
      s.slice = classify_hzd_slice(*walker, l1s, so);
      any = true;
    }
  if (any) r.solver_uses.insert(r.solver_uses.end(), log.uses().begin(), log.uses().end());
}

}  // namespace

BauerStudyResult run_bauer_study(const BauerStudyOptions& o) {
  o.validate();
  const auto t0 = std::chrono::steady_clock::now();
  const auto biped = std::make_shared<const models::multibody::FiveLinkBiped>();
  const int nc = static_cast<int>(o.configurations.size());
  const int ns = static_cast<int>(o.speeds.size());
  int first = 0;
  for (int i = 1; i < ns; ++i)
    if (std::abs(o.speeds[i] - o.start_speed) < std::abs(o.speeds[first] - o.start_speed)) first = i;
  std::vector<std::vector<Slot>> slots(static_cast<std::size_t>(nc),
                                       std::vector<Slot>(static_cast<std::size_t>(ns)));

  // The start: the shipped hand-built test gait (test_gait.hpp) with its lean solved for the first speed.
  auto robot = models::hzd::bauer_test_gait();
  robot.target_speed = o.speeds[first];
  const models::hzd::TestGaitDesign design = models::hzd::design_test_gait(robot);
  if (!design.converged || !design.checks.feasible())
    throw std::runtime_error("bauer study: the test gait has no feasible orbit at " +
                             std::to_string(o.speeds[first]) + " m/s to start from");
  const std::vector<std::pair<std::string, Eigen::VectorXd>> none;
  const int threads = analysis::resolve_threads(o.threads);

  // Phase 1: the first speed of every configuration from the test gait.
  analysis::parallel_for(nc, threads, [&](long c, int) {
    const GaitProblem problem = make_problem(o, o.configurations[c], o.speeds[first], biped);
    solve_speed(o, o.configurations[c], biped, o.speeds[first],
                {{"test gait (test_gait.hpp)", problem.parameters(design.gait)}}, slots[c][first]);
  });
  // Phase 2: chains outwards, each warm-started from its neighbour (Bauer2016 footnote 8); a
  // failed warm start is retried through intermediate speeds.
  analysis::parallel_for(2L * nc, threads, [&](long task, int) {
    const int c = static_cast<int>(task / 2);
    const bool up = task % 2 == 0;
    for (int i = up ? first + 1 : first - 1; up ? i < ns : i >= 0; i += up ? 1 : -1) {
      const int from = up ? i - 1 : i + 1;
      if (slots[c][from].p.size() == 0 || !slots[c][from].result.feasible) break;
      solve_chained(o, o.configurations[c], biped, o.speeds[from], slots[c][from].p, o.speeds[i],
                    slots[c][i]);
    }
  });
  // Phase 3 (multi-start): every other configuration's optimum at the same speed as a start.
  if (o.cross_starts && nc > 1) {
    std::vector<std::vector<Eigen::VectorXd>> snapshot(static_cast<std::size_t>(nc));
    for (int c = 0; c < nc; ++c)
      for (int i = 0; i < ns; ++i) snapshot[c].push_back(slots[c][i].p);
    analysis::parallel_for(static_cast<long>(nc) * ns, threads, [&](long task, int) {
      const int c = static_cast<int>(task / ns), i = static_cast<int>(task % ns);
      std::vector<std::pair<std::string, Eigen::VectorXd>> starts;
      for (int d = 0; d < nc; ++d)
        if (d != c && snapshot[d][i].size() > 0)
          starts.emplace_back("optimum of " + o.configurations[d].id + " at this speed", snapshot[d][i]);
      solve_speed(o, o.configurations[c], biped, o.speeds[i], starts, slots[c][i]);
    });
  }
  // Phase 4: derived numbers and the full-model verification of every gait.
  BauerStudyResult r;
  r.configurations.resize(static_cast<std::size_t>(nc));
  for (int c = 0; c < nc; ++c) {
    r.configurations[c].configuration = o.configurations[c];
    for (int i = 0; i < ns; ++i) {
      BauerSpeedResult& s = slots[c][i].result;
      s.speed = o.speeds[i];
      if (s.solves > 0 && s.gait.time.size() > 1) derive(*biped, o.configurations[c].couplings, s);
      r.configurations[c].speeds.push_back(std::move(s));
    }
  }
  if (o.verify) {
    HzdVerificationOptions vo = o.verification;
    analysis::parallel_for(static_cast<long>(nc) * ns, threads, [&](long task, int) {
      BauerSpeedResult& s = r.configurations[task / ns].speeds[task % ns];
      if (!s.feasible) return;
      s.gain_omega = std::max(o.gain_omega, o.gain_periods / s.gait.step_time);
      const auto walker = verification_walker(biped, r.configurations[task / ns].configuration.couplings, s);
      s.verification = verify_hzd_gait(*walker, vo);
      const Eigen::VectorXcd& mu = s.verification->orbit.floquet.multipliers;
      if (s.verification->orbit.converged && mu.size() > 0) {
        Eigen::Index k = 0;
        (mu.array() - s.delta0_sq).abs().minCoeff(&k);
        s.zd_multiplier = mu(k).real();
        s.max_abs_multiplier = mu.cwiseAbs().maxCoeff();
      }
    });
    r.solver_uses.push_back(
        {"bauer full-model verification", vo.solver.rtol, vo.solver.atol, vo.solver.backend, false});
    if (o.slice_resolution > 0) add_slices(o, biped, r);
  }
  for (auto& c : r.configurations) {
    double ct = 0, es = 0;
    int count = 0;
    bool ok = true;
    for (const auto& s : c.speeds) {
      const double k = (s.speed - 0.4) / 0.2;
      if (std::abs(k - std::round(k)) > 1e-9 || k < -1e-9 || k > 9 + 1e-9) continue;
      if (!s.feasible) ok = false;
      ct += s.gait.energies.c_t;
      es += s.gait.energies.e_stat;
      ++count;
    }
    if (ok && count == 10) {
      c.ct_mean = ct / count;
      c.estat_mean = es / count;
    }
  }
  add_bauer_claims(o, r);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace stride::studies
