/// \file monodromy_bench.cpp
/// Cost of the two monodromy methods of issue #3 against one Poincaré-map evaluation.
///
/// (a) analysis::jacobian_finite_differences (central differences of the map: 2(n−1) + 1 map
///     evaluations) and (b) analysis::jacobian_variational (one simulation of the augmented
///     system x' = f, Φ' = (∂f/∂x) Φ of dimension n + n², saltation matrices at the events),
/// for states of dimension n = 4, 10, 20. Target of the issue: (b) costs at most 3 map
/// evaluations for n ≤ 10.
///
/// Test system: a chain of m = n/2 coupled damped oscillators, state
/// x = (q_0, p_0, q_1, p_1, ..., q_{m−1}, p_{m−1}),
///   q_i' = p_i,
///   p_i' = −ω_i² q_i − 2 ζ ω_i p_i + κ (q_{i−1} − q_i) + κ (q_{i+1} − q_i)   (missing
///          neighbours dropped), ω_i = 1 + 0.25 i, ζ = 0.05, κ = 0.1;
/// oscillator 0 carries the section guard q_0 ↓ 0 with the linear reset p_0 ← c p_0,
/// p_j ← p_j + b_j p_0 (j ≥ 1, the pre-reset p_0), c = 0.9, b_j = 0.4 / j. The section is this
/// event (Section::event("chain", "kick")), the map is evaluated at
/// x₀ = (0, −1, 0.3·(−1)^i / i, −0.2 / i, ...), and the return time is about one period of
/// oscillator 0 (≈ 2π / √(1 + κ)). Guard gradient and reset Jacobian are always given.
///
/// Variants of the model:
///   analytic      Flow::jacobian given (the tridiagonal-block chain Jacobian);
///   numeric_jac   no Flow::jacobian: CVODE BDF uses its difference-quotient Jacobian for the
///                 map, and the variational system computes ∂f/∂x by central differences
///                 (2n flow evaluations) at every right-hand-side call.
/// Integrators (rtol 1e-10, atol 1e-12):
///   cvode_bdf       CVODE BDF, dense linear solver (the default options);
///   cvode_adams     CVODE Adams with fixed-point iteration (no linear solver);
///   cvode_bdf_band  diagnostic: CVODE BDF with the banded solver at half-bandwidth n − 1. For
///                   the map this is a full band (dense); for the augmented system it covers
///                   exactly the block-diagonal Newton Jacobian that variational.cpp supplies,
///                   so the LU of the n(n+1)-dimensional Newton matrix costs O(n⁴) instead of
///                   the dense O(n⁶).
///
/// Benchmarks `monodromy/<op>/<variant>/<integrator>/<n>`, op ∈ {map, fd, variational}; the
/// benchmark time is the wall time of one call (manual timing). Counters:
///   map_us, map_cpu_us  (fd, variational) mean wall and thread-CPU time of one
///                     map.evaluate(x₀), measured interleaved with the timed calls (one
///                     evaluation after each), so the ratios below come from the same stretch of
///                     the same run;
///   a_in_map_evals    (fd) CPU time of (a) / CPU time of one map evaluation: ≈ 2(n−1) + 1;
///   b_in_map_evals    (variational) the same for (b): the target is ≤ 3 for n ≤ 10;
///   *_wall            the same ratios from wall time (noisier on a shared machine: a
///                     preempted thread's wall clock runs on, its CPU clock does not);
///   map_evaluations   simulations spent by the method (MapJacobian::map_evaluations);
///   augmented_dim     (variational) n + n², the dimension of the variational system;
///   max_abs_diff_ab   max |J_a − J_b| over the (n−1)×(n−1) chart Jacobians (sanity; computed
///                     once per configuration, untimed);
///   max_abs_jac       max |J_b|, the scale of the difference above;
///   max_abs_err_exact max |J − J_exact| of this method's chart Jacobian against the closed form
///                     (exact_chart_monodromy: the system is linear between events);
///   return_time       (map) the return time [s].
/// bench/summarize.py prints the ratio table.

#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <ctime>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <tuple>
#include <unsupported/Eigen/MatrixFunctions>
#include <vector>

#include "stride/analysis/monodromy.hpp"
#include "stride/analysis/poincare.hpp"

