// Farrell reproduction benchmarks (Stride issue 15, "Report and benchmarks"): RABBIT with
// massless feet and ankle springs under the time-scaling control (Farrell Secs. II-V).
//
//   farrell_step_bench --write-input FILE [--spring] [--repeat N]
//     Optimizes the 15-parameter gait at 1.25 m/s (objective ∫ΓᵀΓ dt, WalkingCost::kTorqueSquared,
//     the study's reading of "proportional to the Joule loss", Sec. V-B; from seed_parameters,
//     SLSQP with the default NlpOptions and at most 400 evaluations), without spring or, with
//     --spring, with K = 50 N m/rad, q0 = 3.3 rad (Table II; from the no-spring optimum). Writes the input of
//     the scipy peer (scripts/rabbit_peer.py: model, reference coefficients a_j0..a_j4, the finite-time law
//     of default_time_scaling_law, x0 on the zero-dynamics surface at ṡ*(0) of eq. (27), rtol, atol, t_max,
//     repeat) to FILE and prints Stride's own result of the same step (t_impact, x_minus, x_plus,
//     rhs_evaluations, steps, seconds_per_step, method) as JSON on stdout: one step of walker.system() with
//     hybrid::Simulator (CVODE BDF, exact Jacobian) until the impact event, seconds_per_step = mean process
//     CPU time over `repeat` runs, the reset included. bench/run_farrell_peer.sh runs this, the peer and
//     bench/compare_farrell_peer.py.
//
//   farrell_step_bench [Google Benchmark flags]
//     BM_FarrellProfile       one closed-form evaluation (evaluate_parameters, double) at the optimum;
//     BM_FarrellGradient      one FarrellGaitProblem::evaluate with its exact (AD) derivatives;
//     BM_FarrellOptimization  one 15-parameter optimization at 1.25 m/s from the seed;
//     BM_FarrellStep          one full-model step (CVODE BDF) from the fixed point.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "stride/hybrid/simulator.hpp"
#include "stride/models/control/feedback_law.hpp"
#include "stride/models/rabbit/gait_design.hpp"
#include "stride/models/rabbit/gait_problem.hpp"
#include "stride/models/rabbit/rabbit_walker.hpp"
#include "stride/models/rabbit/time_scaling.hpp"
#include "stride/models/rabbit/zero_dynamics.hpp"
#include "stride/studies/farrell_gait_solve.hpp"
#include "stride/studies/farrell_verification.hpp"

