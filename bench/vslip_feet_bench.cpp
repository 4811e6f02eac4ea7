// bench_vslip_feet: cost of the V-SLIP with feet closed loop (Visser et al., "Bipedal locomotion
// using variable stiffness actuation", Sec. IV, eqs. (11)–(14), Proposition 2; double support:
// Proposition 1, eqs. (5), (9), (10)) on the paper's reference gait (Table I, 1.18 m/s, 16
// harmonics): the reference's Fourier series, the single- and double-support right-hand sides,
// one simulated step (lift-off to lift-off) and one Poincaré-map evaluation on the lift-off
// section, with CVODE BDF, CVODE Adams and Boost.Odeint Dormand–Prince 5 (issue #4,
// "Benchmarks").
//
//   bench_vslip_feet [Google Benchmark flags]
//   bench_vslip_feet --export-peer FILE [--repeats N]
//       writes the input of the scipy peer (bench/peers/vslip_feet_peer.py; the layout of
//       vslip_feet_peer_input.hpp, written with nlohmann::json) plus Stride's own results of the
//       same step and map and its wall time per step and per map (median of N repetitions, each
//       integrator);
//       bench/peers/run_vslip_feet_peer.sh runs both sides and writes VSLIP_FEET_PEER.txt.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "peer_main.hpp"
#include "stride/analysis/poincare.hpp"
#include "stride/models/slip/vslip_feet.hpp"
#include "vslip_feet_peer_input.hpp"