namespace {

using stride::hybrid::HybridSystem;
using stride::hybrid::MatOut;
using stride::hybrid::Matrix;
using stride::hybrid::VecOut;
using stride::hybrid::VecRef;
using stride::hybrid::Vector;

constexpr double kRtol = 1e-10;
constexpr double kAtol = 1e-12;
constexpr double kDamping = 0.05;     // ζ
constexpr double kCoupling = 0.1;     // κ [1/s²]
constexpr double kRestitution = 0.9;  // c
constexpr double kKick = 0.4;         // b_j = kKick / j

/// Natural frequency of oscillator i [rad/s].
double omega(int i) { return 1.0 + 0.25 * i; }

/// Whether the model supplies Flow::jacobian.
enum class JacobianVariant { kAnalytic, kNumeric };

/// One integrator configuration under test.
struct IntegratorCase {
  const char* name;
  stride::hybrid::CvodeMethod method;
  stride::hybrid::LinearSolver linear_solver;
};

const std::vector<IntegratorCase>& integrator_cases() {
  using stride::hybrid::CvodeMethod;
  using stride::hybrid::LinearSolver;
  static const std::vector<IntegratorCase> cases = {
      {"cvode_bdf", CvodeMethod::kBdf, LinearSolver::kDense},
      {"cvode_adams", CvodeMethod::kAdams, LinearSolver::kDense},
      {"cvode_bdf_band", CvodeMethod::kBdf, LinearSolver::kBanded},
  };
  return cases;
}

/// The oscillator chain of dimension n (even, ≥ 4) as a one-mode hybrid system "chain" with
/// the guard "kick" (q_0 ↓ 0).
std::shared_ptr<const HybridSystem> make_chain(int n, JacobianVariant variant) {
  if (n < 4 || n % 2 != 0) throw std::invalid_argument("make_chain: expected an even n >= 4");
  const int m = n / 2;
  stride::hybrid::Mode mode;
  mode.name = "chain";
  mode.dimension = n;
  mode.flow.rhs = [m](double, VecRef x, VecOut dx) {
    for (int i = 0; i < m; ++i) {
      const double q = x[2 * i];
      const double p = x[2 * i + 1];
      const double w = omega(i);
      double force = -w * w * q - 2.0 * kDamping * w * p;
      if (i > 0) force += kCoupling * (x[2 * (i - 1)] - q);
      if (i + 1 < m) force += kCoupling * (x[2 * (i + 1)] - q);
      dx[2 * i] = p;
      dx[2 * i + 1] = force;
    }
  };
  if (variant == JacobianVariant::kAnalytic) {
    // Called on a zeroed matrix (CVODE back end and variational.cpp both zero it first).
    mode.flow.jacobian = [m](double, VecRef, MatOut jac) {
      for (int i = 0; i < m; ++i) {
        const double w = omega(i);
        int neighbours = 0;
        if (i > 0) {
          jac(2 * i + 1, 2 * (i - 1)) = kCoupling;
          ++neighbours;
        }
        if (i + 1 < m) {
          jac(2 * i + 1, 2 * (i + 1)) = kCoupling;
          ++neighbours;
        }
        jac(2 * i, 2 * i + 1) = 1.0;
        jac(2 * i + 1, 2 * i) = -w * w - kCoupling * neighbours;
        jac(2 * i + 1, 2 * i + 1) = -2.0 * kDamping * w;
      }
    };
  }
  stride::hybrid::Guard guard;
  guard.name = "kick";
  guard.direction = stride::hybrid::Crossing::kFalling;
  guard.function = [](double, VecRef x) { return x[0]; };
  guard.gradient = [](double, VecRef, VecOut grad) {
    grad.setZero();
    grad[0] = 1.0;
  };
  guard.reset = [m](double, VecRef x) {
    Vector y = x;
    y[1] = kRestitution * x[1];
    for (int j = 1; j < m; ++j) y[2 * j + 1] += kKick / j * x[1];
    return y;
  };
  guard.reset_jacobian = [m](double, VecRef, MatOut jac) {
    jac.setIdentity();
    jac(1, 1) = kRestitution;
    for (int j = 1; j < m; ++j) jac(2 * j + 1, 1) = kKick / j;
  };
  mode.guards.push_back(std::move(guard));
  return std::make_shared<const HybridSystem>(std::vector<stride::hybrid::Mode>{std::move(mode)});
}

/// The section state x₀ = (0, −1, 0.3·(−1)^i / i, −0.2 / i, ...).
Vector initial_state(int n) {
  Vector x = Vector::Zero(n);
  x[1] = -1.0;
  for (int i = 1; i < n / 2; ++i) {
    x[2 * i] = 0.3 * (i % 2 == 0 ? 1.0 : -1.0) / i;
    x[2 * i + 1] = -0.2 / i;
  }
  return x;
}

/// The Poincaré map of the chain at the benchmark's tolerances, reference set at x₀.
std::unique_ptr<stride::analysis::PoincareMap> make_map(int n, JacobianVariant variant,
                                                        const IntegratorCase& integrator) {
  stride::analysis::PoincareOptions options;
  options.simulator.cvode_method = integrator.method;
  options.simulator.linear_solver = integrator.linear_solver;
  if (integrator.linear_solver == stride::hybrid::LinearSolver::kBanded) {
    options.simulator.band_upper = n - 1;
    options.simulator.band_lower = n - 1;
  }
  options.simulator.rtol = kRtol;
  options.simulator.atol = kAtol;
  options.max_time = 50.0;
  auto map = std::make_unique<stride::analysis::PoincareMap>(
      make_chain(n, variant), stride::analysis::Section::event("chain", "kick"), options);
  map->set_reference(initial_state(n));
  return map;
}

/// The chart monodromy in closed form. The flow and the reset are linear (ẋ = A x,
/// x⁺ = R x) and the section is q_0 = 0, so from x₀ the full-state monodromy is
///   M = Π · exp(A T) · S₀,  S₀ = R + (f⁺ − R f⁻) e₀ᵀ / f⁻_0,  Π = I − f e₀ᵀ / f_0,
/// with f⁻ = A x₀, f⁺ = A R x₀, f = A x(T), x(T) = exp(A T) R x₀ and T the return time (taken
/// from a map evaluation); the chart (dropping q_0) monodromy is M[1:, 1:].
Matrix exact_chart_monodromy(int n, double period) {
  const auto sys = make_chain(n, JacobianVariant::kAnalytic);
  const auto& mode = sys->mode(0);
  const Vector x0 = initial_state(n);
  Matrix a = Matrix::Zero(n, n);
  mode.flow.jacobian(0.0, x0, a);
  Matrix r = Matrix::Zero(n, n);
  mode.guards[0].reset_jacobian(0.0, x0, r);
  const Vector f_minus = a * x0;
  const Vector f_plus = a * r * x0;
  Matrix s0 = r;
  s0.col(0) += (f_plus - r * f_minus) / f_minus[0];
  const Matrix flow = (a * period).exp();
  const Vector f = a * (flow * r * x0);
  Matrix projection = Matrix::Identity(n, n);
  projection.col(0) -= f / f[0];
  return (projection * flow * s0).bottomRightCorner(n - 1, n - 1);
}

/// Accuracy of one configuration: max |J_a − J_b|, max |J_b|, and the max errors of J_a and
/// J_b against exact_chart_monodromy. Computed once (untimed) and cached, since Google
/// Benchmark calls a benchmark function several times.
struct Agreement {
  double diff_ab = std::nan("");
  double scale = std::nan("");
  double err_a = std::nan("");
  double err_b = std::nan("");
};

Agreement agreement(int n, JacobianVariant variant, const IntegratorCase& integrator) {
  static std::map<std::tuple<int, int, std::string>, Agreement> cache;
  const auto key = std::make_tuple(n, static_cast<int>(variant), std::string(integrator.name));
  if (auto it = cache.find(key); it != cache.end()) return it->second;
  auto map = make_map(n, variant, integrator);
  const Vector x0 = initial_state(n);
  const auto a = stride::analysis::jacobian_finite_differences(*map, x0);
  const auto b = stride::analysis::jacobian_variational(*map, x0);
  Agreement out;
  if (a.ok() && b.ok()) {
    const Matrix exact = exact_chart_monodromy(n, a.return_time);
    out.diff_ab = (a.chart - b.chart).cwiseAbs().maxCoeff();
    out.scale = b.chart.cwiseAbs().maxCoeff();
    out.err_a = (a.chart - exact).cwiseAbs().maxCoeff();
    out.err_b = (b.chart - exact).cwiseAbs().maxCoeff();
  }
  cache[key] = out;
  return out;
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

/// CPU time of the calling thread [s] (not advanced while the thread is preempted, so ratios
/// of it survive a loaded machine better than wall-time ratios).
double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

/// `monodromy/map/...`: one map evaluation.
void bm_map(benchmark::State& state, int n, JacobianVariant variant, const IntegratorCase& integrator) {
  auto map = make_map(n, variant, integrator);
  const Vector x0 = initial_state(n);
  stride::analysis::PoincareReturn r;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    r = map->evaluate(x0);
    state.SetIterationTime(seconds_since(start));
    benchmark::DoNotOptimize(r.state.data());
  }
  if (!r.ok()) {
    state.SkipWithError(("map evaluation failed: " + r.message).c_str());
    return;
  }
  state.counters["return_time"] = r.return_time;
  state.counters["events"] = r.events;
}

/// Which monodromy method a benchmark times.
enum class Method { kFiniteDifferences, kVariational };

/// `monodromy/fd/...` and `monodromy/variational/...`: one Jacobian by (a) or (b), with one
/// untimed-by-the-benchmark but separately timed map evaluation after each call as the
/// reference of the ratio counters.
void bm_jacobian(benchmark::State& state, int n, JacobianVariant variant, const IntegratorCase& integrator,
                 Method method) {
  const Agreement accuracy = agreement(n, variant, integrator);
  auto map = make_map(n, variant, integrator);
  const Vector x0 = initial_state(n);
  stride::analysis::MapJacobian jac;
  bool map_ok = true;
  double method_seconds = 0.0;
  double map_seconds = 0.0;
  double method_cpu = 0.0;
  double map_cpu = 0.0;
  for (auto _ : state) {
    auto start = std::chrono::steady_clock::now();
    double cpu = thread_cpu_seconds();
    jac = method == Method::kVariational ? stride::analysis::jacobian_variational(*map, x0)
                                         : stride::analysis::jacobian_finite_differences(*map, x0);
    const double elapsed = seconds_since(start);
    method_cpu += thread_cpu_seconds() - cpu;
    state.SetIterationTime(elapsed);
    method_seconds += elapsed;
    benchmark::DoNotOptimize(jac.chart.data());
    start = std::chrono::steady_clock::now();
    cpu = thread_cpu_seconds();
    const auto r = map->evaluate(x0);
    map_seconds += seconds_since(start);
    map_cpu += thread_cpu_seconds() - cpu;
    map_ok = map_ok && r.ok();
    benchmark::DoNotOptimize(r.state.data());
  }
  if (!jac.ok() || !map_ok) {
    state.SkipWithError(("Jacobian failed: " + jac.message).c_str());
    return;
  }
  const std::string ratio = method == Method::kVariational ? "b_in_map_evals" : "a_in_map_evals";
  state.counters["map_us"] = 1e6 * map_seconds / static_cast<double>(state.iterations());
  state.counters["map_cpu_us"] = 1e6 * map_cpu / static_cast<double>(state.iterations());
  state.counters[ratio] = method_cpu / map_cpu;
  state.counters[ratio + "_wall"] = method_seconds / map_seconds;
  state.counters["map_evaluations"] = jac.map_evaluations;
  if (method == Method::kVariational) state.counters["augmented_dim"] = n + n * n;
  state.counters["max_abs_diff_ab"] = accuracy.diff_ab;
  state.counters["max_abs_jac"] = accuracy.scale;
  state.counters["max_abs_err_exact"] = method == Method::kVariational ? accuracy.err_b : accuracy.err_a;
}

}  // namespace

int main(int argc, char** argv) {
  const std::pair<const char*, JacobianVariant> variants[] = {
      {"analytic", JacobianVariant::kAnalytic},
      {"numeric_jac", JacobianVariant::kNumeric},
  };
  for (const int n : {4, 10, 20}) {
    for (const auto& [vname, variant] : variants) {
      for (const IntegratorCase& integrator : integrator_cases()) {
        const std::string suffix = std::string("/") + vname + "/" + integrator.name + "/" + std::to_string(n);
        benchmark::RegisterBenchmark(("monodromy/map" + suffix).c_str(), bm_map, n, variant, integrator)
            ->UseManualTime()
            ->Unit(benchmark::kMillisecond);
        benchmark::RegisterBenchmark(("monodromy/fd" + suffix).c_str(), bm_jacobian, n, variant, integrator,
                                     Method::kFiniteDifferences)
            ->UseManualTime()
            ->Unit(benchmark::kMillisecond);
        benchmark::RegisterBenchmark(("monodromy/variational" + suffix).c_str(), bm_jacobian, n, variant,
                                     integrator, Method::kVariational)
            ->UseManualTime()
            ->Unit(benchmark::kMillisecond);
      }
    }
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
