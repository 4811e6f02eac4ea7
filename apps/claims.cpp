#include "claims.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>

#include "error.hpp"
#include "json.hpp"
#include "stride/models/classic/bouncing_ball.hpp"
#include "stride/models/classic/impact_chain.hpp"
#include "stride/models/classic/rimless_wheel.hpp"

namespace stride::cli {
namespace {

// Tolerances are fixed here, before any comparison is made, and quoted in each note.
constexpr double kImpactTimeTolerance = 1e-8;    // relative, on the k-th impact time
constexpr double kZenoTimeTolerance = 1e-3;      // relative, on the accumulation time
constexpr double kImpactLossTolerance = 1e-9;    // relative, on the summed impact losses
constexpr double kFixedPointTolerance = 1e-8;    // relative, on the orbit's pre-impact speed
constexpr double kMultiplierTolerance = 1e-8;    // relative, variational Floquet multiplier
constexpr double kMultiplierFdTolerance = 1e-5;  // relative, finite-difference Floquet multiplier

/// The stability analysis of the run, converged. \throws std::runtime_error saying why not.
const StabilityRecord& converged_stability(const RunRecord& run) {
  if (!run.stability)
    throw std::runtime_error("no stability analysis (the scenario has no [analysis] table)");
  if (!run.stability->ok()) throw std::runtime_error(run.stability->error);
  return *run.stability;
}

/// Index of state `name` in the scenario's state names. \throws std::runtime_error.
int state_index(const Scenario& s, std::string_view name) {
  for (size_t i = 0; i < s.instance.state_names.size(); ++i) {
    if (s.instance.state_names[i] == name) return static_cast<int>(i);
  }
  throw std::runtime_error("the model has no state '" + std::string(name) + "'");
}

/// The one real multiplier of a 1-D chart. \throws std::runtime_error otherwise.
double single_multiplier(const analysis::FloquetAnalysis& f, std::string_view method) {
  if (f.multipliers.size() != 1) {
    throw std::runtime_error("expected one Floquet multiplier (" + std::string(method) + "), got " +
                             std::to_string(f.multipliers.size()));
  }
  if (f.multipliers[0].imag() != 0.0) throw std::runtime_error("the multiplier is not real");
  return f.multipliers[0].real();
}

/// Times of the events of guard `guard` in time order.
std::vector<double> event_times(const RunRecord& run, std::string_view guard) {
  std::vector<double> times;
  for (const hybrid::EventRecord& ev : run.result.trajectory.events) {
    if (ev.guard_name == guard) times.push_back(ev.time);
  }
  return times;
}

/// Sets the verdict from |stride − paper| <= tolerance·|paper|.
void compare_relative(ClaimResult& r) {
  const bool ok = r.paper && r.stride && std::isfinite(*r.paper) && std::isfinite(*r.stride) &&
                  std::abs(*r.stride - *r.paper) <= r.tolerance * std::abs(*r.paper);
  r.verdict = ok ? Verdict::kReproduced : Verdict::kDiffers;
}

std::string status_text(const RunRecord& run) {
  return std::string(hybrid::to_string(run.result.status.reason)) +
         " at t = " + format_rounded(run.result.status.time, 10) + " s";
}

ClaimDefinition impact_time_claim(int k) {
  ClaimDefinition c;
  c.id = "classic.bouncing_ball.impact_time_" + std::to_string(k);
  c.model = "classic.bouncing_ball";
  c.description = "time of impact " + std::to_string(k);
  c.unit = "s";
  c.tolerance = kImpactTimeTolerance;
  c.reference = [k](const Scenario& s) {
    return models::bouncing_ball_impact_time(models::bouncing_ball_params(s.parameters), k);
  };
  c.evaluate = [k](const RunRecord& run, ClaimResult& r) {
    const auto params = models::bouncing_ball_params(run.scenario.parameters);
    r.paper = models::bouncing_ball_impact_time(params, k);
    r.note =
        "analytic t_k = t1 + (2 v1/g) Σ_{j=1}^{k-1} e^j, t1 = (v0 + v1)/g, v1 = √(v0² + 2 g h0); Stride = "
        "time of 'impact' event number " +
        std::to_string(k) + " located by the root finder; relative tolerance 1e-8 fixed in code";
    const std::vector<double> times = event_times(run, models::kBallImpactGuard);
    if (static_cast<int>(times.size()) < k) {
      r.verdict = Verdict::kNotComputed;
      r.note = "the run had only " + std::to_string(times.size()) + " impacts (" + status_text(run) + "); " +
               r.note;
      return;
    }
    r.stride = times[static_cast<size_t>(k - 1)];
    compare_relative(r);
  };
  return c;
}

ClaimDefinition zeno_time_claim() {
  ClaimDefinition c;
  c.id = "classic.bouncing_ball.zeno_time";
  c.model = "classic.bouncing_ball";
  c.description = "accumulation (Zeno) time of the impacts";
  c.unit = "s";
  c.tolerance = kZenoTimeTolerance;
  c.reference = [](const Scenario& s) {
    return models::bouncing_ball_zeno_time(models::bouncing_ball_params(s.parameters));
  };
  c.evaluate = [](const RunRecord& run, ClaimResult& r) {
    const auto params = models::bouncing_ball_params(run.scenario.parameters);
    r.paper = models::bouncing_ball_zeno_time(params);
    const std::vector<double> times = event_times(run, models::kBallImpactGuard);
    if (!times.empty()) r.stride = times.back();
    const bool zeno = run.result.status.reason == hybrid::StopReason::kZeno;
    r.note = "analytic t∞ = t1 + (2 v1/g) e/(1 − e); Stride = time of the last impact (" +
             std::to_string(times.size()) + " impacts) when the simulator stopped with status " +
             status_text(run) +
             "; reproduced iff the status is zeno, the stop comes before t∞ and within 1e-3 relative of it "
             "(tolerance fixed in code)";
    if (!r.stride) {
      r.verdict = Verdict::kNotComputed;
      return;
    }
    r.verdict = (zeno && *r.stride < *r.paper && std::abs(*r.stride - *r.paper) <= r.tolerance * *r.paper)
                    ? Verdict::kReproduced
                    : Verdict::kDiffers;
  };
  return c;
}

ClaimDefinition energy_decay_claim() {
  ClaimDefinition c;
  c.id = "classic.impact_chain.energy_decay";
  c.model = "classic.impact_chain";
  c.description = "mechanical energy at t_end (reference: energy at t0)";
  c.unit = "J";
  c.tolerance = 0.0;
  c.reference = [](const Scenario& s) {
    return models::impact_chain_energy(models::impact_chain_params(s.parameters), s.instance.initial_state);
  };
  c.evaluate = [](const RunRecord& run, ClaimResult& r) {
    const auto params = models::impact_chain_params(run.scenario.parameters);
    const double e0 = models::impact_chain_energy(params, run.scenario.instance.initial_state);
    const double e1 = models::impact_chain_energy(params, run.result.final_state);
    r.paper = e0;
    r.stride = e1;
    r.verdict = (std::isfinite(e1) && e1 <= e0) ? Verdict::kReproduced : Verdict::kDiffers;
    r.note =
        "ONE-SIDED check, not a relative comparison: dampers (c ≥ 0) and impacts (e ≤ 1) only remove energy, "
        "so E(t_end) ≤ E(0) must hold; reference = E(0), Stride = E(t_end) after " +
        std::to_string(run.result.trajectory.events.size()) + " impacts (" + status_text(run) +
        "); tolerance 0";
  };
  return c;
}

ClaimDefinition impact_loss_claim() {
  ClaimDefinition c;
  c.id = "classic.impact_chain.impact_energy_loss";
  c.model = "classic.impact_chain";
  c.description = "energy lost in all impacts";
  c.unit = "J";
  c.tolerance = kImpactLossTolerance;
  c.evaluate = [](const RunRecord& run, ClaimResult& r) {
    const auto params = models::impact_chain_params(run.scenario.parameters);
    double analytic = 0.0;
    double simulated = 0.0;
    int impacts = 0;
    for (const hybrid::EventRecord& ev : run.result.trajectory.events) {
      analytic += models::impact_chain_impact_loss(params, ev.state_before, ev.guard);
      simulated += models::impact_chain_energy(params, ev.state_before) -
                   models::impact_chain_energy(params, ev.state_after);
      ++impacts;
    }
    r.note = "analytic loss of an impact of equal masses m(1 − e²)/4 (v_i⁻ − v_{i+1}⁻)², summed over the " +
             std::to_string(impacts) +
             " impacts at the located pre-impact velocities; Stride = Σ E(x⁻) − E(x⁺) " +
             "from the event log; relative tolerance 1e-9 fixed in code. Checks the reset conserves momentum "
             "and dissipates exactly the restitution loss";
    if (impacts == 0) {
      r.verdict = Verdict::kNotComputed;
      r.note = "no impact happened (" + status_text(run) + "); " + r.note;
      return;
    }
    r.paper = analytic;
    r.stride = simulated;
    compare_relative(r);
  };
  return c;
}

ClaimDefinition rimless_fixed_point_claim() {
  ClaimDefinition c;
  c.id = "classic.rimless_wheel.fixed_point";
  c.model = "classic.rimless_wheel";
  c.description = "pre-impact speed ω⁻* of the periodic gait";
  c.unit = "rad/s";
  c.tolerance = kFixedPointTolerance;
  c.reference = [](const Scenario& s) {
    return models::rimless_wheel_fixed_point(models::rimless_wheel_params(s.parameters));
  };
  c.evaluate = [](const RunRecord& run, ClaimResult& r) {
    r.paper = models::rimless_wheel_fixed_point(models::rimless_wheel_params(run.scenario.parameters));
    r.note =
        "closed form ω* = √(4 (g/l) sin α sin γ) / sin 2α (Coleman, Chatterjee & Ruina 1997); Stride = θ̇ of "
        "the periodic orbit found by damped Newton on the Poincaré map of the section [analysis] (full "
        "simulation); relative tolerance 1e-8 fixed in code";
    const StabilityRecord& st = converged_stability(run);
    r.stride = st.orbit.state[state_index(run.scenario, "theta_dot")];
    r.note += "; Newton converged in " + std::to_string(st.orbit.iterations) + " iterations, residual " +
              format_rounded(st.orbit.residual_history.empty() ? 0.0 : st.orbit.residual_history.back(), 3);
    compare_relative(r);
  };
  return c;
}

ClaimDefinition rimless_multiplier_claim(bool finite_differences) {
  ClaimDefinition c;
  c.id = finite_differences ? "classic.rimless_wheel.multiplier_fd" : "classic.rimless_wheel.multiplier";
  c.model = "classic.rimless_wheel";
  c.description = finite_differences ? "Floquet multiplier of the gait, finite-difference monodromy"
                                     : "Floquet multiplier of the gait, variational monodromy";
  c.unit = "1";
  c.tolerance = finite_differences ? kMultiplierFdTolerance : kMultiplierTolerance;
  c.reference = [](const Scenario& s) {
    return models::rimless_wheel_multiplier(models::rimless_wheel_params(s.parameters));
  };
  c.evaluate = [finite_differences](const RunRecord& run, ClaimResult& r) {
    r.paper = models::rimless_wheel_multiplier(models::rimless_wheel_params(run.scenario.parameters));
    r.note = std::string(
                 "closed form dω⁻_{k+1}/dω⁻_k = cos²(2α) at the fixed point; Stride = eigenvalue of the "
                 "1×1 monodromy on the section at the found orbit, ") +
             (finite_differences ? "by central differences of the Poincaré map; relative tolerance 1e-5"
                                 : "by the variational equations with the saltation matrix at the impact; "
                                   "relative tolerance 1e-8") +
             " fixed in code";
    const StabilityRecord& st = converged_stability(run);
    r.stride = finite_differences ? single_multiplier(st.floquet_finite_differences, "finite differences")
                                  : single_multiplier(st.floquet_variational, "variational");
    compare_relative(r);
  };
  return c;
}

/// One grid step of the [basin] line axis: (upper − lower) / (resolution − 1).
/// \throws std::runtime_error when the sampling is not a grid.
double basin_line_step(const Scenario& s) {
  if (!s.basin) throw std::runtime_error("the scenario has no [basin] table");
  const analysis::BasinOptions& o = s.basin->options;
  if (o.sampling != analysis::BasinSampling::kGrid)
    throw std::runtime_error("[basin] sampling is not a grid");
  const auto k = static_cast<size_t>(o.line_axis);
  if (k >= o.resolution.size() || o.resolution[k] < 2)
    throw std::runtime_error("[basin] line has < 2 points");
  return (o.upper[k] - o.lower[k]) / (o.resolution[k] - 1);
}

ClaimDefinition rimless_basin_lo_claim() {
  ClaimDefinition c;
  c.id = "classic.rimless_wheel.basin_lo";
  c.model = "classic.rimless_wheel";
  c.description = "lower end of the basin along the pre-impact speed ω⁻";
  c.unit = "rad/s";
  c.tolerance = 0.0;  // replaced by the rule below
  c.tolerance_rule = [](const Scenario& s) {
    return basin_line_step(s) /
           models::rimless_wheel_basin_lower_speed(models::rimless_wheel_params(s.parameters));
  };
  c.reference = [](const Scenario& s) {
    return models::rimless_wheel_basin_lower_speed(models::rimless_wheel_params(s.parameters));
  };
  c.evaluate = [](const RunRecord& run, ClaimResult& r) {
    const Scenario& s = run.scenario;
    r.paper = models::rimless_wheel_basin_lower_speed(models::rimless_wheel_params(s.parameters));
    const double step = basin_line_step(s);
    r.note =
        "analytic bound ω⁻ > √(2 (g/l)(1 − cos(γ − α))) / cos 2α (the wheel gets over the top after the "
        "impact); Stride = smallest converged grid point of the [basin] line through the orbit (each "
        "sample: up to " +
        std::to_string(s.basin->options.max_steps) +
        " Poincaré-map iterations of the full model); tolerance = one grid step " + format_rounded(step, 6) +
        " rad/s relative to the bound, fixed by the grid before the comparison";
    const StabilityRecord& st = converged_stability(run);
    if (!st.basin) throw std::runtime_error("the basin was not computed: " + st.basin_error);
    const analysis::BasinExtent& e = st.basin->extent;
    const int axis = s.basin->options.axes[static_cast<size_t>(s.basin->options.line_axis)];
    if (s.analysis->chart_names[static_cast<size_t>(axis)] != "theta_dot")
      throw std::runtime_error("the [basin] line is not along theta_dot");
    if (!e.valid) throw std::runtime_error("the grid point nearest the orbit did not converge");
    if (std::isnan(e.lo_outer))
      throw std::runtime_error("the basin reaches the lower end of the range: no lower bound found");
    r.stride = e.lo;
    r.note += "; first non-converged point below: " + format_rounded(e.lo_outer, 8) + " rad/s";
    compare_relative(r);
  };
  return c;
}

}  // namespace

const std::vector<ClaimDefinition>& claim_registry() {
  static const std::vector<ClaimDefinition> registry = [] {
    std::vector<ClaimDefinition> r{impact_time_claim(1),
                                   impact_time_claim(10),
                                   zeno_time_claim(),
                                   energy_decay_claim(),
                                   impact_loss_claim(),
                                   rimless_fixed_point_claim(),
                                   rimless_multiplier_claim(false),
                                   rimless_multiplier_claim(true),
                                   rimless_basin_lo_claim()};
    std::sort(r.begin(), r.end(),
              [](const ClaimDefinition& a, const ClaimDefinition& b) { return a.id < b.id; });
    return r;
  }();
  return registry;
}

const ClaimDefinition* find_claim(std::string_view id) {
  for (const ClaimDefinition& c : claim_registry()) {
    if (c.id == id) return &c;
  }
  return nullptr;
}

std::string known_claim_ids() {
  std::string ids;
  for (const ClaimDefinition& c : claim_registry()) ids += (ids.empty() ? "" : ", ") + c.id;
  return ids;
}

ClaimResult evaluate_claim(const ClaimDefinition& claim, const RunRecord& run) {
  ClaimResult r;
  r.id = claim.id;
  r.scenario = run.scenario.name;
  r.description = claim.description;
  r.unit = claim.unit;
  r.tolerance = claim.tolerance;
  if (claim.tolerance_rule) {
    try {
      r.tolerance = claim.tolerance_rule(run.scenario);
    } catch (const std::exception& e) {
      r.note = "not computed: no tolerance: " + one_line(e.what());
      return r;
    }
  }
  if (run.failed()) {
    try {
      if (claim.reference) r.paper = claim.reference(run.scenario);
    } catch (const std::exception&) {
      r.paper.reset();  // no reference either; the note says why the claim is not computed
    }
    r.note = run.completed ? "not computed: the run stopped with " + status_text(run) + ": " +
                                 one_line(run.result.status.message)
                           : "not computed: the run failed: " + run.error;
    return r;
  }
  try {
    claim.evaluate(run, r);
  } catch (const std::exception& e) {
    r.stride.reset();
    r.verdict = Verdict::kNotComputed;
    r.note = "not computed: " + one_line(e.what());
  }
  if (r.verdict == Verdict::kNotComputed) r.stride.reset();
  return r;
}

void write_claims_json(const std::vector<ClaimResult>& results, const std::filesystem::path& path) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw RuntimeFailure("cannot write " + path.string());
  JsonWriter json(out);
  json.begin_array();
  for (const ClaimResult& r : results) {
    json.begin_object();
    json.field("id", r.id).field("scenario", r.scenario).field("description", r.description);
    json.field("paper", r.paper).field("stride", r.stride).field("unit", r.unit);
    json.field("tolerance", r.tolerance).field("relative_difference", r.relative_difference());
    json.field("verdict", to_string(r.verdict)).field("note", r.note);
    json.end_object();
  }
  json.end_array();
  out.close();
  if (!out) throw RuntimeFailure("error while writing " + path.string());
}

}  // namespace stride::cli
