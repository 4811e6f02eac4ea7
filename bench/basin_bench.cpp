// Basin throughput (issue #3): trajectories (basin samples, each up to `max_steps` Poincaré-map
// evaluations) per second with 1 and 2 worker threads, on the rimless wheel of
// scenarios/rimless_wheel.toml (10 spokes, slope 0.08, CVODE BDF, rtol 1e-10) along the
// pre-impact speed line ω⁻ ∈ [0, 4]. The thread ratio is computed by bench/run_basin_benchmarks.sh
// from one run, which also times 2 MPI ranks of `stride basin` against one.
#include <benchmark/benchmark.h>

#include "stride/analysis/basin.hpp"
#include "stride/models/classic/rimless_wheel.hpp"

namespace {

using stride::analysis::BasinOptions;

struct Wheel {
  stride::models::RimlessWheelParams params;
  stride::analysis::PoincareMapFactory factory;
  stride::hybrid::Vector orbit;
  Wheel() {
    params.spokes = 10;
    params.slope = 0.08;
    stride::analysis::PoincareOptions o;
    o.simulator.rtol = 1e-10;
    o.simulator.atol = 1e-12;
    o.failure_guards = {"roll_back"};
    o.max_time = 20.0;
    auto sys =
        std::make_shared<const stride::hybrid::HybridSystem>(stride::models::make_rimless_wheel(params));
    factory =
        stride::analysis::make_map_factory(sys, stride::analysis::Section::event("stance", "impact"), o);
    orbit = stride::hybrid::Vector{
        {params.slope + params.half_angle(), stride::models::rimless_wheel_fixed_point(params)}};
  }
};

void BM_BasinThroughput(benchmark::State& state) {
  static const Wheel wheel;
  BasinOptions o;
  o.axes = {0};
  o.lower = {0.0};
  o.upper = {4.0};
  o.resolution = {200};
  o.max_steps = 60;
  o.tolerance = 1e-6;
  o.threads = static_cast<int>(state.range(0));
  long samples = 0, map_steps = 0;
  for (auto _ : state) {
    const auto r = stride::analysis::basin_of_attraction(wheel.factory, wheel.orbit, o);
    samples += static_cast<long>(r.samples.size());
    for (const auto& s : r.samples) map_steps += s.steps;
    benchmark::DoNotOptimize(r.basin_fraction);
  }
  state.counters["trajectories_per_second"] =
      benchmark::Counter(static_cast<double>(samples), benchmark::Counter::kIsRate);
  state.counters["map_evaluations_per_second"] =
      benchmark::Counter(static_cast<double>(map_steps), benchmark::Counter::kIsRate);
  state.counters["threads"] = static_cast<double>(o.threads);
}
BENCHMARK(BM_BasinThroughput)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
