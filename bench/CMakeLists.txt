# Google Benchmark programs (built when STRIDE_BUILD_BENCH is ON; run them with
# bench/run_benchmarks.sh, which also writes bench/results/*.json and SUMMARY.txt).
find_package(benchmark REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# bench_events: cost of an event (wall time, RHS and guard evaluations per event) on every
# back end, and the overhead of event location (pass-through vs restart vs no guard).
add_executable(bench_events events_bench.cpp)
target_link_libraries(bench_events PRIVATE stride_hybrid stride_models benchmark::benchmark stride_warnings)

# bench_klu: the impact chain at growing N with CVODE BDF and the dense, banded and KLU
# linear solvers, with Google Benchmark's complexity fit.
add_executable(bench_klu klu_bench.cpp)
target_link_libraries(bench_klu PRIVATE stride_hybrid stride_models benchmark::benchmark stride_warnings)

# bench_monodromy: monodromy by finite differences (a) vs variational equations (b) against one
# Poincaré-map evaluation, on an oscillator chain of dimension 4, 10, 20 (issue #3).
add_executable(bench_monodromy monodromy_bench.cpp)
target_link_libraries(bench_monodromy PRIVATE stride_analysis benchmark::benchmark stride_warnings)

# bench_basin: basin-of-attraction throughput (trajectories per second) with 1 and 2 threads
# (issue #3); bench/run_basin_benchmarks.sh adds 2 MPI ranks of `stride basin` and the ratios.
add_executable(bench_basin basin_bench.cpp)
target_link_libraries(bench_basin PRIVATE stride_analysis stride_models benchmark::benchmark stride_warnings)

# bench_hzd: M(q), Coriolis, the IO-linearizing control, one closed-loop step of the 5-link
# walker (CVODE) and one closed-form HZD evaluation (issue: planar multibody and HZD);
# `bench_hzd --export-peer FILE` feeds the scipy peer (bench/peers/run_walker_peer.sh);
# hzd_monodromy_bench.cpp: the monodromy of its periodic orbit, exact derivatives against
# differences (`bench_hzd --report-monodromy FILE`); bench/peers/run_walker_generalisation.sh
# compares the step against a pre-issue-12 bench_hzd.
add_executable(bench_hzd hzd_bench.cpp hzd_monodromy_bench.cpp)
target_link_libraries(bench_hzd PRIVATE stride_analysis stride_models benchmark::benchmark stride_warnings)

# bench_vslip_feet: the V-SLIP with feet closed loop (issue #4): the reference's Fourier series,
# the RHS of both phases, one step and one Poincaré map with CVODE BDF and Adams;
# `bench_vslip_feet --export-peer FILE` feeds the scipy peer (bench/peers/run_vslip_feet_peer.sh);
# the peer's input is written by the header-only vslip_feet_peer_input.hpp (nlohmann::json).
add_executable(bench_vslip_feet vslip_feet_bench.cpp)
target_link_libraries(bench_vslip_feet PRIVATE stride_analysis stride_models benchmark::benchmark
                      nlohmann_json::nlohmann_json stride_warnings)

# bench_bauer: the Bauer2016 trajectory optimization: one objective, one exact gradient against
# forward differences, and one warm-started SLSQP optimization at 1.0 m/s (n_α = 21, n_θ = 401).
add_executable(bench_bauer bauer_optimization_bench.cpp)
target_link_libraries(bench_bauer PRIVATE stride_studies stride_models benchmark::benchmark stride_warnings)

# farrell_step_bench: the Farrell reproduction (issue 15): one closed-form gait evaluation, one
# exact gradient, one 15-parameter SLSQP optimization at 1.25 m/s and one full-model step (CVODE);
# `farrell_step_bench --write-input FILE` feeds the scipy peer (bench/run_farrell_peer.sh).
add_executable(farrell_step_bench farrell_bench.cpp)
target_link_libraries(farrell_step_bench PRIVATE stride_studies stride_models benchmark::benchmark
                      nlohmann_json::nlohmann_json stride_warnings)
