/// \file klu_bench.cpp
/// Dense vs banded vs KLU sparse linear solvers of CVODE BDF on a large hybrid system.
///
/// Measures one whole run of the impact chain (models/classic/impact_chain.hpp: N balls,
/// state dimension 2N, half-bandwidth 3, N − 1 impact guards; default parameters, kick 20 m/s
/// on ball 0) from t = 0 to t = 2.0 with CVODE BDF, rtol 1e-8, atol 1e-10, no dense output,
/// for N = 2, 5, 10, 20, 50, 100, 200, 400, 800 (2 and 5 only to locate the dense/KLU
/// crossover; bench/summarize.py fits exponents from N = 10 on) and three linear solvers:
///   `chain/dense/N`   SUNDIALS dense LU with the model's analytic (dense) Jacobian; skipped
///                     above N = 400 (it is O(N³) per factorization);
///   `chain/banded/N`  SUNDIALS band LU, band_upper = band_lower = 3, same analytic Jacobian;
///   `chain/klu/N`     SuiteSparse KLU with the model's sparse Jacobian and pattern;
/// and two diagnostic families that isolate costs the three above hide:
///   `chain/banded_dq/N` band LU with the analytic Jacobian removed (CVODE's banded difference
///                     quotients): the Stride back end passes the banded solver's analytic
///                     Jacobian through an n×n dense scratch, O(N²) per Jacobian evaluation;
///   `chain/klu_diag/N` KLU with explicit zeros added on the diagonal of the pattern: the
///                     model's pattern has no (2i, 2i) entries, and SUNDIALS 6.4.1's
///                     SUNMatScaleAddI_Sparse (M = I − γJ, at every linear-solver setup) then
///                     takes its insertion path, which clears an n-vector per column: O(N²).
///
/// How to read it. "Time" is the wall time of one run, in milliseconds. Counters (per run):
///   N, dim (= 2N), steps, rhs_evals, jac_evals, events (impacts in the run),
///   us_per_step (run time / accepted steps [µs]: the cost of one step, which separates the
///   linear-algebra scaling from the growth of the number of steps and events with N).
/// Each family also gets Google Benchmark's complexity fit (`chain/<solver>_BigO` and `_RMS`
/// rows): O(N) is fitted for banded and KLU, O(N³) for dense; the RMS row says how well the
/// assumed form fits. The wave started by the kick dies out after about 20 impacts, so from
/// N = 50 on the steps (~700) and events (21) hardly change with N and the time per run scales
/// like the cost of one step. Dense is O(N³) per factorization but refactors rarely (a few
/// dozen times per run), so its O(N²) triangular solves dominate up to N = 400.
/// bench/summarize.py fits the actual exponents (log-log least squares) and finds the N where
/// KLU overtakes dense.

#include <benchmark/benchmark.h>

#include <chrono>
#include <memory>
#include <string>

#include "stride/hybrid/simulator.hpp"
#include "stride/models/classic/impact_chain.hpp"