// benchmark::DoNotOptimize is applied to whole objects (memory operands), never to a double that
// a counter reports afterwards: GCC may satisfy the "+m,r" constraint of a small trivially
// copyable value with a general register and hand back a corrupted double (observed here: a
// counter of 7.4e-323 instead of 1697).
namespace {

namespace rabbit = stride::models::rabbit;
namespace hybrid = stride::hybrid;
using nlohmann::json;
using stride::analysis::NlpOptions;

constexpr double kSpeed = 1.25;  // target speed [m/s] (Tables II-III)
constexpr int kMaxEvaluations = 400;
constexpr double kTmax = 5.0;  // longest simulated step [s] (RabbitWalkerOptions::max_step_time)

/// The ankle spring of a case (K [N m/rad], q0 [rad]); K = 0 is RABBIT without spring.
struct Spring {
  double stiffness = 0.0;
  double offset = 3.3;
};

rabbit::FarrellGaitOptions gait_options() {
  rabbit::FarrellGaitOptions o;
  o.target_speed = kSpeed;
  o.cost = rabbit::WalkingCost::kTorqueSquared;
  return o;
}

NlpOptions nlp_options() {
  NlpOptions o;
  o.max_evaluations = kMaxEvaluations;
  return o;
}

using GaitSolve = stride::studies::FarrellGaitSolve;

/// The 15-parameter optimization (Farrell Sec. V-B) from `start`.
GaitSolve solve_gait(const rabbit::RabbitModel& model, const Eigen::VectorXd& start) {
  return stride::studies::optimize_farrell_gait(model, gait_options(), nlp_options(), start);
}

/// An optimized gait with its closed loop.
struct Gait {
  Spring spring;
  std::shared_ptr<const rabbit::RabbitModel> model;
  Eigen::VectorXd seed;     ///< the start of the optimization
  bool warm_start = false;  ///< the start is the no-spring optimum (else seed_parameters)
  GaitSolve solve;
  rabbit::ReferenceMotion reference;
  std::unique_ptr<rabbit::RabbitWalker> walker;
  Eigen::VectorXd x0;  ///< walker.state_on_reference(ṡ*(0)), the fixed point at s = 0
};

Gait optimize(const Spring& spring) {
  Gait g;
  g.spring = spring;
  g.model = std::make_shared<const rabbit::RabbitModel>(
      rabbit::RabbitModel().with_spring(spring.stiffness, spring.offset));
  // With a spring, from the no-spring optimum (the study's Case 2 warm start): from the hand-built
  // seed, SLSQP ends on a stalling gait with K = 50, q0 = 3.3 (ζ*(0) = 124 < max V = 232, eq. (22)).
  const rabbit::RabbitModel bare;
  g.seed = rabbit::seed_parameters(bare, kSpeed);
  if (spring.stiffness > 0.0) {
    g.warm_start = true;
    g.seed = solve_gait(bare, g.seed).parameters;
  }
  g.solve = solve_gait(*g.model, g.seed);
  const rabbit::GaitProfile<double>& profile = g.solve.values.profile;
  if (!profile.exists() || !profile.stable)
    throw std::runtime_error(
        "farrell_step_bench: the optimized gait: expected an existing, stable gait, got " +
        rabbit::to_string(profile.status) + " " + profile.message);
  g.reference = rabbit::reference_from_parameters(*g.model, Eigen::VectorXd(g.solve.parameters.head(15)));
  g.walker = std::make_unique<rabbit::RabbitWalker>(g.model, g.reference, rabbit::default_time_scaling_law());
  g.x0 = g.walker->state_on_reference(profile.s_dot_star);
  return g;
}

/// The no-spring optimum of the Google Benchmarks (computed once).
const Gait& no_spring_gait() {
  static const Gait g = optimize(Spring{});
  return g;
}

/// rtol 1e-10, atol 1e-12, CVODE BDF with the walker's exact Jacobian; no dense output (the
/// peer keeps only its accepted steps, no interpolant).
hybrid::SimulatorOptions step_options() {
  hybrid::SimulatorOptions o = stride::studies::farrell_tight_solver();
  o.record_dense_output = false;
  return o;
}

/// Process CPU time [s] (the peer's time.process_time()).
double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

/// One step from x0 to the first event (the observer stops the run right after its reset).
hybrid::SimulationResult run_step(hybrid::Simulator& sim, const Eigen::VectorXd& x0) {
  hybrid::SimulationObserver stop;
  stop.on_event = [](const hybrid::EventRecord&) { return hybrid::ObserverAction::kStop; };
  return sim.run(0, 0.0, x0, kTmax, stop);
}

/// The impact event of a step, or an exception saying how the step ended instead.
const hybrid::EventRecord& impact_of(const hybrid::SimulationResult& r) {
  if (r.trajectory.events.empty() || r.trajectory.events.front().guard_name != rabbit::kRabbitImpactGuard)
    throw std::runtime_error("farrell_step_bench: the step: expected an impact, got " +
                             std::string(hybrid::to_string(r.status.reason)) + " (" + r.status.message + ")");
  return r.trajectory.events.front();
}

std::vector<double> to_vector(const Eigen::VectorXd& v) { return {v.data(), v.data() + v.size()}; }

/// The peer's input (scripts/rabbit_peer.py's docstring) for gait g.
json peer_input(const Gait& g, int repeat) {
  const auto& b = g.model->params().body;
  json model = {{"femur_length", b.thigh_length},
                {"tibia_length", b.shank_length},
                {"torso_length", b.trunk_length},
                {"femur_mass", b.thigh_mass},
                {"tibia_mass", b.shank_mass},
                {"torso_mass", b.trunk_mass},
                {"femur_inertia", b.thigh_inertia},
                {"tibia_inertia", b.shank_inertia},
                {"torso_inertia", b.trunk_inertia},
                {"femur_com", b.thigh_com},
                {"tibia_com", b.shank_com},
                {"torso_com", b.trunk_com},
                {"gravity", b.gravity},
                {"stiffness", g.model->params().stiffness},
                {"offset", g.model->params().offset}};
  json reference = json::array();
  for (int j = 0; j < 5; ++j) {
    std::vector<double> row(5);
    for (int k = 0; k < 5; ++k) row[k] = g.reference.a(j, k);
    reference.push_back(row);
  }
  const auto* law =
      dynamic_cast<const stride::models::control::FiniteTimeLaw*>(&g.walker->controller().law());
  if (law == nullptr)
    throw std::runtime_error("farrell_step_bench: the walker's law: expected finite_time, got " +
                             g.walker->controller().law().name());
  const hybrid::SimulatorOptions so = step_options();
  const rabbit::GaitProfile<double>& p = g.solve.values.profile;
  json gait = {{"objective", "torque_squared"},
               {"target_speed", kSpeed},
               {"start", g.warm_start ? "no-spring optimum" : "seed_parameters(1.25 m/s)"},
               {"seed", to_vector(g.seed)},
               {"parameters", to_vector(g.solve.parameters)},
               {"nlp_status", stride::analysis::to_string(g.solve.nlp.status)},
               {"evaluations", g.solve.nlp.evaluations},
               {"max_violation", g.solve.values.max_violation},
               {"wall_seconds", g.solve.wall_seconds},
               {"cost_torque_squared", p.cost_torque_squared},
               {"cost_of_walking_eq31", p.cost_of_walking},
               {"speed", p.speed},
               {"step_time", p.step_time},
               {"step_length", p.step_length},
               {"delta", p.delta},
               {"zeta_star", p.zeta_star},
               {"s_dot_star", p.s_dot_star}};
  return {
      {"model", model},
      {"reference", reference},
      {"law",
       {{"kind", "finite_time"}, {"epsilon", to_vector(law->epsilon())}, {"alpha", to_vector(law->alpha())}}},
      {"x0", to_vector(g.x0)},
      {"rtol", so.rtol},
      {"atol", so.atol},
      {"t_max", kTmax},
      {"repeat", repeat},
      {"method", "DOP853"},
      {"stride_gait", gait}};
}

/// --write-input: the peer's input to `path`, Stride's result of the same step on stdout.
int write_input(const char* path, const Spring& spring, int repeat) {
  const Gait g = optimize(spring);
  const rabbit::GaitProfile<double>& p = g.solve.values.profile;
  std::fprintf(
      stderr,
      "farrell_step_bench: K = %g N m/rad, q0 = %g rad: SLSQP %s after %d evaluations (%.2f s), "
      "max violation %.2e; v = %.6f m/s, T = %.6f s, int GG dt/d = %.4f N^2 m^2 s/m, delta^2 = %.6f, "
      "sdot*(0) = %.6f 1/s\n",
      spring.stiffness, spring.offset, stride::analysis::to_string(g.solve.nlp.status).c_str(),
      g.solve.nlp.evaluations, g.solve.wall_seconds, g.solve.values.max_violation, p.speed, p.step_time,
      p.cost_torque_squared, p.delta * p.delta, p.s_dot_star);
  hybrid::Simulator sim(g.walker->system(), step_options());
  hybrid::SimulationResult r;
  double cpu = 0.0;
  for (int i = 0; i < repeat; ++i) {
    const double t0 = cpu_seconds();
    r = run_step(sim, g.x0);
    cpu += cpu_seconds() - t0;
    impact_of(r);
  }
  const hybrid::EventRecord& e = impact_of(r);
  {
    std::ofstream f(path);
    f << peer_input(g, repeat).dump(1) << "\n";
    if (!f) throw std::runtime_error(std::string("farrell_step_bench: writing ") + path + " failed");
  }
  const json out = {{"t_impact", e.time},
                    {"x_minus", to_vector(e.state_before)},
                    {"x_plus", to_vector(e.state_after)},
                    {"rhs_evaluations", r.counters.rhs_evaluations},
                    {"jacobian_evaluations", r.counters.jacobian_evaluations},
                    {"steps", r.counters.steps},
                    {"seconds_per_step", cpu / repeat},
                    {"repeat", repeat},
                    {"method", "CVODE BDF (exact Jacobian)"}};
  std::printf("%s\n", out.dump(1).c_str());
  return 0;
}

// --- Google Benchmarks ---

void BM_FarrellProfile(benchmark::State& state) {
  const Gait& g = no_spring_gait();
  rabbit::GaitOptions o;
  o.n_samples = gait_options().n_samples;
  double cost = 0.0;
  for (auto _ : state) {
    const rabbit::GaitProfile<double> p =
        rabbit::evaluate_parameters<double>(*g.model, g.solve.parameters, o);
    benchmark::DoNotOptimize(p);
    cost = p.cost_torque_squared;
  }
  state.counters["samples"] = o.n_samples;
  state.counters["cost_torque_squared"] = cost;
}
BENCHMARK(BM_FarrellProfile)->Unit(benchmark::kMicrosecond);

void BM_FarrellGradient(benchmark::State& state) {
  const Gait& g = no_spring_gait();
  const rabbit::FarrellGaitProblem problem(*g.model, gait_options());
  rabbit::FarrellGaitEvaluation out;
  for (auto _ : state) {
    problem.evaluate(g.solve.parameters, true, out);
    benchmark::DoNotOptimize(out.gradient.data());
  }
  state.counters["parameters"] = problem.num_parameters();
  state.counters["constraints"] = static_cast<double>(out.inequality.size() + out.equality.size());
}
BENCHMARK(BM_FarrellGradient)->Unit(benchmark::kMicrosecond);

void BM_FarrellOptimization(benchmark::State& state) {
  const auto model = std::make_shared<const rabbit::RabbitModel>();
  const Eigen::VectorXd seed = rabbit::seed_parameters(*model, kSpeed);
  int evaluations = 0, value_only = 0;
  double cost = 0.0, violation = 0.0, speed = 0.0, wall = 0.0;
  bool converged = false;
  for (auto _ : state) {
    const GaitSolve s = solve_gait(*model, seed);
    benchmark::DoNotOptimize(s);
    evaluations = s.nlp.evaluations;
    value_only = s.nlp.value_only_evaluations;
    cost = s.values.profile.cost_torque_squared;
    violation = s.values.max_violation;
    speed = s.values.profile.speed;
    wall = s.wall_seconds;
    converged = s.nlp.status == stride::analysis::NlpStatus::kConverged;
  }
  state.counters["evaluations"] = evaluations;
  state.counters["value_only_evaluations"] = value_only;
  state.counters["converged"] = converged ? 1 : 0;
  state.counters["cost_torque_squared"] = cost;
  state.counters["max_violation"] = violation;
  state.counters["speed"] = speed;
  state.counters["solver_wall_seconds"] = wall;
}
BENCHMARK(BM_FarrellOptimization)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

void BM_FarrellStep(benchmark::State& state) {
  const Gait& g = no_spring_gait();
  hybrid::Simulator sim(g.walker->system(), step_options());
  hybrid::SimulationResult r;
  for (auto _ : state) {
    r = run_step(sim, g.x0);
    benchmark::DoNotOptimize(r);
  }
  const hybrid::EventRecord& e = impact_of(r);
  state.counters["t_impact"] = e.time;
  state.counters["rhs_evaluations"] = static_cast<double>(r.counters.rhs_evaluations);
  state.counters["jacobian_evaluations"] = static_cast<double>(r.counters.jacobian_evaluations);
  state.counters["steps"] = static_cast<double>(r.counters.steps);
}
BENCHMARK(BM_FarrellStep)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  const char* input = nullptr;
  Spring spring;
  int repeat = 20;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--write-input") == 0 && i + 1 < argc) {
      input = argv[++i];
    } else if (std::strcmp(argv[i], "--spring") == 0) {
      spring = Spring{50.0, 3.3};
    } else if (std::strcmp(argv[i], "--repeat") == 0 && i + 1 < argc) {
      repeat = std::atoi(argv[++i]);
      if (repeat < 1) {
        std::fprintf(stderr, "farrell_step_bench: --repeat: expected an integer >= 1, got %s\n", argv[i]);
        return 2;
      }
    }
  }
  if (input != nullptr) {
    try {
      return write_input(input, spring, repeat);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s\n", e.what());
      return 1;
    }
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