namespace {

namespace slip = stride::models::slip;
namespace hybrid = stride::hybrid;
namespace analysis = stride::analysis;

// rtol/atol of the step and the map, the same in the peer (its defaults).
constexpr double kRtol = 1e-8;
constexpr double kAtol = 1e-10;

struct Setup {
  slip::VslipFeetParams params;
  std::unique_ptr<slip::ReferenceGait> gait;
  slip::HipReference reference;
  std::shared_ptr<const hybrid::HybridSystem> step_system;  // ends at each lift-off
  std::shared_ptr<const hybrid::HybridSystem> map_system;
  Eigen::VectorXd start;    // single support just after a lift-off from the reference
  Eigen::VectorXd section;  // double support just before the third lift-off from `start`
  Eigen::VectorXd band;     // a double-support state inside the band (for the RHS benchmark)
};

/// The three integrators compared: CVODE BDF (Newton, dense difference-quotient Jacobian), CVODE
/// Adams (fixed-point iteration) and Boost.Odeint's Dormand–Prince 5(4) with dense output (events
/// located on the interpolant), all at rtol 1e-8, atol 1e-10.
enum class Integrator { kBdf, kAdams, kDopri5 };

const char* integrator_key(Integrator i) {
  switch (i) {
    case Integrator::kBdf:
      return "bdf";
    case Integrator::kAdams:
      return "adams";
    case Integrator::kDopri5:
      return "dopri5";
  }
  return "";
}

hybrid::SimulatorOptions options(Integrator integrator) {
  hybrid::SimulatorOptions o;
  o.rtol = kRtol;
  o.atol = kAtol;
  o.record_dense_output = false;
  if (integrator == Integrator::kAdams) o.cvode_method = hybrid::CvodeMethod::kAdams;
  if (integrator == Integrator::kDopri5) {
    o.backend = hybrid::Backend::kOdeint;
    o.odeint_stepper = hybrid::OdeintStepper::kDormandPrince5;
  }
  return o;
}

const Setup& setup() {
  static const Setup s = [] {
    Setup r;
    r.gait =
        std::make_unique<slip::ReferenceGait>(slip::make_reference_gait(stride::models::slip::SlipParams{}));
    r.reference = slip::hip_reference(*r.gait);
    r.step_system = std::make_shared<const hybrid::HybridSystem>(
        slip::make_vslip_feet(r.params, r.reference, {.terminal_lift_off = true}));
    r.map_system = std::make_shared<const hybrid::HybridSystem>(slip::make_vslip_feet(r.params, r.reference));
    const Eigen::VectorXd lo = slip::reference_lift_off_state(r.params, r.reference);
    r.start = slip::feet_lift_off_map(r.params, r.reference.step_length, lo);
    hybrid::Simulator sim(*r.map_system, options(Integrator::kBdf));
    const hybrid::SimulationResult run = sim.run("single_support", 0.0, r.start, 20.0);
    int count = 0;
    for (const auto& e : run.trajectory.events) {
      if (e.guard_name == "touchdown" && r.band.size() == 0) r.band = e.state_after;
      if (e.guard_name == "lift_off" && ++count == 3) {
        r.section = e.state_before;
        break;
      }
    }
    if (r.section.size() == 0 || r.band.size() == 0) {
      std::fprintf(stderr, "bench_vslip_feet: the closed loop did not walk 3 steps: %s\n",
                   run.status.message.c_str());
      std::exit(1);
    }
    return r;
  }();
  return s;
}

// The reference's height series (16 harmonics) as the controllers consume it: value, slope and
// curvature at one q1 by three separate sums (FourierSeries::value / derivative /
// second_derivative).
void BM_FourierThreeSums(benchmark::State& state) {
  const slip::FourierSeries& f = setup().gait->height_series();
  double x = 0.11;
  for (auto _ : state) {
    const double v = f.value(x) + f.derivative(x) + f.second_derivative(x);
    benchmark::DoNotOptimize(v);
    x += 1e-9;
  }
}
BENCHMARK(BM_FourierThreeSums);

// The same three numbers in one pass (FourierSeries::evaluate: one sincos and the angle-addition
// recurrence).
void BM_FourierOnePass(benchmark::State& state) {
  const slip::FourierSeries& f = setup().gait->height_series();
  double x = 0.11;
  for (auto _ : state) {
    const slip::FourierSample s = f.evaluate(x);
    benchmark::DoNotOptimize(s);
    x += 1e-9;
  }
}
BENCHMARK(BM_FourierOnePass);

// The closed-loop single-support RHS, eq. (13) with the Proposition 2 input eq. (14).
void BM_SingleSupportRhs(benchmark::State& state) {
  const Setup& s = setup();
  const auto& flow = s.map_system->mode(s.map_system->mode_index("single_support")).flow;
  Eigen::VectorXd dx(s.start.size());
  for (auto _ : state) {
    flow.rhs(0.0, s.start, dx);
    benchmark::DoNotOptimize(dx.data());
  }
}
BENCHMARK(BM_SingleSupportRhs);

// The closed-loop double-support RHS in the band (Proposition 1, eq. (9)).
void BM_DoubleSupportRhs(benchmark::State& state) {
  const Setup& s = setup();
  const auto& flow = s.map_system->mode(s.map_system->mode_index("double_support_band")).flow;
  Eigen::VectorXd dx(s.band.size());
  for (auto _ : state) {
    flow.rhs(0.0, s.band, dx);
    benchmark::DoNotOptimize(dx.data());
  }
}
BENCHMARK(BM_DoubleSupportRhs);

// The single-support guard vector (touchdown, flight, fall) at one state.
void BM_SingleSupportGuards(benchmark::State& state) {
  const Setup& s = setup();
  const auto& guards = s.map_system->mode(s.map_system->mode_index("single_support")).guards;
  for (auto _ : state) {
    double v = 0.0;
    for (const auto& g : guards) v += g.function(0.0, s.start);
    benchmark::DoNotOptimize(v);
  }
}
BENCHMARK(BM_SingleSupportGuards);

// One step: single support from just after a lift-off, touchdown, double support, next lift-off.
void step_benchmark(benchmark::State& state, Integrator integrator) {
  const Setup& s = setup();
  hybrid::Simulator sim(*s.step_system, options(integrator));
  long rhs = 0, runs = 0;
  for (auto _ : state) {
    const auto r = sim.run(0, 0.0, s.start, 20.0);
    benchmark::DoNotOptimize(r.final_time);
    rhs += r.counters.rhs_evaluations;
    ++runs;
  }
  state.counters["rhs_per_step"] = static_cast<double>(rhs) / static_cast<double>(std::max(1L, runs));
}
void BM_StepBdf(benchmark::State& state) { step_benchmark(state, Integrator::kBdf); }
void BM_StepAdams(benchmark::State& state) { step_benchmark(state, Integrator::kAdams); }
void BM_StepDopri5(benchmark::State& state) { step_benchmark(state, Integrator::kDopri5); }
BENCHMARK(BM_StepBdf)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_StepAdams)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_StepDopri5)->Unit(benchmark::kMicrosecond);

analysis::PoincareMap make_map(Integrator integrator) {
  analysis::PoincareOptions po;
  po.simulator = options(integrator);
  return analysis::PoincareMap(setup().map_system,
                               analysis::Section::event("double_support_band", "lift_off"), po);
}