namespace {

using stride::hybrid::LinearSolver;

constexpr double kEndTime = 2.0;
constexpr int kChainSizes[] = {2, 5, 10, 20, 50, 100, 200, 400, 800};
constexpr int kDenseMaxBalls = 400;

/// What is benchmarked: a linear solver, and for the two diagnostic families a modified flow.
enum class Variant {
  kDense,     ///< `chain/dense`: dense LU, analytic dense Jacobian
  kBanded,    ///< `chain/banded`: band LU, analytic Jacobian (written by the model as dense n×n)
  kBandedDq,  ///< `chain/banded_dq`: band LU, no analytic Jacobian: CVODE's banded difference
              ///< quotients (7 rhs calls per Jacobian); diagnostic of the dense-scratch cost
  kKlu,       ///< `chain/klu`: KLU, the model's sparse Jacobian and pattern
  kKluDiag,   ///< `chain/klu_diag`: KLU with explicit zeros added on the pattern's diagonal;
              ///< diagnostic of SUNMatScaleAddI_Sparse's O(n²) insertion of I into a
              ///< pattern without a structural diagonal (SUNDIALS 6.4.1)
};

/// The impact chain as shipped, or modified for a diagnostic variant.
stride::hybrid::HybridSystem make_system(const stride::models::ImpactChainParams& params, Variant variant) {
  stride::hybrid::HybridSystem shipped = stride::models::make_impact_chain(params);
  if (variant != Variant::kBandedDq && variant != Variant::kKluDiag) return shipped;
  stride::hybrid::Mode mode = shipped.mode(0);
  if (variant == Variant::kBandedDq) {
    mode.flow.jacobian = nullptr;
  } else {
    using stride::hybrid::SparseMatrix;
    const Eigen::Index n = mode.dimension;
    SparseMatrix zero_diagonal(n, n);
    zero_diagonal.setIdentity();
    zero_diagonal *= 0.0;  // explicit zeros: Eigen keeps them in the structure
    SparseMatrix pattern = mode.flow.sparsity + zero_diagonal;
    pattern.makeCompressed();
    // The shipped sparse Jacobian on its own pattern, then widened to the new one.
    auto shipped_jacobian = mode.flow.sparse_jacobian;
    SparseMatrix shipped_pattern = mode.flow.sparsity;
    mode.flow.sparse_jacobian = [shipped_jacobian, shipped_pattern, zero_diagonal](
                                    double t, stride::hybrid::VecRef x, SparseMatrix& out) mutable {
      shipped_jacobian(t, x, shipped_pattern);
      out = shipped_pattern + zero_diagonal;
    };
    mode.flow.sparsity = pattern;
  }
  return stride::hybrid::HybridSystem({std::move(mode)});
}

/// `chain/<variant>/N`: one run of the N-ball impact chain per iteration.
void bm_chain(benchmark::State& state, Variant variant) {
  const int balls = static_cast<int>(state.range(0));
  stride::models::ImpactChainParams params;
  params.balls = balls;
  stride::hybrid::SimulatorOptions options;
  options.backend = stride::hybrid::Backend::kCvode;
  options.cvode_method = stride::hybrid::CvodeMethod::kBdf;
  switch (variant) {
    case Variant::kDense:
      options.linear_solver = LinearSolver::kDense;
      break;
    case Variant::kBanded:
    case Variant::kBandedDq:
      options.linear_solver = LinearSolver::kBanded;
      options.band_upper = 3;
      options.band_lower = 3;
      break;
    case Variant::kKlu:
    case Variant::kKluDiag:
      options.linear_solver = LinearSolver::kKlu;
      break;
  }
  options.rtol = 1e-8;
  options.atol = 1e-10;
  options.record_dense_output = false;
  stride::hybrid::Simulator simulator(
      std::make_shared<const stride::hybrid::HybridSystem>(make_system(params, variant)), options);
  const stride::hybrid::Vector x0 = stride::models::impact_chain_initial_state(params);

  stride::hybrid::SimulationResult result;
  double seconds = 0.0;  // wall time inside Simulator::run, summed over the iterations
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    stride::hybrid::SimulationResult r = simulator.run(0, 0.0, x0, kEndTime);
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    benchmark::DoNotOptimize(r.final_state.data());
    state.PauseTiming();  // the old result's destruction is not part of the run
    result = std::move(r);
    state.ResumeTiming();
  }
  if (!result.status.ok()) {
    state.SkipWithError(("run did not end normally: " + result.status.message).c_str());
    return;
  }
  state.SetComplexityN(balls);
  const auto& c = result.counters;
  state.counters["N"] = balls;
  state.counters["dim"] = 2.0 * balls;
  state.counters["steps"] = static_cast<double>(c.steps);
  state.counters["rhs_evals"] = static_cast<double>(c.rhs_evaluations);
  state.counters["jac_evals"] = static_cast<double>(c.jacobian_evaluations);
  state.counters["events"] = static_cast<double>(result.trajectory.events.size());
  state.counters["us_per_step"] =
      1e6 * seconds / static_cast<double>(state.iterations()) / static_cast<double>(c.steps);
}

/// Registers `chain/<name>/N` for every N up to `max_balls`.
void register_family(const char* name, Variant variant, int max_balls, benchmark::BigO complexity) {
  auto* family = benchmark::RegisterBenchmark((std::string("chain/") + name).c_str(), bm_chain, variant);
  for (const int balls : kChainSizes) {
    if (balls <= max_balls) family->Arg(balls);
  }
  family->Unit(benchmark::kMillisecond)->Complexity(complexity);
}

}  // namespace

int main(int argc, char** argv) {
  constexpr int kAll = 1 << 30;
  register_family("dense", Variant::kDense, kDenseMaxBalls, benchmark::oNCubed);
  register_family("banded", Variant::kBanded, kAll, benchmark::oN);
  register_family("klu", Variant::kKlu, kAll, benchmark::oN);
  register_family("banded_dq", Variant::kBandedDq, kAll, benchmark::oN);
  register_family("klu_diag", Variant::kKluDiag, kAll, benchmark::oN);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
