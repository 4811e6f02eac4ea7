// Bauer2016 trajectory optimization (issue: Bauer2016 reproduction): the cost of one objective
// evaluation, of one exact gradient (objective + all constraint Jacobians), the same by forward
// differences, and one warm-started SLSQP optimization at one speed (Bauer2016 footnote 8:
// about 10 s in MATLAB from the solution of a 0.2 m/s faster speed).
//
// Setup: the Table 1 robot, n_α = 21, n_θ = 401. The warm start is the optimum at 1.2 m/s
// (itself optimized from the shipped test gait during setup); the benchmark optimizes 1.0 m/s from it.
#include <benchmark/benchmark.h>

#include <memory>

#include "stride/models/hzd/test_gait.hpp"
#include "stride/studies/bauer_study.hpp"

namespace {

using stride::models::bauer::GaitProblem;
using stride::models::bauer::GaitProblemOutput;
using stride::models::bauer::GaitProblemSpec;

GaitProblem make(double speed) {
  GaitProblemSpec spec;
  spec.target_speed = speed;
  return GaitProblem(spec);
}

const Eigen::VectorXd& start_point() {
  static const Eigen::VectorXd p = [] {
    const GaitProblem p10 = make(1.0);
    return p10.parameters(stride::models::hzd::design_test_gait(stride::models::hzd::bauer_test_gait()).gait);
  }();
  return p;
}

// The optimum at 1.2 m/s (the warm start of the 1.0 m/s benchmark).
const Eigen::VectorXd& warm_start() {
  static const Eigen::VectorXd p = [] {
    const GaitProblem p12 = make(1.2);
    return stride::studies::optimize_bauer_gait(p12, start_point(),
                                                stride::studies::BauerStudyOptions::default_nlp())
        .nlp.x;
  }();
  return p;
}

void BM_BauerObjective(benchmark::State& state) {
  const GaitProblem problem = make(1.0);
  GaitProblemOutput out;
  for (auto _ : state) {
    problem.evaluate(start_point(), false, out);
    benchmark::DoNotOptimize(out.objective);
  }
  state.counters["constraints"] = static_cast<double>(out.inequality.size() + out.equality.size());
}
BENCHMARK(BM_BauerObjective)->Unit(benchmark::kMillisecond);

void BM_BauerExactGradient(benchmark::State& state) {
  const GaitProblem problem = make(1.0);
  GaitProblemOutput out;
  for (auto _ : state) {
    problem.evaluate(start_point(), true, out);
    benchmark::DoNotOptimize(out.gradient.data());
  }
  state.counters["parameters"] = problem.num_parameters();
}
BENCHMARK(BM_BauerExactGradient)->Unit(benchmark::kMillisecond);

// Forward differences of objective and constraints: n_p + 1 evaluations.
void BM_BauerForwardDifferenceGradient(benchmark::State& state) {
  const GaitProblem problem = make(1.0);
  GaitProblemOutput base, shifted;
  for (auto _ : state) {
    problem.evaluate(start_point(), false, base);
    for (int k = 0; k < problem.num_parameters(); ++k) {
      Eigen::VectorXd p = start_point();
      p(k) += 1e-7;
      problem.evaluate(p, false, shifted);
      benchmark::DoNotOptimize(shifted.objective);
    }
  }
}
BENCHMARK(BM_BauerForwardDifferenceGradient)->Unit(benchmark::kMillisecond);

void BM_BauerWarmStartedOptimization(benchmark::State& state) {
  const GaitProblem problem = make(1.0);
  const Eigen::VectorXd& p0 = warm_start();
  double ct = 0;
  int evaluations = 0, value_only = 0;
  bool feasible = false, converged = false;
  for (auto _ : state) {
    const stride::studies::BauerGaitSolve s =
        stride::studies::optimize_bauer_gait(problem, p0, stride::studies::BauerStudyOptions::default_nlp());
    ct = s.gait.energies.c_t;
    evaluations = s.nlp.evaluations;
    value_only = s.nlp.value_only_evaluations;
    feasible = s.feasible;
    converged = s.nlp.status == stride::analysis::NlpStatus::kConverged;
    benchmark::DoNotOptimize(ct);
  }
  state.counters["evaluations"] = evaluations;
  state.counters["value_only_evaluations"] = value_only;
  state.counters["feasible"] = feasible ? 1 : 0;
  state.counters["converged"] = converged ? 1 : 0;
}
BENCHMARK(BM_BauerWarmStartedOptimization)->Unit(benchmark::kMillisecond)->Iterations(1)->Repetitions(3);

// The whole sweep of one robot (13 speeds, no coupling, no verification) on 1 and 2 threads: the
// chains up and down from 1.0 m/s run in parallel; the results must be identical.
void BM_BauerSweep(benchmark::State& state) {
  stride::studies::BauerStudyOptions o;
  o.configurations = {stride::studies::bauer_paper_configurations().front()};
  o.verify = false;
  o.threads = static_cast<int>(state.range(0));
  double ct = 0;
  for (auto _ : state) {
    const auto r = stride::studies::run_bauer_study(o);
    ct = r.configurations.front().ct_mean.value_or(-1.0);
    benchmark::DoNotOptimize(ct);
  }
  state.counters["ct_mean"] = ct;
}
BENCHMARK(BM_BauerSweep)->Arg(1)->Arg(2)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