// One Poincaré-map evaluation on the lift-off section (double support just before a lift-off to
// the next such state).
void map_benchmark(benchmark::State& state, Integrator integrator) {
  analysis::PoincareMap map = make_map(integrator);
  for (auto _ : state) {
    const auto r = map.evaluate(setup().section);
    benchmark::DoNotOptimize(r.return_time);
  }
}
void BM_PoincareMapBdf(benchmark::State& state) { map_benchmark(state, Integrator::kBdf); }
void BM_PoincareMapAdams(benchmark::State& state) { map_benchmark(state, Integrator::kAdams); }
void BM_PoincareMapDopri5(benchmark::State& state) { map_benchmark(state, Integrator::kDopri5); }
BENCHMARK(BM_PoincareMapBdf)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PoincareMapAdams)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PoincareMapDopri5)->Unit(benchmark::kMicrosecond);

/// Wall and thread-CPU seconds of one call, medians over the repetitions (the CPU time is the
/// robust number on a shared machine; the peer reports both the same way).
struct Timing {
  double wall = 0.0;
  double cpu = 0.0;
};

double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

template <class F>
Timing median_seconds(int repeats, F&& f) {
  std::vector<double> wall, cpu;
  for (int i = 0; i < repeats; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = thread_cpu_seconds();
    f();
    cpu.push_back(thread_cpu_seconds() - c0);
    wall.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(wall.begin(), wall.end());
  std::sort(cpu.begin(), cpu.end());
  return {wall[wall.size() / 2], cpu[cpu.size() / 2]};
}

nlohmann::ordered_json json_vector(const Eigen::VectorXd& v) {
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v(i));
  return a;
}

int export_peer(const char* path, int repeats) {
  const Setup& s = setup();
  // The peer's input, then Stride's own results of the same step and map (read by
  // bench/peers/run_vslip_feet_peer.sh, ignored by the peer).
  nlohmann::ordered_json out = stride::bench::vslip_feet_peer_input(s.params, *s.gait, s.start, s.section);
  out["rtol"] = kRtol;
  out["atol"] = kAtol;
  out["stride_repeats"] = repeats;
  // The lift-off reset of the section state: a plain run from it to the next lift-off is the
  // Poincaré map's trajectory (for its RHS count).
  const Eigen::VectorXd after = slip::feet_lift_off_map(s.params, s.reference.step_length, s.section);
  for (const Integrator integrator : {Integrator::kBdf, Integrator::kAdams, Integrator::kDopri5}) {
    const std::string key = integrator_key(integrator);
    hybrid::Simulator sim(*s.step_system, options(integrator));
    const hybrid::SimulationResult step = sim.run(0, 0.0, s.start, 20.0);
    if (step.trajectory.events.empty() || step.trajectory.events.back().guard_name != "lift_off") {
      std::fprintf(stderr, "bench_vslip_feet: %s: the step did not end with a lift-off: %s\n", key.c_str(),
                   step.status.message.c_str());
      return 1;
    }
    const Timing step_s =
        median_seconds(repeats, [&] { benchmark::DoNotOptimize(sim.run(0, 0.0, s.start, 20.0)); });
    analysis::PoincareMap map = make_map(integrator);
    const analysis::PoincareReturn ret = map.evaluate(s.section);
    if (!ret.ok()) {
      std::fprintf(stderr, "bench_vslip_feet: %s: the Poincaré map failed: %s\n", key.c_str(),
                   ret.message.c_str());
      return 1;
    }
    const Timing map_s = median_seconds(repeats, [&] { benchmark::DoNotOptimize(map.evaluate(s.section)); });
    const long map_rhs = sim.run(0, 0.0, after, 20.0).counters.rhs_evaluations;
    nlohmann::ordered_json r;
    r["step_state"] = json_vector(step.final_state);
    r["step_time"] = step.final_time;
    r["step_seconds"] = step_s.wall;
    r["step_cpu_seconds"] = step_s.cpu;
    r["step_rhs_evaluations"] = static_cast<long>(step.counters.rhs_evaluations);
    r["map_state"] = json_vector(ret.state);
    r["map_time"] = ret.return_time;
    r["map_seconds"] = map_s.wall;
    r["map_cpu_seconds"] = map_s.cpu;
    r["map_rhs_evaluations"] = map_rhs;
    out[key] = std::move(r);
    std::printf("bench_vslip_feet: %-6s step %.4g ms CPU (%ld RHS), map %.4g ms CPU (median of %d)\n",
                key.c_str(), step_s.cpu * 1e3, static_cast<long>(step.counters.rhs_evaluations),
                map_s.cpu * 1e3, repeats);
  }
  std::ofstream f(path);
  f << out.dump(1) << "\n";
  f.close();
  if (!f) {
    std::fprintf(stderr, "bench_vslip_feet: cannot write %s\n", path);
    return 1;
  }
  std::printf("bench_vslip_feet: wrote %s\n", path);
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return stride::bench::peer_main(argc, argv, export_peer); }
